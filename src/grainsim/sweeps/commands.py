"""The ``grainsim sweep``, ``plot`` and ``criterion`` commands.

    grainsim sweep [run] SWEEP.yaml [--workers N] [--scheduler tcp://HOST:PORT [--connect-timeout S]]
                   [--out DIR] [--retry-failed]
                      [--checkpoint-every T] [--reuse DIR ...] [--quiet]
    grainsim sweep export DIR --csv FILE [--status STATUS]
    grainsim sweep status DIR [DIR ...]
    grainsim plot DIR --figure NAME --out PNG [--where KEY=VALUE ...] [--chain-length L]
    grainsim criterion --beta B --velocity V (--chain-grains N | --chain-length L | --mean-contacts C | --aggregate FILE) [--json]

Only argparse is imported when the parser is built; the work is imported on
use. Bad input raises a :class:`grainsim.errors.UserError` (ConfigError,
UsageError, ...) or ValueError, which ``grainsim``'s main() turns into exit
status 2. ``grainsim sweep`` exits with 1 when runs failed.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from grainsim.errors import UsageError

SWEEP_USAGE = """grainsim sweep [run] SWEEP.yaml [--workers N] [--scheduler tcp://HOST:PORT [--connect-timeout S]] [--out DIR] [--retry-failed]
                      [--checkpoint-every T] [--reuse DIR ...] [--quiet]
       grainsim sweep export DIR --csv FILE
       grainsim sweep status DIR [DIR ...]"""


def _run_options_given(args) -> list[str]:
    """The options of a sweep run given on the command line, as flags."""
    given = [f"--{k.replace('_', '-')}" for k in ("workers", "scheduler", "out", "reuse", "checkpoint_every")
             if getattr(args, k) is not None]
    return given + [f"--{k.replace('_', '-')}" for k in ("retry_failed", "quiet") if getattr(args, k)]


def _cmd_sweep(args) -> int:
    target = list(args.target)
    if target[0] == "export":
        if len(target) != 2:
            raise UsageError("usage: grainsim sweep export DIR --csv FILE")
        if not args.csv:
            raise UsageError("grainsim sweep export needs --csv FILE")
        given = _run_options_given(args)
        if given:
            raise UsageError(f"grainsim sweep export takes --csv and --status, not {', '.join(given)}")
        args.directory = target[1]
        return _sweep_export(args)
    if target[0] == "status":
        if len(target) < 2:
            raise UsageError("usage: grainsim sweep status DIR [DIR ...]")
        given = _run_options_given(args) + (["--csv"] if args.csv else []) + (["--status"] if args.status else [])
        if given:
            raise UsageError(f"grainsim sweep status takes results directories only, not {', '.join(given)}")
        return _sweep_status(target[1:])
    if target[0] == "run":
        target = target[1:]
    if len(target) != 1:
        raise UsageError(f"usage: {SWEEP_USAGE}")
    if args.csv or args.status:
        raise UsageError("--csv and --status belong to grainsim sweep export DIR --csv FILE")
    args.sweep = target[0]
    return _sweep_run(args)


def _sweep_run(args) -> int:
    from rich.console import Console

    from grainsim.sweeps.driver import run_sweep
    from grainsim.sweeps.spec import load_sweep

    console = Console(stderr=True, soft_wrap=True)
    spec = load_sweep(args.sweep)
    out = Path(args.out or Path("sweeps") / spec.name)
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be at least 1, got {args.workers}")
    every = args.checkpoint_every
    if every is not None and not (math.isfinite(every) and every > 0):
        raise UsageError(f"--checkpoint-every must be a time above 0 (T_n), got {every!r}")
    if every is not None and args.scheduler:
        raise UsageError("--checkpoint-every needs local workers: a Dask worker runs in a temporary directory")
    if args.scheduler:
        from grainsim.sweeps.cluster import DaskBackend

        def make_backend():
            return DaskBackend(args.scheduler, timeout=args.connect_timeout, wait_for_workers=args.connect_timeout)

        where = f"Dask scheduler {args.scheduler}"
    else:
        from grainsim.sweeps.local import LocalBackend, default_workers

        workers = args.workers or default_workers()

        def make_backend():
            return LocalBackend(workers)

        where = f"{workers} local worker process{'es' if workers > 1 else ''}"
    console.print(f"sweep [bold]{spec.name}[/]: {len(spec.points)} points ({spec.mode} of "
                  f"{', '.join(','.join(a.keys) for a in spec.axes) or 'no axes'}) on {where}; results in {out}/",
                  highlight=False)
    try:
        report = run_sweep(spec, out, make_backend, retry_failed=args.retry_failed, progress=not args.quiet,
                           console=console, checkpoint_every=every, reuse=args.reuse or ())
    except KeyboardInterrupt:
        console.print(f"[yellow]interrupted[/]: finished runs are in {out / 'results.sqlite'}; "
                      "the same command resumes the sweep", highlight=False)
        return 130
    console.print(
        f"{report.done} run{'s' if report.done != 1 else ''} done, {report.failed} failed, "
        f"{report.skipped_done} skipped (done before), {report.adopted} adopted from their run directories"
        + (f", {report.reused} taken from the stores of --reuse" if args.reuse else "")
        + (f", {report.skipped_failed} failed before (use --retry-failed)" if report.skipped_failed else "")
        + f"; {report.seconds:.1f} s",
        highlight=False,
    )
    for label, error in report.failures[:10]:
        console.print(f"[red]failed[/] {label}: {error}", highlight=False)
    console.print(f"results: {out / 'results.sqlite'} (grainsim sweep export {out} --csv FILE)", highlight=False)
    return 0 if report.ok else 1


def _sweep_export(args) -> int:
    from grainsim.sweeps.export import export_csv

    rows = export_csv(args.directory, args.csv, status=args.status)
    print(f"{rows} rows written to {args.csv}", file=sys.stderr)
    return 0


def _sweep_status(directories) -> int:
    from grainsim.sweeps.status import format_status, results_directories, sweep_status

    found = [d for given in directories for d in results_directories(given)]
    print("\n".join(format_status(sweep_status(d)) for d in found))
    return 0


def _cmd_plot(args) -> int:
    from grainsim.sweeps.figures import FIGURES, plot

    if args.list:
        for name, figure in FIGURES.items():
            print(f"{name:16s} {figure.doc}")
        return 0
    if not args.directory or not args.figure or not args.out:
        raise UsageError("grainsim plot needs DIR, --figure NAME and --out PNG (or --list)")
    info = plot(args.directory, args.figure, args.out, where=args.where, chain_length=args.chain_length)
    print(f"{args.out}: {info}", file=sys.stderr)
    return 0


def _cmd_criterion(args) -> int:
    from grainsim.sweeps.criterion import criterion_report, format_report
    from grainsim.validators import positive_argument

    positive_argument("--radius", args.radius, "m")

    report = criterion_report(
        beta=args.beta, velocity=args.velocity, chain_grains=args.chain_grains, chain_length=args.chain_length,
        mean_contacts=args.mean_contacts, aggregate=args.aggregate, radius=args.radius, loop_gap=args.loop_gap,
    )
    if args.json:
        print(json.dumps(report, indent=2, sort_keys=True))
    else:
        print(format_report(report))
    return 0


def add_sweep_parsers(sub) -> None:
    """Add ``sweep``, ``plot`` and ``criterion`` to the ``grainsim`` subparsers ``sub``."""
    s = sub.add_parser(
        "sweep", usage=SWEEP_USAGE,
        help="run or resume a parameter sweep; 'sweep export' writes CSV, 'sweep status' says where it stands (docs/sweeps.md)",
        description="Run (or resume) the sweep SWEEP.yaml, export the results store of DIR as CSV, or say where the "
                    "sweeps of DIR ... stand.",
    )
    s.add_argument("target", nargs="+", metavar="SWEEP.yaml | export DIR | status DIR ...",
                   help="a sweep file, or 'export' and a results directory, or 'status' and results directories")
    s.add_argument("--workers", type=int, default=None, help="local worker processes (default: number of cores)")
    s.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on this Dask scheduler instead of locally")
    s.add_argument("--connect-timeout", type=float, default=30.0, metavar="S",
                   help="seconds to wait for the Dask scheduler, and again for its first worker (default 30)")
    s.add_argument("--out", help="results directory (default sweeps/<sweep name>)")
    s.add_argument("--retry-failed", action="store_true", help="run the failed points again")
    s.add_argument("--checkpoint-every", type=float, metavar="T",
                   help="every run writes a checkpoint every T time units (T_n); a run started again after a kill "
                        "continues from it (local workers)")
    s.add_argument("--reuse", action="append", metavar="DIR",
                   help="take a point's run from the results store in DIR when it holds it done (same point id: "
                        "same resolved config) instead of running it again; repeatable")
    s.add_argument("--quiet", action="store_true", help="no progress display")
    s.add_argument("--csv", metavar="FILE", help="export: the CSV file to write")
    s.add_argument("--status", choices=("done", "failed", "pending", "running"), help="export: only rows with this status")
    s.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("plot", help="the source's figures from a sweep's results (docs/sweeps.md)")
    p.add_argument("directory", nargs="?", help="results directory of a sweep")
    p.add_argument("--figure", help="figure name (--list shows them)")
    p.add_argument("--out", help="PNG file to write")
    p.add_argument("--where", action="append", default=[], metavar="KEY=VALUE",
                   help="only runs with this value (beta, velocity, xi_c, vg, growth_xi_c, generator, grains, or a dotted config key)")
    p.add_argument("--chain-length", type=float, default=None, metavar="L",
                   help="figure criterion: chain length L in R for runs whose mean contacts give no N (default 100)")
    p.add_argument("--list", action="store_true", help="list the figures")
    p.set_defaults(func=_cmd_plot)

    c = sub.add_parser("criterion", help="the analytic bouncing criterion F_c/F_max (SPEC section 7, docs/sweeps.md)")
    c.add_argument("--beta", type=float, required=True, help="sintering degree a/R")
    c.add_argument("--velocity", type=float, required=True, metavar="V", help="collision velocity Vc (m/s)")
    group = c.add_mutually_exclusive_group(required=True)
    group.add_argument("--chain-grains", type=float, metavar="N", help="grains per chain N")
    group.add_argument("--chain-length", type=float, metavar="L", help="chain length L in units of R (the source: 100)")
    group.add_argument("--mean-contacts", type=float, metavar="C", help="mean contacts per grain (N from Eq. 16)")
    group.add_argument("--aggregate", metavar="FILE", help="aggregate file: N from its mean contacts and its loops")
    c.add_argument("--radius", type=float, default=0.1e-6, help="grain radius R (m), default 0.1e-6")
    c.add_argument("--loop-gap", type=float, default=0.0, metavar="G",
                   help="with --aggregate: also close loops through pairs whose surfaces are less than G R apart (default 0)")
    c.add_argument("--json", action="store_true")
    c.set_defaults(func=_cmd_criterion)
