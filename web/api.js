// api.js - requests to the handpose service. Every failure becomes an ApiError whose message is
// fit to show a person: the service's own {"error": {"code", "message"}} when it sent one, else a
// sentence about the transport (unreachable server, a body that is not JSON).

export class ApiError extends Error {
  constructor(message, status = 0, code = "") {
    super(message);
    this.name = "ApiError";
    this.status = status;
    this.code = code;
  }
  // "message (HTTP 422, impossible_pose)"; the code helps when reporting a problem.
  get readable() {
    const tail = [this.status ? `HTTP ${this.status}` : "", this.code].filter(Boolean).join(", ");
    return tail ? `${this.message} (${tail})` : this.message;
  }
}

async function errorFrom(resp) {
  let body = null;
  try {
    body = await resp.json();
  } catch {
    // not JSON: a proxy's page or a cut connection
  }
  const e = body && body.error;
  if (e && typeof e.message === "string")
    return new ApiError(e.message, resp.status, typeof e.code === "string" ? e.code : "");
  return new ApiError(`the server answered ${resp.status} ${resp.statusText || ""}`.trim(),
                      resp.status);
}

// fetch() that rejects with ApiError for HTTP errors and network failures; aborts pass through.
export async function request(url, options = {}) {
  let resp;
  try {
    resp = await fetch(url, options);
  } catch (err) {
    if (err && err.name === "AbortError") throw err;
    throw new ApiError("the server could not be reached; is `handpose serve` running?");
  }
  if (!resp.ok) throw await errorFrom(resp);
  return resp;
}

export async function getJSON(url, options = {}) {
  const resp = await request(url, options);
  try {
    return await resp.json();
  } catch {
    throw new ApiError("the server's answer was not valid JSON", resp.status);
  }
}

export const FINGERS = ["thumb", "index", "middle", "ring", "pinky"];

// The query string of a pose ({view, roll, thumb, ...}) as GET /render reads it.
export function poseQuery(pose, extra = {}) {
  const q = new URLSearchParams();
  q.set("view", String(pose.view));
  q.set("roll", String(pose.roll ?? 0));
  for (const f of FINGERS) q.set(f, String(pose[f]));
  for (const [k, v] of Object.entries(extra)) q.set(k, String(v));
  return q.toString();
}

export function renderURL(pose, extra) {
  return `/render?${poseQuery(pose, extra)}`;
}

// POST /estimate with the image as the multipart field "image", so the service (not the
// browser's guess of a MIME type) decides whether the bytes are PNG or JPEG.
export function estimate(blob, params, signal) {
  const form = new FormData();
  form.append("image", blob, blob.name || "image");
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(params)) if (v !== "" && v != null) q.set(k, String(v));
  const qs = q.toString();
  return getJSON(`/estimate${qs ? "?" + qs : ""}`, { method: "POST", body: form, signal });
}
