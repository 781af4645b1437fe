"""Figures of the noise study: the run-length law and the analog circuit's phase diagram."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from neurofield.experiments._figures import MODEL_COLOURS, MODELS, _col, _save, new_figure, styled
from neurofield.experiments._scaling_rows import PAPER_BITS, PAPER_TICKS


def _bits_label(bits) -> str:
    return "exact" if bits is None else f"{bits:g}"


@styled
def noise_scaling_figure(rows, fits, path: Path) -> None:
    """bits_free vs run length (log2 axis) with the fitted law, the 99th percentile run's bits
    with their bootstrap intervals, and P(free at 3 bits)."""
    fig = new_figure(figsize=(13, 5.2))
    a, b = fig.subplots(1, 2)
    for model in MODELS:
        rs = sorted((r for r in rows if r["model"] == model), key=lambda r: r["ticks"])
        if not rs:
            continue
        colour = MODEL_COLOURS[model]
        x = np.log2(_col(rs, "ticks"))
        y = _col(rs, "bits_free")
        fit = next(f for f in fits if f["model"] == model and f["statistic"] == "bits_free")
        a.plot(x, y, "o", color=colour)
        q = _col(rs, "bits_p99")
        err = np.vstack([q - _col(rs, "bits_p99_lo"), _col(rs, "bits_p99_hi") - q])
        a.errorbar(x, q, yerr=np.clip(err, 0, None), fmt="x", color=colour, capsize=3, alpha=0.8)
        xs = np.linspace(x.min(), x.max(), 20)
        a.plot(
            xs,
            fit["intercept"] + fit["slope"] * xs,
            color=colour,
            label=f"{model}: {fit['intercept']:.2f} + {fit['slope']:.2f} log2 n",
        )
        a.plot(x, _col(rs, "bits_median"), marker=".", linestyle=":", color=colour, alpha=0.7)
        b.plot(
            _col(rs, "ticks"), _col(rs, "free_rate_3bits"), marker="o", color=colour, label=model
        )
    a.plot([], [], "x", color="gray", label="x: 99th percentile run (95 % CI)")
    a.plot([], [], marker=".", linestyle=":", color="gray", label="dotted: median run's b*")
    a.axhline(PAPER_BITS, color="gray", linestyle="--", linewidth=1.0)
    a.axvline(math.log2(PAPER_TICKS), color="gray", linestyle=":", linewidth=1.0)
    a.text(math.log2(PAPER_TICKS) + 0.05, 0.2, f"paper demo\nrun, {PAPER_TICKS} ticks", fontsize=9)
    a.set_xlabel("log2 run length n (ticks until the robot's neuron fires)")
    a.set_ylabel("bits_free: no spurious maximum in any run above it")
    a.set_title("noise_scaling - LTA noise needed vs run length")
    a.legend(loc="upper left", fontsize=9)
    b.set_xscale("log", base=2)
    b.set_ylim(-0.03, 1.03)
    b.set_xlabel("run length n [ticks]")
    b.set_ylabel(f"runs free of spurious maxima at {PAPER_BITS:g} bits")
    b.set_title(f"is {PAPER_BITS:g} bits enough? (fraction of runs)")
    b.legend(fontsize=9)
    fig.tight_layout()
    _save(fig, path)


def _success_panel(ax, grid, spreads, noises):
    """A success-rate heat map (rows: noise bits, columns: spreads), values written in."""
    image = ax.imshow(grid, cmap="RdYlGn", vmin=0, vmax=1, origin="lower", aspect="auto")
    for (yi, xi), v in np.ndenumerate(grid):
        ax.text(xi, yi, f"{v:.2f}".lstrip("0") if v < 1 else "1", ha="center", va="center",
                fontsize=7)  # fmt: skip
    ax.set_xticks(range(len(spreads)), [f"{s:g}" for s in spreads], fontsize=8)
    ax.set_yticks(range(len(noises)), [_bits_label(n) for n in noises], fontsize=8)
    return image


@styled
def analog_threshold_figure(rows, cfg: dict, path: Path) -> None:
    """The theta sweep: one phase diagram per (A, leak, register bits) and threshold."""
    thetas = sorted({cfg["analog_threshold"], *cfg["analog_thresholds"]})
    settings = [
        (a, leak, bits)
        for a in cfg["analog_threshold_inhibition"]
        for leak in cfg["analog_leak"]
        for bits in cfg["analog_threshold_bits"]
    ]
    rs = [r for r in rows if r["register"] == "both"]
    index = {
        (r["threshold"], r["inhibition"], r["leak"], r["sta_bits"], r["spread"], r["noise_bits"]): r
        for r in rs
    }
    spreads = list(cfg["analog_spread"])
    noises = sorted(cfg["analog_noise_bits"], key=lambda b: math.inf if b is None else b)
    fig = new_figure(figsize=(3.2 * len(thetas) + 2.0, 2.9 * len(settings) + 0.9))
    axes = np.atleast_2d(fig.subplots(len(settings), len(thetas), squeeze=False))
    image = None
    for i, (a, leak, bits) in enumerate(settings):
        for j, theta in enumerate(thetas):
            ax = axes[i, j]
            grid = np.array(
                [
                    [index[(theta, a, leak, bits, s, n)]["success_rate"] for s in spreads]
                    for n in noises
                ]
            )
            image = _success_panel(ax, grid, spreads, noises)
            ax.set_title(
                f"theta {theta:g}: A = {a:g}, leak {leak:g}, reg {_bits_label(bits)}", fontsize=9
            )
            if i == len(settings) - 1:
                ax.set_xlabel("mismatch spread (relative sd)")
            if j == 0:
                ax.set_ylabel("noise [full-scale bits]")
    fig.suptitle(
        "analog circuit, threshold sweep: robot reaches the goal (rate) on the paper's maps",
        fontsize=12,
    )
    fig.tight_layout(rect=(0, 0, 0.9, 0.97))
    cax = fig.add_axes((0.915, 0.15, 0.015, 0.7))
    fig.colorbar(image, cax=cax, label="success rate (robot reaches the goal)")
    _save(fig, path)


@styled
def analog_phase_diagram(rows, leak: float, threshold: float, path: Path) -> None:
    """Success rate over (mismatch spread, noise bits), one panel per (A, register bits)."""
    rs = [
        r
        for r in rows
        if r["register"] == "both" and r["leak"] == leak and r["threshold"] == threshold
    ]
    a_values = sorted({r["inhibition"] for r in rs})
    bit_values = sorted({r["sta_bits"] for r in rs}, key=lambda b: math.inf if b is None else b)
    spreads = sorted({r["spread"] for r in rs})
    noises = sorted({r["noise_bits"] for r in rs}, key=lambda b: math.inf if b is None else b)
    fig = new_figure(figsize=(3.4 * len(bit_values) + 2.0, 3.1 * len(a_values) + 0.9))
    axes = np.atleast_2d(fig.subplots(len(a_values), len(bit_values), squeeze=False))
    index = {(r["inhibition"], r["sta_bits"], r["spread"], r["noise_bits"]): r for r in rs}
    image = None
    for i, a in enumerate(a_values):
        for j, bits in enumerate(bit_values):
            ax = axes[i, j]
            grid = np.array(
                [[index[(a, bits, s, n)]["success_rate"] for s in spreads] for n in noises]
            )
            image = _success_panel(ax, grid, spreads, noises)
            ax.set_title(
                f"A = {a:g} ({a / 10 - 1:+.0%} over 8 + 2y), registers {_bits_label(bits)}",
                fontsize=9,
            )
            if i == len(a_values) - 1:
                ax.set_xlabel("mismatch spread (relative sd)")
            if j == 0:
                ax.set_ylabel("noise [full-scale bits]")
    fig.suptitle(
        f"analog circuit on the paper's maps: robot reaches the goal (rate), leak {leak:g}, "
        f"threshold {threshold:g}",
        fontsize=12,
    )
    fig.tight_layout(rect=(0, 0, 0.9, 0.97))
    cax = fig.add_axes((0.915, 0.15, 0.015, 0.7))  # inside the canvas, ticks and label too
    fig.colorbar(image, cax=cax, label="success rate (robot reaches the goal)")
    _save(fig, path)


@styled
def analog_registers_figure(rows, path: Path) -> None:
    """Success and LTA correctness with one finite register, the circuit otherwise ideal."""
    fig = new_figure(figsize=(7.5, 4.8))
    ax = fig.subplots()
    for register, colour in (("sta", "#1f77b4"), ("lta", "#d62728")):
        rs = sorted(
            (r for r in rows if r["register"] == register), key=lambda r: r[f"{register}_bits"]
        )
        if not rs:
            continue
        bits = [r[f"{register}_bits"] for r in rs]
        ax.plot(
            bits,
            _col(rs, "success_rate"),
            marker="o",
            color=colour,
            label=f"{register.upper()} register: robot reaches the goal",
        )
        ax.plot(
            bits,
            _col(rs, "lta_right_rate"),
            marker="s",
            linestyle="--",
            color=colour,
            label=f"{register.upper()} register: LTA points home everywhere",
        )
    ax.set_xlabel("register resolution [bits over full scale]")
    ax.set_ylabel("rate over maps")
    ax.set_ylim(-0.03, 1.03)
    ax.set_title("one finite register (A = 18, no mismatch, no noise)")
    ax.legend(fontsize=9)
    fig.tight_layout()
    _save(fig, path)
