"""``smfc``: the command line, a thin layer over the public API (``import smfc_fmi as sf``)."""

from __future__ import annotations

import json
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import click

import smfc_fmi as sf
from smfc_fmi.describe.experiment import run_plants
from smfc_fmi.describe.fis import spec_source
from smfc_fmi.sim.soak import soak_spec
from smfc_fmi.tuning.progress import Bar
from smfc_fmi.tuning.space import ALGORITHMS, parse_dimension, resolve


def _log(msg: str) -> None:
    click.echo(msg, err=True)


#: --platforms of the FMU builds (the names of sf.PLATFORMS, host, all; comma-separated)
_PLATFORMS_OPTION = click.option(
    "--platforms", default="host", show_default=True,
    help=f"binaries to include, comma-separated: {', '.join(sf.PLATFORMS)}, host or all "
         "(others than the host are cross-built with zig: pip install ziglang)")


class _Group(click.Group):
    """Turns the package's own errors into one clear line and exit code 2."""

    def invoke(self, ctx: click.Context) -> object:
        try:
            return super().invoke(ctx)
        except sf.SmfcError as exc:
            click.echo(f"error: {exc}", err=True)
            sys.exit(2)


@click.group(cls=_Group)
@click.version_option(package_name="smfc_fmi")
def main() -> None:
    """Sliding-mode fuzzy controllers: reference model, C99, SIL and FMI co-simulation."""


@main.command()
@click.argument("spec", type=click.Path(exists=True, dir_okay=False))
@click.option("--out", "out", required=True, type=click.Path(file_okay=False),
              help="output directory (summary.json, CSVs, FMUs, plots; for an .ssp: its CSV)")
@click.option("--run", "runs", multiple=True, help="run only these runs (repeatable)")
@click.option("--numeric", "numerics", multiple=True, type=click.Choice(list(sf.NUMERICS)),
              help="SIL numerics (repeatable; default: every numeric the controller supports)")
@click.option("--no-plots", is_flag=True, help="write no PNG plots")
@click.option("--pil", is_flag=True,
              help="also run the target numerics processor-in-the-loop (emulated Cortex-M3)")
@click.option("--plant", "plants", multiple=True, metavar="NAME=PATH",
              help="use the FMU (or plant folder) PATH in place of the plant NAME, with the same "
                   "parameters and start values (repeatable)")
@click.option("--jacobi", is_flag=True,
              help="co-simulate with the Jacobi master (every input from the previous macro "
                   "step, as masters that step FMUs in parallel) instead of Gauss-Seidel")
@click.option("--set", "sets", multiple=True, metavar="NAME=VALUE",
              help="override a tunable controller parameter, or a plant parameter as "
                   "plant.NAME, at run time (repeatable; no C is rebuilt)")
@click.option("--engine", default="c", show_default=True, type=click.Choice(["c", "python"]),
              help="co-simulation engine of runs and systems: the compiled C master or the "
                   "Python master on fmpy (the same trajectories bit for bit; python for debugging)")
def run(spec: str, out: str, runs: tuple[str, ...], numerics: tuple[str, ...],
        no_plots: bool, pil: bool, plants: tuple[str, ...], jacobi: bool,
        sets: tuple[str, ...], engine: str) -> None:
    """Run every closed loop SPEC declares: co-simulation of the FMUs and SIL of the C code.
    SPEC may also be an SSP package (.ssp): the project's master runs it (Gauss-Seidel from
    the FMUs' declared dependencies, or --jacobi) and writes its CSV."""
    if Path(spec).suffix.lower() == ".ssp":
        traj = sf.run_ssp(spec, "jacobi" if jacobi else "gauss-seidel")
        Path(out).mkdir(parents=True, exist_ok=True)
        csv_path = traj.write_csv(Path(out) / f"{Path(spec).stem}.csv")
        _log(f"{spec}: {len(traj.time)} rows in {csv_path}")
        return
    s = sf.load_spec(spec)
    if s.experiment is None:
        raise click.UsageError(f"{spec} declares no EXPERIMENT to run")
    exp = s.experiment
    for item in plants:
        name, sep, path = item.partition("=")
        if not sep or not name or not path:
            raise click.BadParameter(f"{item!r}: expected NAME=PATH", param_hint="--plant")
        old = next((p for r in exp.runs for p in run_plants(r) if p.name == name), None)
        new = sf.Plant.at(path, old.parameters if old else None, old.start if old else None)
        exp = exp.with_plant(name, new)
    summary = sf.run_experiment(exp, Path(out), numerics or sf.NUMERICS,
                                list(runs) or None, log=_log, plots=not no_plots, pil=pil,
                                master="jacobi" if jacobi else None,
                                parameters=_assignments("--set", sets), engine=engine)
    click.echo(json.dumps({"runs": summary["runs"]}, indent=2, sort_keys=True))


