"""``grainsim plot DIR --figure NAME --out PNG``: the source's figures from a sweep's results.

Every figure reads the finished runs of the store. Each run is described by
its *facts*, read from its resolved config: ``beta`` (the sintering degree,
beta_0 = 0.1237 for a run without sintering), ``velocity`` (Vc), ``xi_c``
(of the JKR contacts), ``generator`` and ``grains`` (of the first aggregate),
``vg`` and ``growth_xi_c`` (growth velocity and xi_c of a compacted
aggregate), ``dimensions`` (2 or 3, of the scene), and the modelling choices (``CHOICES``: run length, dt factor,
snap-in, sliding stiffness, inertia, shrinkage law, shear lever, damping time,
adhesion hysteresis; as
configured, also where a choice has no effect, e.g. the shrinkage law of an
unsintered run), so that a store of a sensitivity sweep never pools variants.
Runs that agree on every fact that varies in the store are the
runs of one point (seeds, orientations): a figure shows their mean, with the
standard deviation over them (ddof = 1; none for a single run) as error
bars. Facts that vary but are not on a figure's axes make its series (one
line each, e.g. one per beta); ``--where beta=0.7`` keeps only some runs.

Figures are drawn with matplotlib's Agg canvas (no pyplot, no display) and
written atomically.
"""

from __future__ import annotations

import io
import json
import math
from collections import defaultdict
from pathlib import Path
from typing import Callable

import attrs
import numpy as np

from grainsim.configtools import suggest
from grainsim.errors import InputError
from grainsim.io import atomic_output
from grainsim.sweeps.fits import PowerLaw, power_law_fit
from grainsim.sweeps.spec import get_dotted
from grainsim.sweeps.store import json_column, open_store

CHOICES = {
    "max_time": "run.max_time", "dt_factor": "run.dt_factor", "snap_in": "contacts.models.jkr.snap_in",
    "sliding_stiffness": "contacts.models.jkr.sliding_stiffness", "inertia": "grains.inertia",
    "shrinkage_law": "sinter.shrinkage_law", "shear_lever": "sinter.shear_lever", "recontact": "sinter.recontact",
    "damping_time": "contacts.models.jkr.damping_time", "adhesion_hysteresis": "contacts.models.jkr.adhesion_hysteresis",
}
"""Facts of the modelling choices (docs/physics.md, last section) -> their config keys."""

FACTS = ("beta", "velocity", "xi_c", "generator", "grains", "vg", "growth_xi_c", "dimensions", *CHOICES)
FACT_LABELS = {
    "beta": "beta", "velocity": "Vc (m/s)", "xi_c": "xi_c", "generator": "aggregate", "grains": "grains",
    "vg": "Vg (m/s)", "growth_xi_c": "xi_c (growth)", "dimensions": "dimensions", "max_time": "run length (T_n)", "dt_factor": "dt factor",
    "snap_in": "snap-in", "sliding_stiffness": "sliding stiffness", "inertia": "inertia",
    "shrinkage_law": "shrinkage", "shear_lever": "shear lever", "recontact": "re-contact",
    "damping_time": "damping time (s)",
    "adhesion_hysteresis": "adhesion hysteresis",
}
ENERGY_CHANNELS = (
    ("rolling_friction", "rolling friction"),
    ("sliding_friction", "sliding friction"),
    ("twisting_friction", "twisting friction (3D)"),
    ("break_nonsintered", "breaking non-sintered contacts"),
    ("break_sintered_rolling", "breaking necks: rolling"),
    ("break_sintered_sliding", "breaking necks: sliding"),
    ("break_sintered_stretching", "breaking necks: stretching"),
    ("break_sintered_twisting", "breaking necks: twisting (3D)"),
    ("elastic", "elastic (stored)"),
    ("kinetic", "kinetic (translational + rotational)"),
    ("contact_formation", "contact formation (negative)"),
    ("snap_in", "snap-in (dissipated)"),
    ("normal_damping", "normal damping"),
    ("adhesion_hysteresis", "adhesion hysteresis"),
)
MAX_PANELS = 12


@attrs.frozen
class Run:
    facts: dict
    summary: dict
    config: dict


def _compacted_defaults() -> dict:
    from grainsim.generators.compacted import CompactedParams

    return {f.name: f.default for f in attrs.fields(CompactedParams)}


