"""`neurofield export-demo DIR`: write the no-install demo, a folder of static files.

The demo (``static/demo/``) computes the field (Eq. 4-5) in the browser with plain ES
modules; nothing runs on a server.  Browsers refuse to load module *files* from
``file://`` (Chromium: "blocked by CORS policy"), so the ``index.html`` written here carries
every module inline, as a ``data:`` URL in its import map; the page then opens with a
double click, and from any static host.  The modules are written beside it too, as they
are: they are the sources, and a page served over HTTP can use them through the import map
of ``static/demo/index.html``.
"""

from __future__ import annotations

import argparse
import base64
import importlib.util
import json
import re
import sys
from pathlib import Path

# the import map of static/demo/index.html, replaced by one with the modules inline
IMPORT_MAP = re.compile(r'<script type="importmap">\s*(\{.*?\})\s*</script>', re.DOTALL)
PREFIX = "neurofield-demo/"


def demo_sources() -> Path:
    """The demo's folder in the installed package (``neurofield/static/demo``, or
    ``static/demo`` of a checkout): the folder beside ``neurofield.core``'s, as the server
    finds ``static/``."""
    core = Path(importlib.util.find_spec("neurofield.core").origin).resolve().parent
    return core.parent / "static" / "demo"


def inline_import_map(html: str, modules: dict[str, bytes]) -> str:
    """``html`` with its import map replaced by one mapping each ``neurofield-demo/NAME``
    to a ``data:`` URL of the module ``NAME``."""
    found = IMPORT_MAP.search(html)
    if found is None or json.loads(found.group(1)) != {"imports": {PREFIX: "./"}}:
        raise ValueError(f"the demo's index.html has no import map {{{PREFIX!r}: './'}}")
    imports = {
        PREFIX + name: "data:text/javascript;base64," + base64.b64encode(body).decode("ascii")
        for name, body in sorted(modules.items())
    }
    block = '<script type="importmap">\n' + json.dumps({"imports": imports}) + "\n  </script>"
    return html[: found.start()] + block + html[found.end() :]


def export_demo(directory, *, force: bool = False) -> list[Path]:
    """Write the demo into ``directory`` (created if missing); returns the files written.

    A ``directory`` that holds anything is refused (``ValueError``) unless ``force``, which
    overwrites the demo's own files and leaves everything else there alone.
    """
    out = Path(directory)
    if out.exists() and not out.is_dir():
        raise ValueError(f"DIR: {out} exists and is not a directory")
    if out.is_dir() and any(out.iterdir()) and not force:
        raise ValueError(f"DIR: {out} is not empty (--force overwrites the demo's files in it)")
    src = demo_sources()
    files = sorted(p for p in src.iterdir() if p.is_file() and p.suffix in {".html", ".js", ".css"})
    modules = {p.name: p.read_bytes() for p in files if p.suffix == ".js"}
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for p in files:
        target = out / p.name
        if p.name == "index.html":
            html = inline_import_map(p.read_text(encoding="utf-8"), modules)
            target.write_text(html, encoding="utf-8")
        else:
            target.write_bytes(p.read_bytes())
        written.append(target)
    return written


def configure(parser: argparse.ArgumentParser) -> None:
    parser.description = (
        "Write the demo that needs no install: a folder of static files (index.html, the "
        "field's plain ES modules, a stylesheet) in which the browser computes the field. "
        "Open DIR/index.html from the file system or put the folder on any static host."
    )
    parser.add_argument("dir", metavar="DIR", help="folder to write (created if missing)")
    parser.add_argument(
        "--force", action="store_true", help="write into a folder that is not empty"
    )


def run(args: argparse.Namespace) -> int:
    written = export_demo(args.dir, force=args.force)
    index = Path(args.dir).resolve() / "index.html"
    print(f"wrote {len(written)} files to {args.dir}; open {index.as_uri()} in a browser")
    sys.stdout.flush()
    return 0
