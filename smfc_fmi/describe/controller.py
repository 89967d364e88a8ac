"""The Controller: inputs, parameters, states, named signals, state updates and outputs.

A controller is described by calling its methods in data-flow order; every call validates its
arguments at once and raises :class:`DescriptionError` naming the field and the value.
``lower()`` turns the description into the frozen :class:`smfc_fmi.plan.Plan`.

Step semantics (shared by every backend): at sample k the signals are evaluated in declaration
order from the inputs, the parameters and the states x_k; the outputs are read from them; then
every state is advanced together by its law: forward Euler x_{k+1} = clip(x_k + T * rate_k, lo,
hi) or a direct assignment x_{k+1} = clip(value_k, lo, hi). Every state needs a law; a value
that never changes is a :meth:`Controller.constant`.

Vectors: ``shape=(n,)`` (or a sequence as value, start or initial) declares an input,
parameter or state of n elements ``name[0]`` ... ``name[n-1]`` and returns a
:class:`~smfc_fmi.describe.vector.Vec`; a signal or output of a vector expression is a vector
too. Values, starts, initials and each end of a range or bounds pair are one number for every
element or a sequence of n numbers. ``update`` of a vector state takes a vector law (or a
scalar, broadcast) and gives every element its law.

Matrices: ``shape=(n, m)`` (or a list of rows as value or initial) declares the elements
``name[i,j]`` (row-major) and returns a :class:`~smfc_fmi.describe.matrix.Mat`; values and
bound ends are one number or a list of rows; a signal, output or law of a matrix expression is
a matrix (a law broadcasts as the element-wise operations do).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

from .. import catalog
from ..elements import MAX_ELEMENTS, check_name, cident, element
from ..errors import DescriptionError
from ..plan import Plan, Quantity
from .antecedents import check_bounds
from .checks import finite, identifier, interval, positive
from .expr import Expr, ExprLike, FuzzyCall, Ref, _wrap, find_unlowerable
from .fuzzy import FuzzySystem
from .lower import lower
from .matrix import Mat
from .vector import Vec

DISCRETISATIONS = catalog.DISCRETISATIONS


class Controller:
    """Builder of a controller description; see the module docstring for the step semantics."""

    def __init__(self, name: str, sample_time: float, description: str = "") -> None:
        self.name = identifier("controller.name", name)
        self.sample_time = positive("controller.sample_time", sample_time)
        self.description = str(description)
        self.inputs: list[Quantity] = []
        self.parameters: list[Quantity] = []
        self.states: list[Quantity] = []
        self.signals: list[tuple[str, Expr, str]] = []
        self.updates: dict[str, tuple[Expr, str, str]] = {}
        self.outputs: list[tuple[str, Expr, str, str]] = []
        self.fuzzy_systems: dict[str, FuzzySystem] = {}
        self._names: dict[str, str] = {}
        #: C names of vector elements (w_3 of w[3]) -> the element: no other name may take them
        self._reserved: dict[str, str] = {}

    # -- declarations ---------------------------------------------------------------------
    def _free(self, kind: str, name: str) -> str:
        """Check that ``name`` is a valid, unused name (it is registered by ``_add``)."""
        identifier(f"{kind}.name", name)
        if name in self._names or name == self.name:
            raise DescriptionError(f"{kind}.name", name,
                                   f"already used by a {self._names.get(name, 'controller')}")
        if name in self._reserved:
            raise DescriptionError(f"{kind}.name", name, "is the C name of the vector element "
                                   f"{self._reserved[name]}")
        return name

    def _free_vector(self, kind: str, name: str, dims: tuple[int, ...]) -> None:
        """Check that array ``name`` of shape ``dims`` clashes with no declared name."""
        self._free(kind, name)
        for i in _positions(dims):
            c = cident(element(name, i))
            if c in self._names:
                raise DescriptionError(f"{kind}.name", name, f"its element {element(name, i)} "
                                       f"would have the C name of the {self._names[c]} {c}")

    def _declare(self, kind: str, name: str, shape: object, into: list,
                 make: Callable[[str, Any], Any]) -> Ref | Vec | Mat:
        """Declare a scalar (``shape`` None) or the elements of a vector or matrix, each item
        built by ``make(name, i)`` (i None for a scalar, the index or (row, column) of an
        element; every item is validated before any is kept)."""
        ref = {"input": "in", "parameter": "param", "state": "state", "signal": "sig"}[kind]
        if shape is None:
            self._free(kind, name)
            self._add(kind, name, into, make(name, None))
            return Ref(ref, name)
        dims = _dims(f"{kind}[{name}].shape", shape)
        self._free_vector(kind, name, dims)
        items = [make(element(name, i), i) for i in _positions(dims)]
        self._names[name] = kind
        for i, item in zip(_positions(dims), items):
            self._add(kind, element(name, i), into, item)
            self._reserved[cident(element(name, i))] = element(name, i)
        if len(dims) == 2:
            return Mat([[Ref(ref, element(name, (i, j))) for j in range(dims[1])]
                        for i in range(dims[0])], name)
        return Vec([Ref(ref, element(name, i)) for i in range(dims[0])], name)

    def _add(self, kind: str, name: str, into: list, item: object) -> None:
        """Register a fully validated declaration (nothing is kept from a failed one)."""
        self._names[name] = kind
        into.append(item)

    @staticmethod
    def _range(field: str, rng: tuple[float, float] | None) -> tuple[float, float]:
        return (-math.inf, math.inf) if rng is None else interval(field, rng)

    def input(self, name: str, start: float | Sequence[float] = 0.0,
              range: tuple[Any, Any] | None = None, unit: str = "", description: str = "",
              shape: int | tuple[int, ...] | None = None) -> Any:
        """A measurement or reference sampled at each step; ``range`` is its declared range
        (a vector: ``shape=(n,)``, see the module docstring)."""
        n = _shape(f"input[{name}]", shape, start, *(range or ()))

        def make(el: str, i: int | None) -> Quantity:
            rng = None if range is None else _pair(range, i)
            lo, hi = self._range(f"input[{el}].range", rng)
            v = finite(f"input[{el}].start", _each(start, i))
            if not lo <= v <= hi:
                raise DescriptionError(f"input[{el}].start", v, f"outside range {(lo, hi)}")
            return Quantity(el, 0, v, lo, hi, unit, description)

        return self._declare("input", name, n, self.inputs, make)

    def parameter(self, name: str, value: float | Sequence[float], tunable: bool = True,
                  range: tuple[Any, Any] | None = None, unit: str = "",
                  description: str = "") -> Any:
        """A gain or model constant; tunable ones may change between steps (FMU parameters).
        A sequence of values declares a vector parameter."""
        n = _shape(f"parameter[{name}]", None, value, *(range or ()))

        def make(el: str, i: int | None) -> Quantity:
            rng = None if range is None else _pair(range, i)
            lo, hi = self._range(f"parameter[{el}].range", rng)
            v = finite(f"parameter[{el}].value", _each(value, i))
            if not lo <= v <= hi:
                raise DescriptionError(f"parameter[{el}].value", v, f"outside range {(lo, hi)}")
            return Quantity(el, 0, v, lo, hi, unit, description, bool(tunable))

        return self._declare("parameter", name, n, self.parameters, make)

    def constant(self, name: str, value: float | Sequence[float], unit: str = "",
                 description: str = "") -> Any:
        """A value fixed at build time (a physical constant, a design choice): a non-tunable
        parameter, settable only before initialisation of an FMU. Use it for a "state" that
        never changes: a :meth:`state` without an :meth:`update` law is an error."""
        return self.parameter(name, value, tunable=False, range=None, unit=unit,
                              description=description)

    def state(self, name: str, initial: float | Sequence[float], bounds: tuple[Any, Any],
              unit: str = "", description: str = "",
              shape: int | tuple[int, ...] | None = None) -> Any:
        """A controller state (e.g. an adaptive gain); ``bounds`` are enforced after each
        update (a vector: ``shape=(n,)``, bounds shared or per element)."""
        pair = bounds if isinstance(bounds, (tuple, list)) and len(bounds) == 2 else ()
        n = _shape(f"state[{name}]", shape, initial, *pair)

        def make(el: str, i: int | None) -> Quantity:
            lo, hi = interval(f"state[{el}].bounds", _pair(bounds, i))
            v = finite(f"state[{el}].initial", _each(initial, i))
            if not lo <= v <= hi:
                raise DescriptionError(f"state[{el}].initial", v, f"outside bounds {(lo, hi)}")
            return Quantity(el, 0, v, lo, hi, unit, description)

        return self._declare("state", name, n, self.states, make)

    def signal(self, name: str, expr: Any, description: str = "") -> Any:
        """A named intermediate signal (sliding variable, gain, control term, ...); a vector
        expression (or a list of expressions) gives a vector signal, a matrix one a matrix."""
        if isinstance(expr, Mat):
            es2 = {ix: self._checked(f"signal[{element(name, ix)}]", e)
                   for ix, e in expr.elements()}
            return self._declare("signal", name, expr.shape, self.signals,
                                 lambda el, i: (el, es2[i], description))
        if isinstance(expr, (Vec, list)):
            vec = expr if isinstance(expr, Vec) else Vec(expr, field=f"signal[{name}]")
            es = [self._checked(f"signal[{element(name, i)}]", e) for i, e in enumerate(vec)]

            def make(el: str, i: int | None) -> tuple[str, Expr, str]:
                return (el, es[i or 0], description)

            return self._declare("signal", name, len(es), self.signals, make)
        self._free("signal", name)
        e = self._checked(f"signal[{name}]", expr)
        self._add("signal", name, self.signals, (name, e, description))
        return Ref("sig", name)

    def update(self, state: Any, rate: Any, method: str = "euler",
               description: str = "") -> None:
        """The law of a state: ``method="euler"``: x_{k+1} = clip(x_k + T * rate_k, bounds)
        (forward Euler, the discretisation of every continuous law in the book);
        ``method="assign"``: x_{k+1} = clip(rate_k, bounds) -- ``rate`` is the next value
        (unit delays x_{k+1} = s_k, discrete laws u(k+1) = u(k) + du(k)). A vector state
        takes a vector law of its length (or a scalar, the same for every element), a matrix
        state a matrix law of its shape (or what broadcasts to it: a scalar, a row)."""
        if isinstance(state, Mat):
            if self._names.get(state.name) != "state":
                raise DescriptionError("update.state", state.text(), "is not a declared state")
            laws = Mat.apply(lambda _, r: r, (state, rate), f"update[{state.name}].rate")
            for (_, x), (_, law) in zip(state.elements(), laws.elements()):
                self.update(x, law, method, description)
            return
        if isinstance(state, Vec):
            if self._names.get(state.name) != "state":
                raise DescriptionError("update.state", state.text(), "is not a declared state")
            if isinstance(rate, Vec) and len(rate) != len(state):
                raise DescriptionError(f"update[{state.name}].rate", f"({len(rate)},)",
                                       f"a law per element: expected ({len(state)},)")
            for i, x in enumerate(state):
                self.update(x, rate[i] if isinstance(rate, Vec) else rate, method, description)
            return
        name = state.name if isinstance(state, Ref) else state
        if self._names.get(name) != "state":
            raise DescriptionError("update.state", name, "is not a declared state")
        if name in self.updates:
            raise DescriptionError("update.state", name, "already has an update law")
        if method not in DISCRETISATIONS:
            raise DescriptionError(f"update[{name}].method", method, f"must be one of {DISCRETISATIONS}")
        what = "rate" if method == "euler" else "value"
        self.updates[name] = (self._checked(f"update[{name}].{what}", rate), description, method)

    def output(self, name: str, expr: Any, unit: str = "", description: str = "") -> None:
        """A value the controller emits each step; a vector expression gives the outputs
        ``name[0]`` ... ``name[n-1]``, a matrix one ``name[i,j]``."""
        if isinstance(expr, Mat):
            identifier("output.name", name)
            kind = self._names.get(name)
            if kind is not None and expr.name != name:
                raise DescriptionError("output.name", name, f"already used by a {kind}")
            for ix, e in expr.elements():
                self.output(element(name, ix), e, unit, description)
            return
        if isinstance(expr, Vec):
            identifier("output.name", name)
            kind = self._names.get(name)
            if kind is not None and expr.name != name:
                raise DescriptionError("output.name", name, f"already used by a {kind}")
            for i, e in enumerate(expr):
                self.output(element(name, i), e, unit, description)
            return
        if any(o[0] == name for o in self.outputs):
            raise DescriptionError("output.name", name, "already declared as an output")
        check_name("output.name", name)  # a scalar, or an element of a vector output
        kind = self._names.get(name)
        e = self._checked(f"output[{name}]", expr)
        if kind is not None and not (isinstance(e, Ref) and e.name == name):
            raise DescriptionError("output.name", name, f"already used by a {kind}")
        self.outputs.append((name, e, unit, description))

    # -- checks ---------------------------------------------------------------------------
    def _checked(self, field: str, expr: ExprLike) -> Expr:
        e = _wrap(expr, field)
        bad = find_unlowerable(e)
        if bad is not None:
            raise DescriptionError(field, bad.text(), f"the DSL cannot lower the Python "
                                   f"operation {bad.operation!r} (operators: + - * / ** "
                                   "< <= > >= == != abs round math.floor; functions: sf.*)")
        kinds = {"in": "input", "param": "parameter", "state": "state", "sig": "signal"}
        for kind, name in e.refs():
            if kind == "fuzzy":
                continue
            if self._names.get(name) != kinds[kind]:
                raise DescriptionError(field, name, f"refers to an unknown {kinds[kind]} "
                                       f"of controller {self.name}")
        self._collect_fuzzy(field, e)
        check_bounds(field, e, {q.name: q for q in (*self.inputs, *self.parameters, *self.states)})
        return e

    def _collect_fuzzy(self, field: str, e: Expr) -> None:
        if isinstance(e, FuzzyCall):
            fs = e.system
            known = self.fuzzy_systems.get(fs.name)
            if known is not None and known is not fs:
                raise DescriptionError(field, fs.name, "two different fuzzy systems share this name")
            self.fuzzy_systems[fs.name] = fs
            args = e.operands
        else:
            args = getattr(e, "args", ())
        for a in args:
            self._collect_fuzzy(field, a)

    def lower(self) -> Plan:
        """Validate the whole description and return its :class:`~smfc_fmi.plan.Plan`."""
        return lower(self)


def _dims(field: str, shape: object) -> tuple[int, ...]:
    """The dimensions of an array shape: ``(n,)`` (or ``n``) for a vector, ``(n, m)`` for a
    matrix, each >= 1, at most MAX_ELEMENTS elements in all."""
    dims = shape if isinstance(shape, tuple) else (shape,)
    if (not 1 <= len(dims) <= 2 or any(isinstance(n, bool) or not isinstance(n, int) or n < 1
                                       for n in dims) or math.prod(dims) > MAX_ELEMENTS):
        raise DescriptionError(field, shape, "a shape is (n,) for a vector or (n, m) for a "
                               f"matrix, n, m >= 1, at most {MAX_ELEMENTS} elements")
    return dims


def _positions(dims: tuple[int, ...]) -> list[Any]:
    """The element positions of a shape in row-major order: i of a vector, (i, j) of a matrix."""
    if len(dims) == 1:
        return list(range(dims[0]))
    return [(i, j) for i in range(dims[0]) for j in range(dims[1])]


def _value_shape(v: object) -> tuple[int, ...] | None:
    """(n,) of a sequence of numbers, (n, m) of a list of rows, None for a number."""
    if not isinstance(v, (list, tuple)):
        return None
    if v and all(isinstance(r, (list, tuple)) for r in v):
        return (len(v), *sorted({len(r) for r in v}, reverse=True))
    return (len(v),)


def _shape(field: str, shape: object, *values: object) -> tuple[int, ...] | None:
    """The declared shape: ``shape`` or that of the sequences among ``values`` (None for a
    scalar); every sequence must have that shape."""
    found = {vs for vs in map(_value_shape, values) if vs is not None}
    if shape is None and not found:
        return None
    dims = _dims(f"{field}.shape", shape if shape is not None else max(found, key=len))
    bad = found - {dims}
    if bad:
        raise DescriptionError(field, sorted(bad), f"a sequence of values must have one per "
                               f"element (shape {dims})")
    return dims


def _each(value: Any, i: Any) -> Any:
    """Element i (an index, or (row, column)) of a value that is shared (a number) or given
    per element (a sequence, or a list of rows)."""
    if i is None or not isinstance(value, (list, tuple)):
        return value
    return value[i[0]][i[1]] if isinstance(i, tuple) else value[i]


def _pair(pair: Any, i: Any) -> Any:
    """Element i of a (lo, hi) pair whose ends are shared or per element (a malformed pair
    as it is, for the interval check to report)."""
    if i is None or not isinstance(pair, (tuple, list)) or len(pair) != 2:
        return pair
    return (_each(pair[0], i), _each(pair[1], i))