def _choice_defaults() -> dict:
    """Each choice's default, for configs resolved before the option existed."""
    from grainsim.config import GrainsConfig, RunConfig
    from grainsim_jkr.model import JKRParams
    from grainsim_sinter.model import SinterParams

    objects = {"run": RunConfig(), "contacts.models.jkr": JKRParams(), "grains": GrainsConfig(), "sinter": SinterParams()}
    return {fact: getattr(objects[key.rpartition(".")[0]], key.rpartition(".")[2]) for fact, key in CHOICES.items()}


def run_facts(config: dict) -> dict:
    """The facts of a run (module docstring) from its resolved config."""
    from grainsim.material import Material
    from grainsim.scenes import unsintered_beta

    radius = config.get("grains", {}).get("radius", 0.1e-6)
    sinter = config.get("sinter")
    if sinter:
        beta = float(sinter.get("beta"))
    else:
        beta = round(unsintered_beta(Material(**config.get("material", {})), radius), 4)
    scene = config.get("scene", "collision")
    block = config.get(scene) or {}
    aggregates = block.get("aggregates") or [{}]
    first = aggregates[0] if isinstance(aggregates[0], dict) else {}
    generator = first.get("generator")
    vg = growth_xi_c = None
    if generator == "compacted":
        defaults = _compacted_defaults()
        vg = float(first.get("growth_velocity", defaults["growth_velocity"]))
        growth_xi_c = float(first.get("xi_c", defaults["xi_c"]))
    jkr = (config.get("contacts", {}).get("models") or {}).get("jkr") or {}
    defaults = _choice_defaults()
    choices = {fact: get_dotted(config, key, defaults[fact]) for fact, key in CHOICES.items()}
    return {
        "beta": beta,
        "velocity": block.get("velocity"),
        "xi_c": jkr.get("xi_c"),
        "generator": generator,
        "grains": first.get("grains"),
        "vg": vg,
        "growth_xi_c": growth_xi_c,
        "dimensions": int(block.get("dimensions", 2)),
        **choices,
    }


def _matches(run: Run, key: str, raw: str) -> bool:
    from grainsim.yamlfile import parse_value

    wanted = parse_value(raw, f"--where {key}")
    if isinstance(wanted, str):
        try:
            wanted = float(wanted)  # YAML 1.1 reads 2e-10 (no dot) as a string
        except ValueError:
            pass
    value = run.facts[key] if key in FACTS else get_dotted(run.config, key)
    if isinstance(wanted, (int, float)) and isinstance(value, (int, float)) and not isinstance(value, bool):
        return math.isclose(float(value), float(wanted), rel_tol=1e-9, abs_tol=1e-300)
    return value == wanted


def row_facts(store_path, row: dict, config: dict) -> dict:
    """:func:`run_facts` of a store row's decoded ``config``; InputError naming the store and the
    row when the config is not one grainsim wrote."""
    try:
        return run_facts(config)
    except (TypeError, ValueError, AttributeError, KeyError, IndexError) as exc:
        raise InputError(f"{store_path}: row {row['point_id']!r}: the config is not one grainsim wrote ({exc})") from None


def load_runs(directory: str | Path, where: list[str] | None = None) -> list[Run]:
    """The finished runs of a sweep directory, filtered by ``KEY=VALUE`` conditions."""
    with open_store(directory, must_exist=True) as store:
        rows = store.rows("done")
        where_from = store.path
    runs = []
    for r in rows:
        config = json_column(where_from, r, "config")
        runs.append(Run(row_facts(where_from, r, config), json_column(where_from, r, "summary"), config))
    for condition in where or ():
        key, sep, raw = condition.partition("=")
        if not sep:
            raise ValueError(f"--where needs KEY=VALUE, got {condition!r}")
        key = key.strip()
        runs = [r for r in runs if _matches(r, key, raw)]
    if not runs:
        raise ValueError(f"no finished runs in {directory}" + (f" with {' and '.join(where)}" if where else ""))
    return runs


def varying(runs: list[Run]) -> list[str]:
    """Facts that take more than one value over ``runs``."""
    return [f for f in FACTS if len({json.dumps(r.facts[f]) for r in runs}) > 1]


def _fmt(fact: str, value) -> str:
    if value is None:
        return f"{fact} -"
    if fact in ("xi_c", "growth_xi_c"):
        return f"{FACT_LABELS[fact]} = {value * 1e10:g} A"
    if fact == "dimensions":
        return f"{value}D"
    if isinstance(value, float):
        return f"{FACT_LABELS[fact]} = {value:g}"
    return f"{FACT_LABELS[fact]} = {value}"


def summary_value(run: Run, key: str):
    value = get_dotted(run.summary, key)
    if value is None:
        return None
    return float(value)


@attrs.frozen
class Stat:
    x: float
    mean: float
    std: float
    n: int


