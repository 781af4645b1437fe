"""The documentation site builds offline in strict mode and reads without the network.

``mkdocs build --strict`` (mkdocs.yml) fails on any warning: a broken link, a missing
anchor, a page left out of the nav, an API name mkdocstrings cannot resolve. The built
pages load nothing from another host (no web fonts, no CDN scripts), so ``site/`` opens
from the file system.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from neurofield import core

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> tuple[Path, str]:
    out = tmp_path_factory.mktemp("site")
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return out, proc.stdout + proc.stderr


def test_the_site_builds_in_strict_mode_without_a_warning(site):
    out, log = site
    assert not [line for line in log.splitlines() if "WARNING" in line], log
    for page in ("index", "design", "python", "rest", "benchmarks", "report", "reference/core"):
        assert (out / f"{page}.html").is_file(), page  # offline: no directory URLs


def test_no_page_loads_anything_from_another_host(site):
    out, _ = site
    remote = re.compile(r"""<(?:script|link|img|iframe)\b[^>]*\b(?:src|href)=["'](?:https?:)?//""")
    pages = sorted(out.rglob("*.html"))
    assert len(pages) >= 20
    for page in pages:
        html = page.read_text()
        assert not remote.search(html), page.relative_to(out)
        assert "fonts.googleapis" not in html and "unpkg.com" not in html, page
    assert (out / "search" / "search_index.js").is_file()  # search without a server


def test_the_api_reference_documents_every_public_name_of_core(site):
    out, _ = site
    html = (out / "reference" / "core.html").read_text()
    for name in core.__all__:
        assert f'id="neurofield.core.{name}"' in html, name
    cspace = (out / "reference" / "cspace.html").read_text()
    assert 'id="neurofield.core.cspace.PlanarArm"' in cspace
    mapf = (out / "reference" / "mapf.html").read_text()
    for name in ("solve", "validate", "distance_fields", "read_instance", "MapfResult"):
        assert f'id="neurofield.core.mapf.{name}"' in mapf, name
    server = (out / "reference" / "server.html").read_text()
    assert 'id="neurofield.server.app.create_app"' in server
    # the docstrings themselves, not only the names
    assert "Plan a path from" in html and "climbing a neural field" in html


def test_every_page_of_docs_is_in_the_nav():
    nav = (ROOT / "mkdocs.yml").read_text()
    pages = [p.relative_to(ROOT / "docs").as_posix() for p in (ROOT / "docs").rglob("*.md")]
    assert len(pages) >= 15
    for page in pages:
        assert page in nav, page
