"""Schemathesis against the real server's /openapi.json: no 5xx, responses match the schema."""

from __future__ import annotations

import json
import re
import urllib.request

import pytest
import schemathesis
from hypothesis import HealthCheck, settings
from neurofield.server.app import create_app
from neurofield.server.settings import Settings
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import (
    allow_header_conformance,
    content_type_conformance,
    positive_data_acceptance,
    response_headers_conformance,
    response_schema_conformance,
    status_code_conformance,
    unsupported_method,
)

from tests.conftest import reset_server

pytestmark = pytest.mark.slow

# Every path of the API. POST /api/experiments is left out of the fuzzing only: each call
# starts a background sweep of up to minutes (tests/experiments cover it end to end).
API_PATHS = r"^/api/"


# The schema is built in-process at collection time (parametrisation needs it then) and
# the calls go to the real server; a test below checks the server serves the same schema.
SPEC = create_app(Settings(scene=False, demo=False)).openapi()
schema = (
    schemathesis.openapi.from_dict(SPEC)
    .include(path_regex=API_PATHS)
    .exclude(method="POST", path="/api/experiments")
)


# What a body valid by the schema may still be refused for: rules between fields, which
# JSON Schema cannot state (or FastAPI does not write), each a 422 naming the field. Any
# other 422 (or 400) for a schema-valid request fails the check below.
CROSS_FIELD_RULES = [
    r"^grid: give (exactly )?one of `grid` and `map`",  # one of two optional fields
    r"^agents: give exactly one of `agents` and `scenario`",
    r"^agents_count: only with `scenario`",
    r"^starts: give exactly one of `starts`",
    r"^start: required",  # start, or start_xy, or a map that has one
    r"^goal: required",
    r"^resolution: required",  # metres need a resolution, from the body or the map
    r"metres need the map's world frame",
    # one index per axis of the grid, on it, in a free cell; cells or metres, not both
    r"^(start|goal)s?(\[\d+\])?: expected (\[row, col\]|a list of \d+ indices)",
    r"^(start|goal)s?(\[\d+\])?(_xy)?\b.*(outside|off the map|obstacle|blocked)",
    r"^(start|goal|cell): give .* not both",
    r"^periodic: expected .* one flag per axis",  # as many flags as the grid has axes
    r"^cost(\.shape)?: .*shape",  # the cost layer has the grid's shape
    r"^joint_limits: one \[lo, hi\] or null per link",  # as many limits as links
    r"^joint_limits\[\d+\]: must be finite with lo < hi",  # lo below hi
    r"^circles: \d+ circles and polygons is over the limit",  # two lists share one limit
    r"^grid\.packed: a .* grid packs into",  # as many characters as the shape needs
    r"^(start|goal): must be \d+ finite joint angles",  # one angle per link
    r"^grid\.rows: row \d+ has \d+ cells",  # rows equally long
    r"needs engine=",  # an option that only one engine has
    r"use engine=",  # a metric or cost the chosen engine cannot run
    r"ask for grid=packed",  # text rows only for a 2-D map
    r"an arm session",  # what a session of that kind takes (docs/arm.md: its one rule)
    r"holds (a grid, not an arm|an arm, not a grid)",  # an arm route on a grid session
    r"holds 2-D maps, this one is",  # an export format for the map's dimension
    # the server's own limits (its settings, docs/rest.md)
    r"on this server, got",
    r"more than the limit of \d+",
]
#: A body no JSON schema describes: a .scen file's lines (the document says its grammar).
TEXT_BODY_RULES = {"/api/scenarios/{name}": r"."}


def _detail(response) -> str:
    try:
        detail = response.json().get("detail")
    except ValueError:
        return ""
    return detail if isinstance(detail, str) else json.dumps(detail)


@schemathesis.check
def schema_valid_requests_are_accepted(ctx, response, case):
    """schemathesis's positive-data check ("valid by the schema, so not rejected"), except a
    422 for one of the CROSS_FIELD_RULES, and except the multipart import (schemathesis
    encodes an array of files unlike browsers and curl; tests/server/test_map_files.py
    uploads real files)."""
    if case.operation.path.endswith("/import"):
        return None
    if response.status_code == 413:
        return None  # over one of the server's limits (its settings), not the schema's
    if response.status_code == 422:
        detail = _detail(response)
        rules = [*CROSS_FIELD_RULES, TEXT_BODY_RULES.get(case.operation.path, "(?!)")]
        if any(re.search(rule, part) for part in detail.split("; ") for rule in rules):
            return None
    return positive_data_acceptance(ctx, response, case)


