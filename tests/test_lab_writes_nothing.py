"""Running a lab writes no tracked file: executed in a clean clone, git status stays empty."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.skipif(shutil.which("git") is None or not (ROOT / ".git").exists(),
                    reason="needs git and a git checkout")
def test_running_a_lab_changes_no_tracked_file(tmp_path):
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    tables = sorted((ROOT / "data" / "reproduction").glob("*.csv"))
    before = {p: p.stat().st_mtime_ns for p in tables}
    env = {k: v for k, v in os.environ.items() if k != "NDCLAB_WRITE_REPRO"}
    os.environ.pop("NDCLAB_WRITE_REPRO", None)
    for name in ("00_virtual_lab_tour.ipynb", "03_disturbance_rejection.ipynb"):
        path = clone / "labs" / name
        nb = nbformat.read(path, as_version=4)
        NotebookClient(nb, timeout=300, kernel_name="python3",
                       resources={"metadata": {"path": str(path.parent)}}).execute(env=env)
    status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"],
                            cwd=clone, capture_output=True, text=True, check=True).stdout
    assert status == "", f"running the labs changed the clone:\n{status}"
    # the reproduction tables of the installed checkout are not rewritten either
    assert {p: p.stat().st_mtime_ns for p in tables} == before
