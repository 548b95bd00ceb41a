"""Parameters of seed 003 (Tables 1-6) as values; the whole-model presets grow here."""
from __future__ import annotations

from .materials import Soil, Tunnel
from .floor import Floor
from .track import Fastener, Rail, Track

#: Seed 003 Table 1, hard soil
HARD_SOIL = Soil(young=550e6, poisson=0.3, density=2000.0, damping_p=0.03, damping_s=0.03)
#: Seed 003 Table 1, soft soil
SOFT_SOIL = Soil(young=15e6, poisson=0.49, density=1600.0, damping_p=0.05, damping_s=0.05)
#: Seed 003 Table 2
SEED_TUNNEL = Tunnel(young=50e9, poisson=0.175, density=3000.0, thickness=0.4, inner_radius=5.65)

#: Seed 003 Table 4
SEED_RAIL = Rail(young=207e9, density=7850.0, area=6.93e-3, inertia=23.5e-6)
#: Seed 003 Table 5
SEED_FASTENER = Fastener(stiffness=20e6, damping=10e3)
#: Rails 1.5 m apart, centred on the floor (docs/design.md §3)
SEED_TRACK = Track(rail=SEED_RAIL, fastener=SEED_FASTENER, gauge=1.5, centre=0.0)

#: Seed 003 Table 3 (the floor spans between its junction lines on the shell mid-surface, docs/design.md §3)
SEED_FLOOR = Floor(young=30e9, poisson=0.175, density=3000.0, thickness=0.5, width=10.9)

#: The four cases of seed 003 §5.4: soil and train speed [m/s]
SEED_CASES = {"H20": ("hard", 20.0), "H25": ("hard", 25.0), "S20": ("soft", 20.0), "S25": ("soft", 25.0)}


def seed_case(name: str):
    """The double-deck model of a seed-003 case ("H20", "H25", "S20", "S25").

    Returns a :class:`pip_tunnel.DoubleDeckTunnel` whose parts are its attributes ``soil``, ``tunnel``,
    ``floor``, ``track`` (``track.rail``, ``track.fastener``), so a variant is one ``dataclasses.replace`` away.
    The train speed of the case is :func:`seed_case_speed`.
    """
    from .double_deck import DoubleDeckTunnel

    if name not in SEED_CASES:
        raise ValueError(f"seed_case name must be one of {tuple(SEED_CASES)}, got {name!r}")
    soil = HARD_SOIL if SEED_CASES[name][0] == "hard" else SOFT_SOIL
    return DoubleDeckTunnel(soil=soil, tunnel=SEED_TUNNEL, floor=SEED_FLOOR, track=SEED_TRACK)


def seed_case_speed(name: str) -> float:
    """Train speed of a seed-003 case [m/s]."""
    if name not in SEED_CASES:
        raise ValueError(f"seed_case_speed name must be one of {tuple(SEED_CASES)}, got {name!r}")
    return SEED_CASES[name][1]
