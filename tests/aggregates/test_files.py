"""Aggregate file format: round trip, atomic writing, validation errors that name the file."""

import json
import os

import numpy as np
import pytest

from grainsim.aggregates import FORMAT_VERSION, Aggregate, bcca, load_aggregate, save_aggregate
from grainsim.errors import InputError

R = 0.1e-6


@pytest.fixture(scope="module")
def aggregate():
    return bcca(64, R, 2 * R - 1.02e-9, seed=4)


@pytest.fixture(scope="module")
def aggregate_with_contact_data(aggregate):
    n_contacts = len(aggregate.contacts)
    rng = np.random.default_rng(0)
    return Aggregate(
        positions=aggregate.positions,
        radii=aggregate.radii,
        angles=aggregate.angles,
        contacts=aggregate.contacts,
        provenance=aggregate.provenance,
        contact_model=np.where(np.arange(n_contacts) % 2 == 0, "jkr", "sinter"),
        contact_state={
            "pointer_angles": rng.uniform(size=(n_contacts, 2)),
            "neck_radius": rng.uniform(size=n_contacts),
        },
    )


def valid_members(agg):
    return {
        "format_version": np.array(FORMAT_VERSION, dtype=np.int64),
        "positions": agg.positions,
        "radii": agg.radii,
        "angles": agg.angles,
        "contacts": agg.contacts,
        "provenance": np.array(json.dumps(agg.provenance)),
    }


def write_members(path, members):
    with open(path, "wb") as stream:
        np.savez_compressed(stream, **members)
    return path


def assert_same(a, b):
    for name in ("positions", "radii", "angles", "contacts"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
        assert getattr(a, name).dtype == getattr(b, name).dtype, name
    assert a.provenance == b.provenance
    if a.contact_model is None:
        assert b.contact_model is None
    else:
        assert np.array_equal(a.contact_model, b.contact_model)
    assert a.contact_state.keys() == b.contact_state.keys()
    for name in a.contact_state:
        assert np.array_equal(a.contact_state[name], b.contact_state[name])


def test_round_trip_is_identical(tmp_path, aggregate):
    path = tmp_path / "agg.npz"
    save_aggregate(aggregate, path)
    assert_same(aggregate, load_aggregate(path))


def test_round_trip_with_contact_model_and_state(tmp_path, aggregate_with_contact_data):
    path = tmp_path / "agg.npz"
    save_aggregate(aggregate_with_contact_data, path)
    assert_same(aggregate_with_contact_data, load_aggregate(path))


def test_numpy_scalars_in_provenance_are_saved_as_numbers(tmp_path, aggregate):
    agg = Aggregate(aggregate.positions, aggregate.radii, aggregate.angles, aggregate.contacts,
                    provenance={"radius": np.float64(R), "levels": np.int64(6)})
    save_aggregate(agg, tmp_path / "agg.npz")
    assert load_aggregate(tmp_path / "agg.npz").provenance == {"radius": R, "levels": 6}


def test_file_is_written_at_exactly_the_given_path(tmp_path, aggregate):
    path = tmp_path / "aggregate.data"
    save_aggregate(aggregate, path)
    assert sorted(os.listdir(tmp_path)) == ["aggregate.data"]
    assert_same(aggregate, load_aggregate(path))


def test_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path, aggregate):
    path = tmp_path / "agg.npz"
    save_aggregate(aggregate, path)
    unsaveable = Aggregate(aggregate.positions, aggregate.radii, aggregate.angles, aggregate.contacts,
                           provenance={"not json": object()})
    with pytest.raises(TypeError):
        save_aggregate(unsaveable, path)
    assert sorted(os.listdir(tmp_path)) == ["agg.npz"]
    assert_same(aggregate, load_aggregate(path))


def test_truncated_file_raises_value_error_naming_it(tmp_path, aggregate):
    path = tmp_path / "truncated.npz"
    save_aggregate(aggregate, path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="truncated.npz"):
        load_aggregate(path)


def test_corrupt_member_raises_value_error_naming_it(tmp_path, aggregate):
    path = tmp_path / "corrupt.npz"
    save_aggregate(aggregate, path)
    data = bytearray(path.read_bytes())
    # Flip bytes inside the compressed data (past the first local header).
    for k in range(200, 260):
        data[k] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(ValueError, match="corrupt.npz"):
        load_aggregate(path)


def test_not_an_archive_raises_value_error(tmp_path):
    path = tmp_path / "garbage.npz"
    path.write_bytes(b"this is not an npz file")
    with pytest.raises(ValueError, match="garbage.npz"):
        load_aggregate(path)


def test_a_member_header_with_a_bad_escape_is_refused_without_a_python_warning(tmp_path):
    import warnings
    import zipfile

    from grainsim.testing import npy_member_with_bad_escape

    path = tmp_path / "escape.npz"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("positions.npy", npy_member_with_bad_escape())
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with pytest.raises(ValueError, match="escape.npz"):
            load_aggregate(path)
    assert not caught, [str(w.message) for w in caught]


