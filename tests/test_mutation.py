"""The mutation harness (tests/mutation/): each operator makes the intended edit and only that,
ids are stable, the sample is seeded and spread, the data files parse and cover the tree."""

from __future__ import annotations

import ast

import pytest
import tomllib
from mutation.harness import (
    EQUIVALENT,
    ROOT,
    all_mutants,
    entry_for,
    expand,
    family,
    load_equivalent,
    load_map,
    sample,
    source_files,
    tracked_files,
    unmapped,
)
from mutation.mutant import Mutant
from mutation.ops_c import CMutator
from mutation.ops_py import PyMutator

pytestmark = pytest.mark.unit

C_SRC = """\
/* a < b in a comment */
static int clampi(const int *p, int n, int lo)
{
    int s = 0;
    if (p == NULL) {
        return -1;
    }
    for (int i = 0; i < n; i++) {
        s += p[i] * 2;
    }
    if (s < lo) {
        s = lo;
    }
    s = s > 9 ? 9 : s;
    return take(s, lo) + (int)(*p);
}
"""


def edits(mutants: list[Mutant], op: str) -> list[tuple[int, str, str]]:
    return [(m.line, m.old, m.new) for m in mutants if m.op == op]


def test_c_operators_make_the_intended_edits() -> None:
    ms = list(CMutator("c_runtime/x.c", C_SRC, frozenset(), template=False).mutants())
    assert edits(ms, "rel") == [(5, "==", "!="), (8, "<", "<="), (11, "<", "<="), (14, ">", ">=")]
    # the product is flipped; the pointer declarator, the deref and the cast are not touched
    assert edits(ms, "arith") == [(9, "+=", "-="), (9, "*", "/"), (15, "+", "-")]
    assert edits(ms, "const-inc")[:3] == [(4, "0", "1"), (6, "1", "2"), (8, "0", "1")]
    assert (14, "9", "0") in edits(ms, "const-zero")
    assert edits(ms, "loop-1") == [(8, "", " - 1")] and edits(ms, "loop+1") == [(8, "", " + 1")]
    assert [(m.line, m.new) for m in ms if m.op == "del-guard"] == [(5, "")]
    assert [m.line for m in ms if m.op == "del-clamp"] == [11, 14]
    # the call's arguments are swapped, the definition's parameters are not
    assert edits(ms, "swap-args") == [(15, "s, lo", "lo, s")]
    for m in ms:  # every edit applies and changes the text
        assert m.apply(C_SRC) != C_SRC


def test_template_operators_keep_jinja_apart() -> None:
    src = ("unsigned f(void)\n{\n    unsigned flags = 0u;\n"
           "{% for u in updates %}\n    {{ u.lhs }} = {{ u.a }} + {{ u.b }};\n{% endfor %}\n"
           "    flags |= {{ mask }};\n    return flags;\n}\n")
    ms = list(CMutator("templates/t.c.j2", src, frozenset(), template=True).mutants())
    assert edits(ms, "arith") == [(5, "+", "-")]
    assert not [m for m in ms if m.op == "const-inc" and m.line != 3]  # no edit inside {{ }}
    swaps = [m.apply(src) for m in ms if m.op == "swap-stmt"]
    assert ("    unsigned flags = 0u;\n    flags |= {{ mask }};\n" not in s for s in swaps)
    assert any(s.index("flags |=") < s.index("{% for") for s in swaps)  # block and statement
    drops = [m for m in ms if m.op == "drop-stmt"]
    assert {m.line for m in drops} == {3, 4, 7, 8}
    assert next(m for m in drops if m.line == 4).old.endswith("{% endfor %}\n")


PY_SRC = '''\
def f(x, n=3):
    """Docstring 1 < 2."""
    if x < 0:
        raise ValueError("x")
    y = x * 2 + n
    return y if x and n else -y
'''


