"""Progress bars show for people and stay out of automated runs."""

from __future__ import annotations

import pytest

from ndclab.course.progress import PROGRESS_ENV, progress, progress_enabled


@pytest.mark.parametrize(("value", "on"), [("0", False), ("off", False), (" No ", False),
                                           ("1", True), ("", True)])
def test_switch(monkeypatch, value, on):
    monkeypatch.setenv(PROGRESS_ENV, value)
    assert progress_enabled() is on


def test_bar_is_drawn_only_when_enabled(monkeypatch, capsys):
    monkeypatch.setenv(PROGRESS_ENV, "1")
    assert list(progress(range(4), "counting", unit="n")) == [0, 1, 2, 3]
    assert "counting" in capsys.readouterr().err
    monkeypatch.setenv(PROGRESS_ENV, "0")
    assert list(progress(range(4), "counting")) == [0, 1, 2, 3]
    assert capsys.readouterr().err == ""
