"""Where the cycles of a controller's step go on the emulated LPC1768: self cycles per
function per step (smfc_fmi.target.profile), for one run of an example.

    python benchmarks/profile_target.py examples/it2_pendulum.py [RUN] [--numeric float32] [--steps 300]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from smfc_fmi.sim.record import record  # noqa: E402
from smfc_fmi.spec_file import load_spec  # noqa: E402
from smfc_fmi.target.build import build_target  # noqa: E402
from smfc_fmi.target.profile import profile, table  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("example")
    ap.add_argument("run", nargs="?")
    ap.add_argument("--numeric", default="q16.16")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--keep", default=None, help="build directory to keep (default: temporary)")
    args = ap.parse_args(argv)
    exp = load_spec(Path(args.example)).experiment
    run = exp.run(args.run) if args.run else exp.runs[0]
    plan = run.controller.lower()
    with tempfile.TemporaryDirectory(prefix="smfc_profile_") as td:
        tb = build_target(plan, args.numeric, args.keep or td)
        rec = record(plan, args.numeric, run)
        print(table(*profile(tb, rec.inputs[:args.steps])))
    return 0


if __name__ == "__main__":
    sys.exit(main())
