// The few REST calls of the compare page, through the main page's client (../api.js): a
// failure is an ApiError whose message is the server's `detail` in plain words.

import { request } from "../api.js";

export const api = {
  getMap: (name) => request("GET", `/api/maps/${encodeURIComponent(name)}?grid=rows`),
  trace: (body) => request("POST", "/api/plan/trace", { json: body }),
};
