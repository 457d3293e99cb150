"""Campaign stores with synthetic summaries, made through the sweep store's own API.

(A module of its own name, not conftest: ``from conftest import`` could pick up another conftest.)

The BCCA campaign's numbers are chosen so that every statement's decision is
known by hand (see ``bcca_summary``); the tests check the tables against them.
"""

from pathlib import Path

import yaml

from grainsim.sweeps.spec import load_sweep
from grainsim.sweeps.store import open_store

REPO = Path(__file__).resolve().parents[2]
BASE = REPO / "configs" / "validation" / "bcca_base.yaml"
RUN_SECONDS = 100.0
T_END = 20000.0
VELOCITIES = [3.2, 10.0, 30.0, 50.0, 100.0]
PENDING = {(0.7, 50.0, 3)}
"""(beta, Vc, seed) of the BCCA run left unfinished."""

# (beta, Vc) -> sticking efficiency of every seed (None: seed-dependent, see bcca_summary)
SE = {
    (0.123, 3.2): 1.0, (0.123, 10.0): 1.0, (0.123, 30.0): None, (0.123, 50.0): 0.8, (0.123, 100.0): 0.3,
    (0.7, 3.2): 0.995, (0.7, 10.0): 0.55, (0.7, 30.0): 0.2, (0.7, 50.0): 0.1, (0.7, 100.0): 0.05,
}


def write_sweep(directory: Path, name: str, axes: dict, mode: str = "product") -> Path:
    path = Path(directory) / f"{name}.yaml"
    path.write_text(yaml.safe_dump({"name": name, "base": str(BASE), "mode": mode, "axes": axes}, sort_keys=False))
    return path


def make_campaign(results: Path, name: str, axes: dict, summary_of, pending=lambda config: False,
                  mode: str = "product", keep_open: bool = False):
    """A store RESULTS/NAME/results.sqlite with every point registered and the runs finished
    with ``summary_of(config)`` in ``RUN_SECONDS`` s, except those ``pending`` says.
    Returns the directory (and the open store with ``keep_open``)."""
    spec = load_sweep(write_sweep(results.parent, name, axes, mode))
    out = results / name
    store = open_store(out)
    store.set_meta(axis_keys=spec.axis_keys)
    store.register(spec.points, spec.axis_keys)
    for p in spec.points:
        if not pending(p.config):
            store.start(p.point_id)
            store.finish(p.point_id, {"summary": summary_of(p.config), "seconds": RUN_SECONDS})
    if keep_open:
        return out, store
    store.close()
    return out


def key_of(config) -> tuple:
    return config["sinter"]["beta"], config["collision"]["velocity"], config["seed"]


