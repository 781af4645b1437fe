// The Stats card: the field's tick and activity, the last plan's outcome, which engine
// made it and why (the plan's `engine_reason`), and the server's warnings about the
// session or the plan.

const $ = (id) => document.getElementById(id);

// Writes only what changes: the same text written again still makes the browser lay out
// and repaint the card, on every event while the user paints.
function setText(el, text) {
  if (el.textContent !== text) el.textContent = text;
}

function setClass(el, name) {
  if (el.className !== name) el.className = name;
}

export function formatNumber(x, digits = 3) {
  if (x == null || Number.isNaN(x)) return "–";
  if (!Number.isFinite(x)) return "∞";
  return String(+Number(x).toFixed(digits));
}

// A plan's length: metres on a map with a resolution (the server's `length_m`), else cells.
export function pathLength(plan) {
  if (typeof plan.length_m === "number") return `${formatNumber(plan.length_m)} m`;
  if (typeof plan.length === "number") return `${formatNumber(plan.length)} cells`;
  return "–";
}

function seconds(s) {
  return s < 1 ? `${formatNumber(s * 1000, 1)} ms` : `${formatNumber(s, 2)} s`;
}

// The planner's work: the field's ticks, or the cells an exact search labelled.
export function workDone(work) {
  if (!work || typeof work.count !== "number") return "–";
  return work.unit === "ticks" ? `${work.count} ticks of the field` : `${work.count} cells labelled`;
}

export class Stats {
  constructor(model) {
    this.model = model;
    model.addEventListener("change", (e) => {
      if (["status", "plan", "grid", "sta", "params", "warnings"].includes(e.detail)) this.show();
    });
  }

  show() {
    const m = this.model;
    setText($("stat-tick"), String(m.tick));
    setText($("stat-active"), String(m.activeCount));
    setText($("stat-start-active"), m.reachedTick == null ? "not yet" : `yes, tick ${m.reachedTick}`);
    setText($("stat-size"), m.grid ? `${m.grid.height} × ${m.grid.width}` : "–");
    setText($("stat-viewers"), m.viewers == null ? "–" : String(m.viewers));
    this.showPlan(m.plan3 ?? m.plan); // a 3-D session: the whole path, not the slice's
    this.showWarnings([...(m.warnings || []), ...(m.plan?.warnings || [])]);
  }

  showPlan(plan) {
    const cost = $("stat-cost");
    const outcome = $("stat-outcome");
    const why = $("stat-engine-why");
    if (!plan) {
      setClass(outcome, "");
      setText(cost, "–");
      if (cost.dataset.cost !== "") cost.dataset.cost = "";
      setText($("stat-steps"), "–");
      for (const id of ["stat-length", "stat-time", "stat-work"]) setText($(id), "–");
      setText(outcome, "–");
      setText($("stat-replans"), "–");
      setText($("stat-engine"), "–");
      setText(why, "");
      return;
    }
    setText(cost, formatNumber(plan.cost));
    const shown = plan.cost == null ? "" : String(plan.cost);
    if (cost.dataset.cost !== shown) cost.dataset.cost = shown;
    const steps = Array.isArray(plan.path) ? Math.max(0, plan.path.length - 1) : null;
    setText($("stat-steps"), steps == null ? "–" : String(steps));
    setText($("stat-length"), pathLength(plan));
    setText($("stat-time"), typeof plan.seconds === "number" ? seconds(plan.seconds) : "–");
    setText($("stat-work"), workDone(plan.work));
    if (plan.reached) {
      setText(outcome, "reached the goal");
      setClass(outcome, "ok");
    } else if (plan.stop) {
      setText(outcome, `stopped early at (${plan.stop[0]}, ${plan.stop[1]})` +
        (plan.reason ? ` — ${plan.reason}` : ""));
      setClass(outcome, "warn");
    } else {
      setText(outcome, plan.reason || "did not reach the goal");
      setClass(outcome, "bad");
    }
    const stops = plan.early_stops || [];
    setText($("stat-replans"), String(plan.replans ?? 0) +
      (stops.length ? ` (stops: ${stops.map((s) => `(${s[0]}, ${s[1]})`).join(" ")})` : ""));
    setText($("stat-engine"), plan.engine || "–");
    setText(why, plan.engine_reason || ""); // the server says why (auto's choice)
  }

  showWarnings(warnings) {
    const box = $("stat-warnings");
    const unique = [...new Set(warnings)];
    const key = JSON.stringify(unique);
    if (box.dataset.shown === key) return; // unchanged: no new list to lay out
    box.dataset.shown = key;
    box.replaceChildren(...unique.map((w) => {
      const li = document.createElement("li");
      li.textContent = w;
      return li;
    }));
    box.hidden = unique.length === 0;
  }
}
