"""Edges of the two rule syntaxes: a text rule's parentheses around a consequent or a weight
(an unclosed one is refused naming the token found instead of ')'), and a .fis rule line's
weight at both ends of [0, 1] (0 and 1 accepted, anything outside refused naming it)."""

from __future__ import annotations

import pytest
from test_fis import TIPPER
from test_rule_text import _rule

import smfc_fmi as sf
from smfc_fmi.describe.fis import parse_fis

pytestmark = pytest.mark.unit


@pytest.mark.parametrize("text, token", [
    ("IF s IS NB THEN (u IS PB (0.5)", "("),
    ("IF s IS NB THEN ((PB) x", "x"),
    ("IF s IS NB THEN u IS PB (0.5 x", "x"),
])
def test_unclosed_parenthesis_names_the_token_found(text: str, token: str) -> None:
    with pytest.raises(sf.DescriptionError, match="expected '\\)'") as e:
        _rule(text)
    assert e.value.value == token and e.value.field == "fuzzy_system[f].rules[0]"


def test_closed_parentheses_parse() -> None:
    assert _rule("IF s IS NB THEN (u IS PB) (0.5)") == sf.Rule(("NB", None), "PB", weight=0.5)
    assert _rule("IF s IS NB THEN ((PB))") == sf.Rule(("NB", None), "PB")


@pytest.mark.parametrize("w", ["0", "0.0", "0.25", "1", "1.0"])
def test_fis_rule_weight_at_the_ends_of_its_range(w: str) -> None:
    s = parse_fis(TIPPER.replace("2 0, 2 (1) : 1", f"2 0, 2 ({w}) : 1")).system
    assert s.rules[1].weight == float(w)


@pytest.mark.parametrize("w", ["-0.01", "1.01", "2"])
def test_fis_rule_weight_outside_is_refused(w: str) -> None:
    with pytest.raises(sf.DescriptionError, match=r"a rule weight is a number in \[0, 1\]") as e:
        parse_fis(TIPPER.replace("2 0, 2 (1) : 1", f"2 0, 2 ({w}) : 1"))
    assert e.value.field == "fis[Rules][1]" and e.value.value.strip() == w