def bcca_summary(config) -> dict:
    """A summary with known numbers:

    * sticking efficiency: ``SE``; non-sintered at 30 m/s 0.95 + 0.01 seed (seeds 1-3: mean 0.97, std 0.01);
      fragment mass fraction 1 - SE from Vc 30 m/s up, else 0;
    * outcome: sticking for SE >= 0.9, bouncing at SE 0.55, fragmentation below;
    * energy at every point: rolling friction 0.8 (non-sintered) / 0.1 (0.7), kinetic 0.1 / 0.5;
    * necks (beta 0.7; 2048 initial necks): per initial neck 1e-3 x^0.5 (rolling), 1e-4 x (sliding),
      none stretching, x = E_k/E_sint = Vc^2 / 10;
    * stop rules: the heuristic fires at 5000 T_n with the final outcome, except at beta 0.7, 10 m/s,
      seed 1, where it says 'sticking', 1.0; the proof fires at 2000 T_n at 100 m/s, beta 0.7;
    * fragments: 1 when sticking, else 10 x seed; contacts formed 1024 x seed, broken 512 x seed.
    """
    beta, v, seed = key_of(config)
    se = SE[(beta, v)] if SE[(beta, v)] is not None else 0.95 + 0.01 * seed
    outcome = "sticking" if se >= 0.9 else ("bouncing" if se == 0.55 else "fragmentation")
    sintered = beta > 0.2
    x = v**2 / 10.0
    necks = {"rolling": 1e-3 * x**0.5 * 2048, "sliding": 1e-4 * x * 2048, "stretching": 0.0} if sintered else \
        dict.fromkeys(("rolling", "sliding", "stretching"), 0.0)
    wrong = (beta, v, seed) == (0.7, 10.0, 1)
    proof = (beta, v) == (0.7, 100.0)
    return {
        "grains": 2048, "initial_mean_contacts_per_grain": 2.0, "stopped_by": "max_time", "simulated_time_tn": T_END,
        "stop_rule": "never", "outcome_final": True,
        "sticking_efficiency": se, "gyration_radius_R": 30.0 + seed, "fragment_mass_fraction": 1.0 - se if v >= 30 else 0.0,
        "outcome": outcome, "connected_fraction_last_quarter": 1.0 if outcome == "sticking" else 0.25,
        "separation_speed_last_quarter_m_s": 0.0,
        "energy_fractions": {"rolling_friction": 0.1 if sintered else 0.8, "sliding_friction": 0.05,
                             "break_nonsintered": 0.0, "break_sintered_rolling": 0.02, "break_sintered_sliding": 0.0,
                             "break_sintered_stretching": 0.0, "elastic": 0.03, "contact_formation": -0.02,
                             "kinetic": 0.5 if sintered else 0.1, "kinetic_rotational": 0.01},
        "broken_necks": necks, "broken_necks_per_grain": {m: n / 2048 for m, n in necks.items()},
        "E_k_over_E_sint": x,
        "heuristic_stop_time_tn": 5000.0, "heuristic_outcome": "sticking" if wrong else outcome,
        "heuristic_sticking_efficiency": 1.0 if wrong else se,
        "proof_stop_time_tn": 2000.0 if proof else None, "proof_outcome": outcome if proof else None,
        "proof_sticking_efficiency": se if proof else None,
        "fragments": 1 if outcome == "sticking" else 10 * seed,
        "events": {"contacts_formed": 1024 * seed, "contacts_broken": 512 * seed},
    }


def make_bcca(results: Path, **kwargs):
    axes = {"sinter.beta": [0.123, 0.7], "collision.velocity": VELOCITIES, "seed": [1, 2, 3]}
    return make_campaign(results, "bcca", axes, bcca_summary, pending=lambda c: key_of(c) in PENDING, **kwargs)


def sensitivity_summary(config) -> dict:
    """SE 0.6 by default; shrinkage 'geometric' adds 0.1 x seed, dt_factor 0.01 takes 0.05; outcome
    sticking from SE 0.75 up, else bouncing; rolling friction 0.3 by default, +0.02 with 'geometric'."""
    seed = config["seed"]
    geometric = config["sinter"]["shrinkage_law"] == "geometric"
    fine = config["run"]["dt_factor"] == 0.01
    se = 0.6 + (0.1 * seed if geometric else 0.0) - (0.05 if fine else 0.0)
    summary = bcca_summary(config)
    summary["sticking_efficiency"] = se
    summary["outcome"] = "sticking" if se >= 0.75 else "bouncing"
    summary["energy_fractions"]["rolling_friction"] = 0.3 + (0.02 if geometric else 0.0)
    return summary


def make_sensitivity(results: Path):
    choices = [[law, dt, seed] for seed in (1, 2) for law, dt in (("source", 0.02), ("geometric", 0.02), ("source", 0.01))]
    axes = {"sinter.beta, collision.velocity": [[0.7, 10.0], [0.123, 30.0]],
            "sinter.shrinkage_law, run.dt_factor, seed": choices}
    return make_campaign(results, "sensitivity_demo", axes, sensitivity_summary)
