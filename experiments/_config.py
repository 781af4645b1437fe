"""How big each experiment is: the full reproduction and the quick one CI runs."""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

# Every experiment `neurofield reproduce --only` and `POST /api/experiments` accept, in
# report order (the one list: the CLI and the server read it from here).
FIGURES = (
    "fig1",
    "fig2",
    "fig3",
    "fig4",
    "fig5",
    "fig6",
    "fig6_field",
    "inhibition",
    "sta_noise",
    "noise_scaling",
    "analog",
)

# Stable sweep ids: a task's seed is task_seed(seed, SWEEP[name], index...).
SWEEP = {
    "maps": 1,
    "fig3": 3,
    "fig4": 4,
    "inhibition": 7,
    "sta_noise": 8,
    "bootstrap": 9,
    "noise_scaling": 10,
    "analog": 11,
    "fig4_trials": 12,
}


def _half_bits(lo: float, hi: float) -> tuple[float, ...]:
    n = round((hi - lo) * 2) + 1
    return tuple(lo + 0.5 * i for i in range(n))


@dataclass(frozen=True)
class Config:
    """Sizes of every sweep (counts of maps, seeds, and the parameter grids)."""

    name: str
    # fig 3: selection noise on the paper map
    fig3_bits: tuple[float, ...]
    fig3_seeds: int
    fig3_show_bits: tuple[float, ...] = (0.0, -1.0, -2.0)
    fig3_max_steps_factor: int = 30  # step limit = factor x optimal length
    # fig 4: LTA noise, dynamic range 0-8 bits in half-bit steps
    fig4_bits: tuple[float, ...] = _half_bits(0.0, 8.0)
    fig4_models: tuple[str, ...] = ("state", "state_positive", "readout")
    fig4_maps: int = 30
    fig4_seeds: int = 10
    max_replans: int = 10
    bootstrap: int = 1000
    # beyond the paper: inhibition A and STA circuit noise
    inhibition_values: tuple[float, ...] = (
        2, 4, 6, 7, 8, 8.5, 9, 9.5, 9.75, 10, 10.5, 11, 12, 14, 16, 17, 18, 20
    )  # fmt: skip
    inhibition_maps: int = 24
    sta_bits: tuple[float, ...] = (*_half_bits(-4.0, 0.0), 1.0, 2.0, 4.0, 8.0)
    sta_maps: int = 6
    sta_seeds: int = 4
    # noise_scaling: square maps of these sides (runs of about side ticks), maps x seeds
    scaling_sides: tuple[int, ...] = (10, 14, 20, 28, 40, 57, 80, 113, 160, 200)
    scaling_maps: int = 100
    scaling_seeds: int = 10
    # analog: the physical circuit (core.analog) on paper maps; bits are full-scale bits
    analog_inhibition: tuple[float, ...] = (10.0, 12.0, 14.0, 18.0)
    analog_register_bits: tuple[int | None, ...] = (6, 7, 8, None)
    analog_spread: tuple[float, ...] = (0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3)
    analog_noise_bits: tuple[float | None, ...] = (5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 12.0, None)
    analog_leak: tuple[float, ...] = (0.0, 0.1)
    analog_maps: int = 12
    analog_seeds: int = 2
    analog_single_bits: tuple[int, ...] = (3, 4, 5, 6, 7, 8)  # one register finite at a time
    analog_threshold: float = 0.5
    # theta sweep: the other thresholds, at these A with 8-bit registers (both leaks)
    analog_thresholds: tuple[float, ...] = (0.1, 0.25, 0.75, 0.9)
    analog_threshold_inhibition: tuple[float, ...] = (12.0, 18.0)
    analog_threshold_bits: tuple[int | None, ...] = (8,)

    def to_dict(self) -> dict:
        return asdict(self)


FULL = Config(name="full", fig3_bits=_half_bits(-3.0, 4.0), fig3_seeds=20)

