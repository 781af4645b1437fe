// Where maps come from: a blank grid, seeded random obstacles, the paper's demo map, the
// server's map library (save / load / delete by name), file import and PNG export.
// Built-in maps are read-only; replacing a saved map asks first.

import { api, ApiError } from "./api.js";
import { askConfirm } from "./confirm.js";
import { ownCosts } from "./costs.js";
import { Grid, randomGrid } from "./grid.js";
import { packBits, packCost } from "./session/codec.js";

const $ = (id) => document.getElementById(id);
const words = (names) => names.join(" and ");
const PAPER_DEMO = "paper-demo"; // the built-in map Paper demo loads (the server's /demo)

export class Library {
  constructor(model, { notify }) {
    this.model = model;
    this.notify = notify;
    this.maps = []; // the library's maps as the server listed them last ({name, builtin, ...})
    this.bind();
  }

  // The map-name pattern and the grid limits the server serves (GET /api/config).
  configure(cfg) {
    this.namePattern = new RegExp(cfg.map_name_pattern);
    this.limits = cfg.limits;
    for (const id of ["map-height", "map-width"]) $(id).max = String(cfg.limits.max_side);
  }

  bind() {
    const guard = (fn) => async () => {
      try {
        await fn();
      } catch (err) {
        this.notify(err.message);
      }
    };
    $("btn-clear").addEventListener("click", guard(() => this.clear()));
    $("btn-random").addEventListener("click", guard(() => this.random()));
    $("btn-demo").addEventListener("click", guard(() => this.demo()));
    $("btn-save").addEventListener("click", guard(() => this.save()));
    $("btn-load").addEventListener("click", guard(() => this.load($("map-list").value)));
    $("btn-delete").addEventListener("click", guard(() => this.remove($("map-list").value)));
    $("btn-import").addEventListener("click", guard(() => this.importFiles()));
    $("btn-export").addEventListener("click", guard(() => this.exportPng()));
    const density = $("rand-density");
    density.addEventListener("input", () => ($("rand-density-out").textContent = density.value));
    $("map-list").addEventListener("change", () => this.showSelected());
    this.model.addEventListener("change", (e) => {
      if (e.detail === "grid" && this.model.grid) {
        $("map-height").value = String(this.model.grid.height);
        $("map-width").value = String(this.model.grid.width);
      }
    });
  }

  size() {
    const h = Math.trunc(Number($("map-height").value));
    const w = Math.trunc(Number($("map-width").value));
    const { max_side: side, max_cells: cells } = this.limits;
    if (!(h >= 2 && h <= side)) throw new Error(`rows must be a whole number from 2 to ${side}, got ${$("map-height").value}`);
    if (!(w >= 2 && w <= side)) throw new Error(`cols must be a whole number from 2 to ${side}, got ${$("map-width").value}`);
    if (h * w > cells) {
      throw new Error(`${h} × ${w} = ${h * w} cells is over the server's limit of ${cells} cells`);
    }
    return [h, w];
  }

  // Start and goal survive a new grid when they still fit; otherwise they are cleared.
  markersFor(h, w) {
    const fit = (cell) => (cell && cell[0] < h && cell[1] < w ? cell : null);
    return { start: fit(this.model.start), goal: fit(this.model.goal) };
  }

  // Clear keeps the start and goal where they still fit and says which ones it removed.
  async clear() {
    const [h, w] = this.size();
    const m = this.model;
    const markers = this.markersFor(h, w);
    const dropped = ["start", "goal"].filter((k) => m[k] && !markers[k]);
    const kept = ["start", "goal"].filter((k) => markers[k]);
    await m.setGrid(new Grid(h, w), markers);
    let text = `cleared: a blank ${h} × ${w} map`;
    if (kept.length) text += `; ${words(kept)} kept`;
    if (dropped.length) {
      text += `; the ${words(dropped)} ${dropped.length > 1 ? "were" : "was"} outside it and ` +
        `${dropped.length > 1 ? "were" : "was"} removed: place ${dropped.length > 1 ? "them" : "it"} again`;
    }
    this.notify(text, "info", { timeout: 4000 });
  }

