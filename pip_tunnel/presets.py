"""Parameters of seed 003 (Tables 1-6) as values; the whole-model presets grow here."""
from __future__ import annotations

from .materials import Soil, Tunnel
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
#: Rails 1.5 m apart, centred on the floor (DESIGN.md §3)
SEED_TRACK = Track(rail=SEED_RAIL, fastener=SEED_FASTENER, gauge=1.5, centre=0.0)
