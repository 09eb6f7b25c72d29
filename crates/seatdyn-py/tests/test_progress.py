"""Progress of long work in Python: the library reports to the module's observer, and
the waiting thread draws each stage that has run for a second as a tqdm bar (tqdm is
among the test requirements) on stderr; nothing else is printed."""

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

PILOT = Path(__file__).resolve().parents[3] / "models" / "pilot-cushion-5dof.toml"


def test_a_long_stage_shows_a_tqdm_bar_and_short_work_prints_nothing():
    pytest.importorskip("tqdm")
    code = textwrap.dedent(
        f"""
        import seatdyn
        model = seatdyn.Model.load({str(PILOT)!r})
        seatdyn.lyapunov(model, periods=5, transient=1)
        print("short done", flush=True)
        import sys; sys.stderr.write("--\\n"); sys.stderr.flush()
        seatdyn.lyapunov(model, periods=60, transient=20)
        print("long done", flush=True)
        """
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["short", "done", "long", "done"]
    short, long = r.stderr.split("--\n", 1)
    # Reference: what tqdm writes, the stage's name and its unit.
    assert short == "", f"short work printed: {short!r}"
    assert "lyapunov" in long and "forcing periods" in long, long[-500:]
