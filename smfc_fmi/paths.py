"""Where the shipped C runtime, templates and plant models live.

Run from the source tree (a checkout or an editable install) they are the top-level
``templates/``, ``c_runtime/`` and ``fmus/``; an installed wheel carries them inside the
package as ``smfc_fmi/_data/`` (copied there by setup.py), found with importlib.resources.
"""

from __future__ import annotations

import importlib.resources
from functools import cache
from pathlib import Path

#: the data folders
DATA_DIRS = ("templates", "c_runtime", "fmus")


def _complete(root: Path) -> bool:
    return all((root / d).is_dir() for d in DATA_DIRS)


@cache
def data_root() -> Path:
    """Directory that holds templates/, c_runtime/ and fmus/."""
    source = Path(__file__).resolve().parent.parent
    if (source / "pyproject.toml").is_file() and _complete(source):
        return source
    packaged = importlib.resources.files("smfc_fmi") / "_data"
    if isinstance(packaged, Path) and _complete(packaged):
        return packaged
    raise FileNotFoundError(f"smfc_fmi data files ({', '.join(DATA_DIRS)}) found neither in "
                            f"the source tree {source} nor in the package ({packaged})")


def templates_dir() -> Path:
    return data_root() / "templates"


def runtime_dir() -> Path:
    return data_root() / "c_runtime"


def plants_dir() -> Path:
    return data_root() / "fmus"
