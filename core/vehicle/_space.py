"""``CarSpace``: a vehicle's heading lattice on an occupancy grid, and planning on it."""

from __future__ import annotations

import dataclasses
import functools
import heapq
import itertools
import math
import numbers
import threading

import numpy as np

from .._delays import MAX_DELAY
from .._validate import check_bool, check_choice, check_cost, check_free_2d, check_int
from ._geometry import shape_cells
from ._hybrid import DEFAULT_WEIGHT, add_curve, check_weight, plan_hybrid
from ._path import CarPath
from ._primitives import build_primitives, footprint_cells, pack_runs
from ._search import INF, best_first, blocked_prefix, climb, field_wave, free_states

ENGINES = ("auto", "exact", "astar", "field", "hybrid")
#: Samples along a primitive every this many cells of arc length.
STEP = 0.25
#: The most lattice states (cells x headings x gears) one space may have.
MAX_STATES = 60_000_000
#: The largest turning radius in cells (the primitives' search window grows with it).
MAX_RADIUS_CELLS = 200.0
#: The largest cell cost a lattice takes (its ticks stay far inside int64).
MAX_COST = 1_000_000.0


def _finite(value, name: str) -> float:
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return v


def _wrap(a: float) -> float:
    return math.remainder(a, 2.0 * math.pi)


def _chord_cells(x0, y0, x1, y1) -> list[tuple[int, int, float]]:
    """The cells ``(cx, cy)`` (centres on whole numbers) the segment from ``(x0, y0)`` to
    ``(x1, y1)`` crosses, with the fraction of the segment inside each."""
    cuts = [0.0, 1.0]
    for a, b in ((x0, x1), (y0, y1)):
        if a != b:
            lo, hi = min(a, b), max(a, b)
            k = math.ceil(lo - 0.5)
            while k + 0.5 < hi:
                if k + 0.5 > lo:
                    cuts.append((k + 0.5 - a) / (b - a))
                k += 1
    cuts.sort()
    out = []
    for t0, t1 in itertools.pairwise(cuts):
        if t1 - t0 <= 0.0:
            continue
        tm = 0.5 * (t0 + t1)
        cx = math.floor(x0 + tm * (x1 - x0) + 0.5)
        cy = math.floor(y0 + tm * (y1 - y0) + 0.5)
        out.append((cx, cy, t1 - t0))
    return out


@functools.lru_cache(maxsize=32)
def _profiles(key) -> tuple:
    headings, radius, shape, step, reverse = key
    return tuple(
        centre_profile(p, radius) for p in build_primitives(headings, radius, shape, step, reverse)
    )