@main.command()
@click.argument("spec", type=click.Path(exists=True, dir_okay=False))
@click.option("--run", "run_name", required=True, help="the run or system to export")
@click.option("--out", "out", required=True, type=click.Path(dir_okay=False), help="X.ssp")
def ssp(spec: str, run_name: str, out: str) -> None:
    """Export a run or system of SPEC as an SSP 1.0 package (FMI 2 FMUs, connections,
    parameters; sources and channels as tabulated source FMUs)."""
    s = sf.load_spec(spec)
    if s.experiment is None:
        raise click.UsageError(f"{spec} declares no EXPERIMENT")
    r = s.experiment.run(run_name)
    path = sf.export_ssp(r if isinstance(r, sf.System) else r.system(), out)
    _log(f"{run_name}: {path}")


@main.command()
@click.argument("spec", type=click.Path(exists=True, dir_okay=False))
@click.option("--numeric", default="float64", type=click.Choice(list(sf.NUMERICS)), show_default=True)
@click.option("--out", "out", required=True, type=click.Path(file_okay=False))
@click.option("--run", "run_name", default=None, help="controller to render (when SPEC has several)")
def codegen(spec: str, numeric: str, out: str, run_name: str | None) -> None:
    """Write the C files of a controller, the runtime they need and a main_<name>.c driver."""
    s = sf.load_spec(spec)
    plans = [s.plan(run_name)] if run_name or len(s.plans) == 1 else list(s.plans.values())
    for plan in plans:
        dest = Path(out) if len(plans) == 1 else Path(out) / plan.name
        files = sf.write_c(plan, numeric, dest)
        _log(f"{plan.name}: {len(files)} files in {dest}")


@main.command()
@click.argument("spec", type=click.Path(exists=True, dir_okay=False))
@click.option("--fmi", "fmi_version", default="2", type=click.Choice(["2", "3"]), show_default=True)
@click.option("--numeric", default="float64", type=click.Choice(list(sf.NUMERICS)),
              help="q16.16: the fixed-point C, values converted at the interface, output 'flags'")
@click.option("--out", "out", required=True, type=click.Path(dir_okay=False))
@click.option("--run", "run_name", default=None, help="controller to export (when SPEC has several)")
@_PLATFORMS_OPTION
def fmu(spec: str, fmi_version: str, numeric: str, out: str, run_name: str | None,
        platforms: str) -> None:
    """Export a controller as an FMI co-simulation FMU (sources included)."""
    plan = sf.load_spec(spec).plan(run_name)
    path = sf.build_fmu(plan, out, fmi=int(fmi_version), numeric=numeric, platforms=platforms)
    _log(f"{plan.name}: {path}")


@main.command()
@click.argument("spec", type=click.Path(exists=True, dir_okay=False))
@click.option("--run", "run_name", default=None,
              help="soak this run or controller (default: every controller with states)")
@click.option("--steps", default=1_000_000, show_default=True, type=click.IntRange(min=1))
@click.option("--seed", default=0, show_default=True, type=int)
@click.option("--numeric", "numerics", multiple=True, type=click.Choice(sf.NUMERICS),
              help="repeatable; default: every numeric the controller supports")
def soak(spec: str, run_name: str | None, steps: int, seed: int,
         numerics: tuple[str, ...]) -> None:
    """Step the compiled controllers over seeded inputs with disturbances and sensor faults
    (NaN, +-inf, stuck values, spikes); exit 1 on a state outside its bounds or not finite, or
    a fault without a flag."""
    reports = soak_spec(sf.load_spec(spec), run_name, steps, seed,
                        numerics or sf.NUMERICS, click.echo)
    if not all(r.ok for r in reports):
        sys.exit(1)


@main.command()
@click.argument("spec", type=click.Path(exists=True, dir_okay=False))
@click.option("--run", "run_name", default=None)
def plan(spec: str, run_name: str | None) -> None:
    """Print the plan (the lowered controller) as JSON."""
    click.echo(sf.load_spec(spec).plan(run_name).json)


@main.command()
@click.argument("spec", type=click.Path(exists=True, dir_okay=False))
@click.option("--mcu", default="lpc1768", type=click.Choice(list(sf.MCUS)), show_default=True)
@click.option("--numeric", default="q16.16", type=click.Choice(list(sf.TARGET_NUMERICS)),
              show_default=True)
