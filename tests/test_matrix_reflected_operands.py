"""A matrix on the right of + - * / (smfc_fmi/describe/matrix.py's reflected operators): the
element expressions keep the operands in the order written (what the plan and the generated C
show), and a shape mismatch names the shapes in that order."""

from __future__ import annotations

import pytest

import smfc_fmi as sf
from smfc_fmi import DescriptionError

pytestmark = pytest.mark.unit


def _mv() -> tuple[sf.Mat, object]:
    c = sf.Controller("m", 0.01)
    return c.parameter("M", [[1.0, 2.0], [3.0, 4.0]]), c.input("v", shape=(3,))


@pytest.mark.parametrize(("op", "fn"), [("add", lambda a, b: a + b), ("sub", lambda a, b: a - b),
                                        ("mul", lambda a, b: a * b),
                                        ("div", lambda a, b: a / b)])
def test_a_scalar_on_the_left_stays_on_the_left(op: str, fn) -> None:
    m, _ = _mv()
    for i, j in ((0, 0), (1, 0), (0, 1)):
        assert fn(2.0, m)[i, j].tree() == (op, ("num", 2.0), ("param", f"M[{i},{j}]"))
        assert fn(m, 2.0)[i, j].tree() == (op, ("param", f"M[{i},{j}]"), ("num", 2.0))


@pytest.mark.parametrize("sym", ["+", "-", "*", "/"])
def test_a_vector_on_the_left_is_named_first(sym: str) -> None:
    m, v = _mv()
    fn = {"+": lambda a, b: a + b, "-": lambda a, b: a - b, "*": lambda a, b: a * b,
          "/": lambda a, b: a / b}[sym]
    with pytest.raises(DescriptionError) as err:
        fn(v, m)
    assert (err.value.field, err.value.value) == (f"operand of {sym}", "(3,) and (2, 2)")
    with pytest.raises(DescriptionError) as err:
        fn(m, v)
    assert (err.value.field, err.value.value) == (f"operand of {sym}", "(2, 2) and (3,)")
