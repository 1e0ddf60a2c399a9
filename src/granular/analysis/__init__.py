"""The analysis of a scene's ensemble and of the whole study: scene.py (one scene's points: samples,
expected values, tests, fits), footing.py (the footing's state over a Case 2 ensemble), summary.py
(the study's tables) and response.py (Case 2's response to the footing: load by depth, band
profiles, structure; used as the module `granular.analysis.response`). Callers use the names below
through `granular.analysis`."""

from granular.analysis.footing import bearing_regime, footing_state, footing_state_columns, settlement_summary
from granular.analysis.k0_structure import driver_rows, scene_k0_structure, structure_columns
from granular.analysis.scene import (
    ALL_COMPONENTS,
    NORMAL,
    SHEAR,
    collect_samples,
    continuum_parameters,
    expected_tensors,
    footing_pressure,
    ok_runs,
    packing_parameters,
    parameter_correlation,
    point_analysis,
    sample_sets,
    scene_analysis,
    tensors,
)
from granular.analysis.summary import (
    bp_points,
    component_rows,
    convergence_rows,
    rotation_rows,
    scene_rows,
    study_summary,
)

__all__ = [
    "ALL_COMPONENTS",
    "NORMAL",
    "SHEAR",
    "bearing_regime",
    "bp_points",
    "collect_samples",
    "component_rows",
    "continuum_parameters",
    "convergence_rows",
    "driver_rows",
    "expected_tensors",
    "footing_pressure",
    "footing_state",
    "footing_state_columns",
    "scene_k0_structure",
    "ok_runs",
    "packing_parameters",
    "parameter_correlation",
    "point_analysis",
    "rotation_rows",
    "sample_sets",
    "scene_analysis",
    "scene_rows",
    "settlement_summary",
    "structure_columns",
    "study_summary",
    "tensors",
]
