"""The ``grainsim`` command line: run, plugins, constants, aggregate, sweep,
plot, criterion, validation.

Errors are reported in one place, :func:`main`, as one line on stderr:
a :class:`grainsim.errors.UserError` (config, input file, output location,
resume, usage) or another ``ValueError`` (a library function refusing an
argument) exits with status 2; a run that fails
(:class:`grainsim.simulation.SimulationError`, with where its last good
state was saved) or anything unforeseen (a bug: ``internal error``) with 1;
an interrupt with 130. ``GRAINSIM_DEBUG=1`` prints the traceback as well.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import traceback
from pathlib import Path

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from grainsim.errors import SimulationError, UsageError, UserError

console = Console(stderr=True)


def _cmd_run(args) -> int:
    from grainsim.config import load_config

    if args.resume:
        from grainsim.api import resume

        given = [flag for flag, value in (("CONFIG", args.config), ("--out", args.out), ("--set", args.set),
                                          ("--overwrite", args.overwrite)) if value]
        if given:
            raise UsageError(f"--resume DIR continues the run in DIR with its own config; it takes no {', '.join(given)}")

        out = Path(args.resume)
        result = resume(out, progress=not args.quiet, checkpoint_every=args.checkpoint_every)
    else:
        if args.config is None:
            raise UsageError("grainsim run needs a CONFIG file (or --resume DIR)")
        config = load_config(args.config, overrides=args.set)
        from grainsim.api import run

        out = Path(args.out or config.output.directory or Path("runs") / Path(args.config).stem)
        result = run(config, out=out, progress=not args.quiet, checkpoint_every=args.checkpoint_every,
                     overwrite=args.overwrite)
    s = result.summary
    console.print(
        f"[green]done[/]: {s['steps']} steps of {s['dt_s']:.3g} s ({s['simulated_time_tn']:.0f} T_n) "
        f"in {s['wall_seconds']:.1f} s; energy balance error {s['energy_balance_error']:.2e}"
    )
    if "outcome" in s:
        sticking = f", sticking efficiency {s['sticking_efficiency']:.3f}" if "sticking_efficiency" in s else ""
        provisional = "" if s.get("outcome_final", True) else (
            f" [yellow](not final: the run ended at {s['simulated_time_tn']:.0f} of {result.config.run.max_time:g} T_n, "
            f"stopped by {s['stopped_by']})[/]")
        console.print(f"outcome: [bold]{s['outcome']}[/]{sticking}{provisional}")
        if s.get("collided") is False:
            console.print("[yellow]the aggregates never touched (no contact formed in the run): a miss, not a collision[/]")
    console.print(f"results in {out}/ (summary.json, config.resolved.yaml)")
    return 0


def _cmd_plugins(args) -> int:
    import attrs

    from grainsim.registry import registry

    reg = registry()
    out = Console()
    for kind in reg.KINDS:
        table = Table(title=f"{kind}s", show_lines=False)
        table.add_column("name", style="bold")
        table.add_column("parameters (default)")
        table.add_column("description")
        for name, record in reg.items(kind):
            params = ", ".join(f"{f.name}={f.default!r}" for f in attrs.fields(record.params))
            table.add_row(name, params or "-", getattr(record, "doc", ""))
        out.print(table)
    return 0


def _cmd_constants(args) -> int:
    from grainsim.constants import constants
    from grainsim.validators import positive_argument

    positive_argument("--radius", args.radius, "m")
    values = constants(material=args.material, radius=args.radius, beta=args.beta, xi_c=args.xi_c)
    if args.json:
        print(json.dumps(values, indent=2))
        return 0
    table = Table(title=f"derived constants ({args.material}, R = {args.radius:g} m), SI units")
    table.add_column("model")
    table.add_column("name")
    table.add_column("value", justify="right")
    for model, entries in values["models"].items():
        for name, value in entries.items():
            table.add_row(model, name, f"{value:.6g}")
    table.add_row("", "time_unit_s", f"{values['time_unit_s']:.6g}")
    Console().print(table)
    return 0


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="grainsim", description="2D and 3D DEM collisions of dust aggregates")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run an experiment config")
    r.add_argument("config", nargs="?", help="YAML config file")
    r.add_argument("--checkpoint-every", type=float, metavar="T", help="write a checkpoint every T time units (T_n)")
    r.add_argument("--resume", metavar="DIR", help="continue the run in DIR from its last checkpoint")
    r.add_argument("--out", help="results directory (default runs/<config name>)")
    r.add_argument("--overwrite", action="store_true",
                   help="replace the results of another config in the results directory (docs/outputs.md)")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a config key")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.set_defaults(func=_cmd_run)
    pl = sub.add_parser("plugins", help="list registered contact models, generators, observers")
    pl.set_defaults(func=_cmd_plugins)
    c = sub.add_parser("constants", help="derived constants of the contact models")
    c.add_argument("--material", default="ice")
    c.add_argument("--radius", type=float, default=0.1e-6, help="grain radius R (m)")
    c.add_argument("--beta", type=float, default=None, help="sintering degree for the neck constants")
    c.add_argument("--xi-c", type=float, default=None, help="critical rolling displacement (m)")
    c.add_argument("--json", action="store_true")
    c.set_defaults(func=_cmd_constants)
    from grainsim.aggregates.commands import add_aggregate_parser

    add_aggregate_parser(sub)
    from grainsim.sweeps.commands import add_sweep_parsers

    add_sweep_parsers(sub)
    from grainsim.validation.commands import add_validation_parser

    add_validation_parser(sub)
    return p


def _report(kind: str, message: str, status: int) -> int:
    if os.environ.get("GRAINSIM_DEBUG", "") not in ("", "0"):
        traceback.print_exc()
    # Escaped: a message quotes user input, which may look like rich markup ('[/x]').
    console.print(f"[red]{kind}[/]: {escape(message)}", highlight=False, soft_wrap=True)
    return status


def main(argv=None) -> int:
    """Run the command line; returns the exit status (module docstring)."""
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except UserError as exc:
        return _report(exc.kind, str(exc), 2)
    except SimulationError as exc:
        return _report("simulation stopped", str(exc), 1)
    except ValueError as exc:
        return _report("error", str(exc), 2)
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        return _report("file error", f"{where}{exc.strerror or exc}", 2)
    except KeyboardInterrupt:
        return _report("interrupted", "stopped by the user", 130)
    except MemoryError:
        return _report("out of memory", "the machine has not enough memory for this; try a smaller case", 1)
    except Exception as exc:  # noqa: BLE001 - a bug: one line, the traceback on request
        return _report("internal error", f"{type(exc).__name__}: {exc} (a bug in grainsim; GRAINSIM_DEBUG=1 shows "
                       "the traceback, please report it)", 1)


if __name__ == "__main__":
    sys.exit(main())
