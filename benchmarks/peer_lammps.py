"""The standard 2 x 1024 BCCA collision in grainsim and in LAMMPS, side by side, one core each.

    OMP_NUM_THREADS=1 python benchmarks/peer_lammps.py [--grains 1024] [--steps 1000] [--repeats 10]
                                                      [--scenes jkr,sintered,jkr3d] [--keep DIR]
                                                      [--windows contact,compression,late
                                                       [--velocities 3.2,10,30,50] [--states DIR] [--profile]]

Needs the optional extra ``bench`` (``pip install -e .[bench]``: the PyPI
packages ``lammps`` and ``mpich``). Both codes get the SAME grains: positions,
velocities, radii and masses exported from the grainsim scene that
``benchmarks.common.standard_config`` describes (head-on, Vc = 10 m/s, 0.1 um
ice), the same time step (grainsim's ``sim.dt``) and the same number of steps.
Scenes: ``jkr`` and ``sintered`` (beta = 0.7) in 2D, ``jkr3d`` the JKR scene in
3D (configs/3d/bcca_nonsintered.yaml: 3D BCCA, spins about all three axes).

Window. Both codes start at t = 0 and are advanced, untimed, by the same
number of steps W: the step at which grainsim first sees a contact between the
two aggregates (found in chunks of 100 steps, as ``common.skip_to_contact``
does it). Then ``--repeats`` chunks of ``--steps`` steps are timed in turn,
chunk k of one code, then chunk k of the other (the order alternating), so
both cover the same step window W .. W + repeats x steps and share the
machine's load alike.

Whole-run windows (``--windows``). For each scene and each of ``--velocities``
(the standard collision at that Vc), grainsim runs the collision from t = 0,
untimed, to the start of each window (``peer_state``: first contact, maximum
compression = first minimum of the aggregates' centre-of-mass distance,
late = 3000 T_n after contact) and keeps its state there (a verified
grainsim checkpoint in ``--states``, so a rerun does not simulate again).
LAMMPS is then handed grainsim's grains as they are at the window start
(positions, velocities, spins, radii, masses; intact necks as bonds) with fresh
contact and bond histories, and both codes are timed over the same steps in
alternating chunks as above. JSON key ``windows``: scene -> velocity ->
window -> the same timings and contact counts (at the window's start and
end) as the default window, and with ``--profile`` grainsim's phase shares
over the window (profiling kernel, untimed run of the same steps).

LAMMPS runs serially (one MPI rank, OMP_NUM_THREADS=1, no suffix) through its
Python module: ``pair_style granular`` with ``jkr`` (cohesion = gamma) +
``mindlin`` + ``rolling sds``, undamped, ``fix nve/sphere`` (without ``disc``,
so I = 2/5 m R^2 as in grainsim), ``fix enforce2d`` in 2D, the same neighbour skin;
in 3D also ``twisting marshall`` (LAMMPS's one twisting model without free
constants; its stiffness differs from grainsim's, see the docs); for the sintered scene ``atom_style bpm/sphere``, ``bond_style bpm/rotational``
for the necks and ``fix nve/bpm/sphere``. The input is written out with
``--keep DIR`` (in.jkr.lmp, data.jkr, ...). See "LAMMPS comparison: setup and caveats" in
docs/performance.md.

Prints JSON: per scene the median wall (and CPU) time per step of each code,
its grain-steps per second, their ratio (median of the per-chunk ratios and
ratio of the medians), the contact counts of both codes at step 0, at the
start and at the end of the timed window, LAMMPS's stability checks, and a
two-grain check of LAMMPS's JKR (force at 2R - delta_0, break separation).
"""

from __future__ import annotations

import os

# One core each: set before numba or LAMMPS (and their OpenMP runtimes) load.
os.environ["OMP_NUM_THREADS"] = "1"
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import argparse  # noqa: E402
import ctypes  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import machine, profile_totals, standard_config  # noqa: E402
from peer_state import WINDOWS, cached_window_states, g, to_contact, write_data  # noqa: E402

