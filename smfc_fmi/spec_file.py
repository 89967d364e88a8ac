"""Loading a SPEC: an example file (Python, defining EXPERIMENT or CONTROLLER) or a plan.json."""

from __future__ import annotations

import importlib.util
import sys
from dataclasses import dataclass
from pathlib import Path

from .describe.controller import Controller
from .describe.experiment import Experiment, Run
from .describe.fis import system_from_plan
from .describe.fuzzy import FuzzySystem
from .errors import DescriptionError
from .plan import Plan


@dataclass(frozen=True)
class Spec:
    """What a SPEC file declares: an experiment (optional), its controllers by run name and
    their fuzzy systems by name (the descriptions; from a plan.json, rebuilt from the plan)."""

    path: Path
    experiment: Experiment | None
    plans: dict[str, Plan]
    systems: dict[str, FuzzySystem]

    def system(self, name: str | None = None) -> FuzzySystem:
        """The fuzzy system ``name``; may be omitted when there is one."""
        if name is None and len(self.systems) == 1:
            return next(iter(self.systems.values()))
        if name not in self.systems:
            raise DescriptionError("--system", name, f"{self.path} has the fuzzy systems "
                                   f"{sorted(self.systems)}")
        return self.systems[name]

    def plan(self, run: str | None = None) -> Plan:
        """The plan of ``run`` (a run or controller name); may be omitted when there is one."""
        if run is None:
            if len(self.plans) == 1:
                return next(iter(self.plans.values()))
            raise DescriptionError("--run", None, f"{self.path} declares {len(self.plans)} "
                                   f"controllers; choose one of {sorted(self.plans)}")
        for key, plan in self.plans.items():
            if run in (key, plan.name):
                return plan
        raise DescriptionError("--run", run, f"unknown; choose one of {sorted(self.plans)}")

    def run_of(self, plan: Plan) -> Run | None:
        """The experiment run whose controller lowers to ``plan`` (None without one)."""
        if self.experiment is None:
            return None
        return next((r for r in self.experiment.runs
                     if isinstance(r, Run) and plan.name == self.plans[r.name].name), None)


def run_controllers(exp: Experiment) -> dict[str, Controller]:
    """The controllers of an experiment: a run's by its name, a system's as ``run.component``."""
    out: dict[str, Controller] = {}
    for r in exp.runs:
        if isinstance(r, Run):
            out[r.name] = r.controller
        else:
            out.update({f"{r.name}.{k}": c for k, c in r.components.items()
                        if isinstance(c, Controller)})
    return out


def load_spec(path: str | Path) -> Spec:
    p = Path(path)
    if not p.is_file():
        raise DescriptionError("SPEC", str(path), "no such file")
    if p.suffix == ".json":
        plan = Plan.from_json(p.read_text())
        return Spec(p, None, {plan.name: plan},
                    {fs.name: system_from_plan(fs) for fs in plan.fuzzy_systems})
    name = f"smfc_spec_{abs(hash(str(p.resolve())))}"
    mod_spec = importlib.util.spec_from_file_location(name, p)
    if mod_spec is None or mod_spec.loader is None:
        raise DescriptionError("SPEC", str(path), "is not a Python file")
    module = importlib.util.module_from_spec(mod_spec)
    sys.modules[name] = module
    mod_spec.loader.exec_module(module)
    exp = getattr(module, "EXPERIMENT", None)
    if isinstance(exp, Experiment):
        ctrls = run_controllers(exp)
        systems = {k: v for c in ctrls.values() for k, v in c.fuzzy_systems.items()}
        return Spec(p, exp, {k: c.lower() for k, c in ctrls.items()}, systems)
    ctrl = getattr(module, "CONTROLLER", None)
    if isinstance(ctrl, Controller):
        return Spec(p, None, {ctrl.name: ctrl.lower()}, dict(ctrl.fuzzy_systems))
    raise DescriptionError("SPEC", str(path), "defines neither EXPERIMENT nor CONTROLLER")
