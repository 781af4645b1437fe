// The toolbar and side-panel controls (running, field parameters, noise, replanning; the
// costs card is costs.js).
// Controls send changes to the session model; model changes update them.

import { applyRange, config, fillSelect, inhibitionBound, inhibitionRange } from "./config.js";
import { onNumber } from "./fields.js";

const $ = (id) => document.getElementById(id);

// The move costs the kernel editor shows for each preset: served by /api/config (`kernels`,
// from core.metric_kernel), d_row, d_col order; null = move forbidden, centre unused.
export function presetKernel(name) {
  return config().kernels[name];
}

// What each preset does, in the picker (the values stay the API's names). The "diagonal"
// preset makes straight moves dear: its paths zig-zag, and the name says so.
const METRIC_NAMES = {
  chebyshev: "every move 1 (chebyshev, the paper's)",
  octile: "diagonal √2, straight 1 (octile)",
  manhattan: "4 moves only, no diagonals (manhattan)",
  diagonal: "zig-zag: diagonal 1, straight 3 (fig 6's \"diagonal\")",
};

// Whether a kernel (3 x 3, null = forbidden) allows a diagonal move.
export const hasDiagonal = (kernel) =>
  [kernel[0][0], kernel[0][2], kernel[2][0], kernel[2][2]].some((v) => v != null && Number.isFinite(v));

const NOISE = [
  // checkbox, slider, readout, params.noise key
  ["sel-noise-on", "sel-bits", "sel-bits-out", "selection_bits"],
  ["lta-noise-on", "lta-bits", "lta-bits-out", "lta_bits"],
  ["sta-noise-on", "sta-bits", "sta-bits-out", "sta_bits"],
];

export class Controls {
  constructor(model, { renderer, painter, notify, plan }) {
    this.model = model;
    this.renderer = renderer;
    this.painter = painter;
    this.notify = notify;
    this.planAction = plan;
    this.kernelInputs = [];
    this.buildKernel();
    this.bind();
    model.addEventListener("change", (e) => this.onChange(e.detail));
  }

  // The lists, ranges and starting values the server serves (GET /api/config).
  configure(cfg) {
    this.showKernel(cfg.kernels[cfg.defaults.metric]);
    fillSelect($("metric"), cfg.metrics, (n) => METRIC_NAMES[n] ?? n);
    fillSelect($("engine"), cfg.engines);
    fillSelect($("selection"), cfg.selections);
    fillSelect($("lta-model"), cfg.lta_noise_models);
    for (const [, sliderId, , key] of NOISE) {
      const slider = $(sliderId);
      applyRange(slider, cfg.ranges[key]);
      slider.value = String(cfg.ranges[key].initial);
    }
    applyRange($("inhibition"), cfg.ranges.inhibition);
    applyRange($("fps"), cfg.ranges.fps);
  }

  // The speed slider starts at the session's own rate.
  showFps(fps) {
    $("fps").value = String(fps);
    $("fps-out").textContent = `${$("fps").value} fps`;
  }