from grainsim.api import prepare  # noqa: E402
from grainsim.kernel.clock import restart  # noqa: E402
from grainsim.timestep import time_unit  # noqa: E402

SCENES = {"jkr": ("jkr", False, 2), "sintered": ("sintered_beta07", True, 2), "jkr3d": ("jkr3d", False, 3)}
"""``--scenes`` entry -> (JSON key, sintered, dimensions)."""


def scene_name(sintered: bool, dimensions: int) -> str:
    """The ``--scenes`` entry of a scene (also the stem of its LAMMPS files)."""
    return ("sintered" if sintered else "jkr") + ("3d" if dimensions == 3 else "")


# --------------------------------------------------------------------- LAMMPS


def load_lammps():
    """The ``lammps`` module, with the MPI library of the ``mpich`` wheel preloaded.

    The ``lammps`` wheel links ``libmpi.so.12`` but does not put the ``mpich``
    wheel's ``<prefix>/lib`` on the loader path; loading it RTLD_GLOBAL first
    is enough (no LD_LIBRARY_PATH needed).
    """
    from importlib import metadata

    try:
        candidates = [f.locate() for f in metadata.files("mpich") or () if f.name == "libmpi.so.12"]
    except metadata.PackageNotFoundError:
        candidates = []
    candidates += [Path(prefix) / "lib" / "libmpi.so.12" for prefix in (sys.prefix, sys.base_prefix)]
    for lib in candidates:
        if Path(lib).exists():
            ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
            break
    try:
        import lammps
    except ImportError as exc:  # pragma: no cover - depends on the extra
        raise SystemExit(f"LAMMPS is not installed ({exc}); pip install -e '.[bench]'") from exc
    return lammps


def model_constants(sim, name: str, radius: float) -> dict:
    for model, params in sim.scene.models:
        if model.name == name:
            return model.constants(params, sim.scene.material, radius)
    raise KeyError(name)


def lammps_coefficients(sim) -> dict:
    """LAMMPS parameters equivalent to the grainsim scene's models (see the doc for the mapping)."""
    material = sim.scene.material
    radius = float(sim.state.radius[0])  # current (shrunk, if sintered) radius: JKR contacts use it
    jkr = model_constants(sim, "jkr", radius)
    rstar = radius / 2.0
    f_c = jkr["F_c"]  # = 3 pi gamma R*, LAMMPS's F_pulloff
    coeffs = {
        "E": material.E,
        "nu": material.nu,
        "gamma": material.gamma,
        # mindlin: tangential stiffness = k * a; k = k_t / a0 gives grainsim's k_t = 8 G a0 / (2 - nu)
        # at the equilibrium contact radius (NULL would give 4 G a / (2 - nu), Wada's half).
        "mindlin_k": jkr["k_t"] / jkr["a0"],
        # sliding limit: LAMMPS caps |F_t| at mu (F_ne + 2 F_pulloff), grainsim |s| at u_t_c;
        # equal at the equilibrium contact (F_ne = 0): mu = k_t u_t_c / (2 F_c).
        "mu_s": jkr["k_t"] * jkr["u_t_c"] / (2.0 * f_c),
        # rolling sds: torque = R* k_roll xi, as grainsim's k_r = 4 F_c / R*;
        # limit mu_roll (F_ne + 2 F_pulloff) = k_r xi_c at equilibrium.
        "k_roll": jkr["k_r"],
        "mu_roll": jkr["k_r"] * jkr["xi_c"] / (2.0 * f_c),
        "jkr_constants": {k: jkr[k] for k in ("a0", "F_c", "delta_0", "delta_c", "k_t", "u_t_c", "k_r", "xi_c")},
        "rstar": rstar,
        "dimensions": sim.dimensions,
    }
    if sim.dimensions == 3:
        coeffs["twisting"] = marshall_twisting(coeffs, jkr, material.G)
    try:
        neck = model_constants(sim, "sinter", float(sim.scene.reference_radius))
    except KeyError:
        neck = None
    if neck is not None:
        coeffs["bond"] = {
            "k_r": neck["k_ss"],
            "k_s": neck["k_st"],
            "k_b": neck["k_sr"],
            # twisting: no motion in 2D (omega along z, bond in the plane); stiffness as bending, never breaks
            "k_t": neck["k_sr"],
            "F_rc": neck["k_ss"] * neck["u_ss_c"],
            "F_sc": neck["k_st"] * neck["u_st_c"],
            "tau_bc": neck["k_sr"] * neck["theta_c"],
            "tau_tc": 1.0e6 * neck["k_sr"] * neck["theta_c"],
        }
    return coeffs


