"""report.md and report.html: each claim of the paper next to what we measured.

A report is a claims table, definitions, and one section per experiment: its figures, its
data files and its notes. Notes are blocks - ``("p", text)``, ``("ul", [text, ...])``,
``("table", header, rows)`` - rendered once as markdown and once as HTML, so the two
files always say the same thing.
"""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

from neurofield.experiments import _claims_noise, _claims_paper
from neurofield.experiments._config import FULL, SIZES, fields_of


def claims(s: dict) -> list[dict]:
    """The paper's claims that this run measured, each with our number and a verdict."""
    from neurofield.experiments import _fig6_field

    return _claims_paper.claims(s) + _fig6_field.claims(s) + _claims_noise.claims(s)


# key, title, figures, data files
SECTIONS = [
    ("fig1", "Fig. 1 - STA activity waves", ["fig1.png"], ["fig1.json"]),
    ("fig2", "Fig. 2 - LTA distribution", ["fig2.png"], ["fig2.csv"]),
    ("fig3", "Fig. 3 - selection noise", ["fig3.png"], ["fig3.csv", "fig3.json"]),
    (
        "fig4",
        "Fig. 4 - LTA noise and dynamic range; early stops and the second trial",
        ["fig4.png", "fig4_trials.png"],
        ["fig4.csv", "fig4_trials.csv"],
    ),
    ("fig5", "Fig. 5 - no direction favoured (chebyshev, relaxation engine)", ["fig5.png"],
     ["fig5.json"]),
    ("fig6", "Fig. 6 - diagonal direction favoured (relaxation engine)", ["fig6.png"],
     ["fig6.json"]),
    ("fig6_field", "Fig. 6 out of the oscillatory field itself (conduction delays, "
     "docs/cost_field.md)", ["fig6_field.png"], ["fig6_field.json"]),
    ("inhibition", "Beyond the paper - LTA error vs inhibition A", ["inhibition.png"],
     ["inhibition.csv"]),
    ("sta_noise", "Beyond the paper - gated STA noise", ["sta_noise.png"], ["sta_noise.csv"]),
    (
        "noise_scaling",
        "Beyond the paper - where the 3 bits come from: LTA noise vs run length",
        ["noise_scaling.png"],
        ["noise_scaling.csv", "noise_scaling_fit.csv"],
    ),
    (
        "analog",
        "Beyond the paper - the analog circuit: threshold, ungated noise, mismatch, registers",
        ["analog.png", "analog_leak10.png", "analog_registers.png", "analog_threshold.png"],
        ["analog.csv"],
    ),
]  # fmt: skip

DEFINITIONS = [
    "**Noise**: dynamic range `bits` means amplitude `v_max = 2**-bits` in LTA units (one "
    "output toggle = 1), the paper's `-log2 |v_m|`. Selection noise is `U[0, v_max]`, fresh "
    "at every controller step. LTA noise: the `state` model adds `U[-v_max, v_max]` to every "
    "free neuron's LTA at every tick of Eq. 5 (so it accumulates over the run), "
    "`state_positive` adds the paper's positive `U[0, v_max]` at every tick, and `readout` "
    "adds `U[-v_max, v_max]` once when the controller reads the LTA. The gated STA noise "
    "(`sta_noise_bits`) is `U[-v_max, v_max]` inside Eq. 4 on neurons that carry a current "
    "(active, next to an active neuron, or the goal) only; the `analog` experiment's noise "
    "is ungated and counted in full-scale bits (see its section).",
    "**Run length** `n`: ticks until the robot's neuron first fires (the paper's stop rule); "
    "per-tick noise is summed over `n` ticks.",
    "**Spurious maximum**: a free, reached, non-goal cell whose noisy LTA is >= every "
    "neighbour's; the robot stops there (an *early stop*).",
    "**Distance still to go**: exact sup-norm distance from the stop to the goal over the "
    "start's distance (1 = it never moved). **Second trial**: the field is run again from "
    "the stop with fresh noise; success = it reaches the goal without a further stop. "
    "**Fresh trial**: a first trial from the start with the second trial's noise seed (the "
    "paired control). **Replan success**: reaches the goal within 10 runs in total.",
    "**Intervals**: 95 % percentile bootstrap resampling maps (each with all its noise "
    "seeds), or Wilson score intervals for the analog success rates. **Inflation**: path "
    "cost over the exact optimal cost (waits are not moves).",
    "**Seeds**: every task's seed is `SeedSequence([seed, sweep, ...])`; the same random "
    "numbers are reused across bits (common random numbers), so curves are smooth in bits, "
    "and the numbers never depend on the number of Dask workers.",
]


