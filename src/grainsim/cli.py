"""The ``grainsim`` command line: run, plugins, constants, aggregate."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from rich.console import Console
from rich.table import Table

from grainsim.configtools import ConfigError
from grainsim.simulation import SimulationError

console = Console(stderr=True)


def _cmd_run(args) -> int:
    from grainsim.api import run
    from grainsim.config import load_config

    if args.resume:
        from grainsim.api import resume

        out = Path(args.resume)
        result = resume(out, progress=not args.quiet, checkpoint_every=args.checkpoint_every)
    else:
        if args.config is None:
            raise ValueError("grainsim run needs a CONFIG file (or --resume DIR)")
        config = load_config(args.config, overrides=args.set)
        out = Path(args.out or config.output.directory or Path("runs") / Path(args.config).stem)
        result = run(config, out=out, progress=not args.quiet, checkpoint_every=args.checkpoint_every)
    s = result.summary
    console.print(
        f"[green]done[/]: {s['steps']} steps of {s['dt_s']:.3g} s ({s['simulated_time_tn']:.0f} T_n) "
        f"in {s['wall_seconds']:.1f} s; energy balance error {s['energy_balance_error']:.2e}"
    )
    if "outcome" in s:
        console.print(f"outcome: [bold]{s['outcome']}[/], sticking efficiency {s['sticking_efficiency']:.3f}")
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
    p = argparse.ArgumentParser(prog="grainsim", description="2D DEM collisions of dust aggregates")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run an experiment config")
    r.add_argument("config", nargs="?", help="YAML config file")
    r.add_argument("--checkpoint-every", type=float, metavar="T", help="write a checkpoint every T time units (T_n)")
    r.add_argument("--resume", metavar="DIR", help="continue the run in DIR from its last checkpoint")
    r.add_argument("--out", help="results directory (default runs/<config name>)")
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
    return p


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        console.print(f"[red]config error[/]: {exc}", highlight=False, soft_wrap=True)
        return 2
    except (ValueError, KeyError) as exc:
        console.print(f"[red]error[/]: {exc}", highlight=False, soft_wrap=True)
        return 2
    except SimulationError as exc:
        console.print(f"[red]simulation stopped[/]: {exc}", highlight=False, soft_wrap=True)
        return 3


if __name__ == "__main__":
    sys.exit(main())
