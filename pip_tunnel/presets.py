"""Parameters of seed 003 (Tables 1-6) as values; the whole-model presets grow here."""
from __future__ import annotations

from .materials import Soil, Tunnel

#: Seed 003 Table 1, hard soil
HARD_SOIL = Soil(young=550e6, poisson=0.3, density=2000.0, damping_p=0.03, damping_s=0.03)
#: Seed 003 Table 1, soft soil
SOFT_SOIL = Soil(young=15e6, poisson=0.49, density=1600.0, damping_p=0.05, damping_s=0.05)
#: Seed 003 Table 2
SEED_TUNNEL = Tunnel(young=50e9, poisson=0.175, density=3000.0, thickness=0.4, inner_radius=5.65)
