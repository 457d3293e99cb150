"""Sweep files: points, seeds, ids, shorten, and errors that name the file, the key and what was expected."""


import pytest
import yaml

from sweep_helpers import CONFIGS, REPO, SMOKE, write_sweep
from grainsim.configtools import ConfigError
from grainsim.sweeps.spec import get_dotted, load_sweep, set_dotted

BASE = CONFIGS / "bcca_beta07.yaml"


def test_product_points_seeds_and_ids(tmp_path):
    spec = load_sweep(write_sweep(tmp_path, axes={"sinter.beta": [0.2, 0.5, 0.7], "collision.velocity": [1, 10]}))
    assert len(spec.points) == 6
    assert [(p.params["sinter.beta"], p.params["collision.velocity"]) for p in spec.points][:3] == [(0.2, 1), (0.2, 10), (0.5, 1)]
    for p in spec.points:
        assert p.config["sinter"]["beta"] == p.params["sinter.beta"]
        assert p.config["collision"]["velocity"] == p.params["collision.velocity"]
        assert p.config["seed"] == p.params["seed"]  # derived, recorded as a parameter
    seeds = [p.params["seed"] for p in spec.points]
    assert len(set(seeds)) == 6 and 1 not in seeds  # each its own, not the base seed
    assert len({p.point_id for p in spec.points}) == 6
    assert spec.axis_keys == ["sinter.beta", "collision.velocity", "seed"]
    # stable: the same file gives the same ids; adding a value keeps the other points' seeds and ids
    again = load_sweep(write_sweep(tmp_path, "u", axes={"sinter.beta": [0.2, 0.5, 0.7, 0.3], "collision.velocity": [1, 10]}))
    old = {p.point_id: p.params["seed"] for p in spec.points}
    new = {p.point_id: p.params["seed"] for p in again.points}
    assert old.items() <= new.items()


def test_seed_axis_is_used_as_given(tmp_path):
    spec = load_sweep(write_sweep(tmp_path, axes={"seed": [1, 2, 3]}))
    assert [p.config["seed"] for p in spec.points] == [1, 2, 3]


def test_zip_linked_keys_set_and_shorten(tmp_path):
    base = CONFIGS / "compacted_vg10_vc10_beta07.yaml"
    spec = load_sweep(write_sweep(
        tmp_path, base=base, mode="zip",
        axes={"collision.velocity, collision.aggregates.0.growth_velocity": [1.0, 3.0, [5.0, 6.0]], "seed": [7, 8, 9]},
        set={"sinter.beta": 0.5, "collision.aggregates.0.seed": 1},
        shorten={"grains": 8, "max_time": 50, "drop_observers": ["energy"]},
    ))
    assert len(spec.points) == 3
    got = [(p.config["collision"]["velocity"], p.config["collision"]["aggregates"][0]["growth_velocity"], p.config["seed"])
           for p in spec.points]
    assert got == [(1.0, 1.0, 7), (3.0, 3.0, 8), (5.0, 6.0, 9)]
    for p in spec.points:
        assert p.config["sinter"]["beta"] == 0.5
        assert p.config["collision"]["aggregates"][0]["grains"] == 8
        assert p.config["collision"]["aggregates"][0]["seed"] == 1
        assert p.config["run"]["max_time"] == 50
        assert "energy" not in p.config["observers"]


def test_relative_base(tmp_path):
    (tmp_path / "sweeps").mkdir()
    (tmp_path / "base.yaml").write_text(BASE.read_text())
    path = write_sweep(tmp_path / "sweeps", base="../base.yaml", axes={"seed": [1]})
    assert load_sweep(path).base == (tmp_path / "base.yaml").resolve()


@pytest.mark.parametrize(
    "body, key, message",
    [
        ({"axes": {"seed": [1]}, "modes": "zip"}, "modes", "unknown key; did you mean 'mode'"),
        ({"axes": {"seed": [1]}, "mode": "cartesian"}, "mode", "expected one of product, zip"),
        ({"axes": {"seed": []}}, "axes.seed", "non-empty list"),
        ({"axes": {"seed": 3}}, "axes.seed", "non-empty list"),
        ({"axes": ["seed"]}, "axes", "mapping of dotted config keys"),
        ({"axes": {"seed": [1, 2], "sinter.beta": [0.5]}, "mode": "zip"}, "axes", "equal length"),
        ({"axes": {"a..b": [1]}}, "axes.a..b", "empty part"),
        ({"axes": {"seed": [1]}, "set": {"seed": 2}}, "set.seed", "also an axis key"),
        ({"axes": {"seed": [1, 1]}}, "axes", "are the same run"),
        ({"axes": {"x, y": [[1, 2, 3]]}}, "axes.x, y.0", "expected 2 values"),
        ({"axes": {"seed": [1]}, "shorten": {"grain": 4}}, "shorten.grain", "unknown key; did you mean 'grains'"),
        ({"axes": {"collision.aggregates.5.grains": [4]}}, "axes.collision.aggregates.5.grains", "out of range"),
    ],
)
def test_sweep_file_errors(tmp_path, body, key, message):
    path = write_sweep(tmp_path, **body)
    with pytest.raises(ConfigError) as err:
        load_sweep(path)
    text = str(err.value)
    assert text.startswith(str(path)), text
    assert f": {key}: " in text, text
    assert message in text, text


