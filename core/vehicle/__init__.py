"""Car-like robots: a heading lattice ``(row, col, heading bin)`` with motion primitives,
footprints, and the neural field planning on it.

::

    car = Vehicle(length=0.5, width=0.3, turning_radius=1.0, reverse=False, headings=72)
    space = car.cspace(free, resolution=0.05, origin=(0.0, 0.0))  # free: bool (H, W)
    space.free                    # bool (H, W, headings); axis 2 = heading bin, periodic
    r = space.plan((x0, y0, th0), (x1, y1, th1), engine="auto")  # "exact" | "astar" | "field"
    r = space.plan(a, b, "hybrid", heuristic_weight=2.0)  # Smac-like, cost <= 2 x optimum
    r.reached, r.cost, r.poses, r.reverse, r.to_nav_path()

**Poses** are metres in the map's frame, ROS map_server's convention: cell ``(row, col)`` of
an ``H``-row grid has its centre at ``x = ox + (col + 0.5) * resolution``, ``y = oy + (H -
row - 0.5) * resolution`` (row 0 is the top); ``theta`` is counter-clockwise from ``+x``.
A lattice state is a cell's centre with the heading ``2 pi b / headings`` of bin ``b``; a
start or goal pose snaps to the cell holding it and the nearest bin, and the result says by
how much (``r.start``, ``r.goal``).

**The footprint** is a ``length`` x ``width`` rectangle centred on the pose, long side along
``theta``; cells are closed squares of side ``resolution`` and off the map counts as blocked.

**Moves** (:mod:`._primitives`): per heading bin, shortest Dubins curves (straights and arcs
of exactly the turning radius) to nearby lattice states, for heading changes of 0 and +-1,
2, 4, ... bins up to a quarter turn, built as a state lattice (Pivtoraiko & Kelly) and exactly
symmetric under the grid's quarter turns and its diagonal mirror; reverse moves trace the
forward curves with the car facing back.

**The configuration space is conservative.** A primitive's poses are sampled every
``resolution / 4`` of arc length; between samples the footprint moves by at most
``margin = resolution / 8 * (1 + rho / turning_radius)`` (``rho`` half the rectangle's
diagonal), so the rectangle is grown by ``margin`` on every side before it is tested
against cell squares (separating axes).  ``space.free[row, col, b]`` holds when the grown
rectangle at that state touches no blocked cell; a move is usable from a state when the
grown rectangle touches no blocked cell at any of its samples (its swept cells, tested as
row runs with one prefix-sum lookup each).  So every pose of every returned path keeps the
true footprint off every blocked cell, and states within ``margin`` of an obstacle count as
blocked although the car would fit.

**Costs** are whole ticks of ``resolution / ticks_per_cell`` metres (100 per cell by
default): a move costs its arc length (times ``reverse_penalty`` when reversing), rounded
up, plus ``direction_change_penalty`` (rounded up) when the gear changes; with a change
penalty the state carries the gear of the move that reached it.  ``r.cost`` is that sum in
metres and ``r.length`` the exact arc length.  Every engine minimises the same integer
cost, so they agree on ``r.cost`` exactly.  With a cost grid (``cspace(..., cost=)``,
values >= 1, ``inf`` blocked) a move's length is weighted by the costs of the cells its
centre passes (the line integral along its sampled chords, per start state: ``CarSpace``);
the A* bounds below are then scaled by the least cell cost, and a cost-weighted 2-D
distance bound joins them (``CarSpace.flat_bound`` proves it consistent).

**Engines.** ``"exact"`` is Dijkstra from the start.  ``"astar"`` is A* with the max of two
lower bounds, both consistent: the obstacle-free one, the Dubins distance between the state
and the goal for a forward-only car (every lattice path is a curve of curvature at most
``1 / turning_radius``, so it is no shorter) and the Reeds-Shepp distance
(:mod:`._reeds_shepp`) when it may reverse (the same argument with cusps allowed; farther than
four turning radii from the goal ``max(euclidean distance, turning_radius * |heading
change|)``, cheaper and beaten by the 2-D bound there); and the
obstacle-aware one, the larger of ``kappa * rho`` and ``kappa_octile * rho_octile``, with
``rho`` the hop distance (chebyshev, the paper's field) and ``rho_octile`` the octile
distance (diagonal steps sqrt 2) from the state's cell to the goal's over the free cells
(corners may be cut), both computed by :func:`neurofield.core.exact_distance` and cached per
map and goal.  The centre of the car passes only free cells, and each primitive's centre
walks through them in ``hops`` 8-connected steps, an octile length ``octile``, over a length
of at least ``kappa * hops`` and ``kappa_octile * octile`` cells (``kappa = min(1, min length
/ hops)``, about 1; ``kappa_octile`` the same with ``octile``, about 0.92), so neither bound
exceeds the cost to go (the chebyshev one is the tighter along the axes, the octile one on
diagonals).  ``"field"`` runs the oscillatory field on
the lattice: each state a neuron, each usable primitive a coupling from its end back to its
start with a conduction delay of its cost in ticks, the disturbance at the goal states; the
wave runs until the start's neuron fires and the robot climbs the LTA.  By the delayed
field's theorem (``docs/cost_field.md``: it needs only whole delays >= 1 and ``A >= K +
2y``, ``K`` the most couplings one neuron hears) the LTA after ``n`` ticks is ``max(0, n -
D)`` with ``D`` the lattice cost to the goal, so the climb is a cheapest path.
:func:`reference_field` runs Eq. 4 and 5 literally on the lattice's explicit graph
(:func:`lattice_edges`); the compiled wave is tested against it tick by tick.

``"hybrid"`` (:mod:`._hybrid`) is not optimal, on purpose: nav2 Smac Hybrid-A*'s two
shortcuts on the same lattice, A* with its bound times ``heuristic_weight`` and analytic
expansions (an obstacle-free Dubins / Reeds-Shepp curve to the goal pose, sampled and tested
like a primitive, ends the path when it is free), with the cost kept within
``heuristic_weight`` times the lattice optimum (``r.optimal``, ``r.weight``).
"""

from ._field_reference import lattice_edges, reference_field
from ._path import CarPath
from ._primitives import Primitive, control_set
from ._space import ENGINES, CarSpace
from ._vehicle import Vehicle

__all__ = [
    "ENGINES",
    "CarPath",
    "CarSpace",
    "Primitive",
    "Vehicle",
    "control_set",
    "lattice_edges",
    "reference_field",
]
