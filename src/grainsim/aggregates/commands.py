"""The ``grainsim aggregate`` commands: make, info, plot, set.

    grainsim aggregate make bcca --grains N --seed S --out FILE [--model jkr] [--dimensions 2|3]
    grainsim aggregate make bpca --grains N --seed S --out FILE [--model jkr] [--dimensions 2|3]
    grainsim aggregate make compacted --growth-velocity V [--xi-c X] [--grains N] [--seed S] --out FILE [--dimensions 2|3]
    grainsim aggregate info FILE [--json]
    grainsim aggregate plot FILE --out PNG [--title TEXT]
    grainsim aggregate set [--out DIR] [--quick]

Files are in the aggregate format of :mod:`grainsim.aggregates.files`.
Compacted aggregates go through the on-disk cache of
:mod:`grainsim.generators.compacted`. Bad input raises ValueError with a
one-line message (a :class:`grainsim.errors.UsageError` for a bad argument),
which ``grainsim``'s main() turns into exit status 2.
Only argparse is imported at parser-building time; the work is imported on use.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

from grainsim.errors import UsageError

DEFAULT_RADIUS = 0.1e-6

SET_BCCA_SEEDS = (1, 2, 3, 4, 5)
SET_COMPACTED = {2.0e-10: (1.0, 2.0, 3.0, 4.0, 5.0, 7.5, 10.0, 15.0, 20.0), 30.0e-10: (1.0, 3.0, 5.0, 10.0, 15.0, 20.0)}
"""The source's aggregate set (SPEC section 5): xi_c (m) -> growth velocities (m/s)."""
SET_GRAINS = 1024
SET_COMPACTED_SEED = 1
"""Seed of every compacted aggregate of the set (one aggregate per Vg; the same
random orientations and impact parameters at every Vg, so the set differs by Vg only)."""

GROWTH_KEYS = (
    "lost_grains", "rules", "collisions", "retries", "effective_growth_velocity", "growth_energy_ratio",
    "effective_growth_energy_ratio", "all_settled", "wall_seconds",
)
"""Provenance keys of a compacted aggregate that ``aggregate info`` shows (docs/aggregates.md)."""
LEVEL_KEYS = (
    "level", "merges", "grains_out", "rules", "collisions", "retries", "velocity_min", "grazing_mean", "lost_grains",
)
"""Per-level provenance keys that ``aggregate info`` shows."""

QUICK_GRAINS = 32
QUICK_COMPACTED = {2.0e-10: (1.0, 10.0), 30.0e-10: (10.0,)}
"""The ``--quick`` set: same kinds, small aggregates and a few velocities (for tests)."""


# --------------------------------------------------------------------------- parser