def test_python_operators_make_the_intended_edits() -> None:
    ms = list(PyMutator("smfc_fmi/x.py", PY_SRC).mutants())
    assert edits(ms, "rel") == [(3, "<", "<=")]
    assert sorted(edits(ms, "arith")) == [(5, "*", "/"), (5, "+", "-")]
    assert edits(ms, "del-raise") == [(4, 'raise ValueError("x")', "pass")]
    assert edits(ms, "del-guard") == [(3, "x < 0", "False")]
    assert (6, "and", "or") in edits(ms, "negate") and (3, "x < 0", "not (x < 0)") in edits(ms, "negate")
    assert sorted(edits(ms, "const-inc")) == [(1, "3", "4"), (3, "0", "1"), (5, "2", "3")]
    assert all(m.line != 2 for m in ms)  # the docstring is left alone
    for m in ms:
        ast.parse(m.apply(PY_SRC))


def test_ids_are_stable_and_a_stale_mutant_refuses_to_apply() -> None:
    a = list(PyMutator("smfc_fmi/x.py", PY_SRC).mutants())
    b = list(PyMutator("smfc_fmi/x.py", PY_SRC).mutants())
    assert [m.id for m in a] == [m.id for m in b] and len({m.id for m in a}) == len(a)
    with pytest.raises(ValueError, match="no longer applies"):
        a[-1].apply("# edited\n" + PY_SRC)


def test_sample_is_seeded_and_spread_over_areas_and_families() -> None:
    ms = [Mutant(f"{area}/f{k % 3}.c", k, 1, op, k, k + 1, "<", "<=")
          for area in ("c_runtime", "templates", "smfc_fmi")
          for k, op in enumerate(["rel"] * 40 + ["const-inc"] * 40 + ["del-guard"] * 2)]
    s1, s2 = sample(ms, 30, seed=4), sample(ms, 30, seed=4)
    assert s1 == s2 and s1 != sample(ms, 30, seed=5) and len(s1) == 30
    for area in ("c_runtime", "templates", "smfc_fmi"):
        fams = [family(m.op) for m in s1 if m.area == area]
        assert len(fams) == 10 and fams.count("del") == 2 and fams.count("rel") == 4
    assert len(sample(ms, 2, seed=0, per_file=True)) == 2 * 9


def test_a_tree_without_git_copies_its_sources(tmp_path) -> None:
    """Without git (an exported tree) every file is copied but the build outputs at the root
    and the caches: smfc_fmi/build/ is source, not an output."""
    for f in ("README.md", "smfc_fmi/build/fmu.py", "build/x.o", "out/r.json", "dist/a.whl",
              "smfc_fmi/__pycache__/x.pyc", ".mypy_cache/y"):
        (tmp_path / f).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / f).write_text("x")
    assert tracked_files(tmp_path) == ["README.md", "smfc_fmi/build/fmu.py"]


def test_every_mutated_file_is_mapped_to_existing_tests() -> None:
    entries = load_map()
    assert unmapped(ROOT, entries) == []
    for f in source_files():
        e = entry_for(f, entries)
        assert e is not None and (e.stages or e.skip), f
    for e in entries:
        assert any(entry_for(f, [e]) for f in source_files()), f"{e.glob} matches nothing"
        for stage in e.stages:
            for arg in expand(stage, ROOT):
                if not arg.startswith("-") and arg != "unit":
                    assert (ROOT / arg.partition("::")[0]).exists(), (e.glob, arg)


def test_equivalent_mutants_parse_and_still_exist() -> None:
    equivalent = load_equivalent()
    assert all(reason.strip() for reason in equivalent.values())
    listed = tomllib.loads(EQUIVALENT.read_text(encoding="utf-8")).get("mutant", [])
    files = sorted({e["file"].rpartition(":")[0] for e in listed})
    ids = {m.id for m in all_mutants(files)}
    assert set(equivalent) <= ids, f"stale entries: {sorted(set(equivalent) - ids)}"