@click.option("--run", "run_name", default=None, help="controller / experiment run to build")
@click.option("--out", "out", default=None, type=click.Path(file_okay=False),
              help="build directory (default: a temporary one)")
@click.option("--steps", default=None, type=int, help="limit the recorded sequence")
@click.option("--profile-steps", default=None, type=int,
              help="count cycles on the first N steps only (default: all)")
@click.option("--period", default=None, type=float,
              help="also give the CPU share of this period [s] (the plan's sample time is used "
                   "for the verdict)")
@click.option("--max-share", default=0.5, type=float, show_default=True,
              help="the share of the sample time the pessimistic worst step may take")
@click.option("--full-scale", "full_scale", multiple=True, metavar="OUTPUT=VALUE",
              help="the skeleton's 100 %% duty value of a PWM output (repeatable; default 1.0)")
@click.option("--fault-action", default="zero", type=click.Choice(["zero", "hold"]),
              show_default=True, help="the skeleton's drive when a step raises a flag")
@click.option("--json", "as_json", is_flag=True, help="print the report as JSON")
def target(spec: str, mcu: str, numeric: str, run_name: str | None, out: str | None,
           steps: int | None, profile_steps: int | None, period: float | None,
           max_share: float, full_scale: tuple[str, ...], fault_action: str,
           as_json: bool) -> None:
    """Cross-compile a controller for an MCU, run it on the emulated core and report its cost.

    Exits with status 1 when the controller does not fit (its pessimistic worst step takes more
    than --max-share of its sample time)."""
    s = sf.load_spec(spec)
    plan = s.plan(run_name)
    with tempfile.TemporaryDirectory(prefix="smfc_target_") as td:
        rep = sf.target_report(plan, numeric, Path(out) if out else Path(td), run=s.run_of(plan),
                               mcu=mcu, steps=steps, profile_steps=profile_steps, period=period,
                               max_share=max_share, progress=_emulation_progress(),
                               full_scale=_assignments("--full-scale", full_scale),
                               fault_action=fault_action)
    if not out:
        rep["out_dir"] = None  # the temporary build directory is gone
    if as_json:
        click.echo(json.dumps(rep, indent=2, sort_keys=True))
    else:
        keys = ["controller", "numeric", "mcu", "flash_bytes", "ram_bytes", "stack_bytes",
                "instructions_per_step", "cycles_per_step", "cycles_per_step_pessimistic",
                "period_s", "cpu_share", "cpu_share_pessimistic"]
        keys += ["asked_period_s", "cpu_share_at_period"] if period is not None else []
        keys += ["fits", "bit_exact", "steps", "sequence", "out_dir"]
        for key in keys:
            v = rep[key]
            click.echo(f"{key:28s} {v:.4%}" if key.startswith("cpu_share") else f"{key:28s} {v}")
    if not rep["fits"]:
        click.echo(f"{plan.name} ({numeric}) does not fit: its pessimistic worst step takes "
                   f"{rep['cpu_share_pessimistic']:.1%} of its {rep['period_s']} s period "
                   f"(limit {max_share:.0%})", err=True)
        sys.exit(1)


def _assignments(option: str, items: tuple[str, ...]) -> dict[str, float]:
    """``NAME=VALUE`` options as a mapping (a clear usage error otherwise)."""
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            sep = ""
        if not sep or not name.strip():
            raise click.BadParameter(f"{item!r}: expected NAME=NUMBER", param_hint=option)
    return out


def _emulation_progress() -> Callable[[str, float], None]:
    """Progress of the emulation runs on stderr, every 25 %."""
    shown: dict[str, float] = {}

    def show(stage: str, frac: float) -> None:
        mark = int(frac * 4) / 4
        if mark > shown.get(stage, 0.0):
            shown[stage] = mark
            click.echo(f"  emulation ({stage}): {mark:.0%}", err=True)

    return show


@main.command()
@click.argument("spec", type=click.Path(exists=True, dir_okay=False))
@click.option("--out", "out", required=True, type=click.Path(file_okay=False))
@click.option("--system", "system", default=None, help="only this fuzzy system")
@click.option("--run", "run_name", default=None, help="controller of SPEC (when it has several)")
@click.option("--at", "at", default=None,
              help="input point of the firing view, comma-separated (default: range middles)")