def group_stats(runs: list[Run], x_of: Callable[[Run], float | None], y_of: Callable[[Run], float | None],
                series_facts: list[str], point_facts: list[str]) -> dict[tuple, list[Stat]]:
    """Series key -> points sorted by x: mean and standard deviation of y over the runs of each point.

    A point is the runs that share the values of ``point_facts``; its x is the
    mean of ``x_of`` over them. Runs whose x or y is None are left out.
    """
    points: dict[tuple, list[tuple[float, float]]] = defaultdict(list)
    for run in runs:
        x, y = x_of(run), y_of(run)
        if x is None or y is None or not (math.isfinite(x) and math.isfinite(y)):
            continue
        key = tuple(json.dumps(run.facts[f]) for f in point_facts)
        points[key].append((x, y))
    out: dict[tuple, list[Stat]] = defaultdict(list)
    index = {f: k for k, f in enumerate(point_facts)}
    for key, values in points.items():
        xs = np.array([v[0] for v in values])
        ys = np.array([v[1] for v in values])
        series = tuple(json.loads(key[index[f]]) for f in series_facts)
        std = float(np.std(ys, ddof=1)) if len(ys) > 1 else 0.0
        # the x of runs that share it exactly (a fact): np.mean of three 0.7 is 0.7000000000000001,
        # which a lookup by the fact's value (energy_vs_beta) would miss
        x = float(xs[0]) if np.all(xs == xs[0]) else float(np.mean(xs))
        out[series].append(Stat(x, float(np.mean(ys)), std, len(ys)))
    for stats in out.values():
        stats.sort(key=lambda s: s.x)
    return dict(sorted(out.items(), key=lambda kv: json.dumps(kv[0])))


# --------------------------------------------------------------------------- drawing


def _new_figure(ncols: int, nrows: int = 1, width: float = 4.6, height: float = 3.6):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * ncols, height * nrows), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes


PLAIN_LOG_DECADES = 2.5
"""A log axis spanning fewer decades than this gets plain ticks at 1, 2, 5 x 10^k."""


def _plain_log_ticks(fig) -> None:
    """Label the log axes of ``fig`` that span few decades at 1, 2, 5 x 10^k as plain numbers
    (10, 20, 50), with no minor labels: matplotlib labels the minor ticks of a short log axis in
    scientific notation, and at 3, 4, 6 x 10^0 they run into each other."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    for ax in fig.axes:
        for axis, scale, limits in ((ax.xaxis, ax.get_xscale(), ax.get_xlim()),
                                    (ax.yaxis, ax.get_yscale(), ax.get_ylim())):
            low, high = sorted(limits)
            if scale != "log" or low <= 0 or math.log10(high / low) >= PLAIN_LOG_DECADES:
                continue
            axis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
            axis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
            axis.set_minor_formatter(NullFormatter())


def _save(fig, out: str | Path) -> None:
    _plain_log_ticks(fig)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=120)
    with atomic_output(out) as stream:
        stream.write(buffer.getvalue())


def _series_label(series_facts, key) -> str:
    """The facts that tell a series apart, without those it does not have (a BCCA run has no Vg)
    unless nothing else is left."""
    shown = [_fmt(f, v) for f, v in zip(series_facts, key) if v is not None]
    return ", ".join(shown or [_fmt(f, v) for f, v in zip(series_facts, key)]) or "all runs"


def _legend_below(fig, ax) -> None:
    """``ax``'s legend below the panels of ``fig`` (inside a panel it covers points), the figure
    taller by its rows."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return
    columns = min(len(handles), 4, 2 * sum(a.get_visible() for a in fig.axes))
    fig.set_figheight(fig.get_figheight() + 0.15 + 0.17 * math.ceil(len(handles) / columns))
    fig.legend(handles, labels, fontsize=7, loc="outside lower center", ncols=columns)


def _need(runs: list[Run], key: str, observer: str, figure: str) -> None:
    if all(get_dotted(r.summary, key) is None for r in runs):
        raise ValueError(f"figure {figure} needs the summary key {key!r} (observer {observer!r}), which no run has")


@attrs.frozen
class Panel:
    """One panel of a line figure: the summary ``key`` it needs (of ``observer``), its y label,
    and optionally how to read y from a run (default: the key's value), a log y axis and a
    horizontal reference line."""

    key: str
    label: str
    observer: str
    y: Callable[[Run], float | None] | None = None
    log_y: bool = False
    line: float | None = None

    def y_of(self, run: Run) -> float | None:
        return self.y(run) if self.y is not None else summary_value(run, self.key)


