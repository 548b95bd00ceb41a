"""2.5D Pipe-in-Pipe model of a double-deck tunnel in a full space (seed 003 §2.1).

Conventions (DESIGN.md §2): fields vary as exp(i(ωt − kx)); hysteretic damping with sgn ω; radial
wavenumbers with Re ≥ 0; cylindrical components ordered (r, θ, x); soil tractions t = σ·e_r.
"""
from .materials import Soil, Tunnel
from .track import Fastener, Rail, Track

__all__ = ["Soil", "Tunnel", "Rail", "Fastener", "Track"]
