"""Course commands: handouts write work folders; grade refuses a roster it would hide badly."""

from __future__ import annotations

import nbformat

from ndclab.course import cli, workspace


def test_handout_folders_are_work_folders(tmp_path, monkeypatch):
    labs = tmp_path / "labs"
    labs.mkdir()
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("UNIT = None"), nbformat.v4.new_code_cell("x = 1")]
    nbformat.write(nb, labs / "01_fake.ipynb")
    roster = tmp_path / "roster.csv"
    roster.write_text("student,unit\nada,42\nbob,7\n")
    out = tmp_path / "out"
    assert cli.main(["handouts", str(labs), str(out), "--roster", str(roster)]) == 0
    for student, unit in (("ada", 42), ("bob", 7)):
        folder = out / student
        assert (folder / "01_fake.ipynb").is_file()
        assert (folder / workspace.MARKER).read_text().strip() == str(unit)
        monkeypatch.delenv("NDCLAB_WORK", raising=False)
        monkeypatch.chdir(folder)
        # Lab 01 run there saves the unit's model where Labs 02-10 look for it
        assert workspace.work_dir() == folder
        assert workspace.identified_path(unit) == folder / f"identified_unit{unit}.json"


def test_grade_refuses_a_roster_beside_what_the_kernels_need(tmp_path, capsys):
    subs = tmp_path / "subs"
    subs.mkdir()
    roster = subs / "roster.csv"  # hiding its folder would hide the submissions
    roster.write_text("student,unit\nada,42\n")
    code = cli.main(["grade", str(subs), "--roster", str(roster), "--out",
                     str(tmp_path / "g.csv"), "--labs", str(tmp_path)])
    assert code == 2
    assert "holds the submissions" in capsys.readouterr().err
