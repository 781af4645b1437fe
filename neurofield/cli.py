"""The ``neurofield`` command: one subcommand per job, each in its own module.

Each subcommand module exposes ``configure(parser)`` (arguments only, cheap imports)
and ``run(args) -> int`` (does the work; heavy imports happen here).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from neurofield import __version__

# name -> (module, one-line help)
SUBCOMMANDS = {
    "serve": ("neurofield._serve", "run the web app: UI + REST/websocket API + 3-D scene"),
    "plan": ("neurofield._plan", "plan a path on a map file and print it"),
    "bench": ("neurofield._bench", "benchmark runners (e.g. `bench movingai DIR`)"),
    "reproduce": ("neurofield._reproduce", "regenerate the paper's figures and report"),
    "export-demo": ("neurofield._export_demo", "write the no-install demo (static files)"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="neurofield",
        description="Oscillatory neural fields for globally optimal path planning.",
    )
    parser.add_argument("--version", action="version", version=f"neurofield {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        module = importlib.import_module(module_name)
        p = sub.add_parser(name, help=help_text, description=help_text)
        module.configure(p)
        p.set_defaults(_module=module)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code = int(args._module.run(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, not at exit
        return code
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # e.g. `neurofield plan ... --json | head`: the reader left
        _quiet_stdout()
        return 1
    except (ValueError, FileNotFoundError) as exc:
        print(f"neurofield {args.command}: error: {exc}", file=sys.stderr)
        return 2


def _quiet_stdout() -> None:
    """Point stdout at /dev/null so the interpreter's last flush cannot fail again."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)


if __name__ == "__main__":
    sys.exit(main())