def marshall_twisting(coeffs: dict, jkr: dict, shear_modulus: float) -> dict:
    """LAMMPS's ``twisting marshall`` at the equilibrium contact beside grainsim's 3D twisting
    spring (grainsim_jkr.law3d): Marshall's constants come from the tangential model, stiffness
    k_tw = 1/2 k a^2 with mindlin's coefficient k (so it grows as a^2, grainsim's is fixed at a0)
    and a torque capped at 2/3 mu_s a (F_ne + 2 F_c); grainsim's k_tw = 16/3 G a0^3 and phi_c =
    1/(16 pi) (Dominik & Tielens 1997)."""
    from grainsim_jkr.law3d import PHI_C, TWIST_FACTOR

    a0, f_c = jkr["a0"], jkr["F_c"]
    k_lammps = 0.5 * coeffs["mindlin_k"] * a0**2
    k_grainsim = TWIST_FACTOR * shear_modulus * a0**3
    cap_lammps = 2.0 / 3.0 * coeffs["mu_s"] * a0 * 2.0 * f_c
    return {
        "model": "marshall",
        "k_tw_at_a0_lammps": k_lammps,
        "k_tw_grainsim": k_grainsim,
        "critical_torque_at_rest_lammps": cap_lammps,
        "critical_torque_grainsim": k_grainsim * PHI_C,
        "critical_angle_at_rest_lammps": cap_lammps / k_lammps,
        "critical_angle_grainsim": PHI_C,
    }


def pair_coeff_line(c: dict) -> str:
    """JKR + Mindlin + rolling SDS (+ twisting Marshall in 3D), all damping coefficients zero
    (see :func:`lammps_coefficients`)."""
    return (
        f"pair_coeff * * jkr {g(c['E'])} 0.0 {g(c['nu'])} {g(c['gamma'])} "
        f"damping velocity "
        f"tangential mindlin {g(c['mindlin_k'])} 0.0 {g(c['mu_s'])} "
        f"rolling sds {g(c['k_roll'])} 0.0 {g(c['mu_roll'])}"
        + (" twisting marshall" if "twisting" in c else "")
    )


def lammps_input(sim, data: Path, sintered: bool, coeffs: dict) -> str:
    """The LAMMPS input (up to the first run) for the scene in ``data``."""
    n = sim.state.n_grains
    na = int(np.sum(sim.scene.groups == 0))
    c = coeffs
    mass = float(sim.state.mass[0])
    assert np.all(sim.state.mass == mass), "one grain mass assumed"
    pair = pair_coeff_line(c)
    flat = sim.dimensions == 2
    head = [
        "units si",
        f"dimension {sim.dimensions}",
        "boundary s s " + ("p" if flat else "s"),
        f"atom_style {'bpm/sphere' if sintered else 'sphere'}",
        "atom_modify map array",
    ]
    if sintered:
        b = c["bond"]
        head += ["special_bonds lj 0.0 1.0 1.0 coul 1.0 1.0 1.0", "newton on off"]
    head += [
        # granular pairs need ghost velocities; the cutoff only silences BPM's bond-length warning
        # (serial, non-periodic in x and y: there are no ghost atoms anyway)
        f"comm_modify vel yes cutoff {g(3.0 * sim.scene.reference_radius + 2.0 * sim.skin)}",
        f"read_data {data}",
        f"set atom * mass {g(mass)}",
        f"group A id 1:{na}",
        f"group B id {na + 1}:{n}",
        "pair_style granular",
        pair,
    ]
    if sintered:
        head += [
            "bond_style bpm/rotational smooth no break yes",
            f"bond_coeff 1 {g(b['k_r'])} {g(b['k_s'])} {g(b['k_t'])} {g(b['k_b'])} "
            f"{g(b['F_rc'])} {g(b['F_sc'])} {g(b['tau_tc'])} {g(b['tau_bc'])} 0.0 0.0 0.0 0.0",
        ]
    head += [
        f"neighbor {g(sim.skin)} bin",
        "neigh_modify delay 0 every 1 check yes",
        f"fix integrate all {'nve/bpm/sphere' if sintered else 'nve/sphere'}",
        *(["fix twod all enforce2d"] if flat else []),
        f"timestep {g(sim.dt)}",
        "compute pl_all all pair/local dist force",
        "compute pl_A A pair/local dist force",
        "compute pl_B B pair/local dist force",
        "thermo_style custom step atoms ke",
        "thermo_modify lost error norm no",
        "thermo 0",
    ]
    if sintered:
        head += ["compute nb all nbond/atom"]
    return "\n".join(head) + "\n"


