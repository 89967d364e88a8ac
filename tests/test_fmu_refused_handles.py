"""Handles the FMU core must refuse without touching anything, on a small controller with
array variables:

- FMI 3 set / get naming an element of an array variable after its first (its value
  reference belongs to the array, it is no variable of its own) or an unknown value reference:
  Error, one message naming the function and the value reference, no value set or written
  (Float64 and Float32 FMUs);
- FMI 2 / FMI 3 SerializedFMUStateSize and SerializeFMUState of a state that is NULL, freed,
  or was never returned by GetFMUState: Error with the logged message, the size and the buffer
  untouched, no crash, the instance unharmed.
"""

from __future__ import annotations

from ctypes import POINTER, byref, c_char, c_double, c_float, c_size_t, c_ubyte, c_uint, c_void_p, cast
from typing import Any

import pytest
from fmu_raw import Raw, Raw3, free_state, get_state, raw, serialize, serialized_size

import smfc_fmi as sf
from smfc_fmi.build import fmu as fmub

pytestmark = pytest.mark.c

ERROR = 3
X0 = [0.5, -1.0, 1.5]
E0 = 0.25
K = [1.0, 2.0, 3.0]
U0 = E0 + sum(k * x for k, x in zip(K, X0))  # 3.25, exact in float32 too


def _plan() -> Any:
    c = sf.Controller("elems", 0.01, description="array variables for refused handles")
    e = c.input("e", range=(-1.0, 1.0))
    x = c.input("x", shape=(3,), range=(-2.0, 2.0))
    k = c.parameter("k", K, range=(-5.0, 5.0))
    c.output("u", e + sf.dot(k, x))
    return c.lower()


@pytest.fixture(scope="module")
def instances(tmp_path_factory: pytest.TempPathFactory) -> Any:
    """(numeric, FMI version) -> one raw instance of the controller FMU."""
    from fmpy import extract

    plan = _plan()
    base = tmp_path_factory.mktemp("refused")
    made = {}
    for numeric, version in (("float64", 2), ("float64", 3), ("float32", 3)):
        path = fmub.controller_fmu(plan, numeric, version)
        made[(numeric, version)] = raw(version, path,
                                       extract(str(path), str(base / f"{numeric}{version}")))
    yield made
    for r in made.values():
        r.free()


def _fresh(r: Raw | Raw3) -> None:
    """A new instance in Step Mode with e = E0, x = X0 (and the log cleared)."""
    r.renew()
    r.init()
    if r.version == 3:
        ctype = c_float if r.types["x"] == "Float32" else c_double
        setter = getattr(r.dll, f"fmi3Set{r.types['x']}")
        vrs = (c_uint * 2)(r.vr["e"], r.vr["x"])
        assert setter(r.c, vrs, 2, (ctype * 4)(E0, *X0), 4) == 0
    else:
        assert r.set({"e": E0, **{f"x[{i}]": v for i, v in enumerate(X0)}}) == 0
    r.messages.clear()


def _values(r: Raw3) -> list[float]:
    """e, x and u of an FMI 3 instance (one get)."""
    ctype = c_float if r.types["x"] == "Float32" else c_double
    vals = (ctype * 5)()
    vrs = (c_uint * 3)(r.vr["e"], r.vr["x"], r.vr["u"])
    assert getattr(r.dll, f"fmi3Get{r.types['x']}")(r.c, vrs, 3, vals, 5) == 0
    return list(vals)


