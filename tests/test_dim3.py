"""The 3D kernel (grainsim.kernel.template3d) with the 3D JKR law, and dimensions: 3 configs.

Scenes are a few grains, so the cost is the 3D kernel's compilation (once per
session, numba's disk cache after that) plus seconds of stepping.
"""

import math

import numpy as np
import pytest

from grainsim import api, hookimpl
from grainsim.config import load_config
from grainsim.configtools import ConfigError
from grainsim.errors import ResumeError
from grainsim.material import Material
from grainsim.registry import Registry, plugin_manager
from grainsim.scenes import SCENES, place_pair
from grainsim.simulation import Scene, Simulation
from grainsim.testing import momenta
from grainsim_jkr.model import MODEL as JKR
from grainsim_jkr.model import JKRParams, jkr_constants

R = 0.1e-6
MATERIAL = Material()
D0 = jkr_constants(JKRParams(), MATERIAL, R)["delta_0"]
DT = 2e-12


def tetrahedron(speed, spin, seed=0, xi_c=2e-10):
    """Four grains at the corners of a regular tetrahedron at the JKR rest distance (6 contacts),
    random velocities of scale ``speed`` (m/s, zero total momentum) and spins of scale ``spin`` (rad/s)."""
    d = 2 * R - D0
    corners = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=float)
    pos = corners * d / (2 * math.sqrt(2))
    rng = np.random.default_rng(seed)
    vel = rng.normal(0.0, speed, (4, 3))
    vel -= vel.mean(axis=0)
    quat = rng.normal(size=(4, 4))
    return Scene(
        material=MATERIAL, models=[(JKR, JKRParams(xi_c=xi_c))], touch=0, pos=pos, vel=vel,
        phi=quat / np.linalg.norm(quat, axis=1)[:, None], omega=rng.normal(0.0, spin, (4, 3)),
        radius=np.full(4, R), mass=np.full(4, MATERIAL.grain_mass(R)),
        pairs=np.array([(i, j) for i in range(4) for j in range(i + 1, 4)]), pair_models=np.zeros(6, dtype=np.int64),
    )


