// Talking to the service: JSON in and out, the bearer token from the token field (token.js).
import { getToken } from "./token.js";

export class ApiError extends Error {
  constructor(status, body) {
    super(body && body.detail ? body.detail : `HTTP ${status}`);
    this.status = status;
    this.field = body && body.field;
    if (status === 401) this.message = `${this.message}: type the service's token in the "token" field`;
  }
}

export async function api(path, body) {
  const headers = { "Content-Type": "application/json" };
  const token = getToken();
  if (token) headers.Authorization = `Bearer ${token}`;
  const init = body === undefined ? { headers } : { method: "POST", headers, body: JSON.stringify(body) };
  const res = await fetch(path, init);
  const data = await res.json().catch(() => null);
  if (!res.ok) throw new ApiError(res.status, data);
  return data;
}

// the ids the service knows (store.py): plant:SEED[:SIZE_M] and store or upload names
const PLANT_ID = /^plant:\d{1,9}(:\d{1,4}(\.\d{1,3})?)?$/;
const NAME_ID = /^[A-Za-z0-9_-]{1,64}$/;

// the URL of a map's resource; an id the service cannot know is refused here, so "." or ".." never
// becomes a path segment the URL parser resolves into another resource (%2E is "." to it too)
export function mapUrl(id, resource = "") {
  if (PLANT_ID.test(id) || NAME_ID.test(id)) return `/api/maps/${encodeURIComponent(id)}${resource}`;
  // plant:SEED[:SIZE_M] in form, but out of the service's bounds: say which part
  const plant = /^plant:(\d+)(?::(\d+)(\.\d+)?)?$/.exec(id);
  if (plant && plant[1].length > 9) throw new Error(`map '${id}': a plant seed has at most 9 digits`);
  if (plant) throw new Error(`map '${id}': a plant map is at most 9999 m wide, with at most 3 decimals`);
  throw new Error(`unknown map '${id}': use plant:SEED[:SIZE_M] or a name from the list`);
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
