"""Progress bars: shown on a terminal, quiet with --no-progress or when stderr is not a terminal."""

import io
import sys

from robodolphin.progress import Progress, phase


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_a_terminal_gets_a_bar(monkeypatch):
    err = Terminal()
    monkeypatch.setattr(sys, "stderr", err)
    bar = Progress(4, "sweep", True, already=1)
    bar.update(2)
    bar.update(1)
    assert bar.done == 4
    text = err.getvalue()
    assert "sweep" in text and "4/4" in text
    phase("report: k_s study")
    assert "report: k_s study" in err.getvalue()


def test_quiet_when_asked_or_not_a_terminal(monkeypatch):
    err = Terminal()
    monkeypatch.setattr(sys, "stderr", err)
    Progress(3, "sweep", False).update(3)
    phase("report", enabled=False)
    assert err.getvalue() == ""
    pipe = io.StringIO()
    monkeypatch.setattr(sys, "stderr", pipe)
    bar = Progress(3, "sweep", True)
    bar.update(3)
    phase("report")
    assert pipe.getvalue() == "" and bar.done == 3
