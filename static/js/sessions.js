// The visitor's sessions: the one this browser last showed (remembered in localStorage and
// reopened on the next visit to `/`, so visits do not pile up sessions on the server) and
// the Sessions card, which lists every session on the server to open or delete.

import { api } from "./api.js";
import { askConfirm } from "./confirm.js";

const $ = (id) => document.getElementById(id);
const KEY = "neurofield.session";

// The session this browser showed last (null: none, or no storage).
export function rememberedSession() {
  try {
    return localStorage.getItem(KEY);
  } catch {
    return null; // storage off (a private window's policy): every visit starts afresh
  }
}

export function rememberSession(id) {
  try {
    localStorage.setItem(KEY, id);
  } catch {
    // (see rememberedSession)
  }
}

// One line of the list: id, size, tick, viewers.
function describe(s) {
  const size = Array.isArray(s.shape) ? s.shape.join(" × ") : `${s.height} × ${s.width}`;
  const viewers = s.viewers == null ? "" : ` · ${s.viewers} viewer${s.viewers === 1 ? "" : "s"}`;
  return `${s.id} · ${size} · tick ${s.tick}${viewers}`;
}

export class SessionList {
  // open(id): show session id; fresh(): start a new session and show it.
  constructor(model, { notify, open, fresh }) {
    this.model = model;
    this.notify = notify;
    this.openSession = open;
    this.fresh = fresh;
    this.sessions = [];
    const guard = (fn) => async () => {
      try {
        await fn();
      } catch (err) {
        this.notify(err.message);
      }
    };
    $("btn-session-open").addEventListener("click", guard(() => this.open($("session-list").value)));
    $("btn-session-delete").addEventListener("click", guard(() => this.remove($("session-list").value)));
    $("btn-session-new").addEventListener("click", guard(() => this.create()));
    $("btn-session-refresh").addEventListener("click", guard(() => this.refresh()));
    $("sessions-card").addEventListener("toggle", () => {
      if ($("sessions-card").open) this.refresh().catch((err) => this.notify(err.message));
    });
  }

  // Refreshes can overlap (the card opening, a session attached): only the newest answer is
  // drawn, and it keeps the visitor's selection unless the session shown has changed since.
  async refresh() {
    const asked = (this.asked = (this.asked ?? 0) + 1);
    const sessions = await api.listSessions();
    if (asked !== this.asked) return; // a newer refresh is on its way
    this.sessions = sessions;
    const list = $("session-list");
    const shown = this.model.id;
    const picked = shown === this.drawnFor ? list.value : null;
    this.drawnFor = shown;
    list.replaceChildren(...sessions.map((s) => {
      const opt = document.createElement("option");
      opt.value = s.id;
      opt.textContent = describe(s) + (s.id === shown ? " (shown)" : "");
      return opt;
    }));
    if (picked && sessions.some((s) => s.id === picked)) list.value = picked;
    else if (sessions.some((s) => s.id === shown)) list.value = shown;
    list.dataset.drawn = String(asked); // (which refresh the list shows: for tests and tools)
    $("btn-session-delete").disabled = !sessions.length;
    $("btn-session-open").disabled = !sessions.length;
  }

  async open(id) {
    if (!id) throw new Error("no session selected");
    if (id !== this.model.id) await this.openSession(id);
    await this.refresh();
  }

  async create() {
    await this.fresh();
    await this.refresh();
    this.notify(`started session ${this.model.id}`, "info", { timeout: 2500 });
  }

  // Deleting asks first; deleting the session shown goes on with a new one (the page's
  // "closed" handling).
  async remove(id) {
    if (!id) throw new Error("no session selected");
    const info = this.sessions.find((s) => s.id === id);
    const shown = id === this.model.id ? " It is the one this page shows: a new one starts." : "";
    const viewers = info?.viewers ? ` ${info.viewers} viewer${info.viewers === 1 ? " has" : "s have"} it open.` : "";
    const ok = await askConfirm(`Delete session ${info ? describe(info) : id}?${viewers}${shown}`,
      { ok: "Delete", cancel: "Cancel" });
    if (!ok) {
      this.notify(`kept session ${id}`, "info", { timeout: 2500 });
      return;
    }
    await api.deleteSession(id);
    this.notify(`deleted session ${id}`, "info", { timeout: 4000 });
    await this.refresh();
  }
}