class LammpsRun:
    """One LAMMPS instance holding the scene; steps in place like ``Simulation.advance``."""

    def __init__(self, module, sim, sintered: bool, workdir: Path, tag: str = ""):
        """The grains of ``sim`` as they are now; ``tag`` (e.g. ``.v10.late``) goes into the file names."""
        self.module = module
        self.sintered = sintered
        self.n = sim.state.n_grains
        self.steps = 0
        name = scene_name(sintered, sim.dimensions) + tag
        data = workdir / f"data.{name}"
        write_data(data, sim, sintered)
        self.coeffs = lammps_coefficients(sim)
        self.input = lammps_input(sim, data, sintered, self.coeffs)
        (workdir / f"in.{name}.lmp").write_text(self.input)
        self.lmp = module.lammps(cmdargs=["-log", str(workdir / f"log.{name}.lammps"), "-screen", "none", "-nocite"])
        self.lmp.commands_string(self.input)
        self.lmp.command("run 0")  # setup: neighbour lists, forces, the bonds' reference state
        self._setup_done = False

    def skip_setup(self) -> None:
        """Let the next run skip LAMMPS's setup (``pre no``): the ``run 0`` of the constructor did it."""
        self._setup_done = True

    def advance(self, nsteps: int) -> None:
        # the first run does LAMMPS's setup (neighbour lists, forces); later ones skip it
        self.lmp.command(f"run {int(nsteps)}" + (" pre no post no" if self._setup_done else " post no"))
        self._setup_done = True
        self.steps += int(nsteps)

    def _contacts(self, compute: str) -> int:
        lmp = self.module
        arr = self.lmp.numpy.extract_compute(compute, lmp.LMP_STYLE_LOCAL, lmp.LMP_TYPE_ARRAY)
        if arr is None or len(arr) == 0:
            return 0
        arr = np.asarray(arr).reshape(-1, 2)
        # pair/local reports every pair within the cutoff; a JKR contact exists where LAMMPS's pair
        # computes a force (its touch flag, with the pull-off hysteresis): force != 0, or overlap.
        return int(np.sum((arr[:, 1] != 0.0)))

    def contacts(self) -> dict:
        total, in_a, in_b = (self._contacts(c) for c in ("pl_all", "pl_A", "pl_B"))
        out = {"pair_contacts": total, "between_aggregates": total - in_a - in_b}
        if self.sintered:
            m = self.module
            nb = np.asarray(self.lmp.numpy.extract_compute("nb", m.LMP_STYLE_ATOM, m.LMP_TYPE_VECTOR))
            out["bonds"] = int(round(float(np.sum(nb[: self.n])) / 2.0))
            out["all"] = total + out["bonds"]
        else:
            out["all"] = total
        return out

    def health(self) -> dict:
        x = np.asarray(self.lmp.numpy.extract_atom("x"))[: self.n]
        v = np.asarray(self.lmp.numpy.extract_atom("v"))[: self.n]
        w = np.asarray(self.lmp.numpy.extract_atom("omega"))[: self.n]
        m = np.asarray(self.lmp.numpy.extract_atom("rmass"))[: self.n]
        r = np.asarray(self.lmp.numpy.extract_atom("radius"))[: self.n]
        # in 2D enforce2d keeps v_z and the in-plane spins at zero
        kin = 0.5 * float(np.sum(m[:, None] * v**2) + np.sum(0.4 * m * r**2 * np.sum(w**2, axis=1)))
        return {
            "atoms": int(self.lmp.get_natoms()),
            "atoms_lost": self.n - int(self.lmp.get_natoms()),
            "finite": bool(np.isfinite(x).all() and np.isfinite(v).all()),
            "kinetic_J": kin,
        }

    def close(self):
        self.lmp.close()


