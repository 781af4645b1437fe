// The "Costs & goals" card: the Cost brush's value and scale, Inflate (asks before it
// replaces a cost layer that has costs of its own) and Flat ground, the goal tolerance and
// the nearest-reachable fallback.

import { askConfirm } from "./confirm.js";
import { onNumber } from "./fields.js";
import { costCss } from "./render/palette.js";

const $ = (id) => document.getElementById(id);

// The free cells whose cost is not plain ground (1): what a new layer would replace.
export function ownCosts(cost, grid) {
  if (!cost || !grid) return 0;
  let n = 0;
  for (let k = 0; k < cost.length; k++) if (grid.free[k] && cost[k] !== 1) n++;
  return n;
}

export class CostsCard {
  constructor(model, { painter, notify }) {
    this.model = model;
    this.painter = painter;
    this.notify = notify;
    const guard = (fn) => async () => {
      try {
        await fn();
      } catch (err) {
        this.notify(err.message);
      }
    };
    const costValue = $("cost-value");
    const showCost = () => {
      painter.costValue = Number(costValue.value);
      $("cost-value-out").textContent = costValue.value;
      $("cost-swatch").style.background = costCss(Number(costValue.value));
    };
    costValue.addEventListener("input", showCost);
    $("cost-scale").addEventListener("change", () => {
      costValue.max = $("cost-scale").value;
      if (Number(costValue.value) > Number(costValue.max)) costValue.value = costValue.max;
      showCost();
    });
    showCost();
    $("btn-inflate").addEventListener("click", guard(() => this.inflate()));
    $("btn-clear-cost").addEventListener("click", guard(() => model.clearCost()));
    this.unit = "cells"; // what the card's distances are in: "m" on a map with a resolution
    this.unitRes = null;
    onNumber($("goal-tolerance"), () => {
      const v = $("goal-tolerance").value.trim();
      // params.goal_tolerance is in cells; the field speaks the card's unit
      const tol = v === "" ? null : Math.max(0, Number(v)) / (this.unitRes || 1);
      if (tol !== (model.params.goal_tolerance ?? null)) model.setParams({ goal_tolerance: tol });
    });
    $("nearest-reachable").addEventListener("change", () =>
      model.setParams({ nearest_reachable: $("nearest-reachable").checked }));
    model.addEventListener("change", (e) => {
      if (["params", "grid", "session"].includes(e.detail)) this.showUnits();
      if (e.detail === "params") this.showParams(model.params);
    });
  }

  // Inflate makes a new cost layer from the obstacles: costs painted by hand (or by an
  // earlier Inflate) go, so it asks first when there are any, and says what it did.
  async inflate() {
    const m = this.model;
    await m.flushPaint();
    const own = ownCosts(m.cost, m.grid);
    const cells = `${own} cell${own === 1 ? "" : "s"}`;
    if (own) {
      const ok = await askConfirm(
        `Inflate replaces the cost layer: ${cells} with costs of their own (painted, or from ` +
          "an earlier Inflate) get the inflation's costs. Replace the cost layer?",
        { ok: "Replace", cancel: "Cancel" },
      );
      if (!ok) {
        this.notify("kept the cost layer; nothing was inflated", "info", { timeout: 3000 });
        return;
      }
    }
    this.showUnits();
    const radius = Math.max(0, Number($("inflate-radius").value) || 0);
    const inscribed = Math.max(0, Number($("inflate-inscribed").value) || 0);
    // The server takes nav2's metres, 1 m a cell on a map without a resolution: the fields
    // say metres on a map with one, cells elsewhere, so their values go as they are.
    await m.inflate({ inflation_radius: radius, inscribed_radius: inscribed });
    if (own) {
      this.notify(`inflated: the cost layer was replaced (its ${cells} with their own costs included)`,
        "info", { timeout: 3000 });
    }
  }

  showParams(p) {
    $("nearest-reachable").checked = !!p.nearest_reachable;
    const tol = $("goal-tolerance");
    const shown = p.goal_tolerance == null ? "" : String(+(p.goal_tolerance * (this.unitRes || 1)).toFixed(6));
    if (!tol.dataset.editing) tol.value = shown;
  }

  // The card's distances (inflation radii, goal tolerance) speak metres on a map with a
  // resolution (an imported ROS map), cells elsewhere; a change of map converts the radii
  // typed so far (the tolerance is the session's, shown anew by showParams).
  showUnits() {
    const res = this.model.resolution || null;
    const unit = res ? "m" : "cells";
    if (unit === this.unit && res === this.unitRes) return;
    for (const [id, step] of [["inflate-radius", 1], ["inflate-inscribed", 0.5]]) {
      const input = $(id);
      const cells = Number(input.value) / (this.unitRes || 1);
      if (input.value.trim() !== "") input.value = String(+(cells * (res || 1)).toFixed(4));
      input.step = String(step * (res || 1));
      input.max = String(256 * (res || 1));
      $(`${id}-unit`).textContent = unit;
    }
    $("goal-tolerance").step = String(0.5 * (res || 1));
    $("goal-tolerance-unit").textContent = unit;
    this.unit = unit;
    this.unitRes = res;
    this.showParams(this.model.params);
  }
}
