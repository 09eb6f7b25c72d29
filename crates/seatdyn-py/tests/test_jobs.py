"""The Python functions over the library's jobs against the command line's JSON
files (the same figures, as Python objects), closed forms, and a known truth
recovered by identification from numpy arrays."""

import subprocess

import numpy as np
import pytest

import seatdyn
from helpers import MODELS, REPO, json_figures, seatdyn_binary, small_pilot_study

RANDOM_FLOOR = """
signal = "random"
rms = 1.0
f_lo = 0.5
f_hi = 20.0
duration = 8.0
"""

RECORD_FLOOR = """
signal = "record"
column = "floor_a"
"""

SPRING = """
[model]
name = "spring"
[nodes.ground]
kind = "base"
[nodes.mass]
mass = 2.0
[elements.spring]
type = "spring"
a = "mass"
b = "ground"
k = 1000.0
[elements.damper]
type = "damper"
a = "mass"
b = "ground"
c = 20.0
[excitations.floor]
node = "ground"
quantity = "acceleration"
{floor}
[output]
fs = 128.0
"""

IDENTIFY = """
[identify]
model = "spring.toml"
optimizer = "lm"
objective = "rms"
[[parameters]]
path = "spring.k"
lo = 200.0
hi = 5000.0
start = 1500.0
[[parameters]]
path = "damper.c"
lo = 2.0
hi = 200.0
start = 30.0
[[records]]
file = "record.csv"
excitation = "floor"
input = "floor_a"
output = "mass.a"
measured = "seat_a"
"""


def cli(*args, cwd=None):
    r = subprocess.run([str(seatdyn_binary()), *map(str, args)], capture_output=True, text=True, cwd=cwd)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_identify_from_numpy_arrays_recovers_the_truth_and_equals_the_cli(tmp_path):
    """Reference: the stiffness and damping the record was made with (noise-free, so
    Levenberg-Marquardt must land on them), and `seatdyn identify` on the same record
    written as CSV (shortest round-trip floats, so the same numbers bit for bit)."""
    floor = seatdyn.Model.from_str(SPRING.format(floor=RANDOM_FLOOR)).simulate()["ground.a"]
    model = SPRING.format(floor=RECORD_FLOOR)
    (tmp_path / "spring.toml").write_text(model)
    (tmp_path / "identify.toml").write_text(IDENTIFY)
    run = seatdyn.Model.from_str(model).simulate(inputs={"floor": floor})
    table = {"t": run.t, "floor_a": floor, "seat_a": run["mass.a"]}
    found = seatdyn.identify(tmp_path / "identify.toml", out=tmp_path / "py", tables={"record.csv": table})
    assert found["parameters"] == ["spring.k", "damper.c"]
    assert found["values"] == pytest.approx([1000.0, 20.0], rel=1e-6)
    with open(tmp_path / "record.csv", "w") as f:
        f.write("t,floor_a,seat_a\n")
        for row in zip(*table.values()):
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    cli("identify", tmp_path / "identify.toml", "--out", tmp_path / "cli")
    assert found == json_figures(tmp_path / "cli" / "result.json")
    assert found == json_figures(tmp_path / "py" / "result.json")

    # Validation on the same arrays: the fitted model reproduces the record.
    checked = seatdyn.validate(
        tmp_path / "identify.toml", tmp_path / "py" / "best.toml", out=tmp_path / "val", tables={"record.csv": table}
    )
    assert checked == json_figures(tmp_path / "val" / "validation.json")
    assert abs(checked["records"][0]["rms_relative_difference"]) < 1e-5


def test_identify_tables_are_checked(tmp_path):
    (tmp_path / "spring.toml").write_text(SPRING.format(floor=RECORD_FLOOR))
    (tmp_path / "identify.toml").write_text(IDENTIFY)
    t = np.arange(100) / 128.0
    cases = [
        {"t": t, "floor_a": np.zeros(100)},  # no measured column
        {"t": t, "floor_a": np.zeros(100), "seat_a": np.zeros(99)},  # lengths differ
        {"t": t, "floor_a": np.full(100, np.nan), "seat_a": np.zeros(100)},  # NaN
        {"t": t[::-1], "floor_a": np.zeros(100), "seat_a": np.zeros(100)},  # time decreasing
        {"t": t, "floor_a": np.zeros((100, 2)), "seat_a": np.zeros(100)},  # 2-D
    ]
    for table in cases:
        with pytest.raises(ValueError):
            seatdyn.identify(tmp_path / "identify.toml", out=tmp_path / "o", tables={"record.csv": table})
    with pytest.raises(ValueError):
        seatdyn.identify(tmp_path / "identify.toml", out=tmp_path / "o", tables={"record.csv": 3.0})