def plot(spec: str, out: str, system: str | None, run_name: str | None, at: str | None) -> None:
    """Plot the fuzzy systems of SPEC: MFs / footprints of uncertainty, control surface (two
    inputs) or curve (one input), and the firing view of one input point."""
    s = sf.load_spec(spec)
    plans = [s.plan(run_name)] if run_name else list(s.plans.values())
    specs = {fs.name: fs for p in plans for fs in p.fuzzy_systems}
    if system is not None:
        if system not in specs:
            raise sf.DescriptionError("--system", system, f"known: {sorted(specs)}")
        specs = {system: specs[system]}
    if not specs:
        raise sf.DescriptionError("SPEC", spec, "has no fuzzy system")
    point = None
    if at is not None:
        try:
            point = [float(v) for v in at.split(",")]
        except ValueError:
            raise sf.DescriptionError("--at", at, "expected comma-separated numbers") from None
    for fs in specs.values():
        for path in sf.plot_system(fs, Path(out), point=point):
            _log(str(path))


@main.group()
def fis() -> None:
    """MATLAB Fuzzy Logic Toolbox .fis files."""


@fis.command("import")
@click.argument("file", type=click.Path(exists=True, dir_okay=False))
@click.option("--out", "out", required=True, type=click.Path(dir_okay=False),
              help="SPEC.py (a Python SPEC with SYSTEM and CONTROLLER) or plan.json")
@click.option("--sample-time", default=0.01, show_default=True, type=float,
              help="sample time of the controller around the system")
@click.option("--resolution", default=101, show_default=True, type=int,
              help="output samples of a Mamdani system (MATLAB's evalfis default: 101)")
def fis_import(file: str, out: str, sample_time: float, resolution: int) -> None:
    """Import a .fis file as a SPEC (Python) or a plan.json of a controller around it."""
    f = sf.load_fis(file, resolution)
    dest = Path(out)
    if dest.suffix == ".json":
        ctrl = sf.fis_controller(f.system, sample_time, output=f.output_name)
        dest.write_text(ctrl.lower().json)
    elif dest.suffix == ".py":
        dest.write_text(spec_source(f, Path(file).name, sample_time))
    else:
        raise sf.DescriptionError("--out", out, "must end in .py or .json")
    _log(f"{f.system.name}: {dest}")


@fis.command("export")
@click.argument("spec", type=click.Path(exists=True, dir_okay=False))
@click.option("--system", "system", default=None, help="the fuzzy system (when SPEC has several)")
@click.option("--out", "out", required=True, type=click.Path(dir_okay=False))
@click.option("--output-name", default="y", show_default=True,
              help="name of a TSK system's output variable (Mamdani systems have their own)")
@click.option("--any-resolution", is_flag=True,
              help="export a Mamdani system of another resolution than MATLAB's 101 samples")
def fis_export(spec: str, system: str | None, out: str, output_name: str,
               any_resolution: bool) -> None:
    """Export a fuzzy system of SPEC as a MATLAB .fis file."""
    fs = sf.load_spec(spec).system(system)
    path = sf.write_fis(fs, out, output_name=output_name, any_resolution=any_resolution)
    _log(f"{fs.name}: {path}")


@main.group()
def plant() -> None:
    """Plant models: fmus/NAME of the project, or plant folders (plant.json + C) anywhere."""


@plant.command("build")
@click.argument("name")
@click.option("--fmi", "fmi_version", default="2", type=click.Choice(["2", "3"]), show_default=True)
@click.option("--out", "out", default=None, type=click.Path(),
              help="an X.fmu file, or a directory to write NAME.fmu into (default: the build cache)")
@_PLATFORMS_OPTION
def plant_build(name: str, fmi_version: str, out: str | None, platforms: str) -> None:
    """Build the plant NAME (fmus/NAME) or the plant folder NAME (a path) into an FMU."""
    folder = Path(name) if Path(name, "plant.json").is_file() else None
    plant_name = folder.resolve().name if folder is not None else name
    out_path = Path(out) if out and out.lower().endswith(".fmu") else None
    out_dir = Path(out) if out and out_path is None else None
    path = sf.build_plant_fmu(plant_name, out_dir, fmi_version=int(fmi_version), folder=folder,
                              out_path=out_path, platforms=platforms)
    click.echo(str(path))


@plant.command("new")
@click.argument("name")
@click.option("--dir", "parent", default=".", show_default=True, type=click.Path(file_okay=False),
              help="write the plant folder DIR/NAME")
def plant_new(name: str, parent: str) -> None:
    """Write a commented plant skeleton DIR/NAME (plant.json + model.c) that builds as it is."""
    folder = sf.new_plant(name, parent)
    _log(f"{name}: wrote {folder}; build it with `smfc plant build {folder}`, use it in a spec "
         f"with Plant.dir({str(folder)!r})")
    click.echo(str(folder))


