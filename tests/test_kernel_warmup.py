"""The cold-start helper compiles kernel functions with exactly the signatures a run uses.

If one of its argument types differed from the run's (int64 against uint64,
a literal, another array layout), the run would compile a second
specialisation and the helper would save nothing: these tests fail then.
"""

import pytest

import grainsim
from grainsim.api import prepare
from grainsim.kernel import warmup
from grainsim.scenes import scene_models

WARMED = ("steady_forces", "contact_geometry", "add_to_grains", "turn_pointers", "store_pointers", "steady_book",
          "remove_contact", "full_laws", "elastic_energies", "kick_drift", "kick_kick_drift", "kick", "turn_fast")


@pytest.mark.parametrize("sinter", [None, {"beta": 0.7}, {"beta": 0.7, "rough": True}])
def test_warmed_signatures_are_the_runs(sinter):
    data = {"scene": "collision", "collision": {"velocity": 30.0, "aggregates": [{"generator": "bcca", "grains": 16}]}}
    if sinter is not None:
        data["sinter"] = {"beta": sinter["beta"]}
        if sinter.get("rough"):
            data["contacts"] = {"models": {"rough": {}}}
    config = grainsim.load_config(data)
    models, touch, _ = scene_models(config)
    warmup.compile_after_contacts(models, touch, config.material, config.grains.radius)
    sim, _ = prepare(config)
    sim.advance(50)
    sim.books()
    for name in WARMED:
        signatures = getattr(sim.kernel, name).signatures
        assert len(signatures) == 1, (name, signatures)


def test_helper_runs_once_per_kernel(tmp_path, monkeypatch):
    """The helper process runs to its end, and is launched once per kernel."""
    monkeypatch.delenv("GRAINSIM_NO_WARMUP", raising=False)
    monkeypatch.setattr("os.cpu_count", lambda: 2)
    config = grainsim.load_config({"scene": "pair"})
    models, touch, _ = scene_models(config)
    helper = warmup.start(models, touch, config.material, config.grains.radius)
    if helper is not None:
        assert helper.wait(timeout=300) == 0
    assert warmup.start(models, touch, config.material, config.grains.radius) is None


def test_fingerprint_follows_sources_not_tests(tmp_path, monkeypatch):
    """The kernel cache's fingerprint changes with any source file of a package, and not with
    a file under a tests folder (editing a test must not recompile the kernels)."""
    from grainsim import jit

    package = tmp_path / "plugin"
    (package / "tests").mkdir(parents=True)
    (package / "law.py").write_text("X = 1\n")
    (package / "tests" / "test_law.py").write_text("def test(): pass\n")
    monkeypatch.setattr(jit, "_package_folders", lambda: [package])
    fingerprint = jit.source_fingerprint.__wrapped__
    before = fingerprint()
    (package / "tests" / "test_law.py").write_text("def test(): assert True\n")
    assert fingerprint() == before
    (package / "law.py").write_text("X = 2\n")
    assert fingerprint() != before