def lammps_jkr_pair_check(module, coeffs: dict, radius: float, mass: float) -> dict:
    """Two grains with the benchmark's pair_coeff: LAMMPS's force at grainsim's JKR rest
    distance 2R - delta_0, and the separation at which LAMMPS drops the contact when the
    grains are pulled apart quasi-statically (grainsim: delta = -delta_c)."""
    jkr = coeffs["jkr_constants"]
    f_c, d0, dc = jkr["F_c"], jkr["delta_0"], jkr["delta_c"]
    speed, dt, chunk = 0.1, 1e-12, 50  # 5e-12 m (0.006 delta_c) per chunk

    lmp = module.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    lmp.commands_string(
        f"""units si
dimension {coeffs["dimensions"]}
boundary f f {"p" if coeffs["dimensions"] == 2 else "f"}
atom_style sphere
atom_modify map array
comm_modify vel yes
region box block {g(-4 * radius)} {g(8 * radius)} {g(-4 * radius)} {g(4 * radius)} {g(-radius)} {g(radius)}
create_box 1 box
create_atoms 1 single 0 0 0
create_atoms 1 single {g(2 * radius - d0)} 0 0
set atom * diameter {g(2 * radius)}
set atom * mass {g(mass)}
pair_style granular
{pair_coeff_line(coeffs)}
neighbor {g(0.2 * radius)} nsq
neigh_modify delay 0 every 1 check yes
group two id 2
fix pull two move linear {g(speed)} 0 0
timestep {g(dt)}
run 0 post no"""
    )
    f0 = float(np.asarray(lmp.numpy.extract_atom("f"))[1, 0])
    out = {"force_at_2R_minus_delta0_over_Fc": abs(f0) / f_c}
    fmin, broke = 0.0, None
    for _ in range(int((d0 + 2.0 * dc) / (speed * dt * chunk))):
        lmp.command(f"run {chunk} pre no post no")
        x = np.asarray(lmp.numpy.extract_atom("x"))
        f = float(np.asarray(lmp.numpy.extract_atom("f"))[1, 0])
        if f == 0.0:
            broke = float(x[1, 0] - x[0, 0]) - 2.0 * radius
            break
        fmin = min(fmin, f)
    lmp.close()
    out["break_separation_over_delta_c"] = None if broke is None else broke / dc
    out["largest_pull_over_Fc"] = -fmin / f_c
    out["grainsim_break_separation_over_delta_c"] = 1.0
    return out


# ------------------------------------------------------------------- grainsim


def grainsim_contacts(sim) -> dict:
    s = sim.state
    pairs = s.pairs()
    groups = sim.scene.groups
    between = int(np.sum(groups[pairs[:, 0]] != groups[pairs[:, 1]]))
    out = {"all": s.n_contacts, "between_aggregates": between}
    if "sinter" in [m.name for m in sim.models]:
        sid = sim.scene.model_id("sinter")
        out["bonds"] = int(np.sum(sim.contact_models() == sid))
        out["pair_contacts"] = s.n_contacts - out["bonds"]
    else:
        out["pair_contacts"] = s.n_contacts
    return out


