"""The wheel is the product: one import package, the page's files inside it, and a
`neurofield serve` from a wheel install (not editable, outside the checkout) that serves the
page, the arm, fleet and car pages, /docs, the 3-D scene and plans."""

from __future__ import annotations

import json
import os
import re
import socket
import subprocess
import sys
import time
import tomllib
import urllib.request
import venv
import zipfile
from pathlib import Path

import numpy as np
import pytest
from neurofield.core import plan

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
SETUPTOOLS = PYPROJECT["tool"]["setuptools"]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _folder_of(package: str) -> Path:
    """The repository folder a package of the `neurofield` namespace is built from."""
    mapping = SETUPTOOLS.get("package-dir", {})
    parts = package.split(".")
    for cut in range(len(parts), 0, -1):
        head = ".".join(parts[:cut])
        if head in mapping:
            return ROOT / mapping[head] / Path(*parts[cut:])
    return ROOT / Path(*parts)


def test_every_folder_with_an_init_is_a_listed_package():
    listed = set(SETUPTOOLS["packages"])
    assert all(p == "neurofield" or p.startswith("neurofield.") for p in listed), listed
    data_only = set(SETUPTOOLS.get("package-data", {}))  # static/: files, no Python
    for package in listed:
        folder = _folder_of(package)
        assert folder.is_dir(), f"{package}: no folder {folder}"
        if package in data_only and not list(folder.glob("*.py")):
            continue
        assert (folder / "__init__.py").is_file(), f"{package} has no __init__.py"
    found = set()
    for top, name in [("neurofield", "neurofield")] + [
        (folder, f"neurofield.{key.split('.', 1)[1]}")
        for key, folder in SETUPTOOLS["package-dir"].items()
        if key != "neurofield"
    ]:
        for init in (ROOT / top).rglob("__init__.py"):
            rel = init.parent.relative_to(ROOT / top)
            found.add(".".join([name, *rel.parts]))
    assert found - listed == set(), (
        f"folders with __init__.py missing from pyproject: {found - listed}"
    )


def _repo_static_files() -> set[str]:
    return {
        p.relative_to(ROOT / "static").as_posix()
        for p in (ROOT / "static").rglob("*")
        if p.is_file() and "__pycache__" not in p.parts and p.name != "__init__.py"
    }


def _get(url: str, *, data: bytes | None = None) -> tuple[int, bytes, str]:
    headers = {"content-type": "application/json"} if data is not None else {}
    req = urllib.request.Request(url, data=data, headers=headers)
    with urllib.request.urlopen(req, timeout=60) as r:
        return r.status, r.read(), r.headers.get("content-type", "")


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> dict[str, Path]:
    """`python -m build` of the checkout: an sdist and a wheel."""
    out = tmp_path_factory.mktemp("dist")
    subprocess.run(
        [sys.executable, "-m", "build", "--outdir", str(out), str(ROOT)],
        check=True,
        capture_output=True,
        timeout=900,
    )
    wheels = list(out.glob("neurofield-*.whl"))
    sdists = list(out.glob("neurofield-*.tar.gz"))
    assert len(wheels) == 1 and len(sdists) == 1, list(out.iterdir())
    return {"wheel": wheels[0], "sdist": sdists[0]}


@pytest.mark.slow
def test_the_wheel_holds_one_package_and_every_page_file(built):
    with zipfile.ZipFile(built["wheel"]) as z:
        names = z.namelist()
        top = {n.split("/")[0] for n in names}
        assert top == {"neurofield", "neurofield-0.1.0.dist-info"}, top
        tl = [n for n in names if n.endswith("top_level.txt")]
        if tl:
            assert z.read(tl[0]).decode().split() == ["neurofield"]
    shipped = {
        n.removeprefix("neurofield/static/") for n in names if n.startswith("neurofield/static/")
    }
    assert _repo_static_files() <= shipped, _repo_static_files() - shipped
    for module in ("neurofield/core/__init__.py", "neurofield/server/app.py", "neurofield/cli.py"):
        assert module in names


