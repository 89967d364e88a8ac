"""The float sort-free reducer's polish (smfc_tr.c sf_polish) at consequents a few ulp apart:
there the sweeps' running estimate and the polish's difference sums disagree in rounding, so
the polish moves a rule (down from f_hi at the largest x, or up at the smallest x, on either
end). The C float64 reducer must equal the reference's type_reduce bit for bit on each case;
each case's reference result without the polish differs, so every case needs its move."""
from __future__ import annotations

from pathlib import Path

import pytest
from test_generic_engines_asan import run_harness
from test_reducer_workspace_asan import METHODS, harness, rows_of

from smfc_fmi.fuzzy import reducers
from smfc_fmi.fuzzy.reducers import type_reduce

#: (c_lo, c_hi, f_lo, f_hi), the polish move they need in a comment (l/r: y_l or y_r end)
CASES: list[tuple[list[float], ...]] = [
    ([0.20200000000000085], [0.20200000000000085], [0.477], [0.852]),  # l: down
    ([0.47600000000000176], [0.47600000000000176], [0.082], [0.246]),  # r: down
    ([0.9230000000000008, 0.9229999999999999], [0.9230000000000008, 0.9229999999999999],
     [0.013, 0.48], [0.304, 0.521]),  # l: up
    ([0.9809999999999983, 0.9810000000000001], [0.9809999999999983, 0.9810000000000001],
     [0.03, 0.36], [0.361, 0.438]),  # r: up
    ([1.1690000000000018, 1.169], [1.1690000000000027, 1.169000000000001],
     [0.012, 0.003], [0.401, 0.301]),  # r: down and up
    ([0.909999999999999, 0.9099999999999999, 0.9099999999999999],
     [0.9099999999999999, 0.9099999999999999, 0.9099999999999999],
     [0.284, 0.017, 0.023], [0.43999999999999995, 0.15799999999999997, 0.027]),  # l up, r down
]


def test_each_case_needs_the_polish(monkeypatch: pytest.MonkeyPatch) -> None:
    want = [type_reduce("sortfree", *case) for case in CASES]
    monkeypatch.setattr(reducers, "_sf_polish", lambda *args: None)
    for case, y in zip(CASES, want):
        assert type_reduce("sortfree", *case) != y, case


@pytest.mark.c
def test_float_sortfree_equals_the_reference_where_polish_moves(tmp_path: Path) -> None:
    rows = rows_of(run_harness(tmp_path, "float64", harness(CASES), ("smfc_tr.c",)))
    k = METHODS.index("sortfree")
    for i, case in enumerate(CASES):
        rc, y_l, y_r = rows[i * len(METHODS) + k]
        assert rc == 0
        assert (y_l, y_r) == type_reduce("sortfree", *case), case