def add_aggregate_parser(sub) -> None:
    """Add the ``aggregate`` command group to the ``grainsim`` subparsers ``sub``."""
    agg = sub.add_parser("aggregate", help="make, inspect and draw aggregates (docs/aggregates.md)")
    asub = agg.add_subparsers(dest="aggregate_command", required=True, metavar="{make,info,plot,set}")

    make = asub.add_parser("make", help="make an aggregate and write it to a file")
    msub = make.add_subparsers(dest="generator", required=True, metavar="{bcca,bpca,compacted}")
    for name, text in (("bcca", "ballistic cluster-cluster (2^k grains)"), ("bpca", "ballistic particle-cluster")):
        g = msub.add_parser(name, help=text)
        g.add_argument("--grains", type=int, default=1024, help="number of grains (default 1024)")
        g.add_argument("--seed", type=int, default=1, help="random seed (default 1)")
        g.add_argument(
            "--model", default="jkr",
            help="contacts at the rest distance of this contact model (default jkr: 2R - delta_0; sinter: 2R)",
        )
        _common_make_arguments(g)
    c = msub.add_parser("compacted", help="BCCA hierarchy with every merge a JKR collision at Vg (cached)")
    c.add_argument("--growth-velocity", type=float, required=True, metavar="V", help="growth velocity Vg (m/s)")
    c.add_argument("--xi-c", type=float, default=2.0e-10, help="critical rolling displacement (m, default 2e-10)")
    c.add_argument("--grains", type=int, default=1024, help="grains, a power of two (default 1024)")
    c.add_argument("--seed", type=int, default=1, help="random seed (default 1)")
    c.add_argument("--dt-factor", type=float, default=0.1, help="time step / shortest spring period (default 0.1)")
    c.add_argument("--retries", type=int, default=8,
                   help="further collisions at Vg, each with a new draw, after the first came apart (default 8)")
    c.add_argument("--fallback", choices=("slower", "largest"), default="slower",
                   help="when every try at Vg came apart: slower velocities, then first touch (default), "
                   "or the largest product (grains lost)")
    c.add_argument("--no-cache", action="store_true", help="neither read nor write the aggregate cache")
    c.add_argument("--quiet", action="store_true", help="no progress bars")
    _common_make_arguments(c)
    make.set_defaults(func=cmd_make)

    info = asub.add_parser("info", help="statistics of an aggregate file")
    info.add_argument("file")
    info.add_argument("--json", action="store_true", help="print JSON (keys: docs/aggregates.md)")
    info.set_defaults(func=cmd_info)

    plot = asub.add_parser("plot", help="PNG picture: grains as circles, contacts as lines (3D: seen from +z, "
                           "shaded by depth)")
    plot.add_argument("file")
    plot.add_argument("--out", required=True, help="PNG file to write")
    plot.add_argument("--title", default=None)
    plot.set_defaults(func=cmd_plot)

    st = asub.add_parser("set", help="make the source's aggregate set (5 BCCA, 15 compacted), cached, with an index")
    st.add_argument("--out", default=None, help="directory (default <cache>/aggregates/set or set-quick)")
    st.add_argument("--quick", action="store_true", help=f"small version: {QUICK_GRAINS} grains, a few Vg (for tests)")
    st.add_argument("--quiet", action="store_true", help="no progress bars")
    st.set_defaults(func=cmd_set)


def _common_make_arguments(g) -> None:
    g.add_argument("--out", required=True, help="aggregate file to write (.npz format)")
    g.add_argument("--radius", type=float, default=DEFAULT_RADIUS, help="grain radius R (m, default 1e-7)")
    g.add_argument("--material", default="ice", help="material name (default ice)")
    g.add_argument("--dimensions", type=int, choices=(2, 3), default=2,
                   help="2: discs in the plane (default); 3: spheres")


# --------------------------------------------------------------------------- helpers


def _console():
    from rich.console import Console

    return Console(stderr=True)


def _material(name: str):
    from grainsim.material import MATERIALS

    if name not in MATERIALS:
        raise UsageError(f"unknown material {name!r} (known: {', '.join(sorted(MATERIALS))})")
    return MATERIALS[name]


def _check_make_arguments(args) -> None:
    """What the generators would only find out later (or never: 2^40 grains): refused up front."""
    from grainsim.io import check_output_path
    from grainsim.memory import too_large
    from grainsim.validators import STABLE_DT_FACTOR, check_seed, positive_argument

    check_output_path(args.out)
    positive_argument("--radius", args.radius, "m")
    if args.grains < 1:
        raise UsageError(f"--grains must be at least 1, got {args.grains}")
    problem = too_large(args.grains)
    if problem:
        raise UsageError(f"--grains {args.grains}: {problem}")
    try:
        check_seed(args.seed, "--seed")
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    if args.generator == "compacted":
        positive_argument("--growth-velocity", args.growth_velocity, "m/s")
        positive_argument("--xi-c", args.xi_c, "m")
        if not 0 < args.dt_factor < STABLE_DT_FACTOR:
            raise UsageError(f"--dt-factor must lie in (0, 1/pi = {STABLE_DT_FACTOR:.4f}) (stability), got {args.dt_factor!r}")


def _load(path: str):
    from grainsim.aggregates import load_aggregate

    return load_aggregate(path)


