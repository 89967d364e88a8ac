"""Find the mutants of the tree, sample them, run each against the tests mapped to its file in
an isolated copy of the tree, and report.

The coverage map (``coverage_map.toml``) maps globs of source paths to test selections; the
first matching entry wins, so specific entries come first. ``equivalent.toml`` lists the
mutants judged equivalent, each with its reason."""

from __future__ import annotations

import fnmatch
import json
import os
import random
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomllib

from .mutant import AREAS, Mutant
from .ops_c import CMutator, typedef_names
from .ops_py import PyMutator, parses

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
COVERAGE_MAP = HERE / "coverage_map.toml"
EQUIVALENT = HERE / "equivalent.toml"
#: the mutated sources: C runtime, the C templates, the package
SOURCES = ("c_runtime/**/*.c", "c_runtime/**/*.h", "templates/**/*.c.j2", "templates/**/*.h.j2",
           "smfc_fmi/**/*.py")
#: statuses of a run mutant; timeouts count as killed
KILLED, SURVIVED, TIMEOUT, EQUIV, ERROR = "killed", "survived", "timeout", "equivalent", "error"


@dataclass(frozen=True)
class Entry:
    """One coverage-map entry: the sources it matches and the test stages that cover them
    (each the arguments of one pytest run), or the reason why they are not mutated."""

    glob: str
    stages: tuple[tuple[str, ...], ...]
    timeout: float
    skip: str = ""

    @property
    def tests(self) -> str:
        return " ; ".join(" ".join(s) for s in self.stages)


def load_map(path: Path = COVERAGE_MAP) -> list[Entry]:
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    names = {k: v for k, v in data.items() if isinstance(v, str)}
    default = float(data.get("timeout", 300))

    def stage(text: str) -> tuple[str, ...]:
        return tuple(w for part in shlex.split(text)
                     for w in (shlex.split(names[part[1:]]) if part.startswith("$") else [part]))

    return [Entry(e["glob"], tuple(stage(t) for t in e.get("tests", ())),
                  float(e.get("timeout", default)), e.get("skip", "")) for e in data["entry"]]


def load_equivalent(path: Path = EQUIVALENT) -> dict[str, str]:
    """Mutant id -> the reason it is equivalent."""
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    out: dict[str, str] = {}
    for e in data.get("mutant", []):
        if not re.fullmatch(r"[0-9a-f]{10}", e.get("id", "")) or not e.get("reason", "").strip() \
                or not re.fullmatch(r"\S+:\d+", e.get("file", "")):
            raise ValueError(f"{path}: bad entry {e!r} (id: 10 hex digits, file: path:line, "
                             "reason: text)")
        out[e["id"]] = e["reason"]
    return out


def entry_for(path: str, entries: list[Entry]) -> Entry | None:
    for e in entries:
        if fnmatch.fnmatchcase(path, e.glob):
            return e
    return None


def source_files(root: Path = ROOT) -> list[str]:
    """Every mutated source file, relative to ``root``."""
    found: set[str] = set()
    for pattern in SOURCES:
        found.update(p.relative_to(root).as_posix() for p in root.glob(pattern) if p.is_file())
    return sorted(found)


def unmapped(root: Path = ROOT, entries: list[Entry] | None = None) -> list[str]:
    """Source files no coverage-map entry names (should be empty)."""
    entries = load_map() if entries is None else entries
    return [f for f in source_files(root) if entry_for(f, entries) is None]


def mutants_of(path: str, root: Path = ROOT) -> list[Mutant]:
    """Every mutant of one source file (relative path)."""
    text = (root / path).read_text(encoding="utf-8")
    if path.endswith(".py"):
        return list(PyMutator(path, text).mutants())
    types = typedef_names(tuple(sorted((root / "c_runtime").rglob("*.h"))))
    return list(CMutator(path, text, types, template=path.endswith(".j2")).mutants())


