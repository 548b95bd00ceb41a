"""dva_coupling: absorber rows on a host excited by a moving train, the energy radiated upwards, insertion loss.

Seed 003 §3-§4 (Noori et al.), with the corrections of docs/theory.md §10 items 3, 5 and 11:

* :mod:`~dva_coupling.absorber`: :class:`Absorber` (Eqs. 12, 16), :class:`AbsorberRow`, layouts;
* :mod:`~dva_coupling.coupling`: the fixed-frame coupling per frequency (Eqs. 17-30);
* hosts: :mod:`~dva_coupling.beam` (rail on a rigid floor, closed form; :func:`beam_passby`) and
  :mod:`~dva_coupling.floor_host` (the floor of a double-deck tunnel, from :mod:`pip_tunnel.lattice`);
* :mod:`~dva_coupling.energy`: the strip, P(t), E, E(θ), ESD, one-third-octave energies, IL (Eqs. 31, 37-39);
* :mod:`~dva_coupling.objective`: :class:`EnergyObjective` (realisation and expected excitation);
* :mod:`~dva_coupling.lumped`: the lumped absorber cases of seeds 000-002.
"""
from .absorber import Absorber, AbsorberRow, as_layout
from .beam import BeamPassby, beam_kernel, beam_passby
from .coupling import couple, dynamic_stiffness, transmissibility
from .energy import EnergyResult, Strip, insertion_loss
from .objective import EnergyObjective

__all__ = ["Absorber", "AbsorberRow", "as_layout", "BeamPassby", "beam_kernel", "beam_passby", "couple",
           "dynamic_stiffness", "transmissibility", "EnergyResult", "Strip", "insertion_loss", "EnergyObjective"]
