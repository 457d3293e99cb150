"""``grainsim plot``: means and standard deviations over the runs of a point, every figure, errors."""

import math

import attrs

import pytest

from sweep_helpers import CONFIGS, write_sweep
from grainsim import cli
from grainsim.sweeps import figures
from grainsim.sweeps.spec import load_sweep
from grainsim.sweeps.store import open_store

PNG = b"\x89PNG\r\n\x1a\n"


def fake(point):
    """A summary that depends on beta, Vc and the seed in a known way."""
    c = point.config
    beta, v, seed = c["sinter"]["beta"], c["collision"]["velocity"], c["seed"]
    agg = c["collision"]["aggregates"][0]
    vg = agg.get("growth_velocity", 0.0)
    stick = 1.0 / (1.0 + v * beta) + 0.01 * seed
    return {
        "sticking_efficiency": stick, "gyration_radius_R": 10 + seed, "fragment_mass_fraction": 1 - stick,
        "outcome": "bouncing" if seed % 2 else "sticking",
        "E_k_over_E_sint": v**2 / beta**2 / 100, "initial_mean_contacts_per_grain": 2.0 + 0.02 * vg + 0.001 * seed,
        "broken_necks_per_grain": {"rolling": 0.1 * v, "sliding": 0.01 * v, "stretching": 0.001 * v},
        "broken_necks": {"rolling": 3.2 * v, "sliding": 0.32 * v, "stretching": 0.032 * v}, "grains": 32,
        "connected_fraction_last_quarter": 1.0 - 0.1 * seed,
        "energy_fractions": {"rolling_friction": 0.2, "sliding_friction": 0.1, "break_nonsintered": 0.05,
                             "break_sintered_rolling": 0.1 * beta, "break_sintered_sliding": 0.0,
                             "break_sintered_stretching": 0.0, "contact_formation": -0.05, "elastic": 0.1,
                             "kinetic": 0.5 - 0.1 * beta, "kinetic_rotational": 0.01},
    }


def make_store(tmp_path, name, **sweep):
    spec = load_sweep(write_sweep(tmp_path, name, **sweep))
    out = tmp_path / name
    with open_store(out) as store:
        store.set_meta(axis_keys=spec.axis_keys)
        store.register(spec.points, spec.axis_keys)
        for p in spec.points:
            store.start(p.point_id)
            store.finish(p.point_id, {"summary": fake(p), "seconds": 1.0})
    return out


@pytest.fixture
def bcca(tmp_path):
    return make_store(tmp_path, "bcca", axes={"sinter.beta": [0.3, 0.7], "collision.velocity": [1.0, 10.0, 50.0], "seed": [1, 2, 3]})


@pytest.fixture
def compacted(tmp_path):
    return make_store(
        tmp_path, "comp", base=CONFIGS / "compacted_vg3_beta07.yaml",
        axes={"contacts.models.jkr.xi_c, collision.aggregates.0.xi_c": [2e-10, 3e-9],
              "collision.aggregates.0.growth_velocity": [1.0, 5.0, 10.0], "seed": [1, 2]},
        set={"collision.aggregates.0.seed": 1},
    )


def test_modelling_choices_are_facts(tmp_path):
    """Runs that differ in one modelling choice are different points, never pooled; a choice at
    its default everywhere is no varying fact; configs resolved before a choice existed get its default."""
    store = make_store(tmp_path, "choices", axes={
        "seed": [1, 2], "sinter.beta, contacts.models.jkr.snap_in, sinter.shear_lever":
            [[0.7, "motion", "mid_plane"], [0.7, "dissipated", "mid_plane"], [0.7, "motion", "radius"],
             [0.123, "motion", "mid_plane"], [0.123, "dissipated", "mid_plane"]]})
    runs = figures.load_runs(store)
    assert figures.varying(runs) == ["beta", "snap_in", "shear_lever"]
    assert {r.facts["shear_lever"] for r in runs if r.facts["beta"] == 0.123} == {"mid_plane"}
    stats = figures.group_stats(runs, lambda r: r.facts["velocity"], lambda r: figures.summary_value(r, "sticking_efficiency"),
                                ["beta", "snap_in", "shear_lever"], figures.varying(runs))
    assert len(stats) == 5 and all(p.n == 2 for ps in stats.values() for p in ps)
    old = figures.run_facts({"sinter": {"beta": 0.7}, "collision": {"velocity": 10.0}})
    assert (old["snap_in"], old["inertia"], old["shear_lever"], old["max_time"]) == ("motion", "sphere", "mid_plane", 20000.0)