# No 5xx; every status, content type, header and body as the document says; a method the
# path does not take is a 405 whose Allow names exactly the documented ones; a request
# valid by the schema is not refused (but for the rules between fields above).
CHECKS = [
    not_a_server_error,
    schema_valid_requests_are_accepted,
    status_code_conformance,
    content_type_conformance,
    response_headers_conformance,
    response_schema_conformance,
    unsupported_method,
    allow_header_conformance,
]
# The call sequences check all but "schema-valid requests are accepted": what they send
# follows the answers (ids, names, the state a session reached), which vary from run to run
# with the machine's timing, so a rule between a resource and a request (a 3-D map's export
# format, an arm route on a grid session) turns up in one run and not the next; every
# operation's own bodies are checked against it above.
SEQUENCE_CHECKS = [c for c in CHECKS if c is not schema_valid_requests_are_accepted]
# Bounded: the examples, the coverage phase's edge values and 12 generated cases per
# operation, then 12 stateful scenarios of up to 6 calls (about 2 minutes on 2 cores).
BOUNDED = settings(
    max_examples=12,
    stateful_step_count=6,
    deadline=None,
    derandomize=True,
    suppress_health_check=list(HealthCheck),
)


@schema.parametrize()
@BOUNDED
def test_every_operation_answers_within_its_schema_and_never_5xx(case):
    case.call_and_validate(
        base_url=_server_url(),
        timeout=60,  # a busy CI machine is slow, not broken
        checks=CHECKS,
    )


def test_call_sequences_answer_within_the_schema_and_never_5xx(live_server):
    """Stateful: schemathesis links the operations (a session's id from POST
    /api/sessions into its PATCH, paint, step, ...; a map's name from PUT) and walks
    sequences of them, checking every answer as above."""
    served = (
        schemathesis.openapi.from_url(f"{live_server.url}/openapi.json")
        .include(path_regex=API_PATHS)
        .exclude(method="POST", path="/api/experiments")
    )

    calls: list[tuple[str, str, int]] = []

    class Workflow(served.as_state_machine()):
        def setup(self):
            # every scenario starts from the server's first state: what the links offer
            # (the maps listed, the sessions made) must not depend on the scenarios before,
            # or Hypothesis sees one choice lead to different draws (FlakyStrategyDefinition)
            reset_server(live_server)

        def get_call_kwargs(self, case):
            return {"timeout": 60}

        def validate_response(self, response, case, additional_checks=None, **kwargs):
            calls.append((case.method, case.operation.path, response.status_code))
            case.validate_response(response, checks=SEQUENCE_CHECKS, transport_kwargs=kwargs)

    Workflow.run(settings=BOUNDED)
    # the sequences ran, and reached operations on things made earlier in them (a 2xx
    # from a path with an id in it)
    assert len(calls) >= BOUNDED.max_examples, calls
    assert any("{" in path and status < 300 for _, path, status in calls), calls


_URL: list[str] = []


@pytest.fixture(autouse=True, scope="module")
def _server(live_server):
    _URL[:] = [live_server.url]


def _server_url() -> str:
    return _URL[0]


def test_the_server_serves_the_schema_under_test(live_server):
    with urllib.request.urlopen(f"{live_server.url}/openapi.json") as r:
        assert json.load(r) == json.loads(json.dumps(SPEC))


def test_every_request_body_has_an_example_and_error_responses_are_documented(live_server):
    with urllib.request.urlopen(f"{live_server.url}/openapi.json") as r:
        spec = json.load(r)
    schemas = spec["components"]["schemas"]
    for path, ops in spec["paths"].items():
        for method, op in ops.items():
            content = op.get("requestBody", {}).get("content", {})
            if "application/json" not in content or not re.match(API_PATHS, path):
                continue  # no body, or a multipart upload (tests/server/test_map_files.py)
            ref = content["application/json"]["schema"]
            ref = ref.get("$ref") or next(x["$ref"] for x in ref.get("anyOf", []) if "$ref" in x)
            body = schemas[ref.rsplit("/", 1)[1]]
            assert body.get("examples"), f"{method.upper()} {path}: request body has no example"
            assert "422" in op["responses"], f"{method.upper()} {path}: 422 not documented"
            error = op["responses"]["422"]["content"]["application/json"]["schema"]
            assert error == {"$ref": "#/components/schemas/ErrorResponse"}