  // Clear walls: every wall gone on the map as it is (size, start, goals and the cost
  // layer stay); asks first, saying how many walls go.
  async clearWalls() {
    const m = this.model;
    if (m.volume) throw new Error("Clear walls is for 2-D maps; use Clear for a blank one");
    const g = m.grid;
    if (!g) return;
    let walls = 0;
    for (let k = 0; k < g.free.length; k++) if (!g.free[k]) walls++;
    if (!walls) {
      this.notify("there are no walls to clear", "info", { timeout: 2500 });
      return;
    }
    const n = `${walls} wall${walls === 1 ? "" : "s"}`;
    if (!(await askConfirm(`Clear walls removes ${n} (the start, goals and costs stay). Clear them?`,
      { ok: "Clear walls", cancel: "Cancel" }))) {
      this.notify("kept the walls", "info", { timeout: 2500 });
      return;
    }
    await m.setGrid(new Grid(g.height, g.width), {});
    this.notify(`cleared ${n}`, "info", { timeout: 3000 });
  }

  async random() {
    const [h, w] = this.size();
    const density = Number($("rand-density").value);
    const seed = Math.max(0, Math.trunc(Number($("rand-seed").value) || 0));
    const m = this.model;
    try {
      const s = await api.randomMap(m.id, { density, seed, height: h, width: w });
      if (s) m.applySummary(s, { full: true });
    } catch (err) {
      // An older server without the endpoint: make the same kind of map here.
      if (!(err instanceof ApiError) || (err.status !== 404 && err.status !== 405)) throw err;
      const { start, goal } = this.markersFor(h, w);
      await m.setGrid(randomGrid(h, w, density, seed, [start, goal]), { start, goal });
    }
  }

  // What loading the paper's demo would replace of the user's work: "14 walls and 5 cells
  // with costs", or "" (a blank map, or the demo map itself unchanged).
  async workOnMap() {
    const m = this.model;
    const free = m.volume ? m.volume.free : m.grid?.free;
    if (!free) return "";
    let walls = 0;
    for (let k = 0; k < free.length; k++) if (!free[k]) walls++;
    const costs = ownCosts(m.cost, m.grid);
    if (!walls && !costs) return "";
    if (!costs && !m.volume) {
      const demo = await api.getMap(PAPER_DEMO).catch(() => null);
      const rows = demo?.grid?.rows;
      if (rows && JSON.stringify(rows) === JSON.stringify(m.grid.toRows())) return "";
    }
    const parts = [];
    if (walls) parts.push(`${walls} wall${walls === 1 ? "" : "s"}`);
    if (costs) parts.push(`${costs} cell${costs === 1 ? "" : "s"} with costs`);
    return words(parts);
  }

  // The paper's demo replaces the map: it asks first when the map holds the user's walls
  // or costs, and says what it did.
  async demo() {
    const m = this.model;
    await m.flushPaint();
    const work = await this.workOnMap();
    if (work) {
      const ok = await askConfirm(
        `Paper demo replaces this map, its ${work}, its start and goals with the paper's ` +
          "100 × 100 map. Replace this map?",
        { ok: "Replace", cancel: "Cancel" },
      );
      if (!ok) {
        this.notify("kept this map; the paper demo was not loaded", "info", { timeout: 3000 });
        return;
      }
    }
    const s = await api.demoMap(m.id, { seed: 0 });
    if (s) m.applySummary(s, { full: true });
    if (work) this.notify(`replaced this map (${work}) with the paper's demo`, "info", { timeout: 3000 });
  }

  async refreshList(select = null) {
    const maps = await api.listMaps();
    this.maps = maps;
    const list = $("map-list");
    const keep = select ?? list.value;
    list.replaceChildren();
    if (!maps.length) {
      const opt = document.createElement("option");
      opt.value = "";
      opt.textContent = "(no saved maps)";
      list.append(opt);
    }
    for (const info of maps) {
      const opt = document.createElement("option");
      opt.value = info.name;
      opt.textContent = info.builtin ? `${info.name} (built-in)` : info.name;
      opt.title = `${info.height} × ${info.width}` + (info.builtin ? ", built in: read-only" : "");
      if (info.builtin) opt.className = "builtin";
      list.append(opt);
    }
    if (keep && maps.some((i) => i.name === keep)) list.value = keep;
    this.showSelected({ fillName: false });
  }

  info(name) {
    return this.maps.find((i) => i.name === name) || null;
  }

  // A built-in map offers Load only: its name does not go into Name (saving or importing
  // under it is refused), and Delete is off.
  showSelected({ fillName = true } = {}) {
    const info = this.info($("map-list").value);
    const del = $("btn-delete");
    del.disabled = !info || info.builtin;
    del.title = info?.builtin
      ? `"${info.name}" is built in and read-only: it cannot be deleted`
      : "Delete the selected map";
    if (fillName && info && !info.builtin) $("map-name").value = info.name;
  }