def test_a_3d_run_is_never_pooled_with_a_2d_one(tmp_path):
    flat = figures.run_facts({"collision": {"velocity": 10.0}})
    deep = figures.run_facts({"collision": {"velocity": 10.0, "dimensions": 3}})
    assert (flat["dimensions"], deep["dimensions"]) == (2, 3)
    assert {k for k in flat if flat[k] != deep[k]} == {"dimensions"}
    # one store of both: a series per dimension, each point the two seeds of one dimension and Vc
    store = make_store(tmp_path, "dims", axes={"collision.dimensions": [2, 3], "collision.velocity": [1.0, 10.0],
                                               "seed": [1, 2]})
    runs = figures.load_runs(store)
    assert figures.varying(runs) == ["velocity", "dimensions"]
    stats = figures.group_stats(runs, lambda r: r.facts["velocity"], lambda r: 1.0, ["dimensions"], ["velocity", "dimensions"])
    assert sorted(stats) == [(2,), (3,)] and all(p.n == 2 for ps in stats.values() for p in ps)
    assert figures._series_label(["dimensions"], (3,)) == "3D"
    assert figures.draw(runs, "fragments_vs_vc", tmp_path / "f.png") == "8 runs, 4 points"


def _with_twisting(run):
    """A 3D run's summary: necks also break by twisting, and twisting friction takes energy."""
    summary = {**run.summary,
               "broken_necks": {**run.summary["broken_necks"], "twisting": 1.0},
               "broken_necks_per_grain": {**run.summary["broken_necks_per_grain"], "twisting": 1.0 / 32},
               "energy_fractions": {**run.summary["energy_fractions"], "twisting_friction": 0.2,
                                    "break_sintered_twisting": 0.01}}
    return attrs.evolve(run, summary=summary)


def test_3d_figures_show_the_twisting_mode_and_channel(bcca):
    """The twisting neck mode gets its panel and fit, twisting friction its bar; a 2D figure has neither,
    and no legend entry for a channel no run books (here snap-in, damping, hysteresis)."""
    flat = figures.load_runs(bcca)
    deep = [_with_twisting(r) for r in flat]
    assert figures.neck_modes(flat) == ("rolling", "sliding", "stretching")
    assert figures.neck_modes(deep) == ("rolling", "sliding", "stretching", "twisting")
    assert "twisting" in figures.neck_fits(deep) and "twisting" not in figures.neck_fits(flat)

    def legend(runs):
        fig, _ = figures.FIGURES["energy_vs_beta"].draw(runs, figures._Args())
        return [t.get_text() for t in fig.legends[0].get_texts()]

    assert "twisting friction (3D)" in legend(deep) and "breaking necks: twisting (3D)" in legend(deep)
    assert not {"twisting friction (3D)", "snap-in (dissipated)", "normal damping"} & set(legend(flat))
    fig, _ = figures.FIGURES["ek_sint"].draw(deep, figures._Args())
    labels = [ax.get_ylabel() for ax in fig.axes if ax.get_visible()]
    assert "necks broken by twisting per grain" in labels and len(labels) == 7
    fig, _ = figures.FIGURES["ek_sint"].draw(flat, figures._Args())
    assert len([ax for ax in fig.axes if ax.get_visible()]) == 6


def test_means_and_standard_deviations(bcca):
    runs = figures.load_runs(bcca)
    assert len(runs) == 18
    assert figures.varying(runs) == ["beta", "velocity"]
    stats = figures.group_stats(runs, lambda r: r.facts["velocity"], lambda r: figures.summary_value(r, "sticking_efficiency"),
                                ["beta"], ["beta", "velocity"])
    assert sorted(stats) == [(0.3,), (0.7,)]
    points = stats[(0.7,)]
    assert [p.x for p in points] == [1.0, 10.0, 50.0] and all(p.n == 3 for p in points)
    # seeds 1, 2, 3 add 0.01, 0.02, 0.03: mean + 0.02, sample std 0.01
    assert points[1].mean == pytest.approx(1 / (1 + 7.0) + 0.02)
    assert points[1].std == pytest.approx(0.01)
    assert len(figures.load_runs(bcca, ["beta=0.7", "velocity=10"])) == 3
    # a point's x is its runs' shared value itself (the mean of three 0.7 is not 0.7)
    by_beta = figures.group_stats(runs, lambda r: r.facts["beta"], lambda r: 1.0, ["velocity"], ["beta", "velocity"])
    assert [p.x for p in by_beta[(10.0,)]] == [0.3, 0.7]
    assert len(figures.load_runs(bcca, ["collision.velocity=50"])) == 6


@pytest.mark.parametrize("name", ["sticking_vs_vc", "fragments_vs_vc", "sticking_vs_beta", "energy_vs_beta", "ek_sint", "criterion",
                                  "criterion_vs_beta", "connected_vs_vc", "connected_vs_beta", "necks_vs_ek_sint"])
def test_collision_figures(bcca, tmp_path, name, capsys):
    out = tmp_path / f"{name}.png"
    assert cli.main(["plot", str(bcca), "--figure", name, "--out", str(out)]) == 0
    assert out.read_bytes().startswith(PNG) and out.stat().st_size > 10_000
    assert not list(tmp_path.glob(f".{name}.png.*"))   # written atomically, nothing left behind


@pytest.mark.parametrize("name", ["contacts_vs_vg", "contacts_vs_ekroll", "criterion", "sticking_vs_vc"])
def test_compacted_figures(compacted, tmp_path, name):
    out = tmp_path / f"{name}.png"
    assert cli.main(["plot", str(compacted), "--figure", name, "--out", str(out)]) == 0
    assert out.read_bytes().startswith(PNG)


