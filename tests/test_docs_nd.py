"""docs/nd.md ("3-D worlds and tori"): its REST bodies and CLI commands do what it says (the
CLI verbatim on the maps in examples/, the REST bodies on a real server; its Python lines
run in tests/test_docs_examples.py)."""

from __future__ import annotations

import base64
import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import httpx
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SECTION = (ROOT / "docs" / "nd.md").read_text()


def test_the_rest_bodies_answer_what_the_readme_shows(live_server):
    bodies = [json.loads(b) for b in re.findall(r"-d '(\{.*?\})'", SECTION)]
    plan_a, plan_b, session = bodies
    with httpx.Client(base_url=live_server.url, timeout=60) as http:
        a = http.post("/api/plan", json=plan_a).json()
        assert a["reached"] and a["path"] == [[0, 0, 0], [1, 1, 1], [2, 2, 2]] and a["cost"] == 2.0
        b = http.post("/api/plan", json=plan_b).json()
        assert b["path"] == [[0, 0], [0, 3]] and b["cost"] == 1.0
        s = http.post("/api/sessions", json=session)
        assert s.status_code == 201 and s.json()["shape"] == [12, 32, 40]
        assert http.delete(f"/api/sessions/{s.json()['id']}").status_code == 204
        r = http.get("/api/maps/building-3d/export", params={"format": "3dmap"})
        assert r.text.startswith("voxel 12 32 40\n")
    free = np.frombuffer(base64.b64decode(plan_a["grid"]["packed"]), np.uint8)
    assert np.unpackbits(free, count=27, bitorder="little").all()  # "////Bw==" is the cube


def test_the_cli_commands_run_verbatim_and_give_the_readme_figures():
    block = SECTION.split("<!-- commands:nd -->")[1]
    block = re.search(r"```console\n(.*?)```", block, re.DOTALL).group(1)
    commands = [shlex.split(line.removeprefix("$ ")) for line in block.splitlines()]
    outs = []
    for argv in commands:
        assert argv[0] == ".venv/bin/neurofield"
        proc = subprocess.run(
            [sys.executable, "-m", "neurofield.cli", *argv[1:]],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert proc.returncode == 0, proc.stderr
        outs.append(proc.stdout)
    assert "(3dmap, 12 x 24 x 30)" in outs[0] and "cost: 71" in outs[0].splitlines()
    assert "periodic axes: 0 1" in outs[1] and "cost: 5" in outs[1].splitlines()
    answer = json.loads(outs[2])
    assert answer["periodic"] == [False, True] and answer["cost"] == 38.0
    assert "71 moves" in SECTION and "5 moves" in SECTION and "38 with only" in SECTION
