"""pip_tunnel: the 2.5D Pipe-in-Pipe model of a double-deck tunnel in a full space (seed 003 §2.1).

Conventions (docs/design.md §2): fields vary as exp(i(ωt − kx)); hysteretic damping with sgn ω; radial
wavenumbers with Re ≥ 0; cylindrical components ordered (r, θ, x) with θ from the horizontal; soil tractions
t = σ·e_r; vertical rail/floor displacements and loads positive downward.

Layers, bottom up: materials and geometry (:class:`Soil`, :class:`Tunnel`, :class:`Floor`, :class:`Rail`,
:class:`Fastener`, :class:`Track`) → full-space Green's function (:func:`fullspace_greens`) → soil cavity
(:func:`cavity_compliance`) and Flügge shell (:func:`shell_stiffness`) → :class:`PipTunnel` → floor strip and
junction → :class:`DoubleDeckTunnel` → moving-frame evaluation (:func:`moving_frame_greens`).
"""
from . import presets
from .cavity import cavity_compliance, cavity_field, cavity_stiffness, solid_cylinder_field, solid_cylinder_stiffness
from .double_deck import DoubleDeckTunnel
from .floor import Floor, floor_strip
from .flux import cylinder_energy, cylinder_energy_density, cylinder_power
from .fullspace import fullspace_cylindrical, fullspace_greens
from .greens import GreensResult
from .junction import junction_angles, junction_compliance
from .materials import Soil, Tunnel
from .moving_frame import MovingFrameGrid
from .moving_greens import MovingFrameGreens, moving_frame_greens
from .pip import N_MODES_MAX, N_MODES_SHELL, PipTunnel
from ._point_load import point_load_frequency
from .shell import shell_stiffness
from .track import Fastener, Rail, Track, kelvin_receptance

__all__ = [
    "presets", "Soil", "Tunnel", "Floor", "Rail", "Fastener", "Track", "kelvin_receptance",
    "fullspace_greens", "fullspace_cylindrical",
    "cavity_compliance", "cavity_stiffness", "cavity_field", "solid_cylinder_stiffness", "solid_cylinder_field",
    "shell_stiffness", "PipTunnel", "N_MODES_MAX", "N_MODES_SHELL", "point_load_frequency",
    "floor_strip", "junction_angles", "junction_compliance", "DoubleDeckTunnel", "GreensResult",
    "MovingFrameGrid", "MovingFrameGreens", "moving_frame_greens",
    "cylinder_power", "cylinder_energy_density", "cylinder_energy",
]