def _draw_series(ax, stats: dict[tuple, list[Stat]], series_facts, **style) -> int:
    """One errorbar line per series of ``stats``; returns the number of points drawn."""
    label = style.pop("label", None)
    style = {"marker": "o", "ms": 4, "capsize": 3, "lw": 1.2, **style}
    for series, points in stats.items():
        ax.errorbar([p.x for p in points], [p.mean for p in points], yerr=[p.std for p in points],
                    label=label or _series_label(series_facts, series), **style)
    return sum(len(p) for p in stats.values())


def _line_panels(runs, figure, x_of, x_label, panels, x_facts, ignore=(), log_x=False, title=""):
    """One panel per :class:`Panel` (or (summary key, label, observer)); one line per series;
    error bars = std."""
    panels = [p if isinstance(p, Panel) else Panel(*p) for p in panels]
    for panel in panels:
        _need(runs, panel.key, panel.observer, figure)
    facts = [f for f in varying(runs) if f not in ignore]
    series_facts = [f for f in facts if f not in x_facts]
    point_facts = sorted(set(facts) | set(x_facts), key=FACTS.index)
    fig, axes = _new_figure(len(panels))
    n_points = 0
    for ax, panel in zip(axes[0], panels):
        stats = group_stats(runs, x_of, panel.y_of, series_facts, point_facts)
        n_points = max(n_points, _draw_series(ax, stats, series_facts))
        ax.set_xlabel(x_label)
        ax.set_ylabel(panel.label)
        if log_x:
            ax.set_xscale("log")
        if panel.log_y:
            ax.set_yscale("log")
        if panel.line is not None:
            ax.axhline(panel.line, color="k", ls="--", lw=0.8)
        ax.grid(alpha=0.3)
    _legend_below(fig, axes[0][0])
    fig.suptitle(title or figure, fontsize=10)
    return fig, f"{len(runs)} runs, {n_points} points"


_AXES = {
    "velocity": {"x_label": "Vc (m/s)", "log_x": True},
    "beta": {"x_label": "beta", "log_x": False},
}


def _against(fact: str, runs, figure, panels, title, **options):
    """:func:`_line_panels` with x = the fact ``fact`` (velocity: log axis)."""
    options = {**_AXES[fact], **options}
    return _line_panels(runs, figure, lambda r: r.facts[fact], panels=panels, x_facts=[fact], title=title, **options)


STICKING = Panel("sticking_efficiency", "sticking efficiency", "fragments")
FRAGMENT_MASS = Panel("fragment_mass_fraction", "fragment mass fraction (< 1/4 of the total)", "fragments")


def fig_sticking_vs_vc(runs, args):
    return _against("velocity", runs, "sticking_vs_vc",
                    [STICKING, Panel("gyration_radius_R", "Rg of the largest fragment (R)", "fragments")],
                    "sticking efficiency and gyration radius against Vc")


def fig_fragments_vs_vc(runs, args):
    return _against("velocity", runs, "fragments_vs_vc", [STICKING, FRAGMENT_MASS],
                    "sticking efficiency and fragment mass against Vc")


def fig_sticking_vs_beta(runs, args):
    return _against("beta", runs, "sticking_vs_beta", [STICKING, FRAGMENT_MASS],
                    "sticking efficiency and fragment mass against beta")


def neck_modes(runs: list[Run]) -> tuple[str, ...]:
    """The break modes of the runs' necks: twisting as well when a (3D) run counts it."""
    from grainsim.observers.necks import MODES, MODES_3D

    return MODES_3D if any(get_dotted(r.summary, "broken_necks.twisting") is not None for r in runs) else MODES


