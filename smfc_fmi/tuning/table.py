"""Result tables: rows of named values written as CSV (floats in their shortest repr form,
so the file reads back exactly; None as an empty field) and as Parquet when pyarrow is
importable."""

from __future__ import annotations

import csv
import importlib.util
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

Row = Mapping[str, Any]


def columns(rows: Sequence[Row], first: Sequence[str] = ()) -> list[str]:
    """``first``, then every other key in the order the rows first name it."""
    cols = list(first)
    for r in rows:
        cols += [k for k in r if k not in cols]
    return cols


def _field(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return str(v)


def write_csv(path: Path, rows: Sequence[Row], cols: Sequence[str]) -> Path:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        w.writerows([_field(r.get(c)) for c in cols] for r in rows)
    return path


def read_csv(path: Path) -> list[dict[str, float | str | None]]:
    """A table written by :func:`write_csv`: numbers as floats, empty fields as None."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    out: list[dict[str, float | str | None]] = []
    for r in rows:
        d: dict[str, float | str | None] = {}
        for k, v in r.items():
            try:
                d[k] = float(v) if v != "" else None
            except ValueError:
                d[k] = v
        out.append(d)
    return out


def have_parquet() -> bool:
    return importlib.util.find_spec("pyarrow") is not None


def write_parquet(path: Path, rows: Sequence[Row], cols: Sequence[str]) -> Path | None:
    """The table as Parquet (None, nothing written, without pyarrow)."""
    if not have_parquet():
        return None
    import pyarrow as pa
    import pyarrow.parquet as pq

    pq.write_table(pa.table({c: [r.get(c) for r in rows] for c in cols}), str(path))
    return path


def write(stem: Path, rows: Sequence[Row], cols: Sequence[str]) -> list[Path]:
    """``stem.csv`` and, with pyarrow, ``stem.parquet``."""
    paths = [write_csv(stem.with_suffix(".csv"), rows, cols)]
    pq = write_parquet(stem.with_suffix(".parquet"), rows, cols)
    return paths + ([pq] if pq is not None else [])


__all__ = ["columns", "have_parquet", "read_csv", "write", "write_csv", "write_parquet"]
