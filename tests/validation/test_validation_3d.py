"""The table of docs/3d.md (3D beside 2D), written by ``grainsim validation report`` from a
synthetic 2D BCCA store (validation_helpers.bcca_summary) and a synthetic 3D one whose numbers
are set here."""

from validation_helpers import bcca_summary, key_of, make_bcca, make_campaign
from grainsim import cli
from grainsim.validation import markdown

PROSE = "# 3D\n\nHand-written text that must survive.\n\n"


def summary_3d(config) -> dict:
    """bcca_summary's numbers, except: sticking efficiency 0.6 + 0.1 x seed at beta 0.7, 10 m/s,
    twisting necks broken: 0.002 x seed per initial neck there (2048 initial necks), and twisting
    friction 0.05 x seed of the initial kinetic energy."""
    summary = bcca_summary(config)
    beta, v, seed = key_of(config)
    if (beta, v) == (0.7, 10.0):
        summary["sticking_efficiency"] = 0.6 + 0.1 * seed
        summary["broken_necks"] = {**summary["broken_necks"], "twisting": 0.002 * seed * 2048}
        summary["energy_fractions"] = {**summary["energy_fractions"], "twisting_friction": 0.05 * seed}
    return summary


def rows(text: str, section: str = "dimensions") -> dict[tuple[str, str, str], list[str]]:
    start = text.index(markdown.start_marker(section))
    body = text[start:text.index(markdown.END, start)]
    out = {}
    for line in body.splitlines():
        if line.startswith("| ") and not line.startswith("| ---") and not line.startswith("| case"):
            cells = [c.strip() for c in line.strip("|").split(" | ")]
            out[tuple(cells[:3])] = cells[3:]
    return out


def test_3d_beside_2d(tmp_path, capsys):
    make_bcca(tmp_path / "validation")
    axes = {"collision.dimensions": [3], "sinter.beta": [0.123, 0.7], "collision.velocity": [10.0], "seed": [1, 2]}
    make_campaign(tmp_path / "validation3d", "bcca3d", axes, summary_3d,
                  pending=lambda c: key_of(c) == (0.123, 10.0, 2))
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "3d.md").write_text(PROSE + "".join(f"{markdown.start_marker(name)}\nold\n{markdown.END}\n\n"
                                                for name in ("dimensions", "dimensions_energy", "dimensions_figures")))
    argv = ["validation", "report", "--results", str(tmp_path / "validation"), "--doc", str(docs / "validation.md"),
            "--figures", str(tmp_path / "figures"), "--aggregates", str(tmp_path / "none")]
    assert cli.main(argv) == 0
    assert "bcca3d: 3 of 4 runs done" in capsys.readouterr().out
    text = (docs / "3d.md").read_text()
    assert text.startswith(PROSE) and "old" not in text
    table = rows(text)
    # 2D, from the 2D store only: bcca_summary's SE 0.55 at every seed, 3 seeds, no twisting column
    assert table[("beta 0.7", "10", "2D")][:2] == ["3 of 3 runs done", "0.550 +- 0.000"]
    assert "twisting" not in table[("beta 0.7", "10", "2D")][6]
    # seeds 1-3: fragments 10 x seed (SE 0.55, bouncing); per grain, contacts formed 0.5 x seed, broken 0.25 x seed
    assert table[("beta 0.7", "10", "2D")][2:6] == ["bouncing 3", "0.000 +- 0.000", "20.0 +- 10.0",
                                                    "1.000 +- 0.500; 0.500 +- 0.250"]
    # 3D: seeds 1 and 2 -> SE 0.7, 0.8; twisting 0.002, 0.004 per initial neck
    row = table[("beta 0.7", "10", "3D")]
    assert row[:2] == ["2 of 2 runs done", "0.750 +- 0.071"]
    assert "twisting 0.0030 +- 0.0014" in row[6]
    assert table[("non-sintered", "10", "3D")][:3] == ["1 of 2 runs done", "1.000", "sticking 1"]
    assert table[("non-sintered", "10", "3D")][4:] == ["1.0", "0.500; 0.250", "(no necks)"]
    assert table[("beta 0.7", "30", "3D")][:2] == ["0 of 0 runs done", "-"]
    # energy: rolling, sliding, twisting, JKR breaks, neck breaks (all modes), formation, elastic, kinetic
    energy = rows(text, "dimensions_energy")
    assert energy[("beta 0.7", "10", "2D")] == ["3 of 3 runs done", "0.100 +- 0.000", "0.050 +- 0.000", "-",
                                                "0.000 +- 0.000", "0.020 +- 0.000", "-0.020 +- 0.000",
                                                "0.030 +- 0.000", "0.500 +- 0.000"]
    assert energy[("beta 0.7", "10", "3D")][3] == "0.075 +- 0.035"
    assert energy[("non-sintered", "10", "3D")][:3] == ["1 of 2 runs done", "0.800", "0.050"]
    # the figures: 2D and 3D runs together, a series each
    start = text.index(markdown.start_marker("dimensions_figures"))
    figures = text[start:text.index(markdown.END, start)]
    assert "(21 runs, 8 points)" in figures   # 2D: 6 (beta, Vc) of 3 seeds; 3D: 3 runs at 2; never pooled
    assert "![3D beside 2D: fragments_vs_vc](../3d/fragments_2d_3d.png)" in figures
    assert "(9 runs, 2 panels)" in figures and "(6 runs, 1 panel)" in figures   # 30 m/s: no 3D run
    assert (tmp_path / "3d" / "energy_2d_3d_10ms.png").read_bytes().startswith(b"\x89PNG")


def test_without_the_3d_document_nothing_else_is_written(tmp_path, capsys):
    """The 3D table is written only where its document exists (or is named on the command line)."""
    make_bcca(tmp_path / "validation")
    (tmp_path / "docs").mkdir()
    argv = ["validation", "report", "--results", str(tmp_path / "validation"),
            "--doc", str(tmp_path / "docs" / "validation.md"), "--figures", str(tmp_path / "figures")]
    assert cli.main(argv) == 0
    assert not (tmp_path / "docs" / "3d.md").exists() and not (tmp_path / "3d").exists()
    capsys.readouterr()
    assert cli.main(argv + ["--doc3d", str(tmp_path / "docs" / "missing.md")]) == 2
    err = capsys.readouterr().err
    assert "missing.md: no such document" in err and "<!-- generated: dimensions -->" in err
