"""vtihomolog.engine: the only subpackage that imports exudyn.

Public API: :func:`build_vehicle_model` -> :class:`EngineModel`, :class:`EngineOptions`,
:class:`WheelsetNode`, :class:`ForceCoupling`, :class:`SimulationResult`, :class:`ModalResult`,
the force-provider protocol :class:`ForceProvider` with the state it receives,
:class:`BodyState`, and :func:`engine_version`.
"""
import contextlib as _contextlib
import io as _io
import os as _os
import sys as _sys

#: Environment variable that selects Exudyn's range-checked module (any value but "" or "0").
CHECKED_ENGINE_VARIABLE = "VTIHOMOLOG_EXUDYN_CHECKS"

# Exudyn ships two C++ modules: exudynCPP (range checks) and exudynCPPfast (no range checks, AVX2),
# chosen by sys.exudynFast before the first import. The fast one took the detailed LRV run from
# RTF 6.2 to 3.6 (docs/performance.md, "Exudyn module"); Exudyn itself falls back to the checked
# module on CPUs without AVX2. A choice already made by the caller (sys.exudynFast set, or exudyn
# imported) is left alone. Exudyn prints a note on importing the fast module: swallowed here, the
# module in use is reported by engine_module() and in every run's metadata.
if "exudyn" not in _sys.modules and not hasattr(_sys, "exudynFast"):
    _sys.exudynFast = _os.environ.get(CHECKED_ENGINE_VARIABLE, "").strip() in ("", "0")
with _contextlib.redirect_stdout(_io.StringIO()):
    import exudyn as _exudyn  # noqa: F401

from vtihomolog.engine.connector_uf import ForceEvaluation  # noqa: F401
from vtihomolog.engine.model import (EngineModel, EngineOptions, ForceCoupling,  # noqa: F401
                                     ModalResult, NewtonStart, SimulationResult, WheelsetNode,
                                     build_vehicle_model)
from vtihomolog.engine.state import BodyState, ForceProvider, StepClock  # noqa: F401


def engine_module() -> str:
    """Name of Exudyn's C++ module in use: ``exudynCPPfast`` (no range checks) or ``exudynCPP``.

    Notes
    -----
    Set the environment variable ``VTIHOMOLOG_EXUDYN_CHECKS=1`` before the first import of
    vtihomolog to get the range-checked module (slower; for debugging a model that crashes).
    """
    return "exudynCPPfast" if "exudyn.exudynCPPfast" in _sys.modules else "exudynCPP"


def engine_version() -> str:
    """Version of the multibody engine (Exudyn) in use, with its C++ module, e.g.
    ``1.13.6 (exudynCPPfast)``."""
    return f"{_exudyn.__version__} ({engine_module()})"


__all__ = ["engine_version", "engine_module", "CHECKED_ENGINE_VARIABLE", "build_vehicle_model", "EngineModel", "EngineOptions",
           "ForceCoupling", "WheelsetNode", "SimulationResult", "ModalResult", "ForceProvider",
           "BodyState", "StepClock", "NewtonStart", "ForceEvaluation"]