  // ---- wiring ----
  bind() {
    const m = this.model;
    const guard = (fn) => async () => {
      try {
        await fn();
      } catch (err) {
        this.notify(err.message);
      }
    };

    for (const btn of document.querySelectorAll("button.tool")) {
      btn.addEventListener("click", () => this.setTool(btn.dataset.tool));
    }
    const brush = $("brush-size");
    brush.addEventListener("input", () => {
      this.painter.brushSize = Number(brush.value);
      $("brush-size-out").textContent = brush.value;
    });

    $("btn-play").addEventListener("click", () => this.togglePlay());
    $("btn-step").addEventListener("click", guard(() => m.step(1)));
    $("btn-reset").addEventListener("click", guard(() => m.reset()));
    $("btn-run").addEventListener("click", guard(() => this.runToStart()));
    $("btn-plan").addEventListener("click", () => this.planAction());
    const fps = $("fps");
    fps.addEventListener("input", () => {
      $("fps-out").textContent = `${fps.value} fps`;
      m.setFps(Number(fps.value));
    });

    $("stop-at-start").addEventListener("change", () => {
      m.stopAtStart = $("stop-at-start").checked;
    });
    $("metric").addEventListener("change", () => {
      const name = $("metric").value;
      if (name === "custom") this.sendKernel();
      else {
        this.showKernel(presetKernel(name));
        m.setParams({ metric: name });
      }
    });
    // the plain controls over the metric and corner options
    $("no-corner-cutting").addEventListener("change", () =>
      m.setParams({ corner_cutting: !$("no-corner-cutting").checked }));
    $("allow-diagonal").addEventListener("change", () => {
      // off: 4 neighbours (manhattan); on again: the field's own metric, every move 1
      const name = $("allow-diagonal").checked ? "chebyshev" : "manhattan";
      $("metric").value = name;
      this.showKernel(presetKernel(name));
      m.setParams({ metric: name });
    });
    const inh = $("inhibition");
    inh.addEventListener("input", () => {
      $("inhibition-out").textContent = inh.value;
      this.showBound(Number(inh.value));
    });
    inh.addEventListener("change", () => m.setParams({ inhibition: Number(inh.value) }));
    $("engine").addEventListener("change", () => m.setParams({ engine: $("engine").value }));
    $("selection").addEventListener("change", () => m.setParams({ selection: $("selection").value }));

    for (const [boxId, sliderId, outId, key] of NOISE) {
      const box = $(boxId);
      const slider = $(sliderId);
      const send = () => m.setParams({ noise: { [key]: box.checked ? Number(slider.value) : null } });
      box.addEventListener("change", () => {
        slider.disabled = !box.checked;
        this.showBits(outId, box.checked ? Number(slider.value) : null);
        send();
      });
      slider.addEventListener("input", () => this.showBits(outId, Number(slider.value)));
      slider.addEventListener("change", send);
    }
    $("lta-model").addEventListener("change", () =>
      m.setParams({ noise: { lta_model: $("lta-model").value } }));
    onNumber($("noise-seed"), () => {
      const v = $("noise-seed").value.trim();
      const seed = v === "" ? null : Math.max(0, Math.trunc(Number(v)));
      if (seed !== (m.params.noise.seed ?? null)) m.setParams({ noise: { seed } });
    });
    $("replan").addEventListener("change", () => m.setParams({ replan: $("replan").checked }));
    onNumber($("max-replans"), () => {
      const n = Math.max(0, Math.trunc(Number($("max-replans").value) || 0));
      if (n !== m.params.max_replans) m.setParams({ max_replans: n });
    });
  }

  buildKernel() {
    const host = $("kernel");
    const names = [
      ["up-left", "up", "up-right"],
      ["left", "self", "right"],
      ["down-left", "down", "down-right"],
    ];
    for (let r = 0; r < 3; r++) {
      for (let c = 0; c < 3; c++) {
        const input = document.createElement("input");
        input.type = "number";
        input.min = "0";
        input.step = "0.1";
        input.id = `kernel-${r}-${c}`;
        input.setAttribute("aria-label", `Cost of moving ${names[r][c]}`);
        if (r === 1 && c === 1) {
          input.disabled = true;
          input.placeholder = "0";
          input.setAttribute("aria-label", "Cost of staying (always 0)");
        } else {
          onNumber(input, () => {
            $("metric").value = "custom";
            const kernel = JSON.stringify(this.readKernel());
            if (kernel !== this.sentKernel) this.sendKernel();
          });
        }
        host.appendChild(input);
        this.kernelInputs.push(input);
      }
    }
  }

  readKernel() {
    const k = [[], [], []];
    this.kernelInputs.forEach((input, i) => {
      const r = Math.floor(i / 3);
      if (i === 4) k[r].push(null);
      else k[r].push(input.value.trim() === "" ? null : Number(input.value));
    });
    return k;
  }

  showKernel(kernel) {
    this.kernelInputs.forEach((input, i) => {
      if (i === 4 || input.dataset.editing) return;
      const v = kernel[Math.floor(i / 3)][i % 3];
      input.value = v == null || !Number.isFinite(v) ? "" : String(+v.toFixed(4));
    });
  }

  sendKernel() {
    const kernel = this.readKernel();
    this.sentKernel = JSON.stringify(kernel);
    this.model.setParams({ metric: { kernel } });
  }