def worst_balance_error(scene, dt, duration, cuts=False):
    sim = Simulation(scene, dt, 0.2 * R)
    worst = 0.0
    for _ in range(20):
        sim.advance(int(round(duration / dt)) // 20)
        books = sim.books()
        if not cuts:
            assert sum(books["dissipated"].values()) == 0.0, "the check needs a run without spring cuts"
        assert books["elastic"]["jkr.twisting"] > 0 and books["elastic"]["jkr.rolling"] > 0
        worst = max(worst, books["balance_error"])
    assert books["counts"] == {"contacts_broken": 0, "contacts_formed": 0}
    if cuts:
        assert books["dissipated"]["rolling_friction"] > 0 and books["dissipated"]["sliding_friction"] > 0
    return worst


def test_energy_error_falls_as_dt_squared():
    """Six loaded contacts (normal, rolling, sliding, twisting), no cut, no contact change:
    halving dt divides the worst energy error over the same time by 4 (3.2-4.8, as in 2D:
    the error oscillates and the worst sample is not at exactly the same phase)."""
    duration = 1e-8
    coarse = worst_balance_error(tetrahedron(0.02, 2e5, xi_c=30e-10), 4 * DT, duration)
    fine = worst_balance_error(tetrahedron(0.02, 2e5, xi_c=30e-10), 2 * DT, duration)
    assert coarse < 1e-2
    assert 3.2 < coarse / fine < 4.8


def test_books_with_spring_cuts_close_as_dt_squared():
    """Rolling and sliding cuts, no contact change: each cut books the work of its constant force,
    so the books still close as O(dt^2) (ratio 3.2-4.8 for dt halved, as without cuts)."""
    duration = 1e-8
    coarse = worst_balance_error(tetrahedron(0.3, 3e7, seed=3), 4 * DT, duration, cuts=True)
    fine = worst_balance_error(tetrahedron(0.3, 3e7, seed=3), 2 * DT, duration, cuts=True)
    assert 3.2 < coarse / fine < 4.8


def test_rigid_motion_changes_nothing():
    """The whole scene turned by a rotation Q (positions, velocities, spins; orientations q_Q q)
    and shifted: the same motion, turned and shifted, to 1e-8 of R (rounding grows over 5000
    steps of a chaotic system), the same books to 1e-6."""
    from scipy.spatial.transform import Rotation

    turn = Rotation.from_rotvec([0.4, -1.1, 0.7])
    shift = np.array([3e-6, -5e-6, 2e-6])
    base = tetrahedron(1.0, 1e8, seed=5)
    moved = tetrahedron(1.0, 1e8, seed=5)
    q = turn.as_quat()  # scipy: (x, y, z, w)
    qw, qv = q[3], q[:3]
    quat = base.phi
    moved.pos = turn.apply(base.pos) + shift
    moved.vel = turn.apply(base.vel)
    moved.omega = turn.apply(base.omega)
    moved.phi = np.column_stack([qw * quat[:, 0] - quat[:, 1:] @ qv,
                                 qw * quat[:, 1:] + quat[:, :1] * qv + np.cross(qv, quat[:, 1:])])
    sims = [Simulation(scene, DT, 0.2 * R) for scene in (base, moved)]
    for sim in sims:
        sim.advance(5000)
    a, b = sims[0].state, sims[1].state
    assert np.abs(b.pos - (turn.apply(a.pos) + shift)).max() < 1e-8 * R
    assert np.abs(b.omega - turn.apply(a.omega)).max() < 1e-6 * np.abs(a.omega).max()
    books = [sim.books() for sim in sims]
    assert books[0]["dissipated"]["rolling_friction"] > 0
    for channel, value in books[0]["dissipated"].items():
        assert books[1]["dissipated"][channel] == pytest.approx(value, rel=1e-6, abs=1e-30)


def test_neighbour_list_3d_finds_every_close_pair():
    """build_pairs3 against brute force: 300 grains in a box, every pair closer than
    r_i + r_j + skin listed once, no other."""
    from grainsim.kernel.neighbours import build_pairs3

    rng = np.random.default_rng(4)
    n, skin = 300, 0.2 * R
    pos = rng.uniform(-8 * R, 8 * R, (n, 3))
    radius = rng.uniform(0.8 * R, 1.2 * R, n)
    nli, nlj = np.zeros(20 * n, dtype=np.int64), np.zeros(20 * n, dtype=np.int64)
    cells = np.zeros((5, 1024), dtype=np.int64)
    none = np.zeros(1, dtype=np.int64)
    count = build_pairs3(pos, radius, skin, np.zeros((n, 1), dtype=np.int64), np.zeros(n, dtype=np.int64), none,
                         none, nli, nlj, np.zeros((n, 3)), cells)
    found = {tuple(sorted(p)) for p in zip(nli[:count], nlj[:count])}
    dist = np.linalg.norm(pos[:, None] - pos[None], axis=2)
    close = dist < radius[:, None] + radius[None] + skin
    expected = {(i, j) for i, j in zip(*np.nonzero(np.triu(close, 1)))}
    assert count == len(found) == len(expected) > 100
    assert found == expected


def test_momentum_and_angular_momentum_conserved_through_cuts_and_breaks():
    """Fast random motion cuts every spring and breaks contacts; the books close; linear momentum (pairwise
    forces) and angular momentum (energies invariant under a common rotation, exact gradients)
    hold to rounding: 1e-12 of their scales."""
    scene = tetrahedron(3.0, 3e8, seed=3)
    sim = Simulation(scene, DT, 0.2 * R)
    p0, l0 = momenta(sim.state)
    sim.advance(20000)
    books = sim.books()
    for channel in ("rolling_friction", "sliding_friction", "twisting_friction"):
        assert books["dissipated"][channel] > 0, channel
    assert books["counts"]["contacts_broken"] > 0
    # Everything booked: the books close to 1e-3 (the contact events' O(dt) errors), as in 2D.
    assert books["balance_error"] < 1e-3
    p1, l1 = momenta(sim.state)
    pscale = float(np.sum(scene.mass * np.linalg.norm(scene.vel, axis=1)))
    lscale = pscale * 10 * R + float(np.sum(sim.state.inertia * np.linalg.norm(scene.omega, axis=1)))
    assert np.abs(p1 - p0).max() < 1e-12 * pscale
    assert np.abs(l1 - l0).max() < 1e-12 * lscale


def test_orientations_stay_unit_quaternions():
    """The exact turn by omega dt, renormalised: |q| = 1 to rounding after 2e4 fast steps."""
    sim = Simulation(tetrahedron(3.0, 3e8, seed=3), DT, 0.2 * R)
    sim.advance(20000)
    assert np.abs(np.linalg.norm(sim.state.rot, axis=1) - 1.0).max() < 1e-14


def pair_config(dimensions, **pair):
    return load_config({
        "scene": "pair", "pair": {"dimensions": dimensions, "velocity": 3.0, "offset": 0.5, "bonded": False,
                                  "separation": 2.1, "spin": 3e8, **pair},
        "run": {"dt": DT},
    })


def test_planar_3d_motion_is_the_2d_motion():
    """A pair moving in the z = 0 plane and spinning about z: the 3D kernel and law give the 2D
    kernel's run (no twist arises in the plane; the rolling and sliding cuts are the same
    unique turns). Through contact formation and rolling and sliding cuts the two agree to
    1e-9 of the motion's scales (rounding, amplified by the cuts' square roots)."""
    sims = {}
    for dims in (2, 3):
        config = pair_config(dims)
        sims[dims] = Simulation(SCENES["pair"].build(config), DT, 0.2 * R)
        sims[dims].advance(6000)
    two, three = sims[2].state, sims[3].state
    books2, books3 = sims[2].books(), sims[3].books()
    assert books2["dissipated"]["rolling_friction"] > 0 and books2["dissipated"]["sliding_friction"] > 0
    assert np.abs(three.pos[:, :2] - two.pos).max() < 1e-9 * R
    assert np.abs(three.pos[:, 2]).max() == 0.0
    assert np.abs(three.vel[:, :2] - two.vel).max() < 1e-9 * 3.0
    assert np.abs(three.omega[:, 2] - two.omega).max() < 1e-9 * 3e8
    for channel, value in books2["dissipated"].items():
        assert books3["dissipated"][channel] == pytest.approx(value, rel=1e-8, abs=1e-9 * books2["total"])
    assert books3["dissipated"]["twisting_friction"] == 0.0


def test_small_3d_collision_of_hand_made_aggregates():
    """Two hand-made 3D aggregates (a tetrahedron and a line of three grains, off the axis in z)
    placed by the collision scene's place_pair: they meet, form contacts, and the momentum
    stays zero to rounding."""
    tet = tetrahedron(0.0, 0.0)

    class Aggregate:
        def __init__(self, positions, contacts):
            self.positions = positions
            self.radii = np.full(len(positions), R)
            self.angles = np.tile([1.0, 0.0, 0.0, 0.0], (len(positions), 1))
            self.contacts = np.array(contacts)
            self.n_grains = len(positions)

    d = 2 * R - D0
    line = np.array([[0.0, 0.0, 0.3 * R], [0.0, d, 0.3 * R], [0.0, 2 * d, 0.3 * R]])
    placed = place_pair(Aggregate(tet.pos, tet.pairs), Aggregate(line, [(0, 1), (1, 2)]), 2.0, 0.2 * R, 0.1 * R)
    scene = Scene(material=MATERIAL, models=[(JKR, JKRParams())], touch=0, pos=placed.pos, vel=placed.vel,
                  phi=placed.phi, radius=placed.radii, mass=np.full(7, MATERIAL.grain_mass(R)), pairs=placed.pairs,
                  pair_models=np.zeros(len(placed.pairs), dtype=np.int64), groups=placed.groups)
    sim = Simulation(scene, DT, 0.2 * R)
    assert sim.state.n_contacts == 8
    sim.advance(15000)  # first touch after ~7500 steps
    assert sim.books()["counts"]["contacts_formed"] > 0  # the initial 8 are not counted
    p, _ = momenta(sim.state)
    assert np.abs(p).max() < 1e-12 * float(np.sum(scene.mass * np.linalg.norm(scene.vel, axis=1)))


PAIR_3D = {
    "scene": "pair", "pair": {"dimensions": 3, "velocity": 3.0, "offset": 0.5, "bonded": False, "separation": 2.1,
                              "spin": 1e8},
    "run": {"max_time": 10, "chunk_steps": 50}, "observers": ["energy", "fragments", "outcome", "contacts"],
}


def final_arrays(out):
    with np.load(out / "final_state.npz") as state:
        return {k: state[k] for k in state.files}


def test_3d_pair_config_runs_and_resumes_bit_identically(tmp_path):
    """grainsim's run of a 3D pair with checkpoints: the observers that work in 3D report, the
    summary says dimensions 3, the final state holds quaternions, and the run resumed from its
    last checkpoint ends bit-identical to the uninterrupted one."""
    result = api.run(load_config(PAIR_3D), tmp_path / "out", checkpoint_every=2.5)
    summary = result.summary
    assert summary["dimensions"] == 3 and summary["fragments"] == 1
    assert summary["energy_balance_error"] < 0.02
    reference = final_arrays(tmp_path / "out")
    assert reference["orientations"].shape == (2, 4) and reference["positions"].shape == (2, 3)
    assert reference["contact_pointers"].shape == (1, 12)
    api.resume(tmp_path / "out")
    for name, array in reference.items():
        assert np.array_equal(array, final_arrays(tmp_path / "out")[name]), name


def test_3d_checkpoint_with_2d_pointers_is_refused(tmp_path):
    from damage import rewrite_checkpoint

    api.run(load_config(PAIR_3D), tmp_path / "out", checkpoint_every=2.5)

    def flat(members):
        members["state.cptr"] = np.ascontiguousarray(members["state.cptr"][:, :4])
        return members

    rewrite_checkpoint(tmp_path / "out" / "checkpoint.npz", arrays=flat)
    with pytest.raises(ResumeError, match=r"cptr must be float64 of shape \(\d+, 12\)"):
        api.resume(tmp_path / "out")


@pytest.mark.parametrize("extra, key, message", [
    ({"contacts": {"models": {"rough": {"damping_time": 1e-12}}}}, "contacts.models.rough.damping_time",
     "only its default"),
    ({"contacts": {"models": {"jkr": {"adhesion_hysteresis": 0.1}}}}, "adhesion_hysteresis", "only its default"),
    ({"grains": {"inertia": "disk"}}, "grains.inertia", "2D grain"),
    ({"pair": {"dimensions": 4}}, "pair.dimensions", "one of 2, 3"),
])
def test_3d_configs_refuse_what_has_no_3d_code(extra, key, message):
    data = {"scene": "pair", "pair": {"dimensions": 3}, **extra}
    if "pair" in extra:
        data["pair"] = extra["pair"]
    with pytest.raises(ConfigError, match=message) as info:
        load_config(data)
    assert key in str(info.value)


def test_dimensions_2_is_the_config_of_before():
    """dimensions: 2 spelled out names the same run as leaving it out (an added option)."""
    plain = load_config({"scene": "pair"})
    spelled = load_config({"scene": "pair", "pair": {"dimensions": 2}})
    assert plain.digest() == spelled.digest()
    assert load_config({"scene": "pair", "pair": {"dimensions": 3}}).digest() != plain.digest()


class _FlatPlugin:
    """A third-party plugin whose contact model and observer exist in 2D only."""

    @hookimpl
    def grainsim_contact_models(self):
        import attrs

        return [attrs.evolve(JKR, name="flat", three_d=None)]

    @hookimpl
    def grainsim_observers(self):
        from grainsim.observers import NoParams, ObserverSpec
        from grainsim.observers.necks import ContactCountObserver

        return [ObserverSpec("flatcount", NoParams, ContactCountObserver, "a 2D-only observer")]


@pytest.mark.parametrize("extra, key, message", [
    ({"contacts": {"touch": "flat", "models": {"flat": {}}}}, "contacts.models.flat", "has no 3D law"),
    ({"observers": ["flatcount"]}, "observers.flatcount", "2D only"),
])
def test_3d_configs_refuse_a_plugin_that_is_2d_only(monkeypatch, extra, key, message):
    import grainsim.config
    import grainsim.registry
    import grainsim.scenes

    plugins = Registry(plugin_manager([_FlatPlugin()]))
    for module in (grainsim.config, grainsim.registry, grainsim.scenes):
        monkeypatch.setattr(module, "registry", lambda: plugins)
    load_config({"scene": "pair", **extra})  # the plugin runs in 2D
    with pytest.raises(ConfigError, match=message) as info:
        load_config({"scene": "pair", "pair": {"dimensions": 3}, **extra})
    assert key in str(info.value)


def test_3d_checkpoint_with_a_quaternion_not_of_unit_length_is_refused(tmp_path):
    """The grain pass renormalises the quaternions by one Newton step, exact only near unit
    length: a crafted checkpoint whose quaternions are not unit is refused, not stepped."""
    from damage import rewrite_checkpoint

    api.run(load_config(PAIR_3D), tmp_path / "out", checkpoint_every=2.5)

    def doubled(members):
        members["state.rot"] = members["state.rot"] * 2.0
        return members

    rewrite_checkpoint(tmp_path / "out" / "checkpoint.npz", arrays=doubled)
    with pytest.raises(ResumeError, match=r"quaternions \(rot\) not of unit length"):
        api.resume(tmp_path / "out")