def fig_ek_sint(runs, args):
    modes = neck_modes(runs)
    panels = [(f"broken_necks_per_grain.{m}", f"necks broken by {m} per grain", "necks") for m in modes]
    panels += [("fragment_mass_fraction", "fragment mass fraction", "fragments"),
               ("sticking_efficiency", "sticking efficiency", "fragments")]
    for key, _, observer in panels:
        _need(runs, key, observer, "ek_sint")
    _need(runs, "E_k_over_E_sint", "necks", "ek_sint")
    facts = varying(runs)
    x_facts = ["beta", "velocity"]
    series_facts = [f for f in facts if f != "velocity"]
    point_facts = sorted(set(facts) | set(x_facts), key=FACTS.index)
    # a panel per mode, fragment mass, sticking, all modes together: 3 x 2 in 2D, 4 x 2 in 3D
    fig, axes = _new_figure(math.ceil((len(panels) + 1) / 2), 2)
    flat = list(axes.flat)
    n_points = 0
    for ax, (key, label, _) in zip(flat, panels):
        stats = group_stats(runs, lambda r: summary_value(r, "E_k_over_E_sint"),
                            lambda r, k=key: summary_value(r, k), series_facts, point_facts)
        n_points = max(n_points, _draw_series(ax, stats, series_facts))
        ax.set_xscale("log")
        ax.set_xlabel("E_k / E_sint")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    # the panel after them: all modes together, summed over the series
    ax = flat[len(panels)]
    for spare in flat[len(panels) + 1:]:
        spare.set_visible(False)
    for mode in modes:
        stats = group_stats(runs, lambda r: summary_value(r, "E_k_over_E_sint"),
                            lambda r, m=mode: summary_value(r, f"broken_necks_per_grain.{m}"), [], point_facts)
        points = sorted((p for ps in stats.values() for p in ps), key=lambda p: p.x)
        _draw_series(ax, {(): points}, [], ms=3, capsize=2, lw=0, elinewidth=1, label=mode)
    ax.set_xscale("log")
    ax.set_xlabel("E_k / E_sint")
    ax.set_ylabel("necks broken per grain, by mode")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    flat[0].legend(fontsize=7)
    fig.suptitle("broken necks, fragment mass and sticking efficiency against E_k / E_sint", fontsize=10)
    return fig, f"{len(runs)} runs, {n_points} points"


def fig_energy_vs_beta(runs, args):
    _need(runs, "energy_fractions.kinetic", "energy", "energy_vs_beta")
    facts = varying(runs)
    panel_facts = [f for f in facts if f != "beta"]
    point_facts = sorted(set(facts) | {"beta"}, key=FACTS.index)
    panels: dict[tuple, list[Run]] = defaultdict(list)
    for run in runs:
        panels[tuple(run.facts[f] for f in panel_facts)].append(run)
    if len(panels) > MAX_PANELS:
        raise ValueError(
            f"energy_vs_beta would need {len(panels)} panels (one per {', '.join(panel_facts)}); "
            f"choose some with --where, e.g. --where velocity=10"
        )
    # A channel no run puts energy into (a 2D run has no twisting, most scenes no damping) would
    # only lengthen the legend.
    channels = {ch for ch, _ in ENERGY_CHANNELS if any(summary_value(r, f"energy_fractions.{ch}") for r in runs)}
    ncols = min(3, len(panels))
    nrows = math.ceil(len(panels) / ncols)
    fig, axes = _new_figure(ncols, nrows, width=5.0, height=3.8)
    flat = list(axes.flat)
    for ax, (key, panel_runs) in zip(flat, sorted(panels.items(), key=lambda kv: json.dumps(kv[0], default=str))):
        betas = sorted({r.facts["beta"] for r in panel_runs})
        width = 0.6 * (min(np.diff(betas)) if len(betas) > 1 else 0.1)
        bottom_pos = np.zeros(len(betas))
        bottom_neg = np.zeros(len(betas))
        for c, (channel, label) in enumerate(ENERGY_CHANNELS):
            if channel not in channels:
                continue
            stats = group_stats(panel_runs, lambda r: r.facts["beta"],
                                lambda r, ch=channel: summary_value(r, f"energy_fractions.{ch}"), [], point_facts)
            by_beta = {p.x: p for ps in stats.values() for p in ps}
            means = np.array([by_beta[b].mean if b in by_beta else 0.0 for b in betas])
            stds = np.array([by_beta[b].std if b in by_beta else 0.0 for b in betas])
            base = np.where(means >= 0, bottom_pos, bottom_neg)
            ax.bar(betas, means, width, bottom=base, color=_channel_colour(c), label=label, edgecolor="white", lw=0.3)
            tops = base + means
            ax.errorbar(betas, tops, yerr=stds, fmt="none", ecolor="k", elinewidth=0.6, capsize=2)
            bottom_pos = np.where(means >= 0, tops, bottom_pos)
            bottom_neg = np.where(means < 0, tops, bottom_neg)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_xlabel("beta")
        ax.set_ylabel("fraction of the initial kinetic energy")
        ax.set_title(", ".join(_fmt(f, v) for f, v in zip(panel_facts, key)) or "all runs", fontsize=9)
    for ax in flat[len(panels):]:
        ax.set_visible(False)
    # Inside a panel it hid the bars of the lowest betas.
    _legend_below(fig, flat[0])
    fig.suptitle("energy partition against beta (means; error bars: std of each channel)", fontsize=10)
    return fig, f"{len(runs)} runs, {len(panels)} panel" + ("s" if len(panels) != 1 else "")


