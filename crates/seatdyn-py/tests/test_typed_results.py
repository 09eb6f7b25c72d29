"""Typed results: every function that returns a command's figures returns the class
of `seatdyn.results` built from the library's struct (attribute access, `to_dict()`),
holding exactly what the command line's JSON file holds for the same call.

Reference: the JSON file `seatdyn lyapunov`/`poincare`/`bifurcation`/`orbit` writes for
the same model and settings (the same struct, written by the other face)."""

import subprocess

import pytest

import seatdyn
from seatdyn import results
from helpers import MODELS, json_figures, seatdyn_binary

DUFFING = MODELS / "duffing.toml"


def cli(*args):
    r = subprocess.run([str(seatdyn_binary()), *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def same_as_file(result, path, extra):
    """`result` without the arrays only Python gets (`extra`) equals the file's figures."""
    want = json_figures(path)
    got = {k: v for k, v in result.to_dict().items() if k not in extra}
    assert set(got) == set(want), (sorted(got), sorted(want))
    for key, value in want.items():
        if key != "seconds":  # the wall time of that run
            assert got[key] == value, key


def test_dynamics_results_are_typed_and_equal_the_cli_files(tmp_path):
    m = seatdyn.Model.load(DUFFING)
    ly = seatdyn.lyapunov(m, periods=30, transient=20)
    assert isinstance(ly, results.LyapunovFigures)
    assert ly.sum_per_s == pytest.approx(sum(ly.exponents_per_s), rel=0, abs=1e-12)
    cli("lyapunov", DUFFING, "--periods", 30, "--transient", 20, "--out", tmp_path / "ly")
    same_as_file(ly, tmp_path / "ly/lyapunov.json", {"t_averaged", "history"})

    po = seatdyn.poincare(m, "mass", points=32, transient=20)
    assert isinstance(po, results.SectionFigures) and isinstance(po.regime, str)
    cli("poincare", DUFFING, "--channel", "mass", "--points", 32, "--transient", 20, "--out", tmp_path / "po")
    same_as_file(po, tmp_path / "po/poincare.json", {"sections", "states", "x", "v", "fs"})

    bi = seatdyn.bifurcation(m, "forcing.amplitude", [0.2, 0.3], "mass", samples=8, transient=20)
    assert isinstance(bi, results.BifurcationFigures)
    assert isinstance(bi.regimes[0], results.OrbitRegime) and bi.regimes[1].parameter == 0.3
    assert bi.param == "forcing.amplitude" and len(bi.parameter) == 16  # the diagram's points
    cli(
        "bifurcation", DUFFING, "--param", "forcing.amplitude", "--from", 0.2, "--to", 0.3, "--steps", 1,
        "--channel", "mass", "--samples", 8, "--transient", 20, "--out", tmp_path / "bi",
    )
    file = json_figures(tmp_path / "bi/bifurcation.json")
    assert bi.to_dict()["regimes"] == file["regimes"]

    m.set("forcing.amplitude", 0.25)  # a period-1 orbit (test_continuation.py)
    orbit = seatdyn.periodic_orbit(m)
    assert isinstance(orbit, results.OrbitFigures)
    assert isinstance(orbit.multipliers[0], results.MultiplierFigures)
    assert orbit.state["mass.x"] == orbit.state_array[orbit.states.index("mass.x")]


def test_a_result_reads_as_attributes_and_as_a_dict():
    r = results.IdentifyFigures({"parameters": ["k"], "values": [1.0], "polish": None, "identifiability": {"redundant": []}})
    assert r.values == r["values"] == [1.0]
    assert isinstance(r.identifiability, results.IdentifiabilityFigures)
    assert r.to_dict() == {"parameters": ["k"], "values": [1.0], "polish": None, "identifiability": {"redundant": []}}
    with pytest.raises(AttributeError, match="no field `objective`"):
        r.objective