def all_mutants(files: Iterable[str], root: Path = ROOT) -> list[Mutant]:
    out: dict[str, Mutant] = {}
    for f in files:
        for m in mutants_of(f, root):
            out.setdefault(m.id, m)
    return sorted(out.values(), key=lambda m: (m.path, m.start, m.id))


def family(op: str) -> str:
    """The operator family: ``const-inc`` -> ``const``, ``loop+1`` -> ``loop``."""
    return re.split(r"[-+]", op, maxsplit=1)[0]


def _quota(sizes: dict[str, int], n: int) -> dict[str, int]:
    """``n`` split evenly over groups of the given sizes (what a small group cannot take goes
    to the others)."""
    out: dict[str, int] = {}
    keys = sorted(sizes, key=lambda k: (sizes[k], k))
    for i, k in enumerate(keys):
        out[k] = min(sizes[k], n // (len(keys) - i))
        n -= out[k]
    return out


def sample(mutants: list[Mutant], n: int, seed: int, per_file: bool = False) -> list[Mutant]:
    """A seeded sample of ``n`` mutants per file or in total, spread evenly over the areas (in
    total) and, within each file or area, over the operator families. Each family is shuffled
    with its own seed, so a smaller sample is part of a larger one with the same seed (a run
    can be extended with ``--resume``)."""
    groups: dict[str, dict[str, list[Mutant]]] = {}
    for m in mutants:
        groups.setdefault(m.path if per_file else m.area, {}).setdefault(family(m.op), []).append(m)
    sizes = {k: sum(map(len, fams.values())) for k, fams in groups.items()}
    shares = {k: n for k in groups} if per_file else _quota(sizes, n)
    picked: list[Mutant] = []
    for k in sorted(groups):
        fams = groups[k]
        for f, q in sorted(_quota({f: len(v) for f, v in fams.items()}, shares[k]).items()):
            order = sorted(fams[f], key=lambda m: m.id)
            random.Random(f"{seed}:{k}:{f}").shuffle(order)
            picked += order[:q]
    return sorted(picked, key=lambda m: (m.path, m.start, m.id))


# -- running -------------------------------------------------------------------------------------
@dataclass
class Result:
    mutant: Mutant
    status: str
    seconds: float
    tests: str
    detail: str = ""
    snippet: tuple[str, str] = ("", "")

    def to_json(self) -> dict[str, Any]:
        return {**self.mutant.to_json(), "area": self.mutant.area, "status": self.status,
                "seconds": round(self.seconds, 1), "tests": self.tests,
                "detail": self.detail, "before": self.snippet[0], "after": self.snippet[1]}


def load_results(path: Path, mutants: Iterable[Mutant],
                 keep: tuple[str, ...] = (KILLED, TIMEOUT)) -> list[Result]:
    """The latest results of earlier runs (``results.jsonl``) among the given mutants with a
    status in ``keep``: by default the kills (timeouts included), survivors and errors being
    run again (against new tests)."""
    by_id = {m.id: m for m in mutants}
    latest: dict[str, dict[str, Any]] = {}
    if path.is_file():
        for line in path.read_text(encoding="utf-8").splitlines():
            d = json.loads(line)
            if d["id"] in by_id and d["status"] != EQUIV:
                latest[d["id"]] = d
    return [Result(by_id[i], d["status"], d["seconds"], d["tests"], d["detail"],
                   (d["before"], d["after"])) for i, d in latest.items() if d["status"] in keep]


def tracked_files(root: Path = ROOT) -> list[str]:
    """The files of the tree as git tracks them (their working-tree content is copied); without
    git, every file but the caches and build outputs."""
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=root, capture_output=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        top = {"out", "build", "dist"}  # outputs at the root only (smfc_fmi/build/ is source)
        skip = {".git", "__pycache__", ".pytest_cache", ".hypothesis", ".ruff_cache",
                ".mypy_cache"}
        rel = (p.relative_to(root).parts for p in root.rglob("*") if p.is_file())
        return sorted("/".join(r) for r in rel if r[0] not in top and not skip.intersection(r))
    return [f for f in out.stdout.decode().split("\0") if f and (root / f).is_file()]


def copy_tree(dest: Path, root: Path = ROOT, files: list[str] | None = None) -> None:
    for f in tracked_files(root) if files is None else files:
        (dest / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(root / f, dest / f)


def pytest_command(args: Iterable[str], basetemp: Path) -> list[str]:
    return [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-p", "no:xdist",
            f"--basetemp={basetemp}", *args]


def expand(args: tuple[str, ...], tree: Path) -> list[str]:
    """The stage's arguments with the globs expanded in ``tree``."""
    out: list[str] = []
    for a in args:
        path, sep, rest = a.partition("::")
        out += sorted(f"{p.relative_to(tree).as_posix()}{sep}{rest}" for p in tree.glob(path)) \
            if "*" in path else [a]
    return out


def run_tests(tree: Path, stages: tuple[tuple[str, ...], ...], timeout: float, work: Path) \
        -> tuple[str, str, float]:
    """Run the test stages from ``tree`` with a fresh build cache until one fails:
    (status, detail, seconds)."""
    env = {**os.environ, "SMFC_CACHE": str(work / "cache"), "PYTHONDONTWRITEBYTECODE": "1",
           "MPLBACKEND": "Agg"}
    for k in ("PYTEST_ADDOPTS", "PYTEST_XDIST_WORKER", "PYTHONPATH"):
        env.pop(k, None)
    t0 = time.monotonic()
    for i, args in enumerate(stages):
        left = timeout - (time.monotonic() - t0)
        proc = subprocess.Popen(pytest_command(expand(args, tree), work / f"tmp{i}"), cwd=tree,
                                env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, start_new_session=True)
        try:
            out, _ = proc.communicate(timeout=max(left, 1.0))
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
            return TIMEOUT, f"no result after {timeout:.0f} s (stage {i + 1})", \
                time.monotonic() - t0
        if proc.returncode == 0:
            continue
        if proc.returncode < 0:  # the mutant crashed the test process (a loaded FMU, cffi)
            return KILLED, f"test process killed by signal {-proc.returncode} (stage {i + 1})", \
                time.monotonic() - t0
        if proc.returncode in (1, 2):
            failed = [ln for ln in out.splitlines() if ln.startswith(("FAILED ", "ERROR "))]
            last = out.strip().splitlines()[-1:] or [""]
            return KILLED, (failed or last)[0][:300], time.monotonic() - t0
        return ERROR, f"pytest exit {proc.returncode}: {out[-500:]}", time.monotonic() - t0
    return SURVIVED, "", time.monotonic() - t0


@dataclass
class Runner:
    """Runs mutants of the tree at ``root``, each in its own copy under ``scratch``."""

    root: Path = ROOT
    scratch: Path = field(default_factory=lambda: Path(tempfile.gettempdir()))
    entries: list[Entry] = field(default_factory=load_map)
    timeout: float | None = None
    keep: bool = False

    def __post_init__(self) -> None:
        self.files = tracked_files(self.root)

    def run(self, m: Mutant) -> Result:
        entry = entry_for(m.path, self.entries)
        if entry is None or not entry.stages:
            raise ValueError(f"{m.path}: no tests in the coverage map")
        original = (self.root / m.path).read_text(encoding="utf-8")
        snippet = m.snippet(original)
        work = Path(tempfile.mkdtemp(prefix=f"mut_{m.id}_", dir=self.scratch))
        try:
            tree = work / "tree"
            copy_tree(tree, self.root, self.files)
            mutated = m.apply(original)
            if m.path.endswith(".py") and not parses(mutated):
                return Result(m, ERROR, 0.0, entry.tests, "the mutant does not parse", snippet)
            (tree / m.path).write_text(mutated, encoding="utf-8")
            status, detail, seconds = run_tests(tree, entry.stages, self.timeout or entry.timeout,
                                                work)
        finally:
            if not self.keep:
                shutil.rmtree(work, ignore_errors=True)
        return Result(m, status, seconds, entry.tests, detail, snippet)

    def imports_the_copy(self) -> bool:
        """Whether pytest run from a copy imports the copy's package (not the installed one)."""
        work = Path(tempfile.mkdtemp(prefix="mut_check_", dir=self.scratch))
        try:
            tree = work / "tree"
            copy_tree(tree, self.root, self.files)
            out = subprocess.run([sys.executable, "-c", "import smfc_fmi; print(smfc_fmi.__file__)"],
                                 cwd=tree, capture_output=True, text=True, check=True)
            return Path(out.stdout.strip()).resolve().is_relative_to(tree.resolve())
        finally:
            shutil.rmtree(work, ignore_errors=True)


def run_all(runner: Runner, mutants: list[Mutant], jobs: int,
            on_result: Callable[[Result], None]) -> list[Result]:
    """Run every mutant with ``jobs`` workers, calling ``on_result`` as each one ends."""
    from concurrent.futures import ThreadPoolExecutor, as_completed

    results: list[Result] = []
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        futures = [pool.submit(runner.run, m) for m in mutants]
        for f in as_completed(futures):
            r = f.result()
            results.append(r)
            on_result(r)
    return results


# -- report --------------------------------------------------------------------------------------
def tally(results: Iterable[Result]) -> dict[str, int]:
    t = {KILLED: 0, TIMEOUT: 0, SURVIVED: 0, EQUIV: 0, ERROR: 0}
    for r in results:
        t[r.status] += 1
    return t


def score(t: dict[str, int]) -> float | None:
    """killed (timeouts included) / (total - equivalent - harness errors)."""
    judged = t[KILLED] + t[TIMEOUT] + t[SURVIVED]
    return (t[KILLED] + t[TIMEOUT]) / judged if judged else None


def summary(results: list[Result]) -> dict[str, Any]:
    by_area = {a: tally(r for r in results if r.mutant.area == a) for a in AREAS}
    by_file = {f: tally(r for r in results if r.mutant.path == f)
               for f in sorted({r.mutant.path for r in results})}
    total = tally(results)
    return {"total": {**total, "n": len(results), "score": score(total)},
            "areas": {a: {**t, "score": score(t)} for a, t in by_area.items()},
            "files": {f: {**t, "score": score(t)} for f, t in by_file.items()}}


def markdown(results: list[Result], header: str = "") -> str:
    s = summary(results)

    def row(name: str, t: dict[str, Any]) -> str:
        sc = "-" if t["score"] is None else f"{100 * t['score']:.1f} %"
        return (f"| {name} | {t[KILLED]} | {t[TIMEOUT]} | {t[SURVIVED]} | {t[EQUIV]} | "
                f"{t[ERROR]} | {sc} |")

    head = ("| | killed | timeout | survived | equivalent | error | score |\n"
            "|---|---:|---:|---:|---:|---:|---:|")
    lines = [header, "", "score = (killed + timeout) / (total - equivalent - error); a timeout "
             "counts as killed.", "", head, row("**all**", s["total"])]
    lines += [row(a, t) for a, t in s["areas"].items()]
    lines += ["", head] + [row(f"`{f}`", t) for f, t in s["files"].items()]
    surv = sorted((r for r in results if r.status == SURVIVED),
                  key=lambda r: (r.mutant.path, r.mutant.line))
    if surv:
        lines += ["", "## Survivors", ""]
        for r in surv:
            lines += survivor_block(r)
    return "\n".join(lines) + "\n"


def survivor_block(r: Result) -> list[str]:
    m = r.mutant
    lang = "python" if m.path.endswith(".py") else "c"
    before = [f"- {ln}" for ln in r.snippet[0].split("\n")]
    after = [f"+ {ln}" for ln in r.snippet[1].split("\n")] if r.snippet[1] else ["+ (deleted)"]
    return [f"### `{m.id}` {m.path}:{m.line}:{m.col} ({m.op})", "",
            f"tests run: `{r.tests}`", "", f"```{lang}", *before, *after, "```", ""]
