"""sf.spow over vectors (describe/expr.py): element-wise, each element the scalar spow of the
matching elements, like every other element-wise function."""

from __future__ import annotations

import pytest

import smfc_fmi as sf
from smfc_fmi import DescriptionError
from smfc_fmi.reference import ReferenceController

pytestmark = pytest.mark.unit


def test_spow_of_a_vector_is_the_spow_of_each_element() -> None:
    c = sf.Controller("sp", 0.01)
    v = c.input("v", shape=(3,), range=(-8.0, 8.0))
    a = c.parameter("a", [1.0 / 3.0, 0.5, 2.0])
    one = sf.spow(v, 1.0 / 3.0)
    both = sf.spow(v, a)
    for i in range(3):
        assert one[i].tree() == sf.spow(v[i], 1.0 / 3.0).tree()
        assert both[i].tree() == sf.spow(v[i], a[i]).tree()
    c.output("y", both)
    y = ReferenceController(c.lower()).step([-8.0, 0.0, -3.0])[0]
    assert list(y) == [-2.0, 0.0, -9.0]   # -(8^(1/3)), spow(0) = 0, -(3^2)


def test_spow_of_vectors_of_two_shapes_is_refused() -> None:
    c = sf.Controller("sp", 0.01)
    v, w = c.input("v", shape=(3,)), c.input("w", shape=(2,))
    with pytest.raises(DescriptionError) as err:
        sf.spow(v, w)
    assert (err.value.field, err.value.value) == ("spow()", "(3,) and (2,)")
