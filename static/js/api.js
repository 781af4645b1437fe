// REST client for the neurofield API (docs/design.md §7). Every failure becomes an ApiError whose
// message is plain words taken from the server's `detail`.

export class ApiError extends Error {
  constructor(message, status, detail) {
    super(message);
    this.name = "ApiError";
    this.status = status;
    this.detail = detail;
  }
}

// FastAPI's 422 detail is either a string or a list of {loc, msg}; turn both into one sentence.
export function describeDetail(detail) {
  if (detail == null) return "";
  // "(PATCH goal)"-style hints are for API users; the page has its own tools for that.
  if (typeof detail === "string") return detail.replace(/\s*\((?:PATCH|POST|PUT) [^)]*\)/g, "");
  if (Array.isArray(detail)) {
    return detail
      .map((d) => {
        if (typeof d === "string") return d;
        const loc = Array.isArray(d.loc) ? d.loc.filter((p) => p !== "body").join(".") : "";
        return loc ? `${loc}: ${d.msg}` : d.msg || JSON.stringify(d);
      })
      .join("; ");
  }
  if (typeof detail === "object") return detail.msg || detail.message || JSON.stringify(detail);
  return String(detail);
}

export async function request(method, path, { json, form, query } = {}) {
  let url = path;
  if (query) {
    const q = new URLSearchParams();
    for (const [k, v] of Object.entries(query)) if (v != null) q.set(k, String(v));
    const s = q.toString();
    if (s) url += `?${s}`;
  }
  const init = { method, headers: {} };
  if (json !== undefined) {
    init.headers["Content-Type"] = "application/json";
    init.body = JSON.stringify(json);
  } else if (form !== undefined) {
    init.body = form; // the browser sets the multipart boundary
  }
  let resp;
  try {
    resp = await fetch(url, init);
  } catch (err) {
    throw new ApiError(`cannot reach the server (${err.message})`, 0, null);
  }
  const type = resp.headers.get("content-type") || "";
  let body = null;
  if (type.includes("application/json")) {
    body = await resp.json().catch(() => null);
  } else if (!resp.ok) {
    body = { detail: (await resp.text().catch(() => "")).slice(0, 300) };
  }
  if (!resp.ok) {
    const detail = body && "detail" in body ? body.detail : null;
    const words = describeDetail(detail) || resp.statusText || "request failed";
    throw new ApiError(words, resp.status, detail);
  }
  return body;
}

const enc = encodeURIComponent;

export const api = {
  config: () => request("GET", "/api/config"),
  health: () => request("GET", "/api/health"),
  plan: (body) => request("POST", "/api/plan", { json: body }),

  createSession: (body) => request("POST", "/api/sessions", { json: body }),
  listSessions: () => request("GET", "/api/sessions"),
  getSession: (id) => request("GET", `/api/sessions/${enc(id)}`),
  patchSession: (id, body) => request("PATCH", `/api/sessions/${enc(id)}`, { json: body }),
  deleteSession: (id) => request("DELETE", `/api/sessions/${enc(id)}`),
  // kind: true (obstacles), false (free) or a number (a traversal cost for the cost layer)
  paint: (id, cells, kind) =>
    request("POST", `/api/sessions/${enc(id)}/paint`, {
      json: typeof kind === "number" ? { cells, cost: kind } : { cells, obstacle: kind },
    }),
  inflate: (id, body) => request("POST", `/api/sessions/${enc(id)}/inflate`, { json: body }),
  step: (id, ticks = 1) => request("POST", `/api/sessions/${enc(id)}/step`, { json: { ticks } }),
  run: (id) => request("POST", `/api/sessions/${enc(id)}/run`, { json: {} }),
  reset: (id) => request("POST", `/api/sessions/${enc(id)}/reset`, { json: {} }),
  lta: (id) => request("GET", `/api/sessions/${enc(id)}/lta`),
  path: (id) => request("POST", `/api/sessions/${enc(id)}/path`, { json: {} }),
  movers: (id, body) => request("POST", `/api/sessions/${enc(id)}/movers`, { json: body }),
  robot: (id, body) => request("POST", `/api/sessions/${enc(id)}/robot`, { json: body }),
  randomMap: (id, body) => request("POST", `/api/sessions/${enc(id)}/random`, { json: body }),
  demoMap: (id, body) => request("POST", `/api/sessions/${enc(id)}/demo`, { json: body }),

  // arms (core.cspace): stateless plans and sessions on the C-space torus
  armPlan: (body) => request("POST", "/api/arm/plan", { json: body }),
  createArmSession: (body) => request("POST", "/api/arm/sessions", { json: body }),
  patchArmSession: (id, body) => request("PATCH", `/api/arm/sessions/${enc(id)}`, { json: body }),
  armPath: (id) => request("POST", `/api/arm/sessions/${enc(id)}/path`, { json: {} }),
  // cars (core.vehicle): a plan on the heading lattice
  carPlan: (body) => request("POST", "/api/car/plan", { json: body }),

  listMaps: () => request("GET", "/api/maps"),
  getMap: (name) => request("GET", `/api/maps/${enc(name)}`),
  putMap: (name, body) => request("PUT", `/api/maps/${enc(name)}`, { json: body }),
  deleteMap: (name) => request("DELETE", `/api/maps/${enc(name)}`),
  importMap: (name, files, fields = {}) => {
    const form = new FormData();
    for (const f of files) form.append("files", f, f.name);
    for (const [k, v] of Object.entries(fields)) if (v != null) form.append(k, String(v));
    return request("POST", `/api/maps/${enc(name)}/import`, { form });
  },
  exportUrl: (name, format = "png") => `/api/maps/${enc(name)}/export?format=${enc(format)}`,
};
