"""Lowering of a validated description to the :class:`~smfc_fmi.plan.Plan`.

Value references are numbered in interface order (inputs, outputs, parameters, states) from 1.
A fuzzy system evaluated on the same arguments is one step, placed where it is first used: its
crisp output goes to ``target`` and the other outputs asked for (y_l, y_r, h<i>, h_lo<i>,
h_hi<i>) to the signals named in ``extra``; unnamed uses get hidden signals
``<owner>_fz<k>[_<what>]``.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Iterator, Mapping, Sequence
from typing import Protocol

from .. import plan as P
from ..elements import cident
from ..errors import DescriptionError
from .expr import Expr, FuzzyCall, Op, Ref


class _System(Protocol):
    @property
    def name(self) -> str: ...

    def lower(self) -> P.FuzzySystem: ...


class Description(Protocol):
    """What lowering reads of a :class:`~smfc_fmi.describe.controller.Controller`."""

    @property
    def name(self) -> str: ...
    @property
    def sample_time(self) -> float: ...
    @property
    def description(self) -> str: ...
    @property
    def inputs(self) -> Sequence[P.Quantity]: ...
    @property
    def parameters(self) -> Sequence[P.Quantity]: ...
    @property
    def states(self) -> Sequence[P.Quantity]: ...
    @property
    def signals(self) -> Sequence[tuple[str, Expr, str]]: ...
    @property
    def updates(self) -> Mapping[str, tuple[Expr, str, str]]: ...
    @property
    def outputs(self) -> Sequence[tuple[str, Expr, str, str]]: ...
    @property
    def fuzzy_systems(self) -> Mapping[str, _System]: ...


def _steps(c: Description) -> tuple[P.Step, ...]:
    steps: list[P.ExprStep | dict] = []
    groups: dict[tuple[str, str], dict] = {}
    firings: dict[tuple[str, str], dict] = {}  # (system, args) -> its first step (open rules)

    def fuzzy(e: FuzzyCall, owner: str, name: str | None, desc: str = "") -> str:
        if name is not None and "[" in name:
            name = None  # an element w[i] is not a fuzzy-step name: it copies the value below
        args = tuple(walk(a, owner).tree() for a in e.args)
        cons = tuple(tuple(walk(c, owner).tree() for c in pair) for pair in e.consequents)
        key = (e.system.name, json.dumps([args, cons]) if cons else json.dumps(args))
        step = groups.get(key)
        base = (e.system.name, json.dumps(args))
        shared = open_rules(e.system) and base in firings
        if step is None and shared and (not cons or not firings[base]["consequents"]):
            # every rule open: the firings do not depend on the consequents, so one step
            # gives them and the output of the consequents read in the step
            step = firings[base]
            if cons:
                step["consequents"] = cons
            groups[key] = step
        if step is None:
            target = (name if name is not None and e.what == "y"
                      else f"{cident(owner)}_fz{len(groups) + 1}")
            step = {"target": target, "system": e.system.name, "consequents": cons,
                    "args": args, "extra": {}, "description": desc, "hidden": target != name}
            groups[key] = step
            steps.append(step)
            if open_rules(e.system):
                firings.setdefault(base, step)
        have = step["target"] if e.what == "y" else step["extra"].get(e.what)
        if have is None:
            have = name if name is not None else f"{step['target']}_{e.what}"
            step["extra"][e.what] = have
        return have

    def walk(e: Expr, owner: str) -> Expr:
        if isinstance(e, FuzzyCall):
            return Ref("sig", fuzzy(e, owner, None))
        if isinstance(e, Op):
            return Op(e.op, tuple(walk(a, owner) for a in e.args))
        return e

    for name, expr, desc in c.signals:
        if isinstance(expr, FuzzyCall):
            sig = fuzzy(expr, name, name, desc)
            if sig != name:  # the value was computed earlier under another name
                steps.append(P.ExprStep(name, ("sig", sig), desc))
        else:
            steps.append(P.ExprStep(name, walk(expr, name).tree(), desc))
    return tuple(s if isinstance(s, P.ExprStep) else
                 P.FuzzyStep(s["target"], s["system"], s["args"], tuple(sorted(s["extra"].items())),
                             s["description"], s["hidden"], consequents=s["consequents"])
                 for s in steps)


def open_rules(system: object) -> bool:
    """Every rule of the system has its consequent given at call time (then=None)."""
    return all(getattr(r, "then", 0) is None for r in getattr(system, "rules", ()))


def _quantities(qs: Sequence[P.Quantity], vr: Iterator[int]) -> tuple[P.Quantity, ...]:
    """The declared quantities numbered with their value references."""
    return tuple(dataclasses.replace(q, vr=next(vr)) for q in qs)


def lower(c: Description) -> P.Plan:
    """Check the description as a whole and lower it to a validated :class:`~smfc_fmi.plan.Plan`."""
    if not c.outputs:
        raise DescriptionError(f"controller[{c.name}].outputs", [], "declares no output")
    if not c.inputs:
        raise DescriptionError(f"controller[{c.name}].inputs", [], "declares no input")
    for o in c.outputs:
        if isinstance(o[1], FuzzyCall):
            raise DescriptionError(f"output[{o[0]}]", "fuzzy call",
                                   "declare the fuzzy call as a signal and output the signal")
    for q in c.states:
        if q.name not in c.updates:
            raise DescriptionError(f"state[{q.name}].update", None, "has no update law: give "
                                   f"c.update({q.name}, rate) or c.update({q.name}, value, "
                                   "method='assign'); a value that never changes is a "
                                   "c.constant(...)")
    vr = iter(range(1, 1 << 30))
    inputs = _quantities(c.inputs, vr)
    outputs = tuple(P.Output(n, next(vr), e.tree(), u, d) for n, e, u, d in c.outputs)
    plan = P.Plan(
        name=c.name, description=c.description, sample_time=float(c.sample_time),
        inputs=inputs, outputs=outputs,
        parameters=_quantities(c.parameters, vr),
        states=_quantities(c.states, vr),
        fuzzy_systems=tuple(fs.lower() for fs in c.fuzzy_systems.values()),
        steps=_steps(c),
        updates=tuple(P.Update(s, c.updates[s][0].tree(), c.updates[s][2], c.updates[s][1])
                      for s in (q.name for q in c.states) if s in c.updates))
    return plan.validate()
