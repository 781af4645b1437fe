"""How big each experiment is: the full reproduction and the quick one CI runs."""

from __future__ import annotations

from dataclasses import asdict, dataclass

FIGURES = ("fig1", "fig2", "fig3", "fig4", "fig5", "fig6", "inhibition", "sta_noise")

# Stable sweep ids: a task's seed is task_seed(seed, SWEEP[name], index...).
SWEEP = {"maps": 1, "fig3": 3, "fig4": 4, "inhibition": 7, "sta_noise": 8, "bootstrap": 9}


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
    fig4_models: tuple[str, ...] = ("state", "readout")
    fig4_maps: int = 30
    fig4_seeds: int = 10
    max_replans: int = 10
    bootstrap: int = 1000
    # beyond the paper: inhibition A and STA circuit noise
    inhibition_values: tuple[float, ...] = (2, 4, 6, 7, 8, 8.5, 9, 10, 11, 12, 14, 16, 17, 18, 20)
    inhibition_maps: int = 24
    sta_bits: tuple[float, ...] = (*_half_bits(-4.0, 0.0), 1.0, 2.0, 4.0, 8.0)
    sta_maps: int = 6
    sta_seeds: int = 4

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
    inhibition_values=(4, 8, 9, 12, 18),
    inhibition_maps=4,
    sta_bits=(-3.0, -1.0, 0.0, 4.0),
    sta_maps=2,
    sta_seeds=2,
)


def get_config(quick: bool) -> Config:
    return QUICK if quick else FULL