@pytest.mark.parametrize("numeric", ["float64", "float32"])
def test_fmi3_element_value_references_refused(numeric: str, instances: dict) -> None:
    """A value reference inside an array variable (x's 2nd / 3rd element, k's) is no FMI 3
    variable: set and get refuse it with one message naming the function and the value
    reference, before anything is set (the scalar e named with it keeps its value) or written."""
    r = instances[(numeric, 3)]
    typ = r.types["x"]
    assert typ == ("Float32" if numeric == "float32" else "Float64")
    ctype = c_float if typ == "Float32" else c_double
    setter, getter = (getattr(r.dll, f"fmi3{op}{typ}") for op in ("Set", "Get"))
    heads = {"x": r.vr["x"], "k": r.vr["k"]}
    elements = [heads["x"] + 1, heads["x"] + 2, heads["k"] + 1, heads["k"] + 2]
    assert not set(elements) & set(r.vr.values())  # no variable of their own
    _fresh(r)
    assert _values(r) == [E0, *X0, U0]
    for vr in elements:
        for order in ((r.vr["e"], vr), (vr, r.vr["e"])):
            r.messages.clear()
            vrs = (c_uint * 2)(*order)
            assert setter(r.c, vrs, 2, (ctype * 2)(-0.75, -0.75), 2) == ERROR
            assert [(s, m) for s, _, m in r.messages] == [
                (ERROR, f"fmi3Set{typ}: unknown value reference {vr}")]
            r.messages.clear()
            out = (ctype * 2)(-7.0, -7.0)
            assert getter(r.c, vrs, 2, out, 2) == ERROR
            assert list(out) == [-7.0, -7.0]  # no partial result
            assert [(s, m) for s, _, m in r.messages] == [
                (ERROR, f"fmi3Get{typ}: unknown value reference {vr}")]
        r.messages.clear()
        single = (c_uint * 1)(vr)
        assert setter(r.c, single, 1, (ctype * 1)(0.125), 1) == ERROR
        assert [m for _, _, m in r.messages] == [f"fmi3Set{typ}: unknown value reference {vr}"]
    assert _values(r) == [E0, *X0, U0]  # nothing changed
    assert r.step(0.0, 0.01) == 0  # the instance is unharmed
    assert _values(r) == [E0, *X0, U0]


@pytest.mark.parametrize("version", [2, 3])
def test_serialize_refuses_states_not_of_this_instance(version: int, instances: dict) -> None:
    """SerializedFMUStateSize and SerializeFMUState with a NULL state, a freed one, or a
    pointer GetFMUState never returned: Error, one message naming the function, the size and
    the buffer untouched; the live state still serializes and the instance steps on."""
    r = instances[("float64", version)]
    fn = "fmi2SerializeFMUstate" if version == 2 else "fmi3SerializeFMUState"
    size_fn = "fmi2SerializedFMUstateSize" if version == 2 else "fmi3SerializedFMUStateSize"
    ser, sizer = getattr(r.dll, fn), getattr(r.dll, size_fn)
    byte = c_char if version == 2 else c_ubyte
    _fresh(r)
    status, live = get_state(r)
    assert status == 0
    status, n = serialized_size(r, live)
    assert status == 0 and n > 0
    status, stale = get_state(r)
    assert status == 0
    stale_ptr = stale.value
    assert free_state(r, stale) == 0
    foreign = (c_ubyte * n)()  # memory the FMU never handed out
    for bad in (c_void_p(), c_void_p(stale_ptr), cast(foreign, c_void_p)):
        r.messages.clear()
        size = c_size_t(12345)
        assert sizer(r.c, bad, byref(size)) == ERROR
        assert size.value == 12345
        assert [(s, m) for s, _, m in r.messages] == [
            (ERROR, f"{size_fn}: not an FMU state of this instance (NULL, freed or foreign)")]
        r.messages.clear()
        buf = (byte * n).from_buffer_copy(b"\xa5" * n)
        assert ser(r.c, bad, cast(buf, POINTER(byte)), c_size_t(n)) == ERROR
        assert bytes(buf) == b"\xa5" * n
        assert [(s, m) for s, _, m in r.messages] == [
            (ERROR, f"{fn}: not an FMU state of this instance (NULL, freed or foreign)")]
    assert bytes(foreign) == bytes(n)
    status, blob = serialize(r, live)
    assert status == 0 and len(blob) == n
    assert r.step(0.0, 0.01) == 0
    assert free_state(r, live) == 0
