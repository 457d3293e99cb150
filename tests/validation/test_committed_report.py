"""The committed documents are what ``grainsim validation report`` writes from the committed
stores: a commit that adds campaign results without regenerating them (or changes the report
without committing its output) fails here."""

import shutil

from validation_helpers import REPO

from grainsim.validation.report import report


def test_the_committed_validation_docs_are_regenerated_from_the_committed_stores(tmp_path, monkeypatch):
    docs = tmp_path / "docs"
    docs.mkdir()
    for name in ("validation.md", "3d.md"):
        shutil.copy(REPO / "docs" / name, docs / name)
    monkeypatch.chdir(REPO)  # the report names the stores and aggregate files by the paths it is given
    report("validation", docs / "validation.md", docs / "figures" / "validation", "data/aggregates/compacted",
           "validation3d", docs / "3d.md")
    for name in ("validation.md", "3d.md"):
        stale = (REPO / "docs" / name).read_text() != (docs / name).read_text()
        assert not stale, f"docs/{name} differs from what `grainsim validation report` writes: run it and commit"
