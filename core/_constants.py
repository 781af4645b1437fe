"""The names and bounds every layer shares, defined once (pure Python: cheap to import).

The server, the CLI and the page derive their lists from these (``/api/config``).
"""

from __future__ import annotations

#: Metric preset names (``core.metric_kernel``).
METRIC_PRESETS = ("chebyshev", "octile", "manhattan", "diagonal")

#: ``plan(engine=...)`` choices; "auto" picks among the others.
ENGINES = ("auto", "field", "relaxation", "exact", "astar")

#: Engines that host the noise living in the field's dynamics (STA noise, state LTA noise).
DYNAMICS_ENGINES = ("field",)

#: Engines that find the path by themselves: no LTA, so no controller, noise or MAXNET on one.
ROUTING_ENGINES = ("astar",)

#: Winner-take-all of the controller.
SELECTIONS = ("argmax", "maxnet")

#: Where LTA noise enters: every tick zero-mean, every tick positive (the paper), at readout.
LTA_NOISE_MODELS = ("state", "state_positive", "readout")

#: The models whose noise enters Eq. 5 at every tick (inside the field), not once at readout.
STATE_LTA_NOISE_MODELS = ("state", "state_positive")


def neighbour_count(ndim: int) -> int:
    """``K = 3**ndim - 1``, the Moore neighbours of a cell."""
    return 3**ndim - 1


def inhibition_bound(ndim: int = 2, disturbance: float = 1.0) -> float:
    """The smallest inhibition ``A`` that keeps every reached neuron at period 2 on any map.

    ``A >= K + 2y`` with ``K = 3**ndim - 1`` (``8 + 2y`` in 2-D).  Sketch (the proof is in
    ``docs/inhibition_nd.md``): a neuron first fires at tick ``t = rho + 1`` holding
    ``x = [goal] y + a``, ``a`` its coupled neighbours active at ``t - 1``; at ``t + 1`` it
    holds ``x + [goal] y + b - A``, ``b`` its neighbours active at ``t``.  A neighbour active
    at ``t - 1`` is off at ``t`` (induction), so the two sets are disjoint, ``a + b <= K``,
    and the neuron turns off for every map iff ``A >= K + 2y``; a goal in an open ``3**ndim``
    block reaches ``a = K, b = 0``, so the bound is tight.

    >>> inhibition_bound(2, 1.0), inhibition_bound(3, 0.5)
    (10.0, 27.0)
    """
    return float(neighbour_count(ndim) + 2 * disturbance)


def default_inhibition(ndim: int = 2) -> float:
    """The default ``A = 2 * 3**ndim`` (18 in 2-D): above the bound for every ``y <= 1``.

    It also covers the cruder argument without disjointness (``x <= K + y`` when a
    neuron fires, plus up to ``K`` more the next tick: ``A >= 2K + 2y``).

    >>> default_inhibition(2), default_inhibition(3)
    (18.0, 54.0)
    """
    return float(2 * 3**ndim)
