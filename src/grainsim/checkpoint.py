"""Checkpoints as data: format, versioning and verification in one place (format 3).

A checkpoint (``OUT/checkpoint.npz``, or ``OUT/crash_checkpoint.npz``, the
last good state of a run that failed) holds everything a run needs to go on
bit-identically, and nothing that could run code: an ``.npz`` archive of
plain arrays, written with ``numpy.savez`` and read back with
``allow_pickle=False`` (:mod:`grainsim.npzfile`), plus one member
``header``, a JSON object:

==================== ==========================================================
``format``           ``"grainsim checkpoint"``
``format_version``   3 (:data:`FORMAT_VERSION`); earlier checkpoints were pickles
``grainsim_version`` the version that wrote it; resume needs the same version
``time_unit``        ``"T_n"`` (:data:`grainsim.timestep.TIME_UNIT`), the unit of every
                     config time; a checkpoint counting time in another unit is refused
``config_sha256``    hash of the resolved config (:meth:`grainsim.config.Config.digest`):
                     the checkpoint belongs to its directory's config.resolved.yaml
``steps``            steps done
``arrays``           member name -> ``{dtype, shape, sha256}`` of every array
``run``              ``reference_energy``, ``initial_kinetic``, ``energy_scale``,
                     ``wall_seconds``, ``phase_seconds``: the run's own numbers;
                     ``cpu_seconds``: its CPU time so far (absent from checkpoints
                     written before it was kept, or null: not known);
                     ``source_fingerprints``: the code of each of the run's lives so far
                     (:func:`grainsim.jit.source_fingerprint`; absent from checkpoints
                     written before it was kept, read as ``["unknown"]``)
``observers``        observer name -> its saved state (JSON; an array is
                     ``{"array": MEMBER}``)
==================== ==========================================================

Arrays: ``state.<field>`` for every field of :class:`grainsim.state.State`
(the scratch fields, :data:`grainsim.state.SCRATCH`, are written but not read back),
``ledger``, ``extra.<k>`` for the contact models' extra arrays in order, and
``observer.<k>`` for arrays in observer states.

:func:`read` and :meth:`Checkpoint.record` refuse, with a
:class:`grainsim.errors.ResumeError` naming the file, anything else: a file that is not such an archive, another format
version, time unit or grainsim version, another config, a checksum that
does not match (truncation, a flipped byte), and arrays whose shapes, types
or indices the simulation of the config cannot take (the kernel does not
check bounds, so a crafted file is checked as strictly as a damaged one).
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import attrs
import numpy as np

from grainsim import __version__
from grainsim.errors import InputError, ResumeError
from grainsim.io import atomic_output
from grainsim.npzfile import read_npz
from grainsim.state import SCRATCH, State
from grainsim.timestep import TIME_UNIT

FORMAT = "grainsim checkpoint"
FORMAT_VERSION = 3
CHECKPOINT = "checkpoint.npz"
CRASH = "crash_checkpoint.npz"
OLD_CHECKPOINTS = ("checkpoint.pkl", "crash_checkpoint.pkl")
"""Checkpoints of earlier grainsim versions (pickles): recognised by name, never loaded."""
WHAT = f"a grainsim checkpoint (format {FORMAT_VERSION}, docs/outputs.md)"
RUN_NUMBERS = ("reference_energy", "initial_kinetic", "energy_scale", "wall_seconds")


@attrs.define(eq=False)
class RunRecord:
    """What a checkpoint holds: the simulation's snapshot and the run's own numbers."""

    state: State
    ledger: np.ndarray
    extras: list
    """The contact models' extra arrays, flat, in model order (as :meth:`Simulation.snapshot`)."""
    reference_energy: float
    initial_kinetic: float
    energy_scale: float
    wall_seconds: float
    phase_seconds: dict
    observers: dict
    """Observer name -> what its ``state()`` returned."""
    source_fingerprints: list = attrs.field(factory=list)
    """The code that computed the run so far, one :func:`grainsim.jit.source_fingerprint` per
    life of the run (a resumed run's lives may have run different code)."""
    cpu_seconds: float | None = None
    """CPU time of the run so far (all its threads), None when a life of it did not count it."""


def _digest(array: np.ndarray) -> str:
    # The array's own buffer: no copy of a large state (a checkpoint is written mid-run).
    return hashlib.sha256(np.ascontiguousarray(array).reshape(-1).view(np.uint8)).hexdigest()