def test_single_npy_array_raises_value_error(tmp_path):
    path = tmp_path / "array.npy"
    np.save(path, np.zeros(3))
    with pytest.raises(ValueError, match="array.npy.*npz"):
        load_aggregate(path)


def test_missing_file_is_an_input_error_naming_it(tmp_path):
    with pytest.raises(InputError, match=r"nowhere.npz: no such file; expected an aggregate file"):
        load_aggregate(tmp_path / "nowhere.npz")


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda m: m.update(contacts=np.array([[0, 64]])), "outside 0..63"),
        (lambda m: m.update(contacts=np.array([[-1, 3]])), "outside 0..63"),
        (lambda m: m.update(contacts=np.array([[3, 3]])), "i < j"),
        (lambda m: m.update(contacts=np.array([[1, 2], [1, 2]])), "duplicate"),
        (lambda m: m.update(contacts=np.array([[0.0, 1.0]])), "contacts must be integers"),
        (lambda m: m.update(contacts=np.array([0, 1, 2])), r"shape \(M, 2\)"),
        (lambda m: m.update(positions=m["positions"].astype(np.float32)), "positions must be float64"),
        (lambda m: m.update(positions=m["positions"][:, :1]), r"shape \(N, 2\)"),
        (lambda m: m.update(radii=m["radii"][:-1]), "radii must have shape"),
        (lambda m: m.update(radii=-m["radii"]), "radii must be positive"),
        (lambda m: m.update(angles=np.full(64, np.nan)), "angles contains non-finite"),
        (lambda m: m.pop("angles"), "missing member"),
        (lambda m: m.update(velocity=np.zeros(3)), "unknown member"),
        (lambda m: m.update(format_version=np.array(3)), "format_version"),
        (lambda m: m.update(provenance=np.array("{not json")), "provenance is not valid JSON"),
        (lambda m: m.update(provenance=np.array("[1, 2]")), "JSON object"),
        (lambda m: m.update(contact_model=np.array(["jkr"])), "contact_model must have shape"),
        (lambda m: m.update(contact_state_pointer=np.zeros(2)), "contact_state_pointer must have one row"),
        (lambda m: m.update(contact_state_pointer=np.zeros(len(m["contacts"]), dtype=np.int64)), "must be float64"),
    ],
)
def test_invalid_members_raise_value_error_naming_file_and_problem(tmp_path, aggregate, change, message):
    assert_refused(tmp_path, valid_members(aggregate), change, message)


def assert_refused(tmp_path, members, change, message):
    """The members changed by ``change`` make a file refused with ``message``, naming the file."""
    change(members)
    path = write_members(tmp_path / "bad.npz", members)
    with pytest.raises(InputError, match=message) as raised:
        load_aggregate(path)
    assert str(raised.value).startswith(f"{path}: ")


def test_int32_contacts_are_accepted_and_widened(tmp_path, aggregate):
    members = valid_members(aggregate)
    members["contacts"] = aggregate.contacts.astype(np.int32)
    loaded = load_aggregate(write_members(tmp_path / "int32.npz", members))
    assert loaded.contacts.dtype == np.int64
    assert np.array_equal(loaded.contacts, aggregate.contacts)


def test_no_contacts_round_trip(tmp_path):
    single = Aggregate(positions=[[0.0, 0.0]], radii=[R], angles=[0.0], contacts=[])
    save_aggregate(single, tmp_path / "one.npz")
    loaded = load_aggregate(tmp_path / "one.npz")
    assert loaded.contacts.shape == (0, 2)
    assert loaded.n_grains == 1



def test_file_generator_puts_contacts_at_the_scene_rest_distance(tmp_path):
    """An aggregate file made for JKR contacts (rest at 2R - delta_0) used where the initial
    contacts are sintered necks (rest at 2R) starts with every neck at 2R and no other pair
    closer than 2R; where they are JKR contacts again, the file is used bit for bit; a file of
    another grain radius is refused naming it."""
    from types import SimpleNamespace

    from grainsim.generators.builtin import FileParams, at_rest, make_file
    from grainsim.material import Material
    from grainsim_jkr.model import MODEL, JKRParams

    radius = 1e-7
    jkr_rest = MODEL.rest_distance(JKRParams(), Material(), radius, radius)
    assert 2 * radius - jkr_rest > 1e-3 * radius     # delta_0: far above the rest tolerance
    jkr = SimpleNamespace(radius=radius, contact_distance=jkr_rest, scene_dimensions=2)
    made = at_rest(bcca(64, radius, jkr_rest, seed=4), jkr)
    path = tmp_path / "bcca64.npz"
    save_aggregate(made, path)

    same = make_file(FileParams(str(path)), jkr)
    assert np.array_equal(same.positions, made.positions)

    necks = make_file(FileParams(str(path)), SimpleNamespace(radius=radius, contact_distance=2 * radius, scene_dimensions=2))
    d = necks.positions[necks.contacts[:, 0]] - necks.positions[necks.contacts[:, 1]]
    assert np.max(np.abs(np.hypot(d[:, 0], d[:, 1]) - 2 * radius)) < 1e-9 * radius
    i, j = np.triu_indices(necks.n_grains, 1)
    contact = {tuple(sorted(c)) for c in necks.contacts.tolist()}
    apart = np.array([(a, b) not in contact for a, b in zip(i.tolist(), j.tolist())])
    gaps = np.hypot(*(necks.positions[i] - necks.positions[j]).T)[apart]
    assert gaps.min() >= 2 * radius * (1 - 1e-9)

    with pytest.raises(InputError, match="bcca64.npz: grains of radius 1e-07 to 1e-07 m, but the scene's grains.radius is 2e-07 m"):
        make_file(FileParams(str(path)), SimpleNamespace(radius=2e-7, contact_distance=4e-7, scene_dimensions=2))


