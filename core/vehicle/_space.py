"""``CarSpace``: a vehicle's heading lattice on an occupancy grid, and planning on it."""

from __future__ import annotations

import math
import numbers
import threading

import numpy as np

from .._validate import check_choice, check_free_2d, check_int
from ._geometry import shape_cells
from ._path import CarPath
from ._primitives import build_primitives, footprint_cells, pack_runs
from ._search import INF, best_first, blocked_prefix, climb, field_wave, free_states

ENGINES = ("auto", "exact", "astar", "field")
#: Samples along a primitive every this many cells of arc length.
STEP = 0.25
#: The most lattice states (cells x headings x gears) one space may have.
MAX_STATES = 60_000_000
#: The largest turning radius in cells (the primitives' search window grows with it).
MAX_RADIUS_CELLS = 200.0


def _finite(value, name: str) -> float:
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return v


def _wrap(a: float) -> float:
    return math.remainder(a, 2.0 * math.pi)


class CarSpace:
    """The states ``(row, col, heading bin)`` of a :class:`Vehicle` on a grid and the moves
    between them (made by :meth:`Vehicle.cspace`).

    Poses are metres in the map's frame (ROS map_server's): cell ``(row, col)`` has its
    centre at ``x = ox + (col + 0.5) * resolution``, ``y = oy + (H - row - 0.5) *
    resolution``; bin ``b`` is the heading ``2 pi b / headings`` counter-clockwise from
    ``+x``.

    Attributes
    ----------
    vehicle : Vehicle
    free : bool (H, W, headings), read-only -- the footprint grown by ``margin`` at the state
        touches no blocked cell and stays on the map; axis 2 is periodic
    grid : bool (H, W) -- the occupancy grid, ``True`` = free
    resolution : float [m per cell]; origin : (float, float) [m]
    margin : float [m] -- how much the footprint is grown (``core.vehicle`` docstring)
    primitives : tuple of Primitive -- the lattice's moves (cells), ordered by start bin
    ticks_per_cell : int -- costs are whole ticks of ``resolution / ticks_per_cell`` metres
    """

    def __init__(self, vehicle, free, resolution, origin=(0.0, 0.0), *, ticks_per_cell=100):
        grid = check_free_2d(free)
        res = _finite(resolution, "resolution")
        if res <= 0:
            raise ValueError(f"resolution must be > 0 [m per cell], got {resolution!r}")
        if isinstance(origin, str | bytes) or not hasattr(origin, "__len__"):
            raise ValueError(f"origin must be (x, y) [m], got {origin!r}")
        if len(origin) == 3 and _finite(origin[2], "origin[2]") != 0.0:
            raise ValueError("origin: a rotated map (yaw != 0) is not supported")
        if len(origin) not in (2, 3):
            raise ValueError(f"origin must be (x, y) [m], got {origin!r}")
        ox, oy = _finite(origin[0], "origin[0]"), _finite(origin[1], "origin[1]")
        q = check_int(ticks_per_cell, "ticks_per_cell", minimum=1)
        radius = vehicle.turning_radius / res
        if radius > MAX_RADIUS_CELLS:
            raise ValueError(
                f"turning_radius: {vehicle.turning_radius:g} m is {radius:.0f} cells at this "
                f"resolution, more than {MAX_RADIUS_CELLS:.0f}; use a coarser resolution"
            )
        h, w = grid.shape
        bins = vehicle.headings
        self.gears = 2 if vehicle.reverse and vehicle.direction_change_penalty > 0 else 1
        if h * w * bins * self.gears > MAX_STATES:
            raise ValueError(
                f"free: a {h} x {w} grid with {bins} headings has {h * w * bins * self.gears} "
                f"lattice states, more than {MAX_STATES}"
            )
        self.vehicle = vehicle
        self.grid = grid
        self.resolution = res
        self.origin = (ox, oy)
        self.ticks_per_cell = q
        self.bin_width = 2.0 * math.pi / bins
        self.margin = STEP * res / 2.0 * (1.0 + vehicle.footprint_radius / vehicle.turning_radius)
        shape = vehicle.footprint_shape(self.margin, res)
        self.primitives = build_primitives(bins, radius, shape, STEP, vehicle.reverse)
        prims = self.primitives
        self._foot_ptr, self._foot_runs = pack_runs(footprint_cells(bins, shape))
        self._ptr, self._runs = pack_runs([p.cells for p in prims])
        reach = [np.abs(self._runs).max(initial=0), np.abs(self._foot_runs).max(initial=0)]
        self._pad = int(max(reach)) + 2
        self._prefix = blocked_prefix(grid, self._pad)
        states = free_states(self._prefix, self._pad, h, w, self._foot_ptr, self._foot_runs)
        states.flags.writeable = False
        self.free = states
        # the moves as the kernels read them
        starts = np.array([p.start for p in prims], dtype=np.int64)
        ends = np.array([p.end for p in prims], dtype=np.int64)
        self._by_start = np.searchsorted(starts, np.arange(bins + 1)).astype(np.int64)
        order = np.argsort(ends, kind="stable")
        self._by_end = np.searchsorted(ends[order], np.arange(bins + 1)).astype(np.int64)
        self._by_end_ids = order.astype(np.int64)
        self._start = starts
        self._end = ends
        self._drow = np.array([-p.dy for p in prims], dtype=np.int64)
        self._dcol = np.array([p.dx for p in prims], dtype=np.int64)
        self._rev = np.array([p.reverse for p in prims], dtype=np.int64)
        scale = np.where(self._rev == 1, vehicle.reverse_penalty, 1.0)
        lengths = np.array([p.length for p in prims])
        self._delay = np.ceil(lengths * scale * q - 1e-9).astype(np.int64)
        self._change = (
            math.ceil(vehicle.direction_change_penalty / res * q - 1e-9) if self.gears == 2 else 0
        )
        # the 2-D bounds' scales: no primitive is shorter than this per hop (chebyshev) or
        # per octile cell its centre's walk takes
        self.kappa = min(1.0, min(p.length / p.hops for p in prims))
        self.kappa_octile = min(1.0, min(p.length / p.octile for p in prims))
        self._flat_cache: dict[tuple, np.ndarray] = {}
        self._work = None  # the searches' per-state arrays, kept clean between queries
        self._lock = threading.Lock()  # one search at a time uses them

    # ------------------------------------------------------------------ frames
    @property
    def shape(self) -> tuple[int, int, int]:
        return self.free.shape

    def __repr__(self) -> str:
        h, w, _b = self.free.shape
        return (
            f"CarSpace({self.vehicle!r}, {h} x {w} cells of {self.resolution:g} m, "
            f"{len(self.primitives)} primitives, free={self.free.mean():.1%})"
        )

    def pose(self, state) -> tuple[float, float, float]:
        """The pose ``(x, y, theta)`` [m, m, rad] of lattice state ``(row, col, bin)``."""
        row, col, b = (int(v) for v in state)
        h = self.grid.shape[0]
        ox, oy = self.origin
        return (
            ox + (col + 0.5) * self.resolution,
            oy + (h - row - 0.5) * self.resolution,
            b * self.bin_width,
        )

    def _check_pose(self, pose, name: str) -> tuple[float, float, float]:
        if isinstance(pose, dict):
            pose = tuple(pose.get(k) for k in ("x", "y", "theta"))
        if isinstance(pose, str | bytes) or not hasattr(pose, "__len__") or len(pose) != 3:
            raise ValueError(f"{name} must be a pose (x, y, theta) [m, m, rad], got {pose!r}")
        return tuple(_finite(v, f"{name}[{i}]") for i, v in enumerate(pose))

    def snap(self, pose, name: str = "pose") -> tuple[int, int, int]:
        """The lattice state holding pose ``(x, y, theta)``: the cell containing ``(x, y)``
        and the nearest heading bin; ``ValueError`` naming ``name`` off the map."""
        x, y, th = self._check_pose(pose, name)
        h, w = self.grid.shape
        ox, oy = self.origin
        col = math.floor((x - ox) / self.resolution)
        row = h - 1 - math.floor((y - oy) / self.resolution)
        if not (0 <= row < h and 0 <= col < w):
            raise ValueError(
                f"{name}: ({x:g}, {y:g}) is off the map, which covers x in "
                f"[{ox:g}, {ox + w * self.resolution:g}) and y in "
                f"[{oy:g}, {oy + h * self.resolution:g}) [m]"
            )
        b = round(th / self.bin_width) % self.vehicle.headings
        return row, col, b

    def footprint_cells(self, pose) -> np.ndarray:
        """The cells ``(row, col)`` (``(k, 2)`` int64, on the map only) whose closed squares
        the true footprint (not grown by ``margin``) touches at pose ``(x, y, theta)``."""
        x, y, th = self._check_pose(pose, "pose")
        h, w = self.grid.shape
        ox, oy = self.origin
        res = self.resolution
        at = np.array([[(x - ox) / res - 0.5, (y - oy) / res - 0.5, th]])
        cells = shape_cells(at, self.vehicle.footprint_shape(0.0, res))
        rows, cols = h - 1 - cells[:, 1], cells[:, 0]
        on = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
        return np.stack([rows[on], cols[on]], axis=1).astype(np.int64)

    def _snap_report(self, pose, state) -> dict:
        x, y, th = (float(v) for v in pose)
        sx, sy, sth = self.pose(state)
        return {
            "pose": [x, y, th],
            "state": [int(v) for v in state],
            "snapped": [sx, sy, sth],
            "offset": math.hypot(sx - x, sy - y),
            "heading_offset": abs(_wrap(sth - th)),
        }

    def _check_fits(self) -> None:
        if not self.free.any():
            v = self.vehicle
            what = f"a {v.length:g} x {v.width:g} m footprint"
            if v.polygon is not None:
                what = f"the footprint polygon ({v.length:g} x {v.width:g} m)"
            raise ValueError(
                f"vehicle: {what} fits nowhere on this map (in no cell, at no heading)"
            )

    def _free_state(self, state, pose, name: str) -> None:
        if not self.free[state]:
            x, y, th = pose
            what = "touches an obstacle or leaves the map"
            if not self.grid[state[0], state[1]]:
                what = "is on an obstacle"
            raise ValueError(
                f"{name}: the footprint at ({x:g}, {y:g}, {th:g}) {what} (lattice state "
                f"row {state[0]}, col {state[1]}, heading bin {state[2]}); move it or turn it"
            )

    # ------------------------------------------------------------------ goals and bounds
    def goal_states(self, goal, position_tolerance=0.0, heading_tolerance=0.0) -> np.ndarray:
        """The free lattice states within ``position_tolerance`` [m] (cell centres) and
        ``heading_tolerance`` [rad] of pose ``goal``, as flat indices of one gear, the
        snapped goal state among them when it is free."""
        pos_tol = _finite(position_tolerance, "position_tolerance")
        head_tol = _finite(heading_tolerance, "heading_tolerance")
        if pos_tol < 0 or head_tol < 0:
            raise ValueError("position_tolerance and heading_tolerance must be >= 0")
        gx, gy, gth = self._check_pose(goal, "goal")
        state = self.snap(goal, "goal")
        h, w, bins = self.free.shape
        mask = np.zeros(self.free.shape, dtype=bool)
        mask[state] = True
        if pos_tol > 0 or head_tol > 0:
            ox, oy = self.origin
            xs = ox + (np.arange(w) + 0.5) * self.resolution
            ys = oy + (h - np.arange(h) - 0.5) * self.resolution
            near = np.hypot(xs[None, :] - gx, ys[:, None] - gy) <= pos_tol + 1e-12
            dth = np.abs(
                np.remainder(np.arange(bins) * self.bin_width - gth + np.pi, 2 * np.pi) - np.pi
            )
            mask |= near[:, :, None] & (dth <= head_tol + 1e-12)[None, None, :]
        mask &= self.free
        return np.flatnonzero(mask)

    def flat_bound(self, goal_cells) -> np.ndarray:
        """The A* heuristic's obstacle-aware part in cells: from every cell to the nearest
        goal cell over the free cells, the larger of ``kappa`` times the hop distance
        (chebyshev, the paper's field) and ``kappa_octile`` times the octile distance
        (diagonal steps sqrt 2), corners cut as the centre's walk may cut them; each is a
        lower bound on the cost to go (``core.vehicle``), so their max is (over every cell
        for a polygon footprint that does not hold its pose).  Computed by
        ``neurofield.core.exact_distance`` and cached per goal (float64 (H, W), ``inf``
        unreachable)."""
        from .._exact import exact_distance

        key = tuple(sorted({(int(r), int(c)) for r, c in goal_cells}))
        hit = self._flat_cache.get(key)
        if hit is None:
            # the pose crosses free cells only when the footprint holds it; else every cell
            # may be crossed (a weaker bound, still a bound)
            cells = self.grid if self.vehicle.covers_pose else np.ones_like(self.grid)
            hops = exact_distance(cells, list(key), metric="chebyshev")
            octile = exact_distance(cells, list(key), metric="octile")
            hit = np.maximum(self.kappa * hops, self.kappa_octile * octile)
            if len(self._flat_cache) >= 16:
                self._flat_cache.pop(next(iter(self._flat_cache)))
            self._flat_cache[key] = hit
        return hit

    # ------------------------------------------------------------------ planning
    def _wave(self, goals: np.ndarray, targets: np.ndarray):
        h, w, bins = self.free.shape
        layer = h * w * bins
        all_goals = np.concatenate([goals + g * layer for g in range(self.gears)])
        return field_wave(
            h,
            w,
            bins,
            self.gears,
            self._prefix,
            self._pad,
            self.free,
            self._start,
            self._by_end,
            self._by_end_ids,
            self._drow,
            self._dcol,
            self._delay,
            self._rev,
            self._ptr,
            self._runs,
            self._change,
            all_goals,
            targets,
            np.iinfo(np.int64).max // 4,
        )

    def cost_to_goal(self, goal, *, position_tolerance=0.0, heading_tolerance=0.0) -> np.ndarray:
        """The lattice cost [m] from every state to ``goal`` (float64 ``(H, W, headings)``,
        ``inf`` where the goal cannot be reached), from the field's wave run to the end:
        the neurons' first firing ticks, ``D`` of the LTA theorem, in metres.  With a
        direction-change penalty, the cheaper of the two gears."""
        goals = self.goal_states(goal, position_tolerance, heading_tolerance)
        d, _ = self._wave(goals, np.zeros(0, dtype=np.int64))
        d = d.reshape((self.gears, *self.free.shape)).astype(np.float64)
        d[d < 0] = np.inf
        return d.min(axis=0) * self.resolution / self.ticks_per_cell

    def plan(
        self,
        start,
        goal,
        engine="auto",
        *,
        position_tolerance=0.0,
        heading_tolerance=0.0,
    ) -> CarPath:
        """A cheapest path on the lattice from pose ``start`` to pose ``goal``
        (``(x, y, theta)`` [m, m, rad]), snapped to their lattice states.

        ``engine``: ``"exact"`` (Dijkstra), ``"astar"`` (A* with the admissible bound of
        ``core.vehicle``), ``"field"`` (the neural field's wave from the goal, and the
        robot's climb) or ``"auto"`` (``"astar"``); all three find the same cost.  With a
        tolerance any free state within it of ``goal`` ends the path.
        """
        engine = check_choice(engine, "engine", ENGINES)
        if engine == "auto":
            engine = "astar"
        start = self._check_pose(start, "start")
        goal = self._check_pose(goal, "goal")
        self._check_fits()
        s_state = self.snap(start, "start")
        g_state = self.snap(goal, "goal")
        self._free_state(s_state, start, "start")
        tolerant = position_tolerance != 0 or heading_tolerance != 0
        if not tolerant:
            self._free_state(g_state, goal, "goal")
        goals = self.goal_states(goal, position_tolerance, heading_tolerance)
        if goals.size == 0:
            raise ValueError("goal: no free lattice state lies within the tolerance of the goal")
        h, w, bins = self.free.shape
        layer = h * w * bins
        s_flat = (s_state[0] * w + s_state[1]) * bins + s_state[2]
        starts = np.array([s_flat + g * layer for g in range(self.gears)], dtype=np.int64)
        common = (
            h,
            w,
            bins,
            self.gears,
            self._prefix,
            self._pad,
        )
        ticks = None
        if engine == "field":
            d, ticks = self._wave(goals, starts)
            expansions = int(np.count_nonzero(d >= 0))
            if ticks < 0:
                return self._unreached(engine, expansions, None, start, goal, s_state, g_state)
            first = starts[np.argmin(np.where(d[starts] >= 0, d[starts], INF))]
            via = climb(
                *common,
                self._by_start,
                self._drow,
                self._dcol,
                self._end,
                self._delay,
                self._rev,
                self._ptr,
                self._runs,
                self._change,
                d,
                first,
            )
            total = int(d[first])
            prim_ids = [int(p) for p in via]
        else:
            mask = np.zeros(layer, dtype=np.bool_)
            mask[goals] = True
            cells = np.unique(goals // bins)
            if engine == "astar":
                flat = self.flat_bound(np.stack([cells // w, cells % w], 1))
                mode = 3 if tolerant else (2 if self.vehicle.reverse else 1)
            else:
                flat = np.zeros((h, w))
                mode = 0
            gx = float(g_state[1])
            gy = float(-g_state[0])
            with self._lock:
                found, total, via, expansions = self._search(
                    *common,
                    self.free,
                    self._by_start,
                    self._drow,
                    self._dcol,
                    self._end,
                    self._delay,
                    self._rev,
                    self._ptr,
                    self._runs,
                    self._change,
                    starts,
                    mask,
                    mode,
                    flat,
                    float(self.ticks_per_cell),  # flat_bound holds its kappas
                    np.array([gx, gy, g_state[2] * self.bin_width]),
                    self.vehicle.turning_radius / self.resolution,
                    float(self.ticks_per_cell),
                )
            if found < 0:
                return self._unreached(engine, expansions, ticks, start, goal, s_state, g_state)
            prim_ids = [int(p) for p in via]
            total = int(total)
        return self._build(prim_ids, total, engine, int(expansions), ticks, start, goal, s_state)

    def _search(self, *args):
        """:func:`best_first` on this space's work arrays (made on first use)."""
        if self._work is None:
            n = self.gears * self.free.size
            self._work = (
                np.full(n, INF, dtype=np.int64),
                np.full(n, np.inf),
                np.full(n, -1, dtype=np.int64),
                np.full(n, -1, dtype=np.int32),
                np.empty(n, dtype=np.int64),
                np.full(n, -1, dtype=np.int64),
                np.empty(n, dtype=np.int64),
            )
        return best_first(*args, *self._work)

    def _unreached(self, engine, expansions, ticks, start, goal, s_state, g_state) -> CarPath:
        return CarPath(
            reached=False,
            cost=math.inf,
            length=0.0,
            poses=np.zeros((0, 3)),
            reverse=np.zeros(0, dtype=bool),
            states=np.zeros((0, 3), dtype=np.int64),
            primitives=[],
            engine=engine,
            expansions=int(expansions),
            ticks=None if ticks is None or ticks < 0 else int(ticks),
            start=self._snap_report(start, s_state),
            goal=self._snap_report(goal, g_state),
            reason="no path on the lattice joins the start to the goal",
        )

    def _build(self, prim_ids, total, engine, expansions, ticks, start, goal, s_state):
        res = self.resolution
        x0, y0, th0 = self.pose(s_state)
        th0 = _wrap(th0)
        states = [s_state]
        parts = [np.array([[x0, y0, th0]])]
        gears = [self.primitives[prim_ids[0]].reverse if prim_ids else False]
        row, col, _ = s_state
        theta = th0
        out_prims = []
        for pid in prim_ids:
            p = self.primitives[pid]
            cx, cy, _ = self.pose((row, col, 0))
            poses = p.poses[1:].copy()
            poses[:, :2] = poses[:, :2] * res + (cx, cy)
            poses[:, 2] += theta - p.poses[0, 2]  # the same heading, up to whole turns
            parts.append(poses)
            gears += [p.reverse] * len(poses)
            theta = float(poses[-1, 2])
            row, col = row - p.dy, col + p.dx
            states.append((row, col, p.end))
            out_prims.append(
                {
                    "start": p.start,
                    "end": p.end,
                    "dx": p.dx,
                    "dy": p.dy,
                    "word": p.label,
                    "reverse": bool(p.reverse),
                    "length": p.length * res,
                }
            )
        g_state = states[-1]
        return CarPath(
            reached=True,
            cost=total * res / self.ticks_per_cell,
            length=float(sum(self.primitives[i].length for i in prim_ids) * res),
            poses=np.concatenate(parts),
            reverse=np.array(gears, dtype=bool),
            states=np.array(states, dtype=np.int64).reshape(-1, 3),
            primitives=out_prims,
            engine=engine,
            expansions=expansions,
            ticks=ticks,
            start=self._snap_report(start, s_state),
            goal=self._snap_report(goal, g_state),
        )