def _encode(value, arrays: dict):
    """Observer state as JSON, its arrays moved to members ``observer.<k>``."""
    if isinstance(value, np.ndarray):
        name = f"observer.{len(arrays)}"
        arrays[name] = value
        return {"array": name}
    if isinstance(value, dict):
        if "array" in value:
            raise ValueError("an observer state may not use the key 'array' (it marks arrays in checkpoints)")
        return {str(k): _encode(v, arrays) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_encode(v, arrays) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise TypeError(f"an observer state holds a {type(value).__name__}; only JSON values and numpy arrays are saved")


def _decode(value, arrays: dict):
    if isinstance(value, dict):
        if set(value) == {"array"}:
            name = value["array"]
            if not isinstance(name, str) or not name.startswith("observer.") or name not in arrays:
                raise ValueError(f"an observer state names an array {name!r} the file does not hold")
            return arrays[name]
        return {k: _decode(v, arrays) for k, v in value.items()}
    if isinstance(value, list):
        return [_decode(v, arrays) for v in value]
    return value


def write(path: Path, record: RunRecord, config_digest: str) -> None:
    """Write ``record`` as a checkpoint of the config with digest ``config_digest``, atomically."""
    arrays = {f"state.{f.name}": getattr(record.state, f.name) for f in attrs.fields(State)}
    arrays["ledger"] = record.ledger
    arrays.update({f"extra.{k}": a for k, a in enumerate(record.extras)})
    observer_arrays: dict = {}
    observers = {name: _encode(state, observer_arrays) for name, state in record.observers.items()}
    arrays.update(observer_arrays)
    header = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "grainsim_version": __version__,
        "time_unit": TIME_UNIT,
        "config_sha256": config_digest,
        "steps": record.state.steps,
        "arrays": {
            name: {"dtype": a.dtype.str, "shape": list(a.shape), "sha256": _digest(a)} for name, a in arrays.items()
        },
        "run": {**{k: float(getattr(record, k)) for k in RUN_NUMBERS}, "phase_seconds": dict(record.phase_seconds),
                "source_fingerprints": list(record.source_fingerprints), "cpu_seconds": record.cpu_seconds},
        "observers": observers,
    }
    with atomic_output(path) as stream:
        np.savez(stream, header=np.array(json.dumps(header, sort_keys=True)), **arrays)


def _refuse(path, message: str) -> ResumeError:
    return ResumeError(f"{path}: {message}")


def _header(path, members: dict) -> dict:
    raw = members.pop("header", None)
    if raw is None or raw.shape != () or raw.dtype.kind != "U":
        raise _refuse(path, f"no checkpoint header; expected {WHAT}")
    try:
        header = json.loads(str(raw))
    except (ValueError, RecursionError):
        header = None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise _refuse(path, f"the header is not a grainsim checkpoint's; expected {WHAT}")
    version = header.get("format_version")
    if version != FORMAT_VERSION:
        raise _refuse(path, f"checkpoint format {version!r}, this grainsim ({__version__}) reads format {FORMAT_VERSION}")
    if header.get("time_unit") != TIME_UNIT:
        raise _refuse(path, f"times in {header.get('time_unit')!r}, this grainsim's unit is {TIME_UNIT}: rerun the config")
    if header.get("grainsim_version") != __version__:
        raise _refuse(
            path, f"written by grainsim {header.get('grainsim_version')!r}; resume it with that version "
            f"(this is {__version__}) or rerun the config",
        )
    kinds = {"config_sha256": str, "steps": int, "arrays": dict, "run": dict, "observers": dict}
    for key, kind in kinds.items():
        if not isinstance(header.get(key), kind):
            raise _refuse(path, f"header key {key!r} missing or not {kind.__name__}; expected {WHAT}")
    return header


def _verified_arrays(path, members: dict, listed: dict) -> None:
    if set(listed) != set(members):
        extra, missing = sorted(set(members) - set(listed)), sorted(set(listed) - set(members))
        raise _refuse(path, f"arrays do not match the header (missing {missing}, unlisted {extra}): truncated or damaged")
    for name, array in members.items():
        entry = listed[name]
        if not isinstance(entry, dict) or [entry.get("dtype"), entry.get("shape")] != [array.dtype.str, list(array.shape)]:
            raise _refuse(path, f"array {name!r} is not what the header lists: damaged")
        if entry.get("sha256") != _digest(array):
            raise _refuse(path, f"array {name!r} fails its checksum: the file is damaged")


def _like(path, name: str, saved: np.ndarray, fresh: np.ndarray, same_shape: bool = True) -> np.ndarray:
    if saved.dtype != fresh.dtype or saved.ndim != fresh.ndim or (same_shape and saved.shape != fresh.shape):
        raise _refuse(
            path, f"{name} is {saved.dtype} {saved.shape}, the config's simulation has {fresh.dtype} {fresh.shape}: "
            "the checkpoint is not of this scene",
        )
    return saved


