"""Design cases as values and their TOML files.

- :mod:`optim.cases.spec`: :class:`Case` (model, train, run, unevenness, strip, design space, GA settings) and its
  parts :class:`StripSpec`, :class:`DesignSpace`, :class:`GASettings`, validated on construction; the presets
  :data:`PRESETS` of seed 003 §5.4 (H20, H25, S20, S25, and their quick variants; H20G … S25G in a half-space);
  :class:`CaseError`; :class:`GroundSpec` (the optional [ground], :mod:`optim.cases.ground_io`);
  :class:`AssessmentSpec` with :class:`DinCriterion`, :class:`VdvCriterion` (the optional [assessment]: receivers,
  metrics and limits, :mod:`optim.cases.assessment_io`).
- :mod:`optim.cases.schema`: every table and key of a case file with its unit, range and preset value
  (:data:`TABLES`).
- :mod:`optim.cases.toml_io`: :func:`load_case` (a preset name or a file), :func:`case_from_toml`,
  :func:`case_from_dict`, :func:`case_to_dict`, :func:`case_to_toml`, :func:`preset_dict`, :func:`example_toml`.

This package is the default case module of a study (``Hooks.case_module = "optim.cases"``, :mod:`optim.studies`).
"""
from optim.cases.assessment import AssessmentSpec, DinCriterion, VdvCriterion
from optim.cases.ground import GroundSpec
from optim.cases.spec import (
    GRID_N_MAX,
    PRESETS,
    SEED_POSITIONS,
    Case,
    CaseError,
    DesignSpace,
    GASettings,
    StripSpec,
    degrees_exact,
)
from optim.cases.toml_io import (
    TABLES,
    case_from_dict,
    case_from_toml,
    case_to_dict,
    case_to_toml,
    example_toml,
    load_case,
    preset_dict,
)

__all__ = ["Case", "StripSpec", "DesignSpace", "GASettings", "CaseError", "PRESETS", "SEED_POSITIONS", "GRID_N_MAX",
           "degrees_exact", "TABLES", "load_case", "case_from_toml", "case_from_dict", "case_to_dict",
           "case_to_toml", "preset_dict", "example_toml", "GroundSpec", "AssessmentSpec", "DinCriterion",
           "VdvCriterion"]