def _json_ready(value):
    """NaN and inf are not JSON: write them as null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    return value


def summary(agg, path=None) -> dict:
    """What ``aggregate info --json`` prints: the statistics of
    :func:`grainsim.aggregates.info` plus how the aggregate was made."""
    from grainsim.aggregates import info

    prov = agg.provenance
    out = {**info(agg), "generator": prov.get("generator"), "seed": prov.get("seed")}
    out.update({key: prov[key] for key in GROWTH_KEYS if key in prov})
    if "levels" in prov and "rules" in prov:
        out["levels"] = [{key: level[key] for key in LEVEL_KEYS} for level in prov["levels"]]
    if path is not None:
        out["file"] = str(path)
    return _json_ready(out)


def make_compacted_file(grains, growth_velocity, xi_c, seed, radius, material, cache=True, progress=True,
                        label=None, **options):
    """A compacted aggregate through the cache; ``options`` are further CompactedParams
    (dt_factor, retries, fallback, ...). Returns (aggregate, cache hit, seconds)."""
    from grainsim.generators.compacted import CompactedParams, CompactionProgress, compacted_cached

    params = CompactedParams(grains=grains, growth_velocity=growth_velocity, xi_c=xi_c, seed=seed, **options)
    t0 = time.perf_counter()
    if progress:
        label = label or f"Vg {growth_velocity:g} m/s"
        with CompactionProgress(label=label, console=_console()) as bar:
            agg, _, hit = compacted_cached(params, radius, material, progress=bar, cache=cache)
    else:
        agg, _, hit = compacted_cached(params, radius, material, cache=cache)
    return agg, hit, time.perf_counter() - t0


def _ballistic(generator: str, grains: int, seed: int, radius: float, material, model: str, dimensions: int = 2):
    from grainsim.aggregates import bcca, bpca
    from grainsim.registry import registry

    record = registry().get("contact model", model)
    distance = record.rest_distance(record.default_params(), material, radius, radius)
    return (bcca if generator == "bcca" else bpca)(grains, radius, distance, seed, dimensions)


# --------------------------------------------------------------------------- commands


def cmd_make(args) -> int:
    from grainsim.aggregates import save_aggregate

    _check_make_arguments(args)
    radius = args.radius
    material = _material(args.material)
    t0 = time.perf_counter()
    hit = False
    if args.generator == "compacted":
        agg, hit, _ = make_compacted_file(
            args.grains, args.growth_velocity, args.xi_c, args.seed, radius, material,
            cache=not args.no_cache, progress=not args.quiet,
            dt_factor=args.dt_factor, retries=args.retries, fallback=args.fallback, dimensions=args.dimensions,
        )
    else:
        agg = _ballistic(args.generator, args.grains, args.seed, radius, material, args.model, args.dimensions)
    save_aggregate(agg, args.out)
    s = summary(agg)
    how = "from the cache" if hit else f"made in {time.perf_counter() - t0:.2f} s"
    _console().print(
        f"wrote {args.out}: {s['grains']} grains, {s['mean_contacts_per_grain']:.3f} contacts/grain, "
        f"Rg = {s['gyration_radius_R']:.2f} R ({how})",
        highlight=False,
    )
    return 0


def cmd_info(args) -> int:
    agg = _load(args.file)
    s = summary(agg, args.file)
    if args.json:
        print(json.dumps(s, indent=2, sort_keys=True))
        return 0
    from rich.console import Console
    from rich.table import Table

    table = Table(title=str(args.file))
    table.add_column("key")
    table.add_column("value", justify="right")
    for key, value in s.items():
        if key in ("file", "levels"):
            continue
        if isinstance(value, dict):
            value = ", ".join(f"{k} {v}" for k, v in value.items())
        table.add_row(key, _cell(value))
    console = Console()
    console.print(table)
    if s.get("levels"):
        console.print(_levels_table(s["levels"]))
    return 0


def _cell(value) -> str:
    return "n/a" if value is None else (f"{value:.4g}" if isinstance(value, float) else str(value))


def _levels_table(levels):
    """The completion rule per level of a compacted aggregate: which rule made each merge."""
    from rich.table import Table

    from grainsim.generators.merge import RULES

    table = Table(title="merges per level (docs/aggregates.md, completion rule)")
    for name in ("level", "merges", "grains out", *RULES, "collisions", "retries", "slowest V (m/s)", "grazing", "lost"):
        table.add_column(name, justify="right")
    for level in levels:
        table.add_row(
            *(str(level[key]) for key in ("level", "merges", "grains_out")),
            *(str(level["rules"][rule]) for rule in RULES),
            *(_cell(level[key]) for key in ("collisions", "retries", "velocity_min", "grazing_mean", "lost_grains")),
        )
    return table


def cmd_plot(args) -> int:
    from grainsim.aggregates import plot_aggregate

    agg = _load(args.file)
    if not str(args.out).lower().endswith(".png"):
        raise UsageError(f"--out must name a .png file, got {args.out!r}")
    plot_aggregate(agg, args.out, title=args.title)
    _console().print(f"wrote {args.out}", highlight=False)
    return 0


def set_plan(quick: bool) -> list[dict]:
    """What ``aggregate set`` makes: one entry per aggregate (name, generator, parameters)."""
    grains = QUICK_GRAINS if quick else SET_GRAINS
    table = QUICK_COMPACTED if quick else SET_COMPACTED
    plan = [
        {"name": f"bcca_N{grains}_seed{seed}", "generator": "bcca", "grains": grains, "seed": seed}
        for seed in SET_BCCA_SEEDS
    ]
    for xi_c, velocities in table.items():
        for vg in velocities:
            plan.append(
                {
                    "name": f"compacted_N{grains}_xi{xi_c * 1e10:g}A_vg{vg:g}",
                    "generator": "compacted",
                    "grains": grains,
                    "seed": SET_COMPACTED_SEED,
                    "growth_velocity": vg,
                    "xi_c": xi_c,
                }
            )
    return plan


def cmd_set(args) -> int:
    from grainsim import __version__
    from grainsim.aggregates import save_aggregate
    from grainsim.generators.compacted import aggregate_cache
    from grainsim.io import write_json
    from grainsim.material import MATERIALS
    from grainsim.outdir import ensure_directory

    material = MATERIALS["ice"]
    radius = DEFAULT_RADIUS
    out = ensure_directory(Path(args.out) if args.out else aggregate_cache() / ("set-quick" if args.quick else "set"),
                           "a directory for the aggregate set")
    console = _console()
    entries = []
    plan = set_plan(args.quick)
    for k, item in enumerate(plan, 1):
        t0 = time.perf_counter()
        hit = False
        if item["generator"] == "bcca":
            agg = _ballistic("bcca", item["grains"], item["seed"], radius, material, "jkr")
        else:
            agg, hit, _ = make_compacted_file(
                item["grains"], item["growth_velocity"], item["xi_c"], item["seed"], radius, material,
                progress=not args.quiet, label=f"[{k}/{len(plan)}] {item['name']}",
            )
        seconds = time.perf_counter() - t0
        path = out / f"{item['name']}.npz"
        save_aggregate(agg, path)
        stats = summary(agg)
        parameters = {key: value for key, value in item.items() if key not in ("name", "generator")}
        entries.append(
            {
                "name": item["name"],
                "file": str(path.resolve()),
                "generator": item["generator"],
                "parameters": parameters,
                "cached": hit,
                "seconds": seconds,
                "info": stats,
                "wall_seconds_to_make": agg.provenance.get("wall_seconds"),
            }
        )
        rules = stats.get("rules")
        console.print(
            f"[{k}/{len(plan)}] {item['name']}: {stats['grains']} grains, "
            f"{stats['mean_contacts_per_grain']:.3f} contacts/grain"
            + (", merges: " + ", ".join(f"{n} {rule}" for rule, n in rules.items() if n) if rules else "")
            + (" (cached)" if hit else f" ({seconds:.1f} s)"),
            highlight=False,
        )
    index = {
        "grainsim_version": __version__,
        "quick": bool(args.quick),
        "radius_m": radius,
        "material": "ice",
        "aggregates": entries,
    }
    write_json(out / "index.json", _json_ready(index))
    console.print(f"index: {out / 'index.json'}", highlight=False)
    return 0