QUICK = Config(
    name="quick",
    fig3_bits=_half_bits(-2.0, 2.0),
    fig3_seeds=6,
    fig4_maps=4,
    fig4_seeds=3,
    bootstrap=200,
    inhibition_values=(4, 8, 9, 10, 11, 12, 18),
    inhibition_maps=4,
    sta_bits=(-3.0, -1.0, 0.0, 4.0),
    sta_maps=2,
    sta_seeds=2,
    scaling_sides=(10, 20, 50, 100, 200),
    scaling_maps=4,
    scaling_seeds=3,
    analog_inhibition=(10.0, 18.0),
    analog_register_bits=(7, None),
    analog_spread=(0.0, 0.1, 0.3),
    analog_noise_bits=(6.0, 9.0, None),
    analog_leak=(0.0,),
    analog_maps=2,
    analog_seeds=1,
    analog_single_bits=(4, 6, 7),
    analog_thresholds=(0.25,),
    analog_threshold_inhibition=(18.0,),
    analog_threshold_bits=(7,),
)


# Between the two, what a shared 2-core machine finishes in about half an hour (the full
# run takes hours there): every parameter range of the full run where it matters (all run
# lengths, all register bits, both leaks), fewer maps and seeds, a coarser analog grid.
MEDIUM = replace(
    FULL,
    name="medium",
    fig4_maps=6,
    fig4_seeds=5,
    inhibition_maps=8,
    scaling_maps=20,
    scaling_seeds=5,
    analog_inhibition=(10.0, 12.0, 18.0),
    analog_spread=(0.0, 0.05, 0.1, 0.2, 0.3),
    analog_noise_bits=(6.0, 7.0, 8.0, 9.0, 10.0, None),
    analog_maps=6,
    analog_seeds=1,
)

SIZES = {"quick": QUICK, "medium": MEDIUM, "full": FULL}

# The Config fields each experiment reads (fig1, fig2, fig5, fig6, fig6_field read none):
# a finished experiment is valid for another Config that agrees on these.
FIELDS = {
    "fig3": ("fig3_", "bootstrap"),
    "fig4": ("fig4_", "max_replans", "bootstrap"),
    "inhibition": ("inhibition_", "bootstrap"),
    "sta_noise": ("sta_", "bootstrap"),
    "noise_scaling": ("scaling_", "bootstrap"),
    "analog": ("analog_", "bootstrap"),
}


def fields_of(experiment: str, config: dict) -> dict:
    """The part of ``config`` (``Config.to_dict()``) that ``experiment``'s numbers depend on.

    >>> fields_of("fig4", MEDIUM.to_dict()) == fields_of("fig4", FULL.to_dict())
    False
    >>> fields_of("fig3", MEDIUM.to_dict()) == fields_of("fig3", FULL.to_dict())
    True
    >>> fields_of("fig5", QUICK.to_dict())
    {}
    """
    prefixes = FIELDS.get(experiment, ())
    return {k: v for k, v in config.items() if k.startswith(prefixes)} if prefixes else {}


def shared_fields(config: dict) -> set[str]:
    """The fields of ``config`` that more than one experiment reads (e.g. ``bootstrap``).

    >>> sorted(shared_fields(FULL.to_dict()))
    ['bootstrap']
    """
    seen: dict[str, int] = {}
    for name in FIELDS:
        for key in fields_of(name, config):
            seen[key] = seen.get(key, 0) + 1
    return {k for k, n in seen.items() if n > 1}


def get_config(quick: bool = False, size: str | None = None) -> Config:
    """The sweep sizes: ``size`` (quick, medium, full) or, without it, quick or full."""
    if size is None:
        return QUICK if quick else FULL
    if size not in SIZES:
        raise ValueError(f"size must be one of {list(SIZES)}, got {size!r}")
    if quick and size != "quick":
        raise ValueError(f"size: quick=True conflicts with size={size!r}")
    return SIZES[size]
