"""The examples in examples/python run as documented and print what they claim."""

import re
import subprocess
import sys

import pytest

from helpers import REPO

EXAMPLES = REPO / "examples" / "python"


def run(name, cwd):
    r = subprocess.run([sys.executable, str(EXAMPLES / name)], capture_output=True, text=True, cwd=cwd, timeout=600)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_study1_transmissibility(tmp_path):
    out = run("study1_transmissibility.py", tmp_path)
    peaks = [float(m) for m in re.findall(r"peak \|T\| = ([0-9.]+)", out)]
    assert len(peaks) == 3 and all(1.0 < p < 10.0 for p in peaks), out


def test_identify_from_arrays(tmp_path):
    """The fit lands within 2 % of the values the record was made with (2 % noise)."""
    out = run("identify_from_arrays.py", tmp_path)
    errors = [abs(float(m)) for m in re.findall(r"\(([+-][0-9.]+) %\)", out)]
    assert len(errors) == 2 and max(errors) < 2.0, out


def test_montecarlo_dask(tmp_path):
    pytest.importorskip("dask.distributed")
    pytest.importorskip("matplotlib")
    out = run("montecarlo_dask.py", tmp_path)
    assert "wrote montecarlo_aw.png" in out and (tmp_path / "montecarlo_aw.png").stat().st_size > 10000
