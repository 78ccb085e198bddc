// Talking to the service: JSON in and out, the bearer token from the page's URL (?token=...).
const token = new URLSearchParams(location.search).get("token");

export class ApiError extends Error {
  constructor(status, body) {
    super(body && body.detail ? body.detail : `HTTP ${status}`);
    this.status = status;
    this.field = body && body.field;
  }
}

export async function api(path, body) {
  const headers = { "Content-Type": "application/json" };
  if (token) headers.Authorization = `Bearer ${token}`;
  const init = body === undefined ? { headers } : { method: "POST", headers, body: JSON.stringify(body) };
  const res = await fetch(path, init);
  const data = await res.json().catch(() => null);
  if (!res.ok) throw new ApiError(res.status, data);
  return data;
}

// {"shape": [H, W], "bits": base64 of numpy.packbits, row-major, MSB first} -> Uint8Array of 0/1
export function unpackMask(packed) {
  const [h, w] = packed.shape;
  const bytes = Uint8Array.from(atob(packed.bits), (c) => c.charCodeAt(0));
  const out = new Uint8Array(h * w);
  for (let i = 0; i < h * w; i++) out[i] = (bytes[i >> 3] >> (7 - (i & 7))) & 1;
  return out;
}

export function decodeBytes(b64) {
  return Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
}
