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
    onNumber($("goal-tolerance"), () => {
      const v = $("goal-tolerance").value.trim();
      const tol = v === "" ? null : Math.max(0, Number(v));
      if (tol !== (model.params.goal_tolerance ?? null)) model.setParams({ goal_tolerance: tol });
    });
    $("nearest-reachable").addEventListener("change", () =>
      model.setParams({ nearest_reachable: $("nearest-reachable").checked }));
    model.addEventListener("change", (e) => {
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
    const radius = Math.max(0, Number($("inflate-radius").value) || 0);
    const inscribed = Math.max(0, Number($("inflate-inscribed").value) || 0);
    // The fields say cells; the server takes nav2's metres (1 m a cell without a frame).
    const metres = m.resolution || 1;
    await m.inflate({ inflation_radius: radius * metres, inscribed_radius: inscribed * metres });
    if (own) {
      this.notify(`inflated: the cost layer was replaced (its ${cells} with their own costs included)`,
        "info", { timeout: 3000 });
    }
  }

  showParams(p) {
    $("nearest-reachable").checked = !!p.nearest_reachable;
    const tol = $("goal-tolerance");
    if (!tol.dataset.editing) tol.value = p.goal_tolerance == null ? "" : String(p.goal_tolerance);
  }
}
