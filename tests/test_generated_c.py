"""The generated C reads like hand-written C: one runtime call per statement, comments that cite
what the code does, contraction pinned off, the runtime version checked, identical bytes."""

from __future__ import annotations

import re

import pytest
from conftest import example_plans

from smfc_fmi.backends import NUMERICS
from smfc_fmi.codegen.render import render_controller
from smfc_fmi.codegen.runtime_version import RUNTIME_VERSION

PLANS = example_plans()
CASES = [(k, n) for k in sorted(PLANS) for n in NUMERICS]
_CALL = re.compile(r"\bsmfc_\w+\(")


def _code(line: str) -> str:
    return re.sub(r"/\*.*?\*/", "", line).rstrip()


def _step_body(text: str, name: str) -> list[str]:
    start = text.index(f"unsigned {name}_step({name}_t *self")
    end = text.index(f"unsigned {name}_step_v(")
    return text[start:end].splitlines()


@pytest.mark.parametrize("key, numeric", CASES)
def test_generated_files_are_deterministic_and_complete(key, numeric):
    plan = PLANS[key]
    files = render_controller(plan, numeric)
    assert files == render_controller(plan, numeric)
    for name, text in files.items():
        assert "{{" not in text and "{%" not in text, name
    c = files[f"{plan.name}.c"]
    pragma = c.index("#pragma STDC FP_CONTRACT OFF")
    assert pragma < c.index("#include")
    assert f"SMFC_RUNTIME_VERSION != {RUNTIME_VERSION}" in c
    assert ("numeric.json" in files) == (numeric == "q16.16")


@pytest.mark.parametrize("key, numeric", CASES)
def test_one_runtime_call_per_statement(key, numeric):
    plan = PLANS[key]
    c = render_controller(plan, numeric)[f"{plan.name}.c"]
    body = _step_body(c, plan.name)
    for line in body:
        code = _code(line)
        assert len(_CALL.findall(code)) <= 1, line
        assert len(code) <= 120, line
    # every operation of the plan is its own statement: no nested parentheses of operations
    assert not any(re.search(r"\(\s*\w+ [-+*/] \w+\s*\)", _code(ln)) for ln in body)


@pytest.mark.parametrize("reducer", ["km", "ekm", "iasc", "eiasc", "sortfree", "nt", "bmm",
                                     "first_order", "wm"])
def test_it2_comment_names_the_reducer_it_calls(reducer):
    plan = PLANS["it2_pendulum/it2_adaptive"]
    import dataclasses

    fs = dataclasses.replace(plan.fuzzy_systems[0], reducer=reducer)
    other = dataclasses.replace(plan, fuzzy_systems=(fs,)).validate()
    for numeric in NUMERICS:
        c = render_controller(other, numeric)[f"{plan.name}.c"]
        step_comment = next(ln for ln in _step_body(c, plan.name) if "interval type-2 fuzzy system" in ln)
        assert f"type reducer {reducer} (" in step_comment
        assert "(3.20)" not in step_comment
        assert f"SMFC_TR_{reducer.upper()}" in c


def test_comments_show_the_membership_functions_as_written():
    plan = PLANS["pendulum_fuzzy_gain/fuzzy_gain"]
    for numeric in NUMERICS:
        c = render_controller(plan, numeric)[f"{plan.name}.c"]
        assert "SZ = Triangle(-0.4, 0.0, 0.4)" in c
        assert "SL = RightShoulder(0.8, 1.2)" in c
