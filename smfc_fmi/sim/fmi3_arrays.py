"""FMI 3 array variables seen by element names (``w[3]``, ``P[0,1]``) in the Python master.

An FMI 3 controller FMU declares a vector or matrix as one array variable (``<Dimension>``);
fmi3Get/SetFloat64 move a whole array (nValues = its size). The master works with the plan's
element names, so :class:`ArrayLayout` maps every element name to (the array's value
reference, the element's row-major position) and keeps the last value of every element of an
input or parameter array that was set or declared as start: a set of some elements sends
the whole array with the others unchanged.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Any

from ..elements import element


class ArrayLayout:
    """Element names of the array variables of one FMI 3 model description."""

    def __init__(self, model_variables: Sequence[Any], real_types: Sequence[str]) -> None:
        #: element name -> (array name, position)
        self.where: dict[str, tuple[str, int]] = {}
        #: array name -> (value reference, size, FMI type)
        self.arrays: dict[str, tuple[int, int, str]] = {}
        #: element name -> the value last set (or the start value)
        self.last: dict[str, float] = {}
        for v in model_variables:
            if not v.dimensions or v.type not in real_types:
                continue
            shape = [int(d.start) for d in v.dimensions]
            idx = [i[0] if len(shape) == 1 else i for i in
                   itertools.product(*map(range, shape))]
            self.arrays[v.name] = (v.valueReference, math.prod(shape), v.type)
            starts = str(v.start).split() if v.start is not None else []
            for p, i in enumerate(idx):
                name = element(v.name, i)
                self.where[name] = (v.name, p)
                if p < len(starts):
                    self.last[name] = float(starts[p])

    def elements(self, array: str) -> list[str]:
        """The element names of ``array`` in row-major order."""
        return [n for n, (a, _) in self.where.items() if a == array]

    def expand(self, names: Sequence[str]) -> list[str]:
        """Variable names with every array replaced by its element names."""
        return [e for n in names for e in (self.elements(n) if n in self.arrays else [n])]

    def plan(self, names: Sequence[str]) -> tuple[list[str], list[int]]:
        """For element or scalar ``names``: the FMI variables to access (each array once, in
        first use order) and, per name, its position in their concatenated values."""
        heads = list(dict.fromkeys(self.where[n][0] if n in self.where else n for n in names))
        offset, at = 0, {}
        for h in heads:
            at[h] = offset
            offset += self.arrays[h][1] if h in self.arrays else 1
        pos = [at[self.where[n][0]] + self.where[n][1] if n in self.where else at[n]
               for n in names]
        return heads, pos

    def fill(self, heads: Sequence[str], buf: Any) -> None:
        """The last values of every element of the arrays among ``heads`` into ``buf`` (the
        concatenated values of ``heads``); scalars are left as they are."""
        k = 0
        for h in heads:
            if h not in self.arrays:
                k += 1
                continue
            for e in self.elements(h):
                buf[k] = self.last.get(e, 0.0)
                k += 1