@attrs.define(eq=False)
class Checkpoint:
    """A checkpoint file whose format, version, config and checksums are verified (:func:`read`);
    :meth:`record` checks its contents against the simulation they are to go into."""

    path: Path
    header: dict
    members: dict

    def record(self, sim) -> RunRecord:
        """The run's record, checked against ``sim``, the freshly built simulation of the config."""
        return _record(self.path, self.header, self.members, sim)


def read(path: Path, config_digest: str) -> Checkpoint:
    """The checkpoint at ``path``, verified as a file of the config with digest ``config_digest``
    (nothing needs building for that); ResumeError for anything else (module docstring)."""
    try:
        members = read_npz(path, WHAT)
    except InputError as exc:
        raise ResumeError(str(exc)) from None
    header = _header(path, members)
    if header["config_sha256"] != config_digest:
        raise _refuse(path, "written by a run of another config than this directory's config.resolved.yaml")
    _verified_arrays(path, members, header["arrays"])
    return Checkpoint(path, header, members)


def _record(path, header: dict, members: dict, sim) -> RunRecord:
    fresh = sim.state
    fields = {}
    for f in attrs.fields(State):
        name = f"state.{f.name}"
        if f.name in SCRATCH:
            # Nothing in them outlives a step: fresh ones resume the run bit-identically,
            # also from a build whose kernel keeps other scratch rows.
            fields[f.name] = getattr(fresh, f.name)
            continue
        if name not in members:
            raise _refuse(path, f"no array {name!r}; expected {WHAT}")
        fields[f.name] = _like(path, name, members[name], getattr(fresh, f.name), same_shape=False)
    slots, expected = fields["cstate"].shape[0], fresh.cstate.shape[0]
    if slots != expected:
        raise _refuse(
            path, f"its contacts keep {slots} values each (state.cstate), this grainsim's contact models keep "
            f"{expected}: written by a build of grainsim {header['grainsim_version']} with other contact laws; "
            "resume it with that build or rerun the config",
        )
    state = State(**fields)
    problems = state.problems(len(sim.models), fresh.cstate.shape[0], fresh.dimensions)
    if problems or state.n_grains != fresh.n_grains:
        problems = problems or [f"{state.n_grains} grains, the config's scene has {fresh.n_grains}"]
        raise _refuse(path, "the state cannot be used: " + "; ".join(problems[:3]))
    ledger = _like(path, "ledger", members.get("ledger", np.zeros(0)), sim.ledger.values)
    extras = _model_extras(path, members, sim)
    run = header["run"]
    numbers = {k: run.get(k) for k in RUN_NUMBERS}
    phases = run.get("phase_seconds")
    if not all(isinstance(v, float) and math.isfinite(v) for v in numbers.values()) or not (
        isinstance(phases, dict) and all(isinstance(v, float) for v in phases.values())
    ):
        raise _refuse(path, f"the run's numbers in the header are missing or not finite; expected {WHAT}")
    cpu = run.get("cpu_seconds")
    if not (cpu is None or (isinstance(cpu, float) and math.isfinite(cpu) and cpu >= 0.0)):
        raise _refuse(path, f"the run's cpu_seconds in the header is not a finite number >= 0 or null; expected {WHAT}")
    fingerprints = run.get("source_fingerprints", ["unknown"])
    if not (isinstance(fingerprints, list) and all(isinstance(f, str) for f in fingerprints)):
        raise _refuse(path, f"the run's source_fingerprints in the header are not a list of strings; expected {WHAT}")
    try:
        observers = {name: _decode(value, members) for name, value in header["observers"].items()}
    except (ValueError, RecursionError) as exc:
        raise _refuse(path, str(exc)) from None
    return RunRecord(state=state, ledger=ledger, extras=extras, phase_seconds=phases, observers=observers,
                     source_fingerprints=fingerprints, cpu_seconds=cpu, **numbers)


def _model_extras(path, members: dict, sim) -> list:
    out, k = [], 0
    for (model, params), fresh in zip(sim.scene.models, sim.extras):
        saved = []
        for array in fresh:
            saved.append(_like(path, f"extra.{k}", members.get(f"extra.{k}", np.zeros(0)), array))
            k += 1
        integer = any(a.dtype.kind in "iu" for a in saved)
        check = getattr(model, "check_extras", None)
        if integer and check is None:
            raise _refuse(path, f"contact model {model.name!r} keeps integer arrays but gives no check_extras to verify them")
        problems = check(params, saved) if check is not None else []
        if problems:
            raise _refuse(path, f"contact model {model.name!r}: " + "; ".join(problems[:3]))
        out += saved
    if {name for name in members if name.startswith("extra.")} != {f"extra.{i}" for i in range(k)}:
        raise _refuse(path, "its contact models keep other arrays than the config's: not of this scene")
    return out