def _size_groups(s: dict) -> dict[str, list[str]]:
    """Size name -> the sized experiments of the report run at it (report order)."""
    sizes = s.get("sizes") or {}
    groups: dict[str, list[str]] = {}
    for name in s["figures"]:
        if name in sizes:
            groups.setdefault(sizes[name], []).append(name)
    return groups


def _as_full(s: dict, names: list[str]) -> list[str]:
    """Those of ``names`` whose grid at the size they ran is the full run's grid."""
    full = json.loads(json.dumps(FULL.to_dict()))
    mine = json.loads(json.dumps(s["config"]))
    return [n for n in names if fields_of(n, mine) == fields_of(n, full)]


def _sizes(s: dict) -> str:
    c = s["config"]
    groups = _size_groups(s)
    if len(groups) <= 1:
        parts = [f"`{next(iter(groups), c['name'])}` run, seed {s['seed']}."]
    else:
        per = []
        for size in sorted(groups, key=_size_rank, reverse=True):
            names = groups[size]
            same = _as_full(s, names) if size != "full" else []
            note = f" ({', '.join(same)}: the same grid as the full run)" if same else ""
            per.append(f"**{size}** for {', '.join(names)}{note}")
        parts = [f"Experiments at different sizes, seed {s['seed']}: {'; '.join(per)}."]
    if "fig4" in s:
        parts.append(
            f"Fig. 4: {c['fig4_maps']} maps x {c['fig4_seeds']} noise seeds per (bits, model), "
            f"bits {c['fig4_bits'][0]:g} to {c['fig4_bits'][-1]:g} in half-bit steps."
        )
    if "fig3" in s:
        parts.append(f"Fig. 3: {c['fig3_seeds']} seeds per bits.")
    if "inhibition" in s:
        parts.append(f"Inhibition: {c['inhibition_maps']} maps.")
    if "sta_noise" in s:
        parts.append(f"STA noise: {c['sta_maps']} maps x {c['sta_seeds']} seeds.")
    if "noise_scaling" in s:
        parts.append(
            f"noise_scaling: {c['scaling_maps']} square maps x {c['scaling_seeds']} seeds per "
            f"side and model, sides {', '.join(str(v) for v in c['scaling_sides'])}."
        )
    if "analog" in s:
        parts.append(f"analog: {c['analog_maps']} maps x {c['analog_seeds']} seeds per setting.")
    parts.append(f"Paper-style maps are {_claims_paper.PAPER_MAP}; map 0 uses the run's seed.")
    return " ".join(parts)


def _size_rank(size: str) -> int:
    return list(SIZES).index(size) if size in SIZES else -1


def _command(s: dict) -> str:
    """The command(s) that regenerate the report: one per size, the later ones ``--keep``."""
    groups = _size_groups(s)
    if len(groups) <= 1:
        name = next(iter(groups), s["config"]["name"])
        size = {"quick": " --quick", "full": ""}.get(name, f" --size {name}")
        return f"`neurofield reproduce --out DIR{size} --seed {s['seed']}`"
    base = max(groups, key=lambda k: (len(groups[k]), -_size_rank(k)))
    rest = sorted((k for k in groups if k != base), key=_size_rank)
    commands = [f"`neurofield reproduce --out DIR --size {base} --seed {s['seed']}`"]
    commands += [
        f"`neurofield reproduce --out DIR --size {k} --seed {s['seed']} "
        f"--only {','.join(groups[k])} --keep`"
        for k in rest
    ]
    return ", then ".join(commands)


