// The bearer token: typed into the token field and kept in sessionStorage (this tab only), never
// in the URL. A `?token=...` link is read once, then taken out of the address bar and history.
const KEY = "petropath.token";

export function takeTokenFromUrl() {
  const url = new URL(location.href);
  if (!url.searchParams.has("token")) return;
  setToken(url.searchParams.get("token"));
  url.searchParams.delete("token");
  history.replaceState(history.state, "", url.pathname + url.search + url.hash);
}

export const getToken = () => sessionStorage.getItem(KEY) || "";

export function setToken(token) {
  if (token) sessionStorage.setItem(KEY, token);
  else sessionStorage.removeItem(KEY);
}