def test_cushion_kelvin_voigt_loop(tmp_path):
    """Reference: a Kelvin-Voigt loop x = x0 + X sin(w t), F = k x + c x': storage
    stiffness k, loss factor c w / k; the figures equal cushion.json's."""
    k, c, freq, fs = 40000.0, 300.0, 5.0, 2000.0
    w = 2 * np.pi * freq
    t = np.arange(int(2 * fs)) / fs
    x = 0.02 + 0.004 * np.sin(w * t)
    f = k * x + c * 0.004 * w * np.cos(w * t)
    np.savetxt(tmp_path / "kv.csv", np.c_[t, x, f], delimiter=",", header="t,deflection,force", comments="")
    d = seatdyn.cushion(tmp_path / "kv.csv", "m", "N", time="t", frequency=5.0, fit=["poly:0,1"], out=tmp_path / "o")
    assert d == json_figures(tmp_path / "o" / "cushion.json")
    assert d["dynamic"]["storage_stiffness"] == pytest.approx(k, rel=1e-9)
    assert d["dynamic"]["loss_factor"] == pytest.approx(c * w / k, rel=1e-9)
    assert d["fits"][0]["coefficients_si"][1] == pytest.approx(k, rel=1e-9)
    with pytest.raises(ValueError):
        seatdyn.cushion(tmp_path / "kv.csv", "furlong", "N", out=tmp_path / "o2")


def test_study_returns_its_summary(tmp_path):
    study = small_pilot_study(tmp_path)
    figures = seatdyn.study(str(study), out=tmp_path / "py")
    assert figures == json_figures(tmp_path / "py" / "summary.json")
    cli("study", study, "--out", tmp_path / "cli")
    cli_figures = json_figures(tmp_path / "cli" / "summary.json")
    assert figures == cli_figures
    assert [r["parameter"] for r in figures["orbit_diagram"]] == pytest.approx([0.0, 0.4, 0.8])
    assert len(figures["regime_map_amplitude"]["regimes"]) == 2
    with pytest.raises(ValueError):
        seatdyn.study("no-such-study", out=tmp_path / "x")


DUFFING = MODELS / "duffing.toml"


def test_dynamics_functions_equal_the_cli_json(tmp_path):
    """Reference: `seatdyn lyapunov/poincare/bifurcation` on the same model and
    settings (their JSON files), and the Duffing oscillator's known regimes (period 1
    at gamma = 0.2, chaos at 0.5 with a positive largest exponent)."""
    m = seatdyn.Model.load(DUFFING)
    ly = seatdyn.lyapunov(m, periods=50, transient=20)
    cli("lyapunov", DUFFING, "--periods", 50, "--transient", 20, "--out", tmp_path / "l")
    cli_ly = json_figures(tmp_path / "l" / "lyapunov.json")
    assert {k: ly[k] for k in cli_ly} == cli_ly
    assert ly["history"].shape == (len(ly["t_averaged"]), 2)
    assert ly["exponents_per_s"][0] > 0.05  # chaos at gamma = 0.5

    po = seatdyn.poincare(m, "mass", points=30, transient=50)
    cli("poincare", DUFFING, "--channel", "mass", "--points", 30, "--transient", 50, "--out", tmp_path / "p")
    cli_po = json_figures(tmp_path / "p" / "poincare.json")
    assert {k: po[k] for k in cli_po} == cli_po
    assert po["sections"].shape == (30, 2) and po["states"] == ["mass.x", "mass.v"]
    assert po["regime"] != "period-1"

    bi = seatdyn.bifurcation(m, "forcing.amplitude", [0.2, 0.25], "mass", samples=16, transient=100)
    cli(
        "bifurcation", DUFFING, "--param", "forcing.amplitude", "--from", 0.2, "--to", 0.25, "--steps", 1,
        "--channel", "mass", "--samples", 16, "--transient", 100, "--out", tmp_path / "b",
    )
    cli_bi = json_figures(tmp_path / "b" / "bifurcation.json")
    assert bi["regimes"] == cli_bi["regimes"]
    assert bi["regimes"][0]["regime"] == "period-1"
    table = np.loadtxt(tmp_path / "b" / "bifurcation.csv", delimiter=",", skiprows=1, usecols=(0, 2))
    assert np.array_equal(table[:, 0], bi["parameter"]) and np.array_equal(table[:, 1], bi["value"])

    with pytest.raises(ValueError):
        seatdyn.poincare(m, "nowhere")
    with pytest.raises(ValueError):
        seatdyn.lyapunov(m, exponents=5)
    with pytest.raises(ValueError):
        seatdyn.bifurcation(m, "forcing.amplitude", [0.2, np.nan], "mass")