def grainsim_kinetic(sim) -> float:
    s = sim.state
    spin2 = np.reshape(s.omega**2, (s.n_grains, -1)).sum(axis=1)  # omega: (N,) in 2D, (N, 3) in 3D
    return 0.5 * float(np.sum(s.mass[:, None] * s.vel**2) + np.sum(s.inertia * spin2))


# ---------------------------------------------------------------------- bench


def timed(call, steps: int) -> tuple[float, float]:
    """(wall, CPU) seconds per step of ``call(steps)``; CPU time is this process's
    (both codes run in it, single-threaded), less disturbed by other jobs on the machine."""
    t0, c0 = time.perf_counter(), time.process_time()
    call(steps)
    return (time.perf_counter() - t0) / steps, (time.process_time() - c0) / steps


def alternate(sim, lmp, steps: int, repeats: int) -> tuple[list, list]:
    """``repeats`` chunks of ``steps`` steps of each code, chunk k of one then of the other; the
    (wall, CPU) seconds per step of each chunk, grainsim's and LAMMPS's."""
    gs, lm = [], []
    for k in range(repeats):
        # alternate which code goes first, so a drift in the machine's load favours neither
        if k % 2 == 0:
            gs.append(timed(sim.advance, steps))
            lm.append(timed(lmp.advance, steps))
        else:
            lm.append(timed(lmp.advance, steps))
            gs.append(timed(sim.advance, steps))
    return gs, lm


def timings(gs: list, lm: list, n: int) -> dict:
    """Each code's medians and the speedups of :func:`alternate`'s chunks, for ``n`` grains."""

    def side(samples):
        wall = [w for w, _ in samples]
        cpu = [c for _, c in samples]
        med = statistics.median(wall)
        return {
            "us_per_step_median": med * 1e6,
            "us_per_step_all": [round(p * 1e6, 2) for p in wall],
            "grain_steps_per_s": n / med,
            "cpu_us_per_step_median": statistics.median(cpu) * 1e6,
            "cpu_grain_steps_per_s": n / statistics.median(cpu),
        }

    ratios = [b[0] / a[0] for a, b in zip(gs, lm)]
    cpu_ratios = [b[1] / a[1] for a, b in zip(gs, lm)]
    return {
        "grainsim": side(gs),
        "lammps": side(lm),
        "speedup_definition": "LAMMPS wall time per step / grainsim's (= grainsim's grain-steps/s over LAMMPS's)",
        "speedup_median_of_chunk_ratios": statistics.median(ratios),
        "speedup_ratio_of_medians": statistics.median(w for w, _ in lm) / statistics.median(w for w, _ in gs),
        "speedup_per_chunk": [round(r, 3) for r in ratios],
        "speedup_cpu_time_median_of_chunk_ratios": statistics.median(cpu_ratios),
    }


def measure(module, sintered: bool, grains: int, steps: int, repeats: int, workdir: Path, dimensions: int = 2) -> dict:
    sim, facts = prepare(standard_config(sintered, grains, dimensions=dimensions))
    n = sim.state.n_grains
    t0 = time.perf_counter()
    lmp = LammpsRun(module, sim, sintered, workdir)
    lammps_setup = time.perf_counter() - t0
    counts = {"step_0": {"grainsim": grainsim_contacts(sim), "lammps": lmp.contacts()}}

    # untimed: both codes to the step where grainsim's aggregates first touch
    t0 = time.perf_counter()
    w = to_contact(sim)
    grainsim_warm = time.perf_counter() - t0
    t0 = time.perf_counter()
    lmp.advance(w)
    lammps_warm = time.perf_counter() - t0
    counts["window_start"] = {"grainsim": grainsim_contacts(sim), "lammps": lmp.contacts()}

    gs, lm = alternate(sim, lmp, steps, repeats)
    counts["window_end"] = {"grainsim": grainsim_contacts(sim), "lammps": lmp.contacts()}
    assert sim.state.steps == lmp.steps == w + repeats * steps
    health = lmp.health()
    health["grainsim_kinetic_J"] = grainsim_kinetic(sim)
    coeffs = lmp.coeffs
    lmp.close()
    pair_check = lammps_jkr_pair_check(module, coeffs, float(sim.state.radius[0]), float(sim.state.mass[0]))

    return {
        "grains": n,
        "dt_s": sim.dt,
        "dt_spring": facts["dt_spring"],
        "window": {
            "start_step": w,
            "start_time_s": w * sim.dt,
            "steps_per_repeat": steps,
            "repeats": repeats,
            "end_step": w + repeats * steps,
            "what": "both codes from t = 0, untimed to grainsim's first inter-aggregate contact, then timed",
        },
        **timings(gs, lm, n),
        "untimed_seconds": {
            "lammps_setup": lammps_setup,
            "grainsim_to_window": grainsim_warm,
            "lammps_to_window": lammps_warm,
        },
        "contacts": counts,
        "lammps_health": health,
        "lammps_jkr_pair": pair_check,
        "lammps_coefficients": {k: v for k, v in coeffs.items() if k not in ("jkr_constants",)},
    }


