"""seatdyn.periodic_orbit and seatdyn.continuation against the command line's JSON
files (the same figures), scipy's extended-system values of the double-well Duffing's
period doublings (crates/seatdyn-dynamics/tests/fixtures/continuation_reference.json,
from continuation_reference.py), and Liouville's closed form for the multipliers."""

import json
import subprocess

import numpy as np
import pytest

import seatdyn
from helpers import MODELS, REPO, json_figures, seatdyn_binary

DUFFING = MODELS / "duffing.toml"
REFERENCE = json.loads((REPO / "crates/seatdyn-dynamics/tests/fixtures/continuation_reference.json").read_text())


def cli(*args):
    subprocess.run([str(seatdyn_binary()), "-q", *map(str, args)], check=True, capture_output=True)


def test_periodic_orbit_multipliers_and_guess(tmp_path):
    """Reference: Liouville (det M = exp(-0.3 T) for x'' + 0.3 x' - x + x^3 = g cos 1.2t)
    and `seatdyn orbit` on the same settings."""
    m = seatdyn.Model.load(DUFFING)
    m.set("forcing.amplitude", 0.25)
    o = seatdyn.periodic_orbit(m)
    T = o["forcing_period_s"]
    assert o["states"] == ["mass.x", "mass.v"] and o["monodromy"].shape == (2, 2)
    assert np.linalg.det(o["monodromy"]) == pytest.approx(np.exp(-0.3 * T), rel=1e-8)
    assert np.prod(o["floquet_multipliers"]).real == pytest.approx(np.exp(-0.3 * T), rel=1e-8)
    assert np.allclose(np.sort_complex(np.linalg.eigvals(o["monodromy"])), np.sort_complex(o["floquet_multipliers"]))
    cli("orbit", DUFFING, "--set", "forcing.amplitude=0.25", "--out", tmp_path / "o")
    figures = json_figures(tmp_path / "o" / "orbit.json")
    assert {k: o[k] for k in figures} == figures
    again = seatdyn.periodic_orbit(m, guess=o["state_array"])
    assert again["newton_iterations"] == 0
    with pytest.raises(seatdyn.InputError, match="guess"):
        seatdyn.periodic_orbit(m, guess=[1.0])
    with pytest.raises(seatdyn.InputError, match="period"):
        seatdyn.periodic_orbit(m, period_k=0)


def test_continuation_finds_the_cascade(tmp_path):
    """Reference: scipy's period-doubling values (within 1e-6) and `seatdyn continue`'s
    bifurcations.json on the same settings."""
    m = seatdyn.Model.load(DUFFING)
    c = seatdyn.continuation(m, "forcing.amplitude", (0.25, 0.2915), doublings=2, ds=0.005, ds_max=0.01)
    want = [d["gamma"] for d in REFERENCE["duffing_period_doublings"]]
    got = [b["parameter"] for b in c["bifurcations"]]
    assert [b["kind"] for b in c["bifurcations"]] == ["period-doubling"] * 3
    assert np.allclose(got, want, atol=1e-6, rtol=0)
    assert len(c["feigenbaum_ratios"]) == 1
    pts = c["points"]
    n = len(pts["parameter"])
    assert pts["state"].shape == (n, 2) and pts["multipliers"].shape == (n, 2) and pts["stable"].dtype == bool
    assert set(pts["period_k"]) == {1, 2, 4}
    cli(
        "continue", DUFFING, "--param", "forcing.amplitude", "--from", 0.25, "--to", 0.2915, "--doublings", 2,
        "--ds", 0.005, "--ds-max", 0.01, "--channel", "mass", "--out", tmp_path / "c",
    )
    figures = json_figures(tmp_path / "c" / "bifurcations.json")
    figures.pop("channel")
    keep = {k: c[k] for k in figures if k != "seconds"}
    figures.pop("seconds")
    assert keep == figures
    table = np.loadtxt(tmp_path / "c" / "branch.csv", delimiter=",", skiprows=1, usecols=(2, 5, 6))
    assert np.array_equal(table[:, 0], pts["parameter"]) and np.array_equal(table[:, 1:], pts["state"])
