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
    content_type_conformance,
    response_schema_conformance,
    status_code_conformance,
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


@schema.parametrize()
@settings(max_examples=12, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
def test_every_operation_answers_within_its_schema_and_never_5xx(case):
    case.call_and_validate(
        base_url=_server_url(),
        timeout=60,  # a busy CI machine is slow, not broken
        checks=[
            not_a_server_error,
            status_code_conformance,
            content_type_conformance,
            response_schema_conformance,
        ],
    )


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
