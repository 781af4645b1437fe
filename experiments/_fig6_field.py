"""Fig. 6 out of the oscillatory field itself (beyond the paper's own simulation).

The paper drew fig. 6 with its section-4 relaxation network and said the "active" field
could realise other metrics "by selecting the interconnections and rate constants".  Here
the oscillatory field of Eq. 4-5 does it with conduction delays (``docs/cost_field.md``):
a straight move costs 3, so a neuron's output reaches its straight neighbours 3 ticks
after it fires and its diagonal ones after 1.  On the same paper map and trip as fig. 6
the field's LTA is checked cell for cell against ``max(0, n - D)`` (``D`` the exact
diagonal-metric cost), and its robot's path is drawn beside the relaxation network's.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from neurofield.experiments._files import cells, write_json

from neurofield import core

NAME = "fig6_field"


def run(out: Path, free, start, goal) -> dict:
    """Run the delayed field on the fig. 6 trip, write ``fig6_field.{json,png}``."""
    from neurofield.experiments import _figures_cost

    field = core.NeuralField(free, goal, metric="diagonal")
    fired = field.run_until_active(start)
    n = field.tick
    dist = core.exact_distance(free, goal, metric="diagonal")
    want = np.where(np.isfinite(dist), np.maximum(0.0, n - dist), 0.0)
    lta = field.lta
    r = core.plan(free, start, goal, metric="diagonal", engine="field")
    relax = core.plan(free, start, goal, metric="diagonal", engine="relaxation")
    p, q = np.asarray(r.path), np.asarray(relax.path)
    diag = int(np.all(p[1:] != p[:-1], axis=1).sum())
    summary = {
        "start": list(start),
        "goal": list(goal),
        "metric": "diagonal",
        "delays": {"straight": 3, "diagonal": 1},
        "start_fired": bool(fired),
        "ticks": int(n),
        "exact_cost": float(dist[start]),
        "wrong_lta_cells": int((lta != want)[free].sum()),
        "field_cost": float(r.cost),
        "field_ticks": None if r.ticks is None else int(r.ticks),
        "relaxation_cost": float(relax.cost),
        "same_path_as_relaxation": bool(p.shape == q.shape and np.array_equal(p, q)),
        "moves": len(p) - 1,
        "moves_diagonal": diag,
        "moves_straight": len(p) - 1 - diag,
        "implementation": field.implementation,
    }
    write_json(out / f"{NAME}.json", {**summary, "path": cells(p), "relaxation_path": cells(q)})
    _figures_cost.fig6_field(free, start, goal, lta, n, p, q, out / f"{NAME}.png")
    return summary


def claims(s: dict) -> list[dict]:
    """The claim this figure tests (empty when it was not run)."""
    if NAME not in s:
        return []
    g = s[NAME]
    ok = (
        g["wrong_lta_cells"] == 0
        and g["field_cost"] == g["exact_cost"] == g["relaxation_cost"]
        and g["moves_diagonal"] > g["moves_straight"]
    )
    return [
        {
            "figure": "fig 6 (field)",
            "paper": 'The "active" field can control the optimisation criterion by '
            "selecting the interconnections and rate constants (fig. 6 was drawn with the "
            "relaxation network instead).",
            "measured": f"The oscillatory field with conduction delays (straight 3 ticks, "
            f"diagonal 1) fired at the robot after {g['ticks']} ticks; its LTA differs from "
            f"max(0, n - D) in {g['wrong_lta_cells']} free cells; path cost "
            f"{g['field_cost']:g} (exact {g['exact_cost']:g}, relaxation network "
            f"{g['relaxation_cost']:g}), {g['moves_diagonal']} diagonal and "
            f"{g['moves_straight']} straight moves; same path as the relaxation network: "
            f"{g['same_path_as_relaxation']}.",
            "basis": f"paper map of seed {s['seed']}, the fig. 6 trip "
            f"{tuple(g['start'])} -> {tuple(g['goal'])}, noise-free, "
            f"{g['implementation']} implementation (tested equal to the numpy loop)",
            "verdict": "agrees" if ok else "differs",
        }
    ]
