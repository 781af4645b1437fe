"""The service decodes the wire's parameters into ``core.PlanOptions``: core's checks and
defaults, the wire's names in every 422, the engine's reason as core gives it."""

from __future__ import annotations

import pytest
from fastapi.testclient import TestClient
from neurofield.server import planning
from neurofield.server.app import create_app
from serversupport import app_settings

from neurofield import core

ROWS = ["....", ".##.", "....", "...."]
BASE = {"grid": {"rows": ROWS}, "start": [0, 0], "goal": [3, 3]}


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    settings = app_settings(data_dir=tmp_path_factory.mktemp("data"), scene=False, demo=False)
    with TestClient(create_app(settings)) as c:
        yield c


def test_the_wire_defaults_are_core_defaults():
    options = core.PlanOptions()
    assert {
        "selection_bits": options.selection_noise_bits,
        "lta_bits": options.lta_noise_bits,
        "lta_model": options.lta_noise_model,
        "sta_bits": options.sta_noise_bits,
        "seed": options.seed,
    } == planning.DEFAULT_NOISE
    assert planning.plan_options(planning.DEFAULT_PARAMS) == core.PlanOptions(inhibition=18.0)


@pytest.mark.parametrize(
    ("patch", "detail"),
    [
        (
            {"engine": "exact", "noise": {"sta_bits": 2}},
            "noise.sta_bits: STA noise needs engine='field', not 'exact'",
        ),
        (
            {"engine": "astar", "noise": {"selection_bits": 2}},
            "noise.selection_bits: engine 'astar' finds the path without an LTA to climb; "
            "use engine='exact'",
        ),
        (
            {"engine": "relaxation", "noise": {"lta_bits": 2}},
            "noise.lta_model: 'state' LTA noise needs engine='field', not 'relaxation' "
            "(use lta_noise_model='readout')",
        ),
        ({"start": [1, 1]}, "start: [1, 1] is an obstacle"),
        ({"goal": [[3, 3], [0, 9]]}, "goal[1]: [0, 9] is outside the 4x4 grid"),
        (
            {"periodic": [True]},
            "periodic: expected true, false or one flag per axis (2), got [True]",
        ),
    ],
)
def test_core_refusals_name_the_wire_field(client, patch, detail):
    r = client.post("/api/plan", json={**BASE, **patch})
    assert r.status_code == 422 and r.json()["detail"] == detail


def test_the_answer_carries_cores_engine_reason(client):
    for body in (BASE, {**BASE, "engine": "field"}, {**BASE, "include_lta": True}):
        out = client.post("/api/plan", json=body).json()
        options = planning.plan_options(
            {**planning.DEFAULT_PARAMS, **{k: v for k, v in body.items() if k == "engine"}},
            need_lta=body.get("include_lta", False),
        )
        free = core.maps.parse_rows(ROWS)
        assert out["engine_reason"] == core.plan(free, (0, 0), (3, 3), options).engine_reason