def _growth_energy_ratio(run: Run) -> float | None:
    from grainsim.material import Material

    vg, xi = run.facts["vg"], run.facts["growth_xi_c"]
    if vg is None or xi is None:
        return None
    material = Material(**run.config.get("material", {}))
    radius = run.config.get("grains", {}).get("radius", 0.1e-6)
    e_roll = 6.0 * math.pi**2 * material.gamma * radius * xi
    return material.grain_mass(radius) * vg**2 / 4.0 / e_roll


def _compacted_only(runs, figure):
    runs = [r for r in runs if r.facts["vg"] is not None]
    if not runs:
        raise ValueError(f"figure {figure} needs runs of compacted aggregates (a growth velocity Vg); there are none")
    return runs


# collision facts do not change an aggregate's own contacts: average over them
_COLLISION_FACTS = ("beta", "velocity", "xi_c")


def fig_contacts_vs_vg(runs, args):
    runs = _compacted_only(runs, "contacts_vs_vg")
    return _line_panels(
        runs, "contacts_vs_vg", lambda r: r.facts["vg"], "Vg (m/s)",
        [("initial_mean_contacts_per_grain", "mean contacts per grain of the aggregates", "contacts")],
        x_facts=["vg"], ignore=_COLLISION_FACTS, title="mean contacts per grain against the growth velocity",
    )


def fig_contacts_vs_ekroll(runs, args):
    runs = _compacted_only(runs, "contacts_vs_ekroll")
    return _line_panels(
        runs, "contacts_vs_ekroll", _growth_energy_ratio, "E_k / E_roll, E_k = m Vg^2 / 4",
        [("initial_mean_contacts_per_grain", "mean contacts per grain of the aggregates", "contacts")],
        x_facts=["vg"], ignore=_COLLISION_FACTS, log_x=True,
        title="mean contacts per grain against E_k / E_roll (growth)",
    )


def predicted_ratio(run: Run, chain_length: float | None = None) -> tuple[float | None, str]:
    """(F_c/F_max, how N was found) for a run: N from its mean contacts (Eq. 16) when 2 < C < 3,
    else from the chain length L (in R; default the source's 100 R)."""
    from grainsim.material import Material
    from grainsim.sweeps import criterion

    beta, velocity = run.facts["beta"], run.facts["velocity"]
    if beta is None or velocity is None:
        return None, ""
    material = Material(**run.config.get("material", {}))
    radius = run.config.get("grains", {}).get("radius", 0.1e-6)
    c = run.summary.get("initial_mean_contacts_per_grain")
    if chain_length is None and c is not None and 2.0 < c < 3.0:
        n, how = criterion.chain_grains_from_contacts(c), "N from mean contacts"
    else:
        length = chain_length or criterion.SOURCE_CHAIN_LENGTH_R
        n, how = criterion.chain_grains_from_length(length / 2.0), f"N from L = {length:g} R"
    try:
        return criterion.evaluate(beta, velocity, n, radius, material)["F_c_over_F_max"], how
    except ValueError:
        return None, how


def _predicted(runs, args, figure):
    """The runs the criterion can judge, their (F_c/F_max, how) by id, and the ways N was found."""
    chain_length = getattr(args, "chain_length", None)
    ratios = {id(r): predicted_ratio(r, chain_length) for r in runs}
    runs = [r for r in runs if ratios[id(r)][0] is not None]
    if not runs:
        raise ValueError(f"figure {figure}: no run has a beta, a velocity and a chain length the criterion can use")
    return runs, ratios, sorted({ratios[id(r)][1] for r in runs})