_PARAM_OPTION = click.option(
    "--param", "params", multiple=True, metavar="NAME=LO:HI[:N]",
    help="a tunable controller parameter (plant parameters: plant.NAME) and its interval; N "
         "grid values (repeatable)")
_SCHEDULER_OPTION = click.option(
    "--scheduler", default=None, metavar="ADDRESS",
    help="run the evaluations on this Dask scheduler (default: $SMFC_DASK_SCHEDULER, else "
         "local processes)")
_WORKERS_OPTION = click.option("--workers", default=None, type=int,
                               help="local processes (default: the CPU count; 1: this process)")
_MASTER_OPTION = click.option("--master", default="c", type=click.Choice(["fmu", "c", "sil"]),
                              show_default=True,
                              help="c: the FMUs on the compiled master (as smfc run); fmu: the "
                                   "same FMUs on the Python master; sil: the cffi build of the "
                                   "controller (float64)")


@main.command()
@click.argument("spec", type=click.Path(exists=True, dir_okay=False))
@click.option("--run", "run_name", required=True, help="the experiment run to sweep")
@_PARAM_OPTION
@click.option("--sample", "method", default="grid", type=click.Choice(["grid", "random", "lhs"]),
              show_default=True)
@click.option("--n", "n", default=None, type=int, help="points of --sample random|lhs")
@click.option("--seed", default=0, show_default=True, type=int)
@click.option("--out", "out", required=True, type=click.Path(file_okay=False))
@click.option("--no-plots", is_flag=True, help="write no PNG plots")
@_SCHEDULER_OPTION
@_WORKERS_OPTION
@_MASTER_OPTION
def sweep(spec: str, run_name: str, params: tuple[str, ...], method: str, n: int | None,
          seed: int, out: str, no_plots: bool, scheduler: str | None, workers: int | None,
          master: str) -> None:
    """Every closed-loop metric of a run over a grid or a seeded sample of its parameters (one
    build for all points): sweep.csv (and .parquet with pyarrow), sweep.png, heat maps."""
    job = sf.make_job(spec, run_name, master)
    dims = resolve(job.load()[1], [parse_dimension(p) for p in params])
    res = sf.sweep(job, dims, method, n, seed, out, scheduler, workers,
                    Bar(f"sweep {run_name}").update, plot=not no_plots)
    for path in res.files:
        click.echo(str(path))


@main.command()
@click.argument("spec", type=click.Path(exists=True, dir_okay=False))
@click.option("--run", "run_name", required=True, help="the experiment run to tune")
@_PARAM_OPTION
@click.option("--objectives", default="iae,chattering,reaching_time", show_default=True,
              help="comma-separated closed-loop metrics to minimise, or g1, g2 (9.1)")
@click.option("--generations", default=10, show_default=True, type=int)
@click.option("--population", default=20, show_default=True, type=int)
@click.option("--seed", default=0, show_default=True, type=int)
@click.option("--algorithm", default="nsga2", type=click.Choice(list(ALGORITHMS)),
              show_default=True)
@click.option("--delta1", default=None, type=float,
              help="d1 of g1 (9.1) [s] (default: the baseline's reaching time)")
@click.option("--delta2", default=None, type=float,
              help="d2 of g2 (9.1) (default: the baseline's chattering)")
@click.option("--out", "out", required=True, type=click.Path(file_okay=False))
@click.option("--resume", is_flag=True, help="continue the campaign checkpointed in --out")
@_SCHEDULER_OPTION
@_WORKERS_OPTION
@_MASTER_OPTION
def tune(spec: str, run_name: str, params: tuple[str, ...], objectives: str, generations: int,
         population: int, seed: int, algorithm: str, delta1: float | None,
         delta2: float | None, out: str, resume: bool, scheduler: str | None,
         workers: int | None, master: str) -> None:
    """Multi-objective tuning with pymoo: pareto.csv/.png, hypervolume.csv/.png,
    evaluations.csv, a checkpoint per generation and the chosen (knee) design in design/."""
    job = sf.make_job(spec, run_name, master)
    dims = resolve(job.load()[1], [parse_dimension(p) for p in params])
    names = [o.strip() for o in objectives.split(",") if o.strip()]
    res = sf.tune(job, dims, names, generations, population, seed, out, algorithm, resume,
                   scheduler, workers, Bar(f"tune {run_name}").update, delta1, delta2,
                   on_generation=lambda g: _log(f"generation {g}/{generations} checkpointed"))
    click.echo(json.dumps({"chosen": res.front[res.chosen], "baseline": res.baseline,
                           "front_size": len(res.front),
                           "hypervolume": res.hypervolume}, indent=2, sort_keys=True))


if __name__ == "__main__":  # pragma: no cover
    main()
