"""smfc_fmi: sliding-mode fuzzy controllers from a Python description to C, SIL and FMI.

The public API, ``import smfc_fmi as sf``:

- describing: ``sf.Controller``, ``sf.FuzzySystem``, ``sf.IT2FuzzySystem``,
  ``sf.MamdaniSystem``, ``sf.IT2MamdaniSystem``, ``sf.Variable``, ``sf.Rule``, ``sf.Not``,
  ``sf.grid_rules``, ``sf.Linear``, the membership functions (``sf.Triangle``,
  ``sf.Gaussian``, ``sf.IT2GaussianMean``, ...), the expression helpers (``sf.abs_``,
  ``sf.sign``, ``sf.sat``, ``sf.sin``, ...), ``sf.adaptive_gain``, ``sf.parameter_estimates``,
  ``sf.linear_surface``, ``sf.surface_coefficients``, ``sf.integral_surface``,
  ``sf.switching``, the Chapter 6 adaptive laws (``sf.fuzzy_estimate``,
  ``sf.indirect_adaptive_fuzzy_smc``, ``sf.direct_adaptive_fuzzy_smc``,
  ``sf.fuzzy_switching_gains``, ``sf.pi_switching``, ``sf.terminal_adaptive_fuzzy_smc``, ...),
  experiments (``sf.Experiment``, ``sf.Run``, ``sf.Plant``);
- the plan and the errors: ``sf.Plan``, ``sf.DescriptionError``, ``sf.BuildError``,
  ``sf.SimulationError``, ``sf.SmfcError``;
- doing: ``sf.write_c(plan, numeric, out_dir)``, ``sf.build_fmu(plan, path, fmi=2|3,
  numeric=..., platforms=...)`` (``sf.PLATFORMS``: the binary platforms),
  ``sf.build_plant_fmu(name)``, ``sf.sil(plan, numeric)`` (the compiled controller with the
  float64 reference in lockstep; ``sf.sil.batch(plan, inputs, numeric=...)`` steps it over an
  array of inputs in one call), ``sf.run_experiment(experiment, out)``,
  ``sf.run_compiled(run, overrides)`` / ``sf.CompiledMaster(run)`` (the compiled
  co-simulation master, many runs per call), ``sf.evaluate_batch(run, [overrides, ...])`` (metrics per
  parameter set),
  ``sf.target_report(plan, numeric, out_dir)``, ``sf.load_spec(path)``;
- sweeps and tuning (Chapter 9): ``sf.evaluate(run, overrides)`` (the closed-loop metrics
  with parameters overridden at run time), ``sf.make_job(spec, run)``,
  ``sf.sweep(job, dims, ...)``, ``sf.tune(job, dims, objectives, ...)``;
- MATLAB .fis files: ``sf.read_fis(path)``, ``sf.write_fis(system, path)``, ``sf.load_fis``
  (with the output's name and range), ``sf.fis_controller(system, sample_time)``; plots of a
  plan's fuzzy systems: ``sf.plot_system(plan_system, out_dir)``, ``sf.plot_plan(plan, out_dir)``;
- type reducers: ``sf.type_reduce`` (Python) and ``sf.c_type_reducer`` (the C runtime's).

The description layer is imported with the package; everything that needs a C compiler,
cffi, fmpy or matplotlib is imported on first use (module ``__getattr__``). The ``smfc``
command line is a thin layer over these names.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from . import describe as _describe
from ._version import __version__
from .describe import *  # noqa: F403 - the description layer is the facade's (describe.__all__)
from .describe.experiment import Experiment, Run
from .describe.fis import FisFile, fis_controller, load_fis, read_fis, write_fis
from .describe.mf import IT2MembershipFunction, MembershipFunction
from .describe.plant import Plant
from .describe.system import Channel, Fault, Noise, Source, System
from .errors import BuildError, DescriptionError, SimulationError, SmfcError
from .fuzzy import type_reduce, wm_bounds
from .plan import FLAG_DOMAIN, FLAG_NO_FIRE, FLAG_NONFINITE, Plan

if TYPE_CHECKING:
    from .api import build_fmu
    from .backends import NUMERICS
    from .build.cross import PLATFORMS
    from .build.fmu import FMU_NUMERICS, build_plant_fmu, plant_fmu
    from .codegen.plant_scaffold import new_plant
    from .codegen.render import write_controller as write_c
    from .sim.cmaster import CompiledMaster, run_compiled
    from .sim.csystem import CompiledSystemMaster
    from .sim.evaluate import evaluate, evaluate_batch
    from .sim.fuzzy_plots import plot_plan, plot_system
    from .sim.pil import pil_run
    from .sim.run import run_experiment
    from .sim.sil import Lockstep, SteppedController, reference_controller, sil, sil_controller
    from .sim.sil_tr import c_type_reducer
    from .sim.ssp import export_ssp, run_ssp
    from .sim.system_master import run_system
    from .sim.target import target_report
    from .spec_file import Spec, load_spec
    from .target.build import MCUS, TARGET_NUMERICS
    from .tuning.executor import make_job
    from .tuning.moo import tune
    from .tuning.sweep import sweep

#: names imported on first use: name -> (module of smfc_fmi, attribute)
_LAZY: dict[str, tuple[str, str]] = {
    "build_fmu": ("api", "build_fmu"),
    "FMU_NUMERICS": ("build.fmu", "FMU_NUMERICS"),
    "build_plant_fmu": ("build.fmu", "build_plant_fmu"),
    "plant_fmu": ("build.fmu", "plant_fmu"),
    "new_plant": ("codegen.plant_scaffold", "new_plant"),
    "NUMERICS": ("backends", "NUMERICS"),
    "PLATFORMS": ("build.cross", "PLATFORMS"),
    "write_c": ("codegen.render", "write_controller"),
    "c_type_reducer": ("sim.sil_tr", "c_type_reducer"),
    "run_experiment": ("sim.run", "run_experiment"),
    "export_ssp": ("sim.ssp", "export_ssp"),
    "run_ssp": ("sim.ssp", "run_ssp"),
    "run_system": ("sim.system_master", "run_system"),
    "run_compiled": ("sim.cmaster", "run_compiled"),
    "CompiledMaster": ("sim.cmaster", "CompiledMaster"),
    "CompiledSystemMaster": ("sim.csystem", "CompiledSystemMaster"),
    "evaluate_batch": ("sim.evaluate", "evaluate_batch"),
    "pil_run": ("sim.pil", "pil_run"),
    "plot_system": ("sim.fuzzy_plots", "plot_system"),
    "plot_plan": ("sim.fuzzy_plots", "plot_plan"),
    "Lockstep": ("sim.sil", "Lockstep"),
    "SteppedController": ("sim.sil", "SteppedController"),
    "reference_controller": ("sim.sil", "reference_controller"),
    "sil_controller": ("sim.sil", "sil_controller"),
    "sil": ("sim.sil", "sil"),
    "target_report": ("sim.target", "target_report"),
    "Spec": ("spec_file", "Spec"),
    "load_spec": ("spec_file", "load_spec"),
    "MCUS": ("target.build", "MCUS"),
    "TARGET_NUMERICS": ("target.build", "TARGET_NUMERICS"),
    "evaluate": ("sim.evaluate", "evaluate"),
    "make_job": ("tuning.executor", "make_job"),
    "sweep": ("tuning.sweep", "sweep"),
    "tune": ("tuning.moo", "tune"),
}


def __getattr__(name: str) -> Any:
    try:
        module, attr = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    value = getattr(importlib.import_module(f".{module}", __name__), attr)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    *_describe.__all__,
    "__version__", "build_fmu", "build_plant_fmu", "BuildError", "c_type_reducer",
    "CompiledMaster", "CompiledSystemMaster", "evaluate_batch", "run_compiled",
    "Channel", "DescriptionError", "evaluate", "Experiment", "export_ssp", "Fault", "Noise",
    "run_ssp", "run_system", "Source", "System", "fis_controller", "FisFile", "FLAG_DOMAIN",
    "FLAG_NO_FIRE",
    "FLAG_NONFINITE", "FMU_NUMERICS", "IT2MembershipFunction", "load_fis", "load_spec", "Lockstep",
    "make_job", "MCUS", "MembershipFunction", "new_plant", "NUMERICS", "pil_run", "PLATFORMS",
    "Plan", "Plant",
    "plant_fmu",
    "plot_plan", "plot_system", "read_fis", "reference_controller", "Run", "run_experiment", "sil",
    "sil_controller", "SimulationError", "SmfcError", "Spec", "SteppedController", "sweep",
    "TARGET_NUMERICS", "target_report", "tune", "type_reduce", "wm_bounds", "write_c", "write_fis",
]