# --------------------------------------------------------------------------- 3D, and format 1


FORMAT_1_FILE = os.path.join(os.path.dirname(__file__), "data", "bcca16_format1.npz")
"""Written by grainsim before 3D aggregates (format_version 1): bcca(16, R, 2R - delta_0, seed=4)
with every other contact "jkr", the rest "sinter", and a contact_state_neck_radius."""


def test_format_1_files_still_read():
    with np.load(FORMAT_1_FILE, allow_pickle=False) as members:
        assert int(members["format_version"]) == 1
    old = load_aggregate(FORMAT_1_FILE)
    made = bcca(16, R, 2 * R - 1.02e-9, seed=4)
    for name in ("positions", "radii", "angles", "contacts"):
        assert np.array_equal(getattr(old, name), getattr(made, name)), name
    assert list(old.contact_model) == ["jkr", "sinter"] * 7 + ["jkr"]
    assert np.array_equal(old.contact_state["neck_radius"], np.linspace(1e-9, 2e-9, 15))
    assert old.dimensions == 2


def test_2d_files_differ_from_format_1_only_in_the_version(tmp_path):
    path = tmp_path / "again.npz"
    save_aggregate(load_aggregate(FORMAT_1_FILE), path)
    with np.load(FORMAT_1_FILE, allow_pickle=False) as old, np.load(path, allow_pickle=False) as new:
        assert sorted(old.files) == sorted(new.files)
        assert int(new["format_version"]) == FORMAT_VERSION == 2
        for name in old.files:
            if name != "format_version":
                assert np.array_equal(old[name], new[name]) and old[name].dtype == new[name].dtype, name


@pytest.fixture(scope="module")
def aggregate_3d():
    agg = bcca(64, R, 2 * R - 1.02e-9, seed=4, dimensions=3)
    n_contacts = len(agg.contacts)
    return Aggregate(agg.positions, agg.radii, agg.angles, agg.contacts, agg.provenance,
                     contact_model=np.where(np.arange(n_contacts) % 3 == 0, "jkr", "sinter"),
                     contact_state={"pointers": np.random.default_rng(1).normal(size=(n_contacts, 3, 2))})


def test_3d_round_trip_is_identical(tmp_path, aggregate_3d):
    path = tmp_path / "agg3.npz"
    save_aggregate(aggregate_3d, path)
    loaded = load_aggregate(path)
    assert_same(aggregate_3d, loaded)
    assert loaded.dimensions == 3 and loaded.angles.shape == (64, 4)
    with np.load(path, allow_pickle=False) as members:
        assert "quaternions" in members.files and "angles" not in members.files
        assert members["positions"].shape == (64, 3)


def valid_members_3d(agg):
    members = valid_members(agg)
    members["quaternions"] = members.pop("angles")
    return members


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda m: m.pop("quaternions"), "missing member quaternions"),
        (lambda m: m.update(angles=np.zeros(64)), "unknown member.*angles.*3D"),
        (lambda m: m.update(quaternions=m["quaternions"][:, :3]), r"quaternions must hold unit quaternions"),
        (lambda m: m.update(quaternions=2 * m["quaternions"]), r"quaternions must be unit quaternions"),
        (lambda m: m.update(quaternions=m["quaternions"].astype(np.float32)), "quaternions must be float64"),
        (lambda m: m.update(format_version=np.array(1)), "format_version 1 holds 2D aggregates only"),
    ],
)
def test_invalid_3d_members_raise_value_error_naming_file_and_problem(tmp_path, aggregate_3d, change, message):
    assert_refused(tmp_path, valid_members_3d(aggregate_3d), change, message)


def test_quaternions_in_a_2d_file_are_unknown(tmp_path, aggregate):
    assert_refused(tmp_path, valid_members(aggregate), lambda m: m.update(quaternions=np.zeros((64, 4))),
                   "unknown member.*quaternions.*2D")