def _intro(s: dict) -> list:
    return [
        ("p", f"Regenerated by {_command(s)}. {_sizes(s)}"),
        (
            "p",
            "Rows and columns are `(row, col)` with (0, 0) at the top-left. The paper's "
            'goal "(70,10) in the upper right hand corner" suggests its labels are (x, y); '
            "we keep the project's (row, col) labels, so the goal is drawn lower left. Every "
            "number below comes from the CSV/JSON files next to this report.",
        ),
    ]


def _blocks(s: dict) -> list:
    """The whole report as (level-2 title or None, blocks) sections."""
    table = (
        "table",
        ["figure", "paper", "measured", "rests on", "verdict"],
        [[c["figure"], c["paper"], c["measured"], c["basis"], c["verdict"]] for c in s["claims"]],
    )
    out = [(None, _intro(s)), ("Claims and measurements", [table])]
    out.append(("Definitions", [("ul", DEFINITIONS)]))
    notes = _claims_noise.notes(s)
    for key, title, figures, data in SECTIONS:
        if key not in s["figures"]:
            continue
        blocks = [("img", name, title) for name in figures if name in s.get("_files", figures)]
        blocks += notes.get(key, [])
        blocks.append(("p", "Data: " + ", ".join(f"[{d}]({d})" for d in data)))
        out.append((title, blocks))
    return out


# ---------------------------------------------------------------- rendering


def _md_cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _markdown(sections) -> str:
    md = ["# neurofield - reproduction of Lemmon (NIPS 1991)"]
    for title, blocks in sections:
        if title:
            md += ["", f"## {title}"]
        for block in blocks:
            md.append("")
            kind = block[0]
            if kind == "p":
                md.append(block[1])
            elif kind == "ul":
                md += [f"- {item}" for item in block[1]]
            elif kind == "img":
                md.append(f"![{block[2]}]({block[1]})")
            elif kind == "table":
                md.append("| " + " | ".join(block[1]) + " |")
                md.append("|" + "---|" * len(block[1]))
                md += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in block[2]]
    return "\n".join(md) + "\n"


def _inline(text) -> str:
    """HTML of the little markdown the report uses: **bold**, `code`, [links](href)."""
    out = html.escape(str(text))
    out = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", out)
    out = re.sub(r"`(.+?)`", r"<code>\1</code>", out)
    return re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", r'<a href="\2">\1</a>', out)


def _html(sections) -> str:
    body = ["<h1>neurofield - reproduction of Lemmon (NIPS 1991)</h1>"]
    for title, blocks in sections:
        if title:
            body.append(f"<h2>{html.escape(title)}</h2>")
        for block in blocks:
            kind = block[0]
            if kind == "p":
                body.append(f"<p>{_inline(block[1])}</p>")
            elif kind == "ul":
                body.append("<ul>" + "".join(f"<li>{_inline(i)}</li>" for i in block[1]) + "</ul>")
            elif kind == "img":
                body.append(f'<img src="{block[1]}" alt="{html.escape(block[2])}">')
            elif kind == "table":
                head = "".join(f"<th>{_inline(h)}</th>" for h in block[1])
                rows = "".join(
                    "<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in row) + "</tr>"
                    for row in block[2]
                )
                body.append(f"<table><tr>{head}</tr>{rows}</table>")
    return (
        '<!doctype html><html lang="en"><head><meta charset="utf-8">'
        "<title>neurofield reproduction</title><style>"
        "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}"
        "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;"
        "padding:4px 8px;vertical-align:top}img{max-width:100%}</style></head><body>"
        + "\n".join(body)
        + "</body></html>\n"
    )


def write(out: Path, s: dict) -> None:
    """Write report.md and report.html for the summary ``s`` into ``out``."""
    out = Path(out)
    s = {**s, "_files": {p.name for p in out.iterdir() if p.is_file()}}
    sections = _blocks(s)
    (out / "report.md").write_text(_markdown(sections))
    (out / "report.html").write_text(_html(sections))


def rebuild(out: Path) -> dict:
    """Rewrite the claims and the report of a finished run from its results.json."""
    out = Path(out)
    summary = json.loads((out / "results.json").read_text())
    summary["claims"] = claims(summary)
    write(out, summary)
    (out / "results.json").write_text(json.dumps(summary, indent=1, sort_keys=True) + "\n")
    return summary
