"""MovingAI benchmark lengths: octile without corner cutting reproduces ``optimal_length``.

Compared within the printed precision (half a unit in the last printed digit plus a little
slack, see ``tests/data/movingai/README.md``).
"""

from pathlib import Path

import numpy as np
import pytest
from neurofield.core import exact_distance, plan
from neurofield.core.maps import read_movingai_map, read_movingai_scen

DATA = Path(__file__).resolve().parents[1] / "data" / "movingai"
SMALL = ["arena", "den312d"]
LARGE = ["Berlin_0_256", "maze512-1-0", "random512-10-0"]


def tolerance(text: str) -> float:
    # half a unit in the last printed digit, plus 1 % of it: the published lengths carry
    # their generator's own rounding (random512-10-0 prints 499.764 for 499.7645020)
    decimals = len(text.partition(".")[2])
    return 0.5 * 10.0**-decimals * 1.01 + 1e-9 * max(1.0, float(text))


def load(name):
    return read_movingai_map(DATA / f"{name}.map"), read_movingai_scen(DATA / f"{name}.map.scen")


def sample(scenarios, k, seed=0):
    if len(scenarios) <= k:
        return scenarios
    idx = np.random.default_rng(seed).choice(len(scenarios), size=k, replace=False)
    return [scenarios[i] for i in sorted(idx)]


@pytest.mark.slow
@pytest.mark.parametrize("name", SMALL + LARGE)
def test_exact_octile_lengths_match_the_published_optimal_lengths(name):
    free, scenarios = load(name)
    chosen = scenarios if name in SMALL else sample(scenarios, 200)
    assert len(chosen) >= min(200, len(scenarios))
    bad = []
    for s in chosen:
        d = exact_distance(free, s.goal, metric="octile", corner_cutting=False)[s.start]
        if not abs(d - float(s.length_text)) <= tolerance(s.length_text):
            bad.append((s.start, s.goal, d, s.length_text))
    assert bad == []


@pytest.mark.parametrize("name", SMALL + LARGE)
def test_planned_octile_paths_have_the_published_length(name):
    free, scenarios = load(name)
    for s in sample(scenarios, 5, seed=1):
        r = plan(free, s.start, s.goal, metric="octile", corner_cutting=False)
        assert r.reached and tuple(r.path[0]) == s.start and tuple(r.path[-1]) == s.goal
        assert abs(r.cost - float(s.length_text)) <= tolerance(s.length_text)


def test_relaxation_network_matches_the_published_lengths_on_arena():
    free, scenarios = load("arena")
    for s in sample(scenarios, 8, seed=2):
        r = plan(free, s.start, s.goal, metric="octile", corner_cutting=False, engine="relaxation")
        assert r.reached and abs(r.cost - float(s.length_text)) <= tolerance(s.length_text)