def small_cushion_study(tmp_path):
    """Study 2's file on a coarse mesh, 8 s runs, two cases and no calibration."""
    text = (REPO / "studies" / "cushion-dynamic-stiffness.toml").read_text()
    text = text[: text.index("[[cases]]")] + "[[cases]]\npreload = 400.0\nmagnitude = 0.5\n[[cases]]\npreload = 600.0\nmagnitude = 0.5\n"
    for a, b in [
        ("element_size = 0.025 ", "element_size = 0.1 "),
        ("preload_steps = 8 ", "preload_steps = 2 "),
        ("duration = 60.0 ", "duration = 8.0 "),
        ("resolution = 0.25 ", "resolution = 1.0 "),
    ]:
        assert a in text, a
        text = text.replace(a, b)
    p = tmp_path / "cushion-dynamic-stiffness.toml"
    p.write_text(text)
    return p


def fe_case(point, study):
    return seatdyn.cushion_case(study, point["preload"], point["magnitude"])


def test_cushion_cases_through_a_sweep_equal_the_study(tmp_path):
    """Reference: the study's own summary.json for the same cases (the same library
    function runs each case; only the wall times differ)."""
    study = small_cushion_study(tmp_path)
    figures = seatdyn.study(str(study), out=tmp_path / "s")
    design = [{"preload": c["preload_n"], "magnitude": c["magnitude_ms2"]} for c in figures["cases"]]
    frame = seatdyn.sweep(None, design, fe_case, options={"study": str(study)})
    timing = {"seconds", "assembly_s", "solve_s"}
    for i, case in enumerate(figures["cases"]):
        for key, value in case.items():
            if key not in timing:
                assert frame.loc[i, key] == value, key
    # Preload stiffens the foam (the source's trend): |K| at 600 N above 400 N.
    assert np.mean(frame.loc[1, "modulus_n_per_m"]) > np.mean(frame.loc[0, "modulus_n_per_m"])
    with pytest.raises(ValueError):
        seatdyn.cushion_case(str(study), -1.0, 0.5)
    with pytest.raises(ValueError):
        seatdyn.sweep(None, design, "simulate")


def test_set_params_equals_simulate_params(tmp_path):
    """Reference: `seatdyn simulate --params` on the same file (the CLI's run)."""
    (tmp_path / "best.toml").write_text('"suspension_spring.k" = 30000.0\n"x2.mass" = 72.5\n')
    m = seatdyn.Model.load(MODELS / "suspension-seat.toml")
    assert m.set_params(tmp_path / "best.toml") == {"suspension_spring.k": 30000.0, "x2.mass": 72.5}
    run = m.simulate(duration=2.0)
    cli("simulate", MODELS / "suspension-seat.toml", "--params", tmp_path / "best.toml", "--duration", 2,
        "--out", tmp_path / "cli")
    table = np.loadtxt(tmp_path / "cli" / "timeseries.csv", delimiter=",", skiprows=1)
    assert np.array_equal(table[:, 1 + run.channels.index("x2.a")], run["x2.a"])
    (tmp_path / "bad.toml").write_text('"x9.mass" = 1.0\n')
    with pytest.raises(seatdyn.ModelError) as e:
        m.set_params(tmp_path / "bad.toml")
    assert e.value.line == 1 and e.value.field == "x9.mass"
