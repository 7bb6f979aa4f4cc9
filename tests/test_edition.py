"""Student and instructor editions, and the built-site checks."""

from pathlib import Path

import nbformat
import pytest

from ndclab.course.build.check_site import external_assets, missing_lab_pages, solution_leaks
from ndclab.course.edition import instructor_edition, solution_texts, student_edition, write_edition

SECRET = "The secret worked answer is kp = 0.1234 for this unit."


def _nb():
    nb = nbformat.v4.new_notebook()
    nb.cells.append(nbformat.v4.new_markdown_cell("# Lab 99"))
    sol = nbformat.v4.new_markdown_cell(SECRET)
    sol.metadata["tags"] = ["solution"]
    code = nbformat.v4.new_code_cell("kp = 0.1234  # the secret worked answer in code")
    code.metadata["tags"] = ["solution"]
    nb.cells += [sol, code, nbformat.v4.new_code_cell("print(1)")]
    return nb


def test_student_edition_removes_every_solution_and_keeps_the_rest():
    nb = _nb()
    out = student_edition(nb)
    text = "\n".join(c.source for c in out.cells)
    assert "secret" not in text
    assert len(out.cells) == len(nb.cells)
    assert out.cells[0].source == "# Lab 99" and out.cells[3].source == "print(1)"
    assert all("solution" not in c.metadata.get("tags", []) for c in out.cells)
    assert nb.cells[1].source == SECRET  # the argument is not modified


def test_instructor_edition_wraps_solutions_in_dropdowns():
    out = instructor_edition(_nb())
    assert out.cells[1].source.startswith("::::{admonition} Solution\n:class: dropdown")
    assert SECRET in out.cells[1].source
    # hide-cell: input and every output in one dropdown (hide-input left the outputs outside)
    assert out.cells[2].metadata["tags"] == ["solution", "hide-cell"]
    assert out.cells[2].metadata["mystnb"]["code_prompt_show"] == "Solution: code and output"
    assert "hide-cell" not in out.cells[3].metadata.get("tags", [])


EXERCISE = ("# Exercise 99.1: with `J` and Eq. (99.2), give kp_1hz *per count* [N m/rad]\n"
            "# for |T| < 1.\n### BEGIN SOLUTION\nkp_1hz = 0.0245\nprint(kp_1hz)\n"
            "### END SOLUTION\nndl.check.exercise(\"99.1\", kp_1hz=kp_1hz, unit=UNIT)")


def test_instructor_edition_puts_exercise_code_in_a_dropdown_below_its_prompt():
    nb = nbformat.v4.new_notebook()
    ex = nbformat.v4.new_code_cell(EXERCISE)
    ex.metadata["tags"] = ["exercise"]
    ex.outputs = [nbformat.v4.new_output("stream", name="stdout", text="0.0245\n")]
    nb.cells.append(ex)
    out = instructor_edition(nb)
    prompt, code = out.cells
    assert prompt.cell_type == "markdown" and prompt.metadata["tags"] == ["exercise-prompt"]
    assert prompt.source == ("**Exercise 99.1.** With `J` and Eq. (99.2), give kp\\_1hz "
                             "\\*per count\\* \\[N m/rad\\] for \\|T\\| \\< 1.")
    assert code.source == EXERCISE and code.outputs == ex.outputs  # runs and shows the same
    assert code.metadata["tags"] == ["exercise", "hide-cell"]
    assert code.metadata["mystnb"]["code_prompt_show"] == ("Exercise 99.1: worked solution "
                                                           "and check")
    assert "mystnb" not in ex.metadata  # the argument is not modified


def test_instructor_edition_takes_the_reproduction_cells_off_the_page():
    nb = nbformat.v4.new_notebook()
    tab = nbformat.v4.new_code_cell("print(tab.add('sec', 'quantity', 'Hz', 1.0, 1.0).line())")
    tab.metadata["tags"] = ["repro"]
    plain = nbformat.v4.new_code_cell("x = 1")
    nb.cells = [plain, tab]
    out = instructor_edition(nb)
    # still in the notebook (a downloaded edition runs), but off the rendered lab page
    assert [c.source for c in out.cells] == [plain.source, tab.source]
    assert out.cells[1].metadata["tags"] == ["repro", "remove-cell"]
    assert "tags" not in out.cells[0].metadata or out.cells[0].metadata["tags"] == []
    assert nb.cells[1].metadata["tags"] == ["repro"]  # the argument is not modified


def test_write_edition_rejects_unknown_edition(tmp_path):
    with pytest.raises(ValueError, match="edition='teacher'"):
        write_edition(tmp_path, tmp_path / "out", "teacher")


def test_write_edition_writes_every_lab(tmp_path):
    src = tmp_path / "labs"
    src.mkdir()
    nbformat.write(_nb(), src / "99_test.ipynb")
    written = write_edition(src, tmp_path / "out", "student")
    assert [p.name for p in written] == ["99_test.ipynb"]
    assert "secret" not in Path(written[0]).read_text()


def test_site_checks_find_external_assets_missing_pages_and_leaks(tmp_path):
    html = tmp_path / "html"
    (html / "labs").mkdir(parents=True)
    (html / "index.html").write_text(
        '<a href="https://example.org">a plain link is fine</a>'
        '<link rel="stylesheet" href="_static/local.css">')
    assert external_assets(html) == []
    (html / "labs" / "bad.html").write_text(
        '<script src="https://cdn.example.org/mathjax.js"></script>'
        f"<p>{SECRET}</p>")
    assert len(external_assets(html)) == 1
    labs = tmp_path / "labs"
    labs.mkdir()
    nbformat.write(_nb(), labs / "99_test.ipynb")
    assert missing_lab_pages(html, labs) == ["99_test"]
    assert solution_texts(nbformat.read(labs / "99_test.ipynb", as_version=4))
    assert len(solution_leaks(html, labs)) == 1


def test_student_stub_keeps_the_announced_answer_checks():
    nb = nbformat.v4.new_notebook()
    sol = nbformat.v4.new_code_cell(
        "kp, kd = 0.1, 0.016\n# check: print(ndl.check.pd_gains(kp, kd, wn_hz=2.0, zeta=1.0))")
    sol.metadata["tags"] = ["solution"]
    nb.cells.append(sol)
    stub = student_edition(nb).cells[0].source
    assert "# print(ndl.check.pd_gains(kp, kd, wn_hz=2.0, zeta=1.0))" in stub
    assert "0.016\n" not in stub.split("check them")[0]
