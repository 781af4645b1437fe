"""The figure of fig. 6 out of the oscillatory field (``experiments._fig6_field``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from neurofield.experiments._figures import _grid_axes, _mark, _save, new_figure, styled


@styled
def fig6_field(free, start, goal, lta, tick, path_cells, relax_cells, path: Path) -> None:
    """Left: the delayed field's LTA when the robot's neuron fires, with its path.  Right:
    that path beside the relaxation network's (fig. 6)."""
    fig = new_figure(figsize=(13, 6.6))
    left, right = fig.subplots(1, 2)
    shown = np.ma.masked_where(~free, lta)
    im = left.imshow(shown, cmap="magma", interpolation="nearest")
    left.imshow(np.where(free, np.nan, 0.6), cmap="gray", vmin=0, vmax=1, interpolation="nearest")
    p = np.asarray(path_cells)
    left.plot(p[:, 1], p[:, 0], color="#2ca02c", linewidth=2, label="field's path")
    _mark(left, start, goal)
    _grid_axes(left, free.shape)
    left.set_title(f"oscillatory field, delays straight 3 / diagonal 1: LTA at tick {tick}")
    left.legend(loc="lower right", fontsize=9, framealpha=0.9)
    fig.colorbar(im, ax=left, fraction=0.046, pad=0.02, label="LTA (output toggles)")
    right.imshow(free, cmap="gray", vmin=0, vmax=1, interpolation="nearest")
    q = np.asarray(relax_cells)
    right.plot(q[:, 1], q[:, 0], color="#1f77b4", linewidth=5, alpha=0.5, label="relaxation")
    right.plot(p[:, 1], p[:, 0], color="#2ca02c", linewidth=2, label="field")
    diag = np.all(p[1:] != p[:-1], axis=1)
    right.plot([], [], " ", label=f"field: {int(diag.sum())} diagonal, {int((~diag).sum())} "
               "straight moves")  # fmt: skip
    _mark(right, start, goal)
    _grid_axes(right, free.shape)
    right.set_title("fig. 6 paths: the field beside the relaxation network")
    right.legend(loc="lower right", fontsize=9, framealpha=0.9)
    fig.tight_layout()
    _save(fig, path)
