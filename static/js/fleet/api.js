// The few REST calls of the fleet page, through the main page's client (../api.js): a failure
// is an ApiError whose message is the server's `detail` in plain words (a 422 names the
// field, e.g. "agents[3].goal: ...").

import { request } from "../api.js";

const enc = encodeURIComponent;

export const api = {
  getMap: (name) => request("GET", `/api/maps/${enc(name)}?grid=rows`),
  mapf: (body) => request("POST", "/api/mapf", { json: body }),
  // a fleet run live on a session of its own (common/live.js)
  putFleet: (id, body) => request("PUT", `/api/sessions/${enc(id)}/fleet`, { json: body }),
};