  // Before a map is written under `name`: refuse built-in names, ask before replacing a
  // saved map. True when the write should go ahead (with overwrite).
  async mayWrite(name, verb) {
    await this.refreshList();
    const info = this.info(name);
    if (!info) return true;
    if (info.builtin) {
      throw new Error(`"${name}" is a built-in map and read-only; type another name to ${verb} under`);
    }
    const when = info.updated ? ` (saved ${new Date(info.updated * 1000).toLocaleString()})` : "";
    return askConfirm(
      `A map named "${name}" is already in the library${when}. Replace it with this one?`,
      { ok: "Replace", cancel: "Cancel" },
    );
  }

  name() {
    const name = $("map-name").value.trim();
    if (!name) throw new Error("type a name for the map first");
    if (!this.namePattern.test(name)) {
      throw new Error(`"${name}" is not a valid map name: use letters, digits, '_', '.', '-' (up to 64, starting with a letter or digit)`);
    }
    return name;
  }

  // Save (and Export, which saves first) asks before it replaces a saved map; false when
  // the user said no.
  async save({ verb = "save" } = {}) {
    const name = this.name();
    const m = this.model;
    if (!(await this.mayWrite(name, verb))) {
      this.notify(`kept the saved "${name}"; nothing was written`, "info", { timeout: 2500 });
      return false;
    }
    await m.flushPaint();
    const v = m.volume; // a 3-D session saves its whole volume, packed
    // the whole session: grid, start, every goal, the cost layer (2-D)
    const goals = v ? m.goals3 : m.goals;
    await api.putMap(name, {
      grid: v ? { shape: [v.depth, v.height, v.width], packed: packBits(v.free) } : { rows: m.grid.toRows() },
      start: v ? m.start3 : m.start,
      goal: goals?.length > 1 ? goals : v ? m.goal3 : m.goal,
      cost: !v && m.cost ? packCost(m.cost, [m.grid.height, m.grid.width]) : null,
      meta: { source: "page" },
    });
    await this.refreshList(name);
    this.notify(`saved "${name}"`, "info", { timeout: 2500 });
    return true;
  }

  async load(name) {
    if (!name) throw new Error("no saved map selected");
    const map = await api.getMap(name);
    if (!map.grid.rows && map.shape.length === 3) {
      // a 3-D map opens as a new 3-D session, shown slice by slice
      await this.model.create({ map: name }); // (the page shows and remembers it)
      $("map-name").value = name;
      return;
    }
    if (!map.grid.rows) {
      throw new Error(`"${name}" is a ${map.shape.length}-D map; the page shows 2-D and 3-D maps`);
    }
    // the session takes the stored map whole (PATCH map): its grid, start, goal(s), cost
    // layer, how it wraps, its resolution and origin (metres) and its unknown cells
    await this.model.loadMap(name);
    $("map-name").value = name;
  }

  async remove(name) {
    if (!name) throw new Error("no saved map selected");
    if (this.info(name)?.builtin) throw new Error(`"${name}" is built in and read-only`);
    await api.deleteMap(name);
    await this.refreshList();
    this.notify(`deleted "${name}"`, "info", { timeout: 2500 });
  }

  async importFiles() {
    const files = [...$("import-file").files];
    if (!files.length) throw new Error("choose a file to import first (PNG, PGM + YAML, or .map)");
    let name = $("map-name").value.trim();
    if (!name) {
      name = files[0].name.replace(/\.[^.]*$/, "").replace(/[^A-Za-z0-9_.-]/g, "-").slice(0, 64);
      if (!/^[A-Za-z0-9]/.test(name)) name = `map-${name}`;
      $("map-name").value = name;
    }
    this.name(); // validates
    if (!(await this.mayWrite(name, "import"))) {
      this.notify(`kept the saved "${name}"; nothing was imported`, "info", { timeout: 2500 });
      return;
    }
    await api.importMap(name, files, { overwrite: this.info(name) ? "true" : null });
    await this.refreshList(name);
    await this.load(name);
    this.notify(`imported "${name}"`, "info", { timeout: 2500 });
  }

  async exportPng() {
    const name = this.name();
    if (!(await this.save({ verb: "export" }))) return;
    const format = this.model.volume ? "npy" : "png"; // a 3-D map: the numpy file
    const a = document.createElement("a");
    a.href = api.exportUrl(name, format);
    a.download = `${name}.${format}`;
    document.body.append(a);
    a.click();
    a.remove();
  }
}
