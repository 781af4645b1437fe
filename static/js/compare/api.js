// The few REST calls of the compare page; a failure becomes an Error whose message is the
// server's `detail` in plain words (a 422 names the field, e.g. "start: ...").

function words(detail) {
  if (detail == null) return "";
  if (typeof detail === "string") return detail;
  if (Array.isArray(detail)) {
    return detail
      .map((d) => {
        const loc = Array.isArray(d.loc) ? d.loc.filter((p) => p !== "body").join(".") : "";
        return loc ? `${loc}: ${d.msg}` : d.msg || JSON.stringify(d);
      })
      .join("; ");
  }
  return JSON.stringify(detail);
}

async function request(method, path, json) {
  const init = { method, headers: {} };
  if (json !== undefined) {
    init.headers["Content-Type"] = "application/json";
    init.body = JSON.stringify(json);
  }
  let resp;
  try {
    resp = await fetch(path, init);
  } catch (err) {
    throw new Error(`cannot reach the server (${err.message})`, { cause: err });
  }
  const body = await resp.json().catch(() => null);
  if (!resp.ok) {
    const detail = body && "detail" in body ? body.detail : null;
    const error = new Error(words(detail) || resp.statusText || "request failed");
    error.status = resp.status;
    throw error;
  }
  return body;
}

export const api = {
  listMaps: () => request("GET", "/api/maps"),
  getMap: (name) => request("GET", `/api/maps/${encodeURIComponent(name)}?grid=rows`),
  trace: (body) => request("POST", "/api/plan/trace", body),
};
