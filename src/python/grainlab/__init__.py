"""grainlab: a virtual triaxial laboratory for granular materials (DEM of spheres).

The compiled module (grainlab._grainlab) does the work with the same C++ libraries as the
`grainlab` command line; this package re-exports it. Units are SI unless a name says otherwise
(``_kPa``, ``_mm``, ``_px``); stresses are compression positive. docs/python.md has the guide.

Areas:
  studies and tests  Study, Study.run -> StudyRun, TestResult (history, summary),
                     read_history, read_summary, default_study_toml
  specimens          prepare, Specimen (load, save, export_packing), read_packing
  the engine         World (load, from_packing, step, measure, positions, set_servo, ...)
  analysis           analyze (files), analyze_curve (arrays)
  gradings           Grading
  grain shape        shape

Errors are grainlab.Error (a ValueError) carrying the CLI's message; Ctrl-C during a run raises
KeyboardInterrupt after the run has written its checkpoint (resume with resume=True).
"""
from ._grainlab import (  # noqa: F401
    Error,
    Grading,
    Specimen,
    Study,
    StudyRun,
    TestResult,
    World,
    __version__,
    analyze,
    analyze_curve,
    default_study_toml,
    prepare,
    read_history,
    read_packing,
    read_summary,
    shape,
)

__all__ = [
    "Error", "Grading", "Specimen", "Study", "StudyRun", "TestResult", "World", "analyze", "analyze_curve",
    "default_study_toml", "prepare", "read_history", "read_packing", "read_summary", "shape",
]