@pytest.mark.slow
def test_a_wheel_install_serves_the_page_the_scene_and_plans(built, tmp_path):
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    py = env_dir / "bin" / "python"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    subprocess.run(
        [str(py), "-m", "pip", "install", "-q", str(built["wheel"])],
        check=True,
        capture_output=True,
        timeout=1200,
        env=env,
        cwd=tmp_path,
    )
    # Only `neurofield` is importable: the old generic names are gone, and the package is
    # the installed copy, not the checkout.
    probe = (
        "import importlib.util, json, neurofield, neurofield.core as nf;"
        "from neurofield.core import plan; from neurofield.core.cspace import PlanarArm;"
        "print(json.dumps({'file': neurofield.__file__,"
        " 'missing': [m for m in ('core', 'server', 'experiments', 'static')"
        " if importlib.util.find_spec(m) is None]}))"
    )
    out = subprocess.run(
        [str(py), "-c", probe], check=True, capture_output=True, text=True, cwd=tmp_path, env=env
    )
    facts = json.loads(out.stdout)
    assert Path(facts["file"]).is_relative_to(env_dir), facts
    assert facts["missing"] == ["core", "server", "experiments", "static"], facts

    port, viser_port = free_port(), free_port()
    data = tmp_path / "data"
    log_path = tmp_path / "serve.log"
    with open(log_path, "wb") as log:
        process = subprocess.Popen(
            [
                str(env_dir / "bin" / "neurofield"),
                "serve",
                "--port",
                str(port),
                "--viser-port",
                str(viser_port),
            ],
            cwd=tmp_path,
            env=dict(env, NEUROFIELD_DATA_DIR=str(data)),
            stdout=log,
            stderr=subprocess.STDOUT,
        )
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 600
        while True:
            assert process.poll() is None, log_path.read_text(errors="replace")
            try:
                if _get(f"{base}/api/health")[0] == 200:
                    break
            except OSError:
                pass
            assert time.monotonic() < deadline, log_path.read_text(errors="replace")
            time.sleep(0.5)

        status, page, kind = _get(f"{base}/")
        assert status == 200 and "text/html" in kind
        status, arm, _ = _get(f"{base}/arm")
        assert status == 200 and b"<html" in arm.lower()
        status, fleet, _ = _get(f"{base}/fleet")
        assert status == 200 and b"/static/js/fleet/main.js" in fleet
        status, car, _ = _get(f"{base}/car")
        assert status == 200 and b"/static/js/car/main.js" in car
        # every file of static/ is served, and the pages' own links point at files that exist
        for rel in sorted(_repo_static_files()):
            status, body, _ = _get(f"{base}/static/{rel}")
            assert status == 200 and body == (ROOT / "static" / rel).read_bytes(), rel
        for html in (page, arm, fleet, car):
            for src in re.findall(rb'(?:src|href)="(/static/[^"]+)"', html):
                assert _get(base + src.decode())[0] == 200, src
        status, docs, _ = _get(f"{base}/docs")
        assert status == 200 and b"swagger" in docs.lower()
        assert _get(f"{base}/docs-assets/swagger-ui-bundle.js")[0] == 200
        status, scene, _ = _get(f"http://127.0.0.1:{viser_port}/")
        assert status == 200 and b"<html" in scene.lower()

        rows = ["....", ".##.", "...."]
        body = json.dumps({"grid": {"rows": rows}, "start": [0, 0], "goal": [2, 3]}).encode()
        status, answer, _ = _get(f"{base}/api/plan", data=body)
        result = json.loads(answer)
        assert status == 200 and result["reached"] is True, result
        assert result["path"][0] == [0, 0] and result["path"][-1] == [2, 3]
        free = np.array([[c != "#" for c in row] for row in rows])
        assert result["cost"] == pytest.approx(plan(free, (0, 0), (2, 3)).cost), result
    finally:
        process.terminate()
        try:
            process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