def fig_criterion(runs, args):
    _need(runs, "sticking_efficiency", "fragments", "criterion")
    runs, ratios, hows = _predicted(runs, args, "criterion")
    facts = varying(runs)
    series_facts = [f for f in facts if f != "velocity"]
    fig, axes = _new_figure(2)
    panels = [
        (lambda r: summary_value(r, "sticking_efficiency"), "measured sticking efficiency"),
        (bouncing, "measured fraction of bouncing runs"),
    ]
    for ax, (y_of, label) in zip(axes[0], panels):
        stats = group_stats(runs, lambda r: ratios[id(r)][0], y_of, series_facts, facts or ["velocity"])
        _draw_series(ax, stats, series_facts, lw=1.0)
        ax.axvline(1.0, color="k", ls="--", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel("predicted F_c / F_max (bouncing expected left of 1)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.suptitle(f"analytic bouncing criterion beside the measured outcome ({'; '.join(hows)})", fontsize=10)
    return fig, f"{len(runs)} runs"


def bouncing(run: Run) -> float | None:
    """1 for a run that ended bouncing, 0 for another outcome, None without an outcome."""
    outcome = run.summary.get("outcome")
    return None if outcome is None else float(outcome == "bouncing")


def fig_criterion_vs_beta(runs, args):
    runs, ratios, hows = _predicted(runs, args, "criterion_vs_beta")
    return _against(
        "beta", runs, "criterion_vs_beta",
        [Panel("sticking_efficiency", "predicted F_c / F_max (bouncing below 1)", "fragments",
               y=lambda r: ratios[id(r)][0], log_y=True, line=1.0),
         Panel("outcome", "measured fraction of bouncing runs", "outcome", y=bouncing)],
        f"analytic bouncing criterion against beta, beside the measured outcome ({'; '.join(hows)})",
    )


_CONNECTED = [("sticking_efficiency", "sticking efficiency at the end of the run", "fragments"),
              ("connected_fraction_last_quarter", "fraction of the last quarter connected", "outcome")]
_CONNECTED_TITLE = "end-of-run sticking efficiency beside the connected fraction of the last quarter"


def fig_connected_vs_vc(runs, args):
    return _against("velocity", runs, "connected_vs_vc", _CONNECTED, _CONNECTED_TITLE)


def fig_connected_vs_beta(runs, args):
    return _against("beta", runs, "connected_vs_beta", _CONNECTED, _CONNECTED_TITLE)


def fig_sticking_vc_eq_vg(runs, args):
    runs = [r for r in runs if r.facts["vg"] is not None and r.facts["velocity"] is not None
            and math.isclose(r.facts["vg"], r.facts["velocity"], rel_tol=1e-9)]
    if not runs:
        raise ValueError("figure sticking_vc_eq_vg needs runs of compacted aggregates colliding at their growth velocity (Vc = Vg)")
    return _against(
        "velocity", runs, "sticking_vc_eq_vg",
        [("sticking_efficiency", "sticking efficiency", "fragments"),
         ("gyration_radius_R", "Rg of the largest fragment (R)", "fragments")],
        "compacted aggregates colliding at their growth velocity", x_label="Vc = Vg (m/s)", ignore=("vg",),
    )


def necks_per_initial_neck(run: Run, mode: str) -> float | None:
    """Necks broken in ``mode`` over the necks the run started with (its initial contacts, all
    sintered); None for a run without sintering or without the counts."""
    from grainsim.material import Material
    from grainsim.scenes import unsintered_beta

    material = Material(**run.config.get("material", {}))
    beta0 = unsintered_beta(material, run.config.get("grains", {}).get("radius", 0.1e-6))
    broken = get_dotted(run.summary, f"broken_necks.{mode}")
    contacts, grains = run.summary.get("initial_mean_contacts_per_grain"), run.summary.get("grains")
    if run.facts["beta"] is None or run.facts["beta"] <= beta0 * (1.0 + 1e-3) or broken is None or not contacts or not grains:
        return None
    return float(broken) / (contacts * grains / 2.0)


def neck_fits(runs: list[Run]) -> dict[str, PowerLaw]:
    """Per mode, the power law of broken necks per initial neck against E_k/E_sint, fitted over
    the sintered runs (each run a point; runs with no neck broken in a mode cannot enter a
    log-log fit and are counted in ``left_out``)."""
    out = {}
    for mode in neck_modes(runs):
        pairs = [(summary_value(r, "E_k_over_E_sint"), necks_per_initial_neck(r, mode)) for r in runs]
        pairs = [(x, y) for x, y in pairs if x is not None and y is not None]
        out[mode] = power_law_fit([x for x, _ in pairs], [y for _, y in pairs])
    return out


def fig_necks_vs_ek_sint(runs, args):
    _need(runs, "broken_necks.rolling", "necks", "necks_vs_ek_sint")
    _need(runs, "E_k_over_E_sint", "necks", "necks_vs_ek_sint")
    runs = [r for r in runs if necks_per_initial_neck(r, "rolling") is not None]
    if not runs:
        raise ValueError("figure necks_vs_ek_sint needs sintered runs (beta above beta_0)")
    point_facts = sorted(set(varying(runs)) | {"beta", "velocity"}, key=FACTS.index)
    fig, axes = _new_figure(1, width=6.0, height=4.4)
    ax = axes[0][0]
    fits = neck_fits(runs)
    colours = _colours()
    for c, mode in enumerate(neck_modes(runs)):
        stats = group_stats(runs, lambda r: summary_value(r, "E_k_over_E_sint"),
                            lambda r, m=mode: necks_per_initial_neck(r, m), [], point_facts)
        points = sorted((p for ps in stats.values() for p in ps if p.mean > 0), key=lambda p: p.x)
        fit = fits[mode]
        _draw_series(ax, {(): points}, [], lw=0, elinewidth=1, color=colours(c), label=f"{mode}: {fit.describe('x')}")
        if fit.ok:
            xs = np.geomspace(min(p.x for p in points), max(p.x for p in points), 50)
            ax.plot(xs, fit(xs), color=colours(c), lw=1.0, ls="--")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("E_k / E_sint, E_k = m Vc^2 / 4")
    ax.set_ylabel("broken necks per initial neck")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.suptitle("broken necks per initial neck (points: mean +- std; dashed: power-law fits over the runs)", fontsize=9)
    return fig, f"{len(runs)} runs"


def _colours():
    import matplotlib

    return matplotlib.colormaps["tab10"]


def _channel_colour(c: int):
    """A distinct colour for each of up to 20 energy channels: tab10, then tab20's light shades."""
    import matplotlib

    return matplotlib.colormaps["tab10"](c) if c < 10 else matplotlib.colormaps["tab20"]((2 * (c - 10) + 1) % 20)


@attrs.frozen
class FigureSpec:
    draw: Callable
    doc: str


FIGURES: dict[str, FigureSpec] = {
    "sticking_vs_vc": FigureSpec(fig_sticking_vs_vc, "sticking efficiency and Rg against Vc, a line per beta (and other varying facts)"),
    "fragments_vs_vc": FigureSpec(fig_fragments_vs_vc, "sticking efficiency and fragment mass fraction against Vc, a line per beta (and other varying facts, e.g. dimensions)"),
    "sticking_vs_beta": FigureSpec(fig_sticking_vs_beta, "sticking efficiency and fragment mass fraction against beta, a line per Vc"),
    "energy_vs_beta": FigureSpec(fig_energy_vs_beta, "energy partition (stacked fractions by channel) against beta, a panel per Vc"),
    "ek_sint": FigureSpec(fig_ek_sint, "broken necks per grain (by mode), fragment mass and sticking efficiency against E_k/E_sint"),
    "contacts_vs_vg": FigureSpec(fig_contacts_vs_vg, "mean contacts per grain of compacted aggregates against Vg"),
    "contacts_vs_ekroll": FigureSpec(fig_contacts_vs_ekroll, "mean contacts per grain against E_k/E_roll (E_k = m Vg^2/4)"),
    "criterion": FigureSpec(fig_criterion, "predicted F_c/F_max (SPEC section 7) against measured sticking efficiency and bouncing"),
    "criterion_vs_beta": FigureSpec(fig_criterion_vs_beta, "predicted F_c/F_max and the measured fraction of bouncing runs against beta, a line per Vc"),
    "connected_vs_vc": FigureSpec(fig_connected_vs_vc, "end-of-run sticking efficiency beside the connected fraction of the last quarter, against Vc"),
    "connected_vs_beta": FigureSpec(fig_connected_vs_beta, "end-of-run sticking efficiency beside the connected fraction of the last quarter, against beta"),
    "sticking_vc_eq_vg": FigureSpec(fig_sticking_vc_eq_vg, "compacted aggregates colliding at their growth velocity: sticking efficiency and Rg against Vc = Vg"),
    "necks_vs_ek_sint": FigureSpec(fig_necks_vs_ek_sint, "broken necks per initial neck by mode against E_k/E_sint, with power-law fits"),
}


def plot(directory: str | Path, figure: str, out: str | Path, where: list[str] | None = None,
         chain_length: float | None = None) -> str:
    """Draw ``figure`` from the runs of sweep ``directory`` into PNG ``out``; returns a short description."""
    if figure not in FIGURES:
        raise ValueError(f"unknown figure {figure!r}{suggest(figure, FIGURES)}; figures: {', '.join(FIGURES)}")
    return draw(load_runs(directory, where), figure, out, chain_length)


def draw(runs: list[Run], figure: str, out: str | Path, chain_length: float | None = None) -> str:
    """Draw ``figure`` from ``runs`` into PNG ``out``; returns a short description.
    Raises ValueError (naming what is missing) when the runs cannot make the figure."""
    if not runs:
        raise ValueError(f"figure {figure}: no finished runs")
    fig, info = FIGURES[figure].draw(runs, _Args(chain_length))
    _save(fig, out)
    return info


@attrs.frozen
class _Args:
    chain_length: float | None = None