def centre_profile(prim, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Where primitive ``prim``'s centre spends its arc length: ``(cells, weights)``, the
    cells ``(d_row, d_col)`` relative to its start cell (int64 ``(k, 2)``, sorted) and the
    arc length [cells] charged to each (float64 ``(k,)``, summing to ``prim.length``).

    The sampled poses split the curve into pieces of one segment each (a straight or an arc
    of ``radius`` cells): a piece is ``radius * |dtheta|`` long on an arc, its chord on a
    straight (the lengths then scaled to sum to ``prim.length`` exactly), and each cell its
    chord crosses is charged the piece's length times the share of the chord inside that
    cell.  A move's cost with a cost grid is ``sum_k weights[k] * cost[start + cells[k]]``
    cells (``CarSpace``): the line integral of the cost along the chords."""
    poses = prim.poses
    d = np.diff(poses, axis=0)
    turn = np.abs(d[:, 2])
    ds = np.where(turn > 1e-12, radius * turn, np.hypot(d[:, 0], d[:, 1]))
    ds = ds * (prim.length / ds.sum())
    acc: dict[tuple[int, int], float] = {}
    for (x0, y0), (x1, y1), piece in zip(
        poses[:-1, :2].tolist(), poses[1:, :2].tolist(), ds.tolist(), strict=True
    ):
        for cx, cy, share in _chord_cells(x0, y0, x1, y1):
            acc[(-cy, cx)] = acc.get((-cy, cx), 0.0) + piece * share
    keys = sorted(acc)
    cells = np.array(keys, dtype=np.int64).reshape(-1, 2)
    return cells, np.array([acc[k] for k in keys])


def walk_ratio(cells: np.ndarray, weights: np.ndarray, end) -> float:
    """The A* cost bound's ratio for one primitive (``CarSpace.flat_bound``): the largest
    ``kappa`` such that some 8-connected walk of distinct cells among ``cells`` from ``(0,
    0)`` to ``end`` has ``weights >= kappa / 2`` at both of its ends and ``>= kappa`` at every
    cell between (a max-min path, grown from the start by the best ratio first)."""
    ratio = {}
    for (r, c), wgt in zip(cells.tolist(), weights.tolist(), strict=True):
        ratio[(r, c)] = wgt / (0.5 if (r, c) in ((0, 0), tuple(end)) else 1.0)
    start, end = (0, 0), tuple(int(v) for v in end)
    best = {start: ratio[start]}
    queue = [(-ratio[start], start)]
    while queue:
        neg, (r, c) = heapq.heappop(queue)
        if -neg < best[(r, c)]:
            continue
        if (r, c) == end:
            return -neg
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                n = (r + dr, c + dc)
                if n == (r, c) or n not in ratio:
                    continue
                v = min(-neg, ratio[n])
                if v > best.get(n, -1.0):
                    best[n] = v
                    heapq.heappush(queue, (-v, n))
    raise AssertionError("the centre's cells do not chain")  # pieces are < 1 cell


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
    cost : float64 (H, W) or None, read-only -- the cell costs moves are weighted by (1 on
        blocked cells), None without a cost grid

    ``cost`` (optional, the grid's shape): per-cell costs ``>= 1``, ``inf`` = blocked (the
    2-D cost field's convention, ``core.check_cost``), at most ``MAX_COST``.  A move then
    costs its centre's arc length weighted by the costs of the cells it passes (``centre_
    profile``): ``ceil(ticks_per_cell * penalty * sum_k weight_k * cost[cell_k])`` ticks
    (at least 1), so the same primitive costs more through dear cells.  Without it a move
    costs its arc length, as with a cost grid of ones (up to 1e-9 tick of rounding).
    """

    def __init__(
        self, vehicle, free, resolution, origin=(0.0, 0.0), *, cost=None, ticks_per_cell=100
    ):
        grid = check_free_2d(free)
        cost = check_cost(cost, grid, "cost")
        if cost is not None:
            finite = cost[grid & np.isfinite(cost)]
            if finite.size and finite.max() > MAX_COST:
                raise ValueError(
                    f"cost must be <= {MAX_COST:.0f} on free cells (inf = blocked), got "
                    f"{finite.max():g}"
                )
            grid = grid & np.isfinite(cost)  # a cell of infinite cost is an obstacle
            cost = np.where(grid, cost, 1.0)
            cost.flags.writeable = False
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
        self._prim_key = (bins, radius, shape, STEP, vehicle.reverse)
        self.primitives = build_primitives(*self._prim_key)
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
        self.cost = cost
        self._costing = (  # move_ticks' arrays: empty without a cost grid
            np.zeros((0, 0)),
            np.zeros(1, dtype=np.int64),
            np.zeros((0, 2), dtype=np.int64),
            np.zeros(0),
            np.zeros(0),
        )
        self._free_scale = 1.0  # the obstacle-free bounds' factor: the least cell cost
        self.kappa_cost = 0.0  # the cost-distance bound's ratio (flat_bound); 0 = unused
        if cost is not None:
            self._weigh(cost, scale * q)
        # the 2-D bounds' scales: no primitive is shorter than this per hop (chebyshev) or
        # per octile cell its centre's walk takes
        self.kappa = min(1.0, min(p.length / p.hops for p in prims))
        self.kappa_octile = min(1.0, min(p.length / p.octile for p in prims))
        self._flat_cache: dict[tuple, np.ndarray] = {}
        self._work = None  # the searches' per-state arrays, kept clean between queries
        self._lock = threading.Lock()  # one search at a time uses them

    def _weigh(self, cost: np.ndarray, qscale: np.ndarray) -> None:
        """The moves' cost-weighted ticks (``move_ticks``' arrays), their upper bounds in
        ``_delay`` (the field's ring depth) and the A* cost bound's factors."""
        profiles = _profiles(self._prim_key)
        cptr = np.zeros(len(profiles) + 1, dtype=np.int64)
        cptr[1:] = np.cumsum([len(c) for c, _w in profiles])
        ccell = np.ascontiguousarray(np.concatenate([c for c, _w in profiles]), dtype=np.int64)
        cw = np.concatenate([w for _c, w in profiles])
        reach = int(np.abs(ccell).max(initial=0)) + 2
        if reach > self._pad:  # a centre outside its footprint may be farther out
            self._pad = reach
            self._prefix = blocked_prefix(self.grid, reach)
        h, w = self.grid.shape
        pad = self._pad
        wcost = np.ones((h + 2 * pad, w + 2 * pad))
        wcost[pad : pad + h, pad : pad + w] = cost
        qscale = np.ascontiguousarray(qscale, dtype=np.float64)
        self._costing = (wcost, cptr, ccell, cw, qscale)
        top = float(cost.max(initial=1.0))
        sums = np.array([w.sum() for _c, w in profiles])
        self._delay = (np.ceil(sums * qscale * top - 1e-9) + 1).astype(np.int64)
        on = cost[self.grid]
        if self.vehicle.covers_pose and on.size:
            self._free_scale = float(on.min())
            self.kappa_cost = min(
                walk_ratio(c, wgt, (-p.dy, p.dx))
                for (c, wgt), p in zip(profiles, self.primitives, strict=True)
            )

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
        if pos_tol == 0 and head_tol == 0:  # the state alone: no mask over the lattice
            flat = (state[0] * w + state[1]) * bins + state[2]
            return np.array([flat] if self.free[state] else [], dtype=np.int64)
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
        unreachable).

        With a cost grid both are multiplied by ``m``, the least cost of a free cell, and
        a third bound joins the max: ``kappa_cost * max(0, phi(c) + (cost[c] - cmax) / 2)``,
        ``phi`` the cost-weighted hop distance to the goal cells (``exact_distance`` with
        ``cost``: a step into cell ``m`` costs ``cost[m]``) and ``cmax`` the dearest goal
        cell's cost.  Why each is consistent (``h(s) <= ticks(s -> t) / q + h(t)`` for every
        move, ``q`` the ticks per cell, and 0 on the goal cells, so admissible):

        * A move charges ``sum_k weight_k * cost_k >= m * length`` (weights sum to the
          length), and ``kappa * hops`` and ``kappa_octile * octile`` of the move are at most
          its length; the distances obey the triangle inequality, so ``m`` times either
          bound falls by at most ``m * length`` over the move.
        * The centre of a footprint that holds its pose only passes free cells (each piece's
          chord midpoint is within ``STEP / 2 <= margin`` of a sample's pose, inside the
          grown footprint, which touches free cells only).  Take the walk of distinct cells
          ``a_0 .. a_n`` through the move's cells that ``walk_ratio`` found, from the start
          cell to the end cell: ``phi(a_0) <= cost[a_1] + ... + cost[a_n] + phi(a_n)``, so
          ``psi(c) = phi(c) + cost[c] / 2`` falls by at most ``cost[a_0] / 2 + cost[a_1] +
          ... + cost[a_{n-1}] + cost[a_n] / 2``, which is at most ``charge / kappa_p``
          because ``weight(a_0), weight(a_n) >= kappa_p / 2`` and ``weight(a_i) >= kappa_p``
          in between (all weights positive, the cells distinct).  ``kappa_cost`` is the
          least ``kappa_p``; subtracting the constant ``cmax / 2`` and taking the max with 0
          keep it consistent and make it 0 on every goal cell.

        The ticks are ``ceil(q * penalty * charge - 1e-9)``, so every bound holds up to 1e-9
        tick; costs are whole ticks, so A* still pops the goal at the optimum.  For a
        footprint that does not hold its pose the cost-distance bound is left out
        (``kappa_cost = 0``) and ``m = 1``.
        """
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
            if self.cost is not None:
                hit *= self._free_scale
                if self.kappa_cost > 0:
                    phi = exact_distance(self.grid, list(key), metric="chebyshev", cost=self.cost)
                    top = max(float(self.cost[c]) for c in key)
                    psi = np.maximum(0.0, phi + (self.cost - top) / 2.0)
                    hit = np.maximum(hit, self.kappa_cost * psi * (1.0 - 1e-9))
            if len(self._flat_cache) >= 16:
                self._flat_cache.pop(next(iter(self._flat_cache)))
            self._flat_cache[key] = hit
        return hit

    # ------------------------------------------------------------------ planning
    def _wave(self, goals: np.ndarray, targets: np.ndarray):
        longest = int(self._delay.max(initial=1)) + self._change
        if self.cost is not None and longest > MAX_DELAY:
            raise ValueError(
                f"cost: the field's longest conduction delay would be about {longest} ticks, "
                f"more than {MAX_DELAY}; use engine='exact' or 'astar', or fewer "
                "ticks_per_cell"
            )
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
            *self._costing,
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
        return self._in_metres(d)

    def _in_metres(self, d: np.ndarray) -> np.ndarray:
        """The wave's first firing ticks ``d`` (``-1``: never) as :meth:`cost_to_goal`."""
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
        keep_field=False,
        heuristic_weight=None,
        analytic_expansion=None,
    ) -> CarPath:
        """A cheapest path on the lattice from pose ``start`` to pose ``goal``
        (``(x, y, theta)`` [m, m, rad]), snapped to their lattice states.

        ``engine``: ``"exact"`` (Dijkstra), ``"astar"`` (A* with the admissible bound of
        ``core.vehicle``), ``"field"`` (the neural field's wave from the goal, and the
        robot's climb) or ``"auto"`` (``"astar"``); all three find the same cost.  With a
        tolerance any free state within it of ``goal`` ends the path.

        ``keep_field`` (engine ``"field"``): the wave runs to its end, not only until the
        start fires, and the path keeps it as ``cost_field`` (:meth:`cost_to_goal`'s array), so
        a caller who shows the field runs one wave, not two.
        ``"hybrid"`` is not optimal (nav2 Smac Hybrid-A*'s shortcuts, :mod:`._hybrid`): A*
        with the bound times ``heuristic_weight`` (default 2) and, with
        ``analytic_expansion`` (default on), obstacle-free Dubins / Reeds-Shepp curves shot
        to the goal pose, the path then ending with that curve (moves marked ``analytic``).
        Its cost is at most ``heuristic_weight`` times the lattice optimum (``r.weight``;
        ``r.optimal`` is false unless the weight is 1 and no curve was taken).
        """
        engine = check_choice(engine, "engine", ENGINES)
        if engine == "auto":
            engine = "astar"
        if engine != "hybrid":
            for name, value in (
                ("heuristic_weight", heuristic_weight),
                ("analytic_expansion", analytic_expansion),
            ):
                if value is not None:
                    raise ValueError(f"{name}: needs engine='hybrid', not {engine!r}")
        weight = check_weight(DEFAULT_WEIGHT if heuristic_weight is None else heuristic_weight)
        analytic = check_bool(
            True if analytic_expansion is None else analytic_expansion, "analytic_expansion"
        )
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
        kept = None
        if engine == "field":
            if keep_field:  # the whole wave; the start fired the tick after its first D
                d, _ = self._wave(goals, np.zeros(0, dtype=np.int64))
                fired = d[starts][d[starts] >= 0]
                ticks = int(fired.min()) + 1 if fired.size else -1
                kept = self._in_metres(d)
            else:
                d, ticks = self._wave(goals, starts)
            expansions = int(np.count_nonzero(d >= 0))
            if ticks < 0:
                lost = self._unreached(engine, expansions, None, start, goal, s_state, g_state)
                return dataclasses.replace(lost, cost_field=kept)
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
                *self._costing,
                d,
                first,
            )
            total = int(d[first])
            prim_ids = [int(p) for p in via]
        else:
            mask = np.zeros(layer, dtype=np.bool_)
            mask[goals] = True
            cells = np.unique(goals // bins)
            if engine in ("astar", "hybrid"):
                flat = self.flat_bound(np.stack([cells // w, cells % w], 1))
                mode = 3 if tolerant else (2 if self.vehicle.reverse else 1)
            else:
                flat = np.zeros((h, w))
                mode = 0
            gx = float(g_state[1])
            gy = float(-g_state[0])
            if engine == "hybrid":
                return self._plan_hybrid(
                    common,
                    mask,
                    mode,
                    flat,
                    starts,
                    (gx, gy),
                    g_state,
                    start,
                    goal,
                    s_state,
                    weight,
                    analytic and bool(self.free[g_state]),
                )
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
                    *self._costing,
                    starts,
                    mask,
                    mode,
                    flat,
                    float(self.ticks_per_cell),  # flat_bound holds its kappas
                    np.array([gx, gy, g_state[2] * self.bin_width]),
                    self.vehicle.turning_radius / self.resolution,
                    float(self.ticks_per_cell) * self._free_scale,  # the Dubins bound's
                )
            if found < 0:
                return self._unreached(engine, expansions, ticks, start, goal, s_state, g_state)
            prim_ids = [int(p) for p in via]
            total = int(total)
        path = self._build(prim_ids, total, engine, int(expansions), ticks, start, goal, s_state)
        return path if kept is None else dataclasses.replace(path, cost_field=kept)

    def _moves(self, starts, mask, mode, flat, goal_cells, g_state) -> tuple:
        """The arguments :func:`best_first` takes after ``common``."""
        gx, gy = goal_cells
        return (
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
            *self._costing,
            starts,
            mask,
            mode,
            flat,
            float(self.ticks_per_cell),  # flat_bound holds its kappas
            np.array([gx, gy, g_state[2] * self.bin_width]),
            self.vehicle.turning_radius / self.resolution,
            float(self.ticks_per_cell) * self._free_scale,  # the Dubins bound's
        )

    def _plan_hybrid(
        self,
        common,
        mask,
        mode,
        flat,
        starts,
        goal_cells,
        g_state,
        start,
        goal,
        s_state,
        weight,
        analytic,
    ) -> CarPath:
        """The ``"hybrid"`` engine (:mod:`._hybrid`)."""
        import dataclasses

        args = self._moves(starts, mask, mode, flat, goal_cells, g_state)
        with self._lock:
            found, total, via, expansions, tries, curve = plan_hybrid(
                self, common, args, weight=weight, analytic=analytic, step=STEP
            )
        if found < 0:
            r = self._unreached("hybrid", expansions, None, start, goal, s_state, g_state)
            return dataclasses.replace(r, optimal=False, weight=weight)
        prim_ids = [int(p) for p in via]
        r = self._build(prim_ids, int(total), "hybrid", int(expansions), None, start, goal, s_state)
        if curve is not None:  # from the state the moves reach on to the goal
            g_state = tuple(int(v) for v in g_state)
            r = add_curve(self, r, *curve, g_state, self._snap_report(goal, g_state), STEP)
        return dataclasses.replace(
            r, optimal=weight == 1.0 and curve is None, weight=weight, analytic_tries=int(tries)
        )

    def _search_arrays(self) -> None:
        """The searches' per-state work arrays (made on first use, kept clean)."""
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

    def _search(self, *args):
        """:func:`best_first` on this space's work arrays."""
        self._search_arrays()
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
                    "analytic": False,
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