def test_growth_energy_ratio(compacted):
    run = next(r for r in figures.load_runs(compacted, ["vg=10", "growth_xi_c=2e-10"]))
    m = 4 / 3 * math.pi * (0.1e-6) ** 3 * 1000
    e_roll = 6 * math.pi**2 * 0.1 * 0.1e-6 * 2e-10
    assert figures._growth_energy_ratio(run) == pytest.approx(m * 100 / 4 / e_roll)
    ratio, how = figures.predicted_ratio(run)
    assert how == "N from mean contacts" and ratio is not None   # C = 2.2 + 0.001 seed: Eq. 16 gives N


def test_plot_errors(bcca, tmp_path, capsys):
    out = tmp_path / "x.png"
    assert cli.main(["plot", str(bcca), "--figure", "sticking_vs_v", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "unknown figure 'sticking_vs_v'" in err and "sticking_vs_vc" in err and "criterion" in err
    assert cli.main(["plot", str(bcca), "--figure", "contacts_vs_vg", "--out", str(out)]) == 2
    assert "compacted" in capsys.readouterr().err
    assert cli.main(["plot", str(tmp_path / "none"), "--figure", "criterion", "--out", str(out)]) == 2
    assert cli.main(["plot", str(bcca), "--figure", "criterion", "--out", str(out), "--where", "beta=0.9"]) == 2
    assert "no finished runs" in capsys.readouterr().err
    assert not out.exists()
    assert cli.main(["plot", "--list"]) == 0
    assert "energy_vs_beta" in capsys.readouterr().out


def test_vc_eq_vg_figure(tmp_path):
    out = make_store(
        tmp_path, "vceqvg", base=CONFIGS / "compacted_vg3_beta07.yaml",
        axes={"collision.velocity, collision.aggregates.0.growth_velocity": [1.0, 5.0], "seed": [1, 2]},
        set={"collision.aggregates.0.seed": 1},
    )
    runs = figures.load_runs(out)
    png = tmp_path / "vc_eq_vg.png"
    assert figures.draw(runs, "sticking_vc_eq_vg", png) == "4 runs, 2 points"   # one line: Vg moves with Vc
    assert png.read_bytes().startswith(PNG)
    elsewhere = [attrs.evolve(r, facts={**r.facts, "vg": 9.0}) for r in runs]
    with pytest.raises(ValueError, match="Vc = Vg"):
        figures.draw(elsewhere, "sticking_vc_eq_vg", png)


def test_broken_necks_per_initial_neck_and_their_fit(bcca):
    """32 grains with 1 initial contact per grain (16 necks): 3.2 Vc rolling breaks = 0.2 Vc per neck;
    E_k/E_sint = Vc^2 / beta^2 / 100, so per neck = 0.2 * 10 beta x^0.5: exponent 0.5 at each beta."""
    runs = [attrs.evolve(r, summary={**r.summary, "initial_mean_contacts_per_grain": 1.0})
            for r in figures.load_runs(bcca, ["beta=0.7"])]
    run = next(r for r in runs if r.facts["velocity"] == 10.0)
    assert figures.necks_per_initial_neck(run, "rolling") == pytest.approx(3.2 * 10 / 16)
    fit = figures.neck_fits(runs)["rolling"]
    assert fit.exponent == pytest.approx(0.5) and fit.prefactor == pytest.approx(0.2 * 10 * 0.7)
    assert fit.points == 9 and fit.left_out == 0


def test_a_short_log_axis_gets_plain_ticks_a_long_one_keeps_its_decades():
    """Vc from 3.2 to 50 m/s: ticks at 5, 10, 20, 50 written plainly, no minor labels (matplotlib's
    own labels the minor ticks 3 x 10^0, 4 x 10^0 ... into each other); six decades stay as they were."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from grainsim.sweeps.figures import _plain_log_ticks

    fig = Figure()
    FigureCanvasAgg(fig)
    short, long = fig.subplots(1, 2)
    short.plot([3.2, 50.0], [1.0, 0.5])
    short.set_xscale("log")
    long.plot([1e-3, 1e3], [1.0, 2.0])
    long.set_xscale("log")
    before = type(long.xaxis.get_major_formatter())
    _plain_log_ticks(fig)
    fig.canvas.draw()
    labels = [t.get_text() for t in short.xaxis.get_ticklabels() if t.get_visible() and t.get_text()]
    assert set(labels) >= {"5", "10", "20", "50"}
    assert not [t.get_text() for t in short.xaxis.get_ticklabels(minor=True) if t.get_text()]
    assert type(long.xaxis.get_major_formatter()) is before


def test_a_series_label_leaves_out_the_facts_a_series_does_not_have():
    from grainsim.sweeps.figures import _series_label

    facts = ["generator", "vg", "growth_xi_c"]
    assert _series_label(facts, ("bcca", None, None)) == "aggregate = bcca"
    assert _series_label(facts, ("compacted", 3.0, 2e-10)) == "aggregate = compacted, Vg (m/s) = 3, xi_c (growth) = 2 A"
    assert _series_label(["vg"], (None,)) == "vg -"          # nothing else to tell it by