def measure_windows(module, sintered: bool, grains: int, velocity: float, windows, steps: int, repeats: int,
                    workdir: Path, cache: Path, profile: bool = False) -> dict:
    """Each of ``windows`` (:mod:`peer_state`) of the standard collision at ``velocity``: both
    codes start from grainsim's state at the window start and are timed in alternating chunks.
    ``profile``: grainsim's profiling kernel then runs the same steps again, untimed, for the
    phase shares and counts of :func:`common.profile_totals`."""
    config = standard_config(sintered, grains, velocity)
    sim, facts = prepare(config)
    n = sim.state.n_grains
    unit = time_unit(config.material, config.grains.radius)
    start = sim.snapshot()
    sim.advance(1)  # compiles or loads the kernel, outside the timings
    sim.restore_snapshot(start)
    tag = f"{scene_name(sintered, 2)}_v{velocity:g}_n{grains}"
    t0 = time.perf_counter()
    states = cached_window_states(sim, config, unit, windows, cache, tag)
    to_windows = time.perf_counter() - t0
    out = {"grains": n, "dt_s": sim.dt, "dt_spring": facts["dt_spring"], "time_unit_s": unit,
           "grainsim_seconds_to_windows": to_windows}
    profiled = None
    if profile:
        profiled, _ = prepare(config, profile=True)
        profiled.advance(1)  # compiles or loads the profiling kernel
    for name, (snapshot, where) in states.items():
        sim.restore_snapshot(snapshot)
        w = sim.state.steps
        lmp = LammpsRun(module, sim, sintered, workdir, tag=f".v{velocity:g}.{name}")
        lmp.skip_setup()
        counts = {"window_start": {"grainsim": grainsim_contacts(sim), "lammps": lmp.contacts()}}
        gs, lm = alternate(sim, lmp, steps, repeats)
        counts["window_end"] = {"grainsim": grainsim_contacts(sim), "lammps": lmp.contacts()}
        health = lmp.health()
        health["grainsim_kinetic_J"] = grainsim_kinetic(sim)
        lmp.close()
        print(f"{tag} {name}: step {w}, speedup {statistics.median(b[0] / a[0] for a, b in zip(gs, lm)):.2f}",
              file=sys.stderr, flush=True)
        out[name] = {
            "window": {**where, "steps_per_repeat": steps, "repeats": repeats, "end_step": w + repeats * steps,
                       "what": "both codes from grainsim's state at the window start (LAMMPS with fresh "
                               "contact and bond histories), then timed"},
            **timings(gs, lm, n),
            "contacts": counts,
            "lammps_health": health,
        }
        if profiled is not None:
            out[name]["grainsim_profile"] = profile_window(profiled, snapshot, steps * repeats)
    return out


