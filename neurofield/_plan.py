"""`neurofield plan MAP`: plan one path on a map file of any format and any ndim and print it.

Cells are comma-separated integers, one per axis (``R,C`` in 2-D, ``Z,R,C`` for a 3-D
building, ``X,Y,Z`` for a MovingAI ``.3dmap``). ``--periodic`` wraps every axis; ``--periodic
1,0`` one flag per axis. ``--cost FILE`` adds a cost layer of the map's shape: a numpy
``.npy``, or text (2-D: one row of numbers a line, separated by commas or spaces; ``inf``,
``x`` or ``#`` = blocked); a move into a cell costs the metric's move cost times its cost.

Exit status: 0 when the robot reached the goal, 1 when it did not, 2 on bad input
(unreadable map, start on an obstacle, ...), with a message naming the problem.
"""

from __future__ import annotations

import argparse
import json
import re
import sys

# "-1.5,2" is a value (a pair with a negative first number), not an option.
_NUMBER = r"-?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?"
NEGATIVE_PAIR = re.compile(rf"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?(,{_NUMBER})?$")


def configure(parser: argparse.ArgumentParser) -> None:
    from neurofield.core import ENGINES, METRIC_PRESETS  # constants only: no numba is loaded
    from neurofield.core.maps import READ_FORMATS

    parser.description = (
        "Plan a path on a map file: text rows (.txt; 3-D: slices with a blank line between), "
        "an occupancy image (.png/.pgm/.bmp), a ROS map_server YAML (+ its image), a MovingAI "
        ".map or 3-D .3dmap, or a numpy .npy of any ndim. Cells are one integer per axis "
        "(ROW,COL in 2-D with (0, 0) at the top-left; Z,ROW,COL ...); ROS maps also take "
        "world X,Y in metres."
    )
    # argparse would take "--start-xy -1.5,2" for two options; accept negative pairs as values.
    parser._negative_number_matcher = NEGATIVE_PAIR
    parser.add_argument("map", metavar="MAP", help="map file (for ROS maps: the .yaml)")
    start = parser.add_mutually_exclusive_group(required=True)
    start.add_argument(
        "--start", metavar="R,C", help="start cell, one integer per axis (2-D: row, column)"
    )
    start.add_argument("--start-xy", metavar="X,Y", help="start in metres (ROS maps)")
    goal = parser.add_mutually_exclusive_group(required=True)
    goal.add_argument(
        "--goal", metavar="R,C", help="goal cell, one integer per axis (2-D: row, column)"
    )
    goal.add_argument("--goal-xy", metavar="X,Y", help="goal in metres (ROS maps)")
    parser.add_argument(
        "--metric",
        default="chebyshev",
        choices=METRIC_PRESETS,
        help="move costs (default: chebyshev, the paper's field)",
    )
    parser.add_argument(
        "--engine", default="auto", choices=ENGINES, help="what plans the path (default: auto: A*)"
    )
    parser.add_argument(
        "--corner-cutting",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="allow diagonal moves past a blocked corner (default: yes; "
        "MovingAI lengths need --no-corner-cutting)",
    )
    parser.add_argument(
        "--periodic",
        nargs="?",
        const="all",
        default=None,
        type=periodic_flags,
        metavar="FLAGS",
        help="wrap around: alone every axis (a torus); or one 0/1 per axis, e.g. 1,0 "
        "(put it after MAP)",
    )
    parser.add_argument(
        "--format",
        choices=READ_FORMATS,
        help="map format (default: detected from the file)",
    )
    parser.add_argument(
        "--threshold",
        type=float,
        default=0.5,
        help="images: occupied when (255 - v) / 255 > THRESHOLD (default 0.5)",
    )
    parser.add_argument("--negate", action="store_true", help="images: bright pixels are obstacles")
    parser.add_argument(
        "--unknown-free",
        action="store_true",
        help="ROS maps: treat unknown cells as free (default: blocked)",
    )
    parser.add_argument(
        "--cost",
        metavar="FILE",
        help="cost layer of the map's shape: .npy, or text rows of numbers (2-D; "
        "inf / x / # = blocked); every value >= 1",
    )
    parser.add_argument("--seed", type=int, default=None, help="seed for noisy engines")
    parser.add_argument(
        "--png",
        metavar="OUT.png",
        help="also draw the map, the path and the start and goal, scaled to about 1024 px",
    )
    parser.add_argument(
        "--lta",
        action="store_true",
        help="with --png: colour the free cells by the field's LTA (dark far, bright near "
        "the goal)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def parse_pair(text: str | None, option: str, kind=int):
    """``"3,4"`` -> (3, 4); ValueError naming the option otherwise."""
    what = "two integers" if kind is int else "two numbers"
    parts = (text or "").replace(" ", "").split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        return kind(parts[0]), kind(parts[1])
    except ValueError:
        label = "R,C" if kind is int else "X,Y"
        raise ValueError(f"{option} must be {label} ({what}), got {text!r}") from None


_FLAG_WORDS = {"1": True, "0": False, "yes": True, "no": False, "true": True, "false": False}


def periodic_flags(text: str) -> bool | tuple[bool, ...]:
    """``"all"`` -> True; ``"1,0"`` -> (True, False) (argparse type of ``--periodic``)."""
    if text.strip().lower() == "all":
        return True
    words = [w.strip().lower() for w in text.split(",")]
    if not all(w in _FLAG_WORDS for w in words):
        raise argparse.ArgumentTypeError(
            f"takes nothing (every axis) or one 0/1 per axis like 1,0, got {text!r} "
            "(put --periodic after MAP)"
        )
    return tuple(_FLAG_WORDS[w] for w in words)


def parse_cell(text: str | None, option: str, ndim: int) -> tuple[int, ...]:
    """``"3,4"`` -> (3, 4): one integer per axis of the map; ValueError naming the option."""
    if ndim == 2:
        return parse_pair(text, option)
    parts = (text or "").replace(" ", "").split(",")
    try:
        if len(parts) != ndim:
            raise ValueError
        return tuple(int(p) for p in parts)
    except ValueError:
        raise ValueError(
            f"{option} must be {ndim} integers separated by commas (the map is {ndim}-D), "
            f"got {text!r}"
        ) from None


def _check_periodic(periodic, ndim: int):
    if isinstance(periodic, tuple) and len(periodic) != ndim:
        raise ValueError(
            f"--periodic has {len(periodic)} flags, the map has {ndim} axes (give one per axis, "
            "or none to wrap every axis)"
        )
    return False if periodic is None else periodic


def _cell_from_xy(data, text: str, option: str) -> tuple[int, int]:
    x, y = parse_pair(text, option, float)
    if not data.has_world:
        raise ValueError(
            f"{option} needs a map with a world frame (a ROS map_server YAML); "
            f"this is a {data.format} map, use {option.removesuffix('-xy')} R,C"
        )
    row, col = (int(v) for v in data.world_to_cell((x, y)))
    height, width = data.shape
    if not (0 <= row < height and 0 <= col < width):
        raise ValueError(f"{option} ({x:g}, {y:g}) m is outside the map")
    return row, col


def run(args: argparse.Namespace) -> int:
    from neurofield.core import plan
    from neurofield.core.maps import read_map

    data = read_map(
        args.map,
        format=args.format,
        threshold=args.threshold,
        negate=args.negate,
        unknown_free=args.unknown_free,
    )
    ndim = data.free.ndim
    if args.png and ndim != 2:
        raise ValueError(f"--png draws 2-D maps; this map is {ndim}-D (shape {list(data.shape)})")
    periodic = _check_periodic(args.periodic, ndim)
    start = (
        _cell_from_xy(data, args.start_xy, "--start-xy")
        if args.start_xy
        else parse_cell(args.start, "--start", ndim)
    )
    goal = (
        _cell_from_xy(data, args.goal_xy, "--goal-xy")
        if args.goal_xy
        else parse_cell(args.goal, "--goal", ndim)
    )
    cost = None if args.cost is None else read_cost(args.cost, data.free.shape)
    result = plan(
        data.free,
        start,
        goal,
        cost=cost,
        periodic=periodic,
        metric=args.metric,
        engine=args.engine,
        corner_cutting=args.corner_cutting,
        seed=args.seed,
        need_lta=bool(args.png and args.lta),  # else only the path is printed or drawn
    )
    wraps = (bool(periodic),) * ndim if isinstance(periodic, bool) else periodic
    out = {
        "map": args.map,
        "format": data.format,
        "shape": list(data.shape),
        **({"height": data.shape[0], "width": data.shape[1]} if ndim == 2 else {}),
        "periodic": list(wraps),
        "start": list(start),
        "goal": list(goal),
        **result.to_dict(),
        "steps": max(len(result.path) - 1, 0),
        "length_cells": path_length(result.path.reshape(-1, ndim), data.free.shape, wraps),
        "metric": args.metric,
        "has_cost": cost is not None,
    }
    if data.has_world:
        out["resolution"] = data.resolution
        out["origin"] = list(data.origin)
        out["start_xy"] = data.cell_to_world(start).tolist()
        out["goal_xy"] = data.cell_to_world(goal).tolist()
        out["path_xy"] = data.cell_to_world(result.path.reshape(-1, ndim)).tolist()
        out["cost_m"] = result.cost * data.resolution  # the metric cost [m] (kept as it was)
        out["length_m"] = out["length_cells"] * data.resolution
    if args.lta and not args.png:
        raise ValueError("--lta draws the LTA into the --png picture; give --png OUT.png")
    if args.png:
        draw_png(args.png, data, result.path, start, goal, lta=result.lta if args.lta else None)
        out["png"] = args.png
    if args.json:
        print(json.dumps(out))
    else:
        _print_text(out, sys.stdout)
    return 0 if result.reached else 1


_BLOCKED_WORDS = {"inf", "+inf", "infinity", "x", "#"}


def read_cost(path: str, shape: tuple[int, ...]):
    """The cost layer in ``path`` (``.npy``, or text rows of numbers) for a map of
    ``shape``; ValueError naming ``--cost`` and what is wrong."""
    import numpy as np

    try:
        if path.endswith(".npy"):
            cost = np.load(path, allow_pickle=False)
        else:
            with open(path, encoding="utf-8") as f:
                lines = [line.replace(",", " ").split() for line in f if line.strip()]
            rows = []
            for i, words in enumerate(lines, start=1):
                try:
                    rows.append(
                        [np.inf if w.lower() in _BLOCKED_WORDS else float(w) for w in words]
                    )
                except ValueError:
                    raise ValueError(f"--cost: line {i} of {path!r} is not numbers") from None
            if len({len(r) for r in rows}) > 1:
                raise ValueError(f"--cost: the rows of {path!r} have different lengths")
            cost = np.array(rows, dtype=np.float64)
    except OSError as exc:
        raise ValueError(f"--cost: cannot read {path!r} ({exc.strerror or exc})") from None
    except (EOFError, UnicodeDecodeError) as exc:
        raise ValueError(f"--cost: {path!r} is not a cost file ({exc})") from None
    if cost.dtype.kind not in "iuf":
        raise ValueError(f"--cost: expected numbers, got {cost.dtype} in {path!r}")
    if cost.shape != tuple(shape):
        raise ValueError(
            f"--cost: the layer's shape {list(cost.shape)} is not the map's {list(shape)}"
        )
    return cost.astype(np.float64)


def path_length(cells, shape, periodic) -> float:
    """The Euclidean length [cells] of a path of neighbouring cells: sqrt(axes changed) a
    move (wrapped moves count as one cell on their axis)."""
    import numpy as np

    cells = np.asarray(cells, dtype=np.int64)
    if len(cells) < 2:
        return 0.0
    d = np.abs(np.diff(cells, axis=0))
    for axis, wrap in enumerate(periodic):
        if wrap:
            d[:, axis] = np.minimum(d[:, axis], shape[axis] - d[:, axis])
    return float(np.sqrt((d * d).sum(axis=1)).sum())


def _print_text(out: dict, stream) -> None:
    cost = f"cost: {out['cost']:.6g}"
    if out.get("has_cost"):
        cost += f" (weighted: {out['metric']} move costs x cell costs)"
    lines = [
        f"map: {out['map']} ({out['format']}, {' x '.join(map(str, out['shape']))})",
        f"start: {tuple(out['start'])}  goal: {tuple(out['goal'])}",
        f"reached: {'yes' if out['reached'] else 'no'}"
        + ("" if out["reached"] else f" ({out['reason']}; stopped at {tuple(out['stop'])})"),
        cost,
        f"steps: {out['steps']}",
        f"engine: {out['engine']}",
        "path: " + " ".join(",".join(map(str, cell)) for cell in out["path"]),
    ]
    if "length_m" not in out:
        lines.insert(5, f"length [cells]: {out['length_cells']:.6g}")
    if any(out["periodic"]):
        axes = [str(i) for i, w in enumerate(out["periodic"]) if w]
        lines.insert(2, f"periodic axes: {' '.join(axes)}")
    if "path_xy" in out:
        lines.insert(
            2,
            "start [m]: ({:.3f}, {:.3f})  goal [m]: ({:.3f}, {:.3f})".format(
                *out["start_xy"], *out["goal_xy"]
            ),
        )
        lines.append(
            f"length [m]: {out['length_m']:.6g} ({out['length_cells']:.6g} cells of "
            f"{out['resolution']:g} m)"
        )
        lines.append("path [m]: " + " ".join(f"{x:.3f},{y:.3f}" for x, y in out["path_xy"]))
    if "png" in out:
        lines.append(f"png: {out['png']}")
    stream.write("\n".join(lines) + "\n")


#: The LTA colour ramp (far from the goal -> at the goal), interpolated linearly.
LTA_RAMP = ((40, 20, 90), (40, 90, 160), (40, 160, 130), (150, 200, 60), (250, 230, 40))
PNG_SIDE = 1024  # [px] about the long side of a --png picture (1 to 16 px a cell)
START_RGB, GOAL_RGB, PATH_RGB = (30, 160, 30), (30, 60, 220), (220, 30, 30)


def png_scale(shape) -> int:
    """Pixels per cell of a --png picture: about ``PNG_SIDE`` px on the long side."""
    return max(1, min(16, -(-PNG_SIDE // max(shape))))


def lta_colours(lta, free):
    """uint8 (H, W, 3): ``LTA_RAMP`` over the reached free cells' LTA (its lowest to its
    highest), light grey where the wave has not been: the field's LTA counts toggles (0
    unreached), other metrics' is ``-cost`` (``-inf`` unreached)."""
    import numpy as np

    lta = np.asarray(lta, dtype=np.float64)
    reached = free & np.isfinite(lta)
    if (lta[reached] > 0).any():  # toggles: 0 is a neuron that never fired
        reached &= lta > 0
    rgb = np.full((*free.shape, 3), 235, dtype=np.uint8)
    if not reached.any():
        return rgb
    lo, hi = float(lta[reached].min()), float(lta[reached].max())
    t = np.zeros(free.shape) if hi == lo else (lta - lo) / (hi - lo)
    ramp = np.asarray(LTA_RAMP, dtype=np.float64)
    x = np.clip(t, 0.0, 1.0) * (len(ramp) - 1)
    k = np.minimum(x.astype(int), len(ramp) - 2)
    f = (x - k)[..., None]
    colours = ramp[k] * (1 - f) + ramp[k + 1] * f
    rgb[reached] = np.round(colours[reached]).astype(np.uint8)
    return rgb


def draw_png(path: str, data, cells, start, goal, *, lta=None) -> None:
    """The map (white free, black blocked, grey unknown; with ``lta`` the free cells
    coloured by it, ``LTA_RAMP``) at ``png_scale`` px a cell, the path as a red line
    through the cells' centres, start (green) and goal (blue) filled and, on small cells,
    ringed so they show on big maps."""
    import numpy as np
    from PIL import Image, ImageDraw

    free = data.free
    rgb = np.where(free[..., None], 255, 0).astype(np.uint8).repeat(3, axis=2)
    if lta is not None:
        rgb = np.where(free[..., None], lta_colours(lta, free), rgb)
    if data.unknown is not None:
        rgb[data.unknown & ~free] = (160, 160, 160)
    scale = png_scale(free.shape)
    img = Image.fromarray(rgb, mode="RGB")
    if scale > 1:
        img = img.resize((free.shape[1] * scale, free.shape[0] * scale), Image.NEAREST)
    draw = ImageDraw.Draw(img)

    def centre(cell):
        return ((cell[1] + 0.5) * scale - 0.5, (cell[0] + 0.5) * scale - 0.5)

    points = [centre(c) for c in np.asarray(cells).reshape(-1, 2)]
    width = max(1, scale // 3)
    if len(points) > 1:
        draw.line(points, fill=PATH_RGB, width=width, joint="curve")
    elif points:
        draw.point(points, fill=PATH_RGB)
    ring = max(6, scale)  # [px] a marker as large as a finger's target on big maps
    for cell, colour in ((start, START_RGB), (goal, GOAL_RGB)):
        r, c = cell
        draw.rectangle(
            (c * scale, r * scale, (c + 1) * scale - 1, (r + 1) * scale - 1), fill=colour
        )
        if scale < 8:
            x, y = centre(cell)
            draw.ellipse((x - ring, y - ring, x + ring, y + ring), fill=colour, outline=(0, 0, 0))
    try:
        img.save(path, format="PNG")
    except OSError as exc:
        raise ValueError(f"--png: cannot write {path!r} ({exc.strerror or exc})") from None