  // The period-2 bound next to the inhibition slider; below it the LTA may not hold the
  // distances (the server's warning says so too, in the Stats card).
  showBound(a) {
    const y = this.model.params?.disturbance ?? config().defaults.disturbance;
    const ndim = this.ndim();
    const bound = inhibitionBound(y, ndim);
    const { formula } = config().inhibition_bound;
    const el = $("inhibition-bound");
    const below = a < bound;
    el.textContent = `period-2 bound: A ≥ ${+bound.toFixed(3)} (${formula}, N = ${ndim}, y = ${y})` +
      (below ? ": below it the waves break up and the LTA may not hold the distances" : "");
    el.classList.toggle("warn", below);
    $("inhibition").setAttribute("aria-describedby", "inhibition-bound");
  }

  // The session's number of axes (a 3-D session's volume: 3).
  ndim() {
    return this.model.volume ? 3 : config().inhibition_bound.ndim;
  }

  showBits(outId, bits) {
    $(outId).textContent = bits == null ? "off" : `${bits} bit${Math.abs(bits) === 1 ? "" : "s"}`;
  }

  setTool(tool) {
    this.painter.setTool(tool);
    for (const btn of document.querySelectorAll("button.tool")) {
      btn.setAttribute("aria-pressed", String(btn.dataset.tool === tool));
    }
  }

  togglePlay() {
    const m = this.model;
    if (m.playing) m.pause();
    else m.play(Number($("fps").value));
  }

  async runToStart() {
    const m = this.model;
    if (!m.startCell) {
      this.notify("place the start first: the wave runs until it reaches the start");
      return;
    }
    const s = await m.run();
    if (s && s.reached_tick == null) {
      this.notify("the wave never reached the start: it is walled off from the goal", "info");
    }
  }

  // ---- model -> controls ----
  showPlaying() {
    const play = $("btn-play");
    const playing = String(this.model.playing);
    // written only when it changes (every status event of a paint would restyle the button)
    if (play.dataset.playing !== playing) play.dataset.playing = playing; // the CSS shows "Play" or "Pause"
    if (play.getAttribute("aria-pressed") !== playing) play.setAttribute("aria-pressed", playing);
  }

  onChange(what) {
    if (what === "params") this.showParams();
    if (what === "status") this.showPlaying();
  }

  showParams() {
    const p = this.model.params;
    if (typeof p.metric === "string" && presetKernel(p.metric)) {
      $("metric").value = p.metric;
      this.showKernel(presetKernel(p.metric));
    } else if (p.metric && typeof p.metric === "object" && Array.isArray(p.metric.kernel)) {
      $("metric").value = "custom";
      this.showKernel(p.metric.kernel.map((row) => row.map((v) => (v == null ? null : Number(v)))));
    }
    $("no-corner-cutting").checked = !p.corner_cutting;
    $("allow-diagonal").checked = hasDiagonal(this.readKernel());
    if (typeof p.inhibition === "number") {
      applyRange($("inhibition"), inhibitionRange(this.ndim())); // before the value: it clamps
      $("inhibition").value = String(p.inhibition);
      $("inhibition-out").textContent = String(p.inhibition);
      this.showBound(p.inhibition);
    }
    if (p.engine) $("engine").value = p.engine;
    if (p.selection) $("selection").value = p.selection;
    const noise = p.noise || {};
    for (const [boxId, sliderId, outId, key] of NOISE) {
      const bits = noise[key];
      $(boxId).checked = bits != null;
      $(sliderId).disabled = bits == null;
      if (bits != null) $(sliderId).value = String(bits);
      this.showBits(outId, bits ?? null);
    }
    if (noise.lta_model) $("lta-model").value = noise.lta_model;
    // A field the user is typing in keeps what they typed.
    const seed = $("noise-seed");
    if (!seed.dataset.editing) seed.value = noise.seed == null ? "" : String(noise.seed);
    $("replan").checked = !!p.replan;
    const maxReplans = $("max-replans");
    if (typeof p.max_replans === "number" && !maxReplans.dataset.editing) {
      maxReplans.value = String(p.max_replans);
    }
  }
}