def profile_window(sim, snapshot, steps: int) -> dict:
    """Phase shares and counts (:func:`common.profile_totals`) of a profiling simulation run
    ``steps`` steps from ``snapshot``, and its CPU nanoseconds per contact-step (the profiling
    kernel's clock reads make it slower than the timed kernel)."""
    sim.restore_snapshot(snapshot)
    restart(sim.state.clock)
    c0 = time.process_time()
    sim.advance(steps)
    seconds = time.process_time() - c0
    row = profile_totals(sim.state.clock)
    row["cpu_ns_per_contact_step"] = seconds * 1e9 / max(1, row["contact_steps"])
    row["mean_contacts"] = row["contact_steps"] / max(1, row["steps"])
    return row


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return ""


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--grains", type=int, default=1024, help="grains per aggregate")
    p.add_argument("--steps", type=int, default=1000, help="steps per timed chunk")
    p.add_argument("--repeats", type=int, default=10, help="timed chunks per code (interleaved)")
    p.add_argument("--scenes", default="jkr,sintered", help=f"comma list of {', '.join(SCENES)}")
    p.add_argument("--keep", type=Path, default=None, help="write the LAMMPS inputs, data files and logs here")
    p.add_argument("--windows", default=None,
                   help=f"comma list of {', '.join(WINDOWS)}: time these windows of whole collisions instead of "
                        "the default one (both codes from t = 0 to the first contact at 10 m/s)")
    p.add_argument("--velocities", default="3.2,10,30,50", help="m/s, comma list (with --windows)")
    p.add_argument("--states", type=Path, default=None,
                   help="cache of grainsim's states at the window starts (default KEEP/states with --keep, "
                        "else peer_lammps_states in the system's temporary directory)")
    p.add_argument("--profile", action="store_true",
                   help="with --windows: also run each window's steps with grainsim's profiling kernel (untimed)")
    a = p.parse_args()
    scenes = [s.strip() for s in a.scenes.split(",") if s.strip()]
    unknown = set(scenes) - set(SCENES)
    if unknown:
        p.error(f"unknown scenes {sorted(unknown)}; expected some of {', '.join(SCENES)}")
    windows = [w.strip() for w in (a.windows or "").split(",") if w.strip()]
    if set(windows) - set(WINDOWS):
        p.error(f"unknown windows {sorted(set(windows) - set(WINDOWS))}; expected some of {', '.join(WINDOWS)}")
    if windows and any(SCENES[s][2] == 3 for s in scenes):
        p.error("--windows: 2D scenes only (jkr, sintered); jkr3d has the default window")
    try:
        velocities = [float(v) for v in a.velocities.split(",")]
    except ValueError:
        p.error(f"--velocities: expected numbers (m/s) separated by commas, got {a.velocities!r}")
    module = load_lammps()
    info = machine()
    probe = module.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    info["lammps"] = probe.version()
    info["lammps_mpi_ranks"] = 1
    probe.close()
    info["omp_num_threads"] = os.environ.get("OMP_NUM_THREADS")
    info["cpu_model"] = cpu_model()
    info["load_average_start"] = [round(x, 2) for x in os.getloadavg()]
    result = {"machine": info, "command": " ".join(["python"] + sys.argv)}
    with tempfile.TemporaryDirectory(prefix="peer_lammps_") as tmp:
        workdir = a.keep or Path(tmp)
        workdir.mkdir(parents=True, exist_ok=True)
        cache = a.states or (a.keep / "states" if a.keep else Path(tempfile.gettempdir()) / "peer_lammps_states")
        for scene in scenes:
            key, sintered, dimensions = SCENES[scene]
            if not windows:
                result[key] = measure(module, sintered, a.grains, a.steps, a.repeats, workdir, dimensions)
                continue
            for v in velocities:
                result.setdefault("windows", {}).setdefault(key, {})[f"{v:g}"] = measure_windows(
                    module, sintered, a.grains, v, windows, a.steps, a.repeats, workdir, cache, a.profile)
                # what is measured so far, in case a long run is stopped
                (workdir / "windows_so_far.json").write_text(json.dumps(result, indent=1))
    result["machine"]["load_average_end"] = [round(x, 2) for x in os.getloadavg()]
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
