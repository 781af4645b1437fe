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
    response_headers_conformance,
    response_schema_conformance,
    status_code_conformance,
    unsupported_method,
)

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


# No 5xx; every status, content type, header and body as the document says; a method the
# path does not take is a 405 whose Allow names exactly the documented ones. (Not
# "positive data accepted": a cost layer of another shape than the grid, a start outside
# it, ... are valid by the schema's types and still a 422 naming the field.)
CHECKS = [
    not_a_server_error,
    status_code_conformance,
    content_type_conformance,
    response_headers_conformance,
    response_schema_conformance,
    unsupported_method,
    allow_header_conformance,
]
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
        def get_call_kwargs(self, case):
            return {"timeout": 60}

        def validate_response(self, response, case, additional_checks=None, **kwargs):
            calls.append((case.method, case.operation.path, response.status_code))
            case.validate_response(response, checks=CHECKS, transport_kwargs=kwargs)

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