def test_missing_and_bad_base(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("axes: {seed: [1]}\n")
    with pytest.raises(ConfigError, match="missing key 'base'"):
        load_sweep(path)
    path.write_text("base: nowhere.yaml\n")
    with pytest.raises(ConfigError, match=r"s.yaml:1:1: base: no config file"):
        load_sweep(path)


def test_every_point_is_validated_before_anything_runs(tmp_path):
    path = write_sweep(tmp_path, axes={"sinter.beta": [0.5, 1.5]})
    with pytest.raises(ConfigError) as err:
        load_sweep(path)
    text = str(err.value)
    assert "point 1 (sinter.beta=1.5" in text and "sinter.beta" in text
    path = write_sweep(tmp_path, axes={"sinter.bta": [0.5]})
    with pytest.raises(ConfigError, match="point 0 .*sinter.bta: unknown key; did you mean 'beta'"):
        load_sweep(path)


def test_dotted_keys():
    data = {"a": {"b": [{"c": 1}, {"c": 2}]}}
    set_dotted(data, "a.b.1.c", 5)
    set_dotted(data, "x.y", [1, 2])
    assert data["a"]["b"][1]["c"] == 5 and data["x"] == {"y": [1, 2]}
    assert get_dotted(data, "a.b.1.c") == 5 and get_dotted(data, "a.b.7.c", "none") == "none"
    with pytest.raises(ValueError, match="expected an index"):
        set_dotted(data, "a.b.c", 1)
    with pytest.raises(ValueError, match="neither a mapping nor a list"):
        set_dotted(data, "a.b.0.c.d", 1)


def test_campaign_files_load():
    """Every sweep file under configs/sweeps/ is valid; the campaigns have the SPEC section 6 sizes."""
    files = sorted((REPO / "configs" / "sweeps").glob("*.yaml"))
    names = {f.stem for f in files}
    assert "smoke" in names and len(files) >= 5, names
    specs = {}
    for path in files:
        specs[path.stem] = spec = load_sweep(path)
        text = yaml.safe_load(path.read_text())
        assert text.get("description") or path.stem == "smoke"
    assert len(specs["smoke"].points) <= 10
    betas = [0.123, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
    for name in ("bcca_xi2", "bcca_xi30"):
        spec = specs[name]
        assert sorted({p.params["sinter.beta"] for p in spec.points}) == betas
        assert sorted({p.params["seed"] for p in spec.points}) == [1, 2, 3, 4, 5]
        assert min(p.params["collision.velocity"] for p in spec.points) == 1
        assert max(p.params["collision.velocity"] for p in spec.points) == 100
    xi = {name: specs[name].points[0].config["contacts"]["models"]["jkr"]["xi_c"]
          for name in ("bcca_xi2", "bcca_xi30")}
    assert xi == {"bcca_xi2": 2e-10, "bcca_xi30": 3e-9}
    for name, vgs in (("xi2", [1, 2, 3, 4, 5, 7.5, 10, 15, 20]), ("xi30", [1, 3, 5, 10, 15, 20])):
        for kind in ("compacted", "compacted_vc_eq_vg"):
            spec = specs[f"{kind}_{name}"]
            aggs = [p.config["collision"]["aggregates"] for p in spec.points]
            assert all(len(a) == 1 and a[0]["generator"] == "compacted" and a[0]["seed"] == 1 for a in aggs)
            assert sorted({a[0]["growth_velocity"] for a in aggs}) == vgs
            assert {a[0]["xi_c"] for a in aggs} == {xi[f"bcca_{name}"]}
            if kind == "compacted_vc_eq_vg":
                assert all(p.config["collision"]["velocity"] == p.config["collision"]["aggregates"][0]["growth_velocity"]
                           for p in spec.points)


SENSITIVITY_DEFAULTS = {
    "run.max_time": 20000, "run.dt_factor": 0.02, "contacts.models.jkr.snap_in": "motion",
    "contacts.models.jkr.sliding_stiffness": "source", "grains.inertia": "sphere",
    "sinter.shrinkage_law": "source", "sinter.shear_lever": "mid_plane", "sinter.recontact": "shrunk",
}
SENSITIVITY_FLIPS = {
    "run.max_time": 3168, "run.dt_factor": 0.01, "contacts.models.jkr.snap_in": "dissipated",
    "contacts.models.jkr.sliding_stiffness": "wada", "grains.inertia": "disk",
    "sinter.shrinkage_law": ["geometric", "none"], "sinter.shear_lever": "radius", "sinter.recontact": "original",
}
SINTER_ONLY = {"sinter.shrinkage_law", "sinter.shear_lever", "sinter.recontact"}


def test_sensitivity_campaign_flips_one_choice_at_a_time():
    """configs/sweeps/sensitivity.yaml: seeds 1-5 slowest; per seed and case the default and
    every flip of one choice (the sinter-only ones only at beta 0.7); full-size, to max_time."""
    spec = load_sweep(REPO / "configs" / "sweeps" / "sensitivity.yaml")
    points = spec.points
    assert spec.axis_keys[0] == "seed"
    assert [p.params["seed"] for p in points] == sorted(p.params["seed"] for p in points)
    assert sorted({p.params["seed"] for p in points}) == [1, 2, 3, 4, 5]
    cases = {(0.7, 10), (0.123, 30), (0.123, 10)}
    expected = {}
    for beta, velocity in cases:
        flips = [("default", None)]
        for key, values in SENSITIVITY_FLIPS.items():
            if beta < 0.2 and key in SINTER_ONLY:
                continue
            flips += [(key, v) for v in (values if isinstance(values, list) else [values])]
        expected[(beta, velocity)] = flips
    seen = {}
    for p in points:
        case = (p.params["sinter.beta"], p.params["collision.velocity"])
        changed = [k for k, v in SENSITIVITY_DEFAULTS.items() if p.params[k] != v]
        assert len(changed) <= 1, p.label
        flip = (changed[0], p.params[changed[0]]) if changed else ("default", None)
        seen.setdefault((p.params["seed"], case), []).append(flip)
        config = p.config
        assert config["observers"]["outcome"]["stop"] == "never" and "snapshots" not in config["observers"]
        assert [a["grains"] for a in config["collision"]["aggregates"]] == [1024, 1024]
        assert config["contacts"]["models"]["jkr"]["xi_c"] == 2e-10
    assert set(seen) == {(seed, case) for seed in range(1, 6) for case in cases}
    for (seed, case), flips in seen.items():
        assert sorted(flips, key=str) == sorted(expected[case], key=str), (seed, case)
    assert len(points) == 5 * (10 + 6 + 6)
    # The sensitivity table (grainsim.validation.sensitivity) finds each case's default as the
    # centre of the star, and every other point one config key away from it.
    from grainsim.validation.campaigns import Entry
    from grainsim.validation.sensitivity import default_point, differences

    group = [Entry("sensitivity", p.point_id, p.index, "done", p.params, p.config, {}, {}, 1.0)
             for p in points if p.params["seed"] == 1 and p.params["sinter.beta"] == 0.7]
    base = default_point(group)
    assert all(base.params[k] == v for k, v in SENSITIVITY_DEFAULTS.items())
    assert all(len(differences(base.config, e.config)) == 1 for e in group if e is not base)


def test_options_added_later_keep_the_ids_of_existing_stores():
    """Point ids hash the resolved config without the options added after the first stores
    were filled (grains.inertia, snap_in, shear_lever) while they are at their defaults: the
    ids below were those of these points before the options existed. A failure here means a
    change renames every run of every existing store; declare a new option with
    grainsim.configtools.added_option to keep them."""
    smoke = load_sweep(SMOKE)
    validation = load_sweep(REPO / "configs" / "validation" / "bcca.yaml")
    assert [p.point_id for p in smoke.points[:2]] == ["f21d57984386", "13c07dbff979"]
    assert [p.point_id for p in validation.points[:2]] == ["0b7074fc7510", "e4fdd830a5b8"]
    # The committed campaign store names its runs by these ids.
    store = REPO / "validation" / "bcca" / "results.sqlite"
    if store.exists():
        import sqlite3

        with sqlite3.connect(f"file:{store}?mode=ro&immutable=1", uri=True) as conn:
            stored = {row[0] for row in conn.execute("SELECT point_id FROM runs WHERE status = 'done'")}
        assert stored and stored <= {p.point_id for p in validation.points}
    point = smoke.points[0]
    assert point.config["grains"]["inertia"] == "sphere"  # the full config has the option
    assert point.config["contacts"]["models"]["jkr"]["snap_in"] == "motion"


def test_options_added_later_count_in_the_id_when_set(tmp_path):
    spec = load_sweep(write_sweep(tmp_path, axes={"seed": [3], "grains.inertia": ["sphere", "disk"],
                                                  "contacts.models.jkr.snap_in": ["motion", "dissipated"]}))
    assert len({p.point_id for p in spec.points}) == 4
    plain = load_sweep(write_sweep(tmp_path, "plain", axes={"seed": [3]}))
    (default,) = [p for p in spec.points if p.params["grains.inertia"] == "sphere"
                  and p.params["contacts.models.jkr.snap_in"] == "motion"]
    assert default.point_id == plain.points[0].point_id  # set to the default: the same run


def test_smoke_is_small():
    spec = load_sweep(SMOKE)
    assert spec.shorten is not None and spec.shorten.grains <= 32 and spec.shorten.max_time <= 2000
    assert 4 <= len(spec.points) <= 10


def test_compacted_validation_campaign_feeds_the_report():
    """configs/validation/compacted.yaml: its first points are SPEC section 8's compacted
    statement (Vg = Vc = 3 m/s, non-sintered and beta 0.7), seed-major; the report's figure
    jobs of Figs. 10 and 13 find their points in it by the facts it records."""
    from grainsim.sweeps.figures import run_facts
    from grainsim.validation.campaigns import Campaign, Entry
    from grainsim.validation.figureset import JOBS

    spec = load_sweep(REPO / "configs" / "validation" / "compacted.yaml")
    assert spec.name.startswith("validation_compacted")
    points = spec.points
    assert len({p.point_id for p in points}) == len(points)
    first = [(p.params["seed"], p.params["sinter.beta"], p.params["collision.velocity"],
              p.params["collision.aggregates.0.growth_velocity"]) for p in points[:2]]
    assert first == [(1, 0.123, 3.0, 3.0), (1, 0.7, 3.0, 3.0)]
    assert all(p.config["collision"]["aggregates"][0]["generator"] == "compacted" for p in points)
    assert {p.params["seed"] for p in points} == {1, 2, 3, 4, 5}
    entries = [Entry("compacted", p.point_id, p.index, "pending", p.params, p.config,
                     run_facts(p.config), None, None) for p in points]
    campaign = Campaign("compacted", REPO / "validation" / "compacted", tuple(entries), None)
    found = {job.filename: len(job.entries([campaign])) for job in JOBS}
    # Fig. 10: Vg 1, 3, 10 at five Vc, and the statement point (Vg = Vc = 3), five seeds
    assert found["fig10_nonsintered.png"] == found["fig10_beta07.png"] == 5 * (3 * 5 + 1)
    assert found["fig13_vc_eq_vg_xi2.png"] >= 5 * 3 * 8
    # Fig. 13 at 30 A (block D): Vg = Vc = 1, 3, 5, 10, 15, 20 m/s, three betas, five seeds
    assert found["fig13_vc_eq_vg_xi30.png"] == 5 * 3 * 6
    assert found["fig17_criterion_compacted.png"] > 0



def test_damping_campaign_pairs_each_undamped_point_of_the_validation_campaign():
    """configs/sweeps/damping.yaml: seeds 1-5 slowest; the four reference cases without and with
    damping; the undamped points are the BCCA validation campaign's (same ids), the damped ones
    differ from them in the damping time only; full-size, to max_time."""
    spec = load_sweep(REPO / "configs" / "sweeps" / "damping.yaml")
    points = spec.points
    assert len(points) == 40 and spec.axis_keys[0] == "seed"
    assert [p.params["seed"] for p in points] == sorted(p.params["seed"] for p in points)
    validation = {p.point_id: p for p in load_sweep(REPO / "configs" / "validation" / "bcca.yaml").points}
    from grainsim.validation.sensitivity import differences

    cases = {(0.7, 10), (0.123, 10), (0.123, 30), (0.123, 50)}
    undamped = {}
    for p in points:
        case = (p.params["sinter.beta"], p.params["collision.velocity"])
        assert case in cases
        config = p.config
        assert [a["grains"] for a in config["collision"]["aggregates"]] == [1024, 1024]
        assert config["observers"]["outcome"]["stop"] == "never"
        if p.params["contacts.models.jkr.damping_time"] == 0.0:
            assert p.point_id in validation
            undamped[(p.params["seed"], case)] = config
    assert len(undamped) == 20
    for p in points:
        if p.params["contacts.models.jkr.damping_time"] > 0.0:
            base = undamped[(p.params["seed"], (p.params["sinter.beta"], p.params["collision.velocity"]))]
            assert list(differences(base, p.config)) == ["contacts.models.jkr.damping_time"]
