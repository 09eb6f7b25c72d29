"""FMUs exported by `seatdyn fmu`, loaded by FMPy (PyPI), the reference importer:
FMPy's validation finds no problem, its master runs them, and they reproduce
`seatdyn simulate` of the same model."""

import subprocess

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from helpers import MODELS, fmu_library, seatdyn_binary


def export(tmp_path, model, *args, name="seat.fmu"):
    fmu_library()
    out = tmp_path / name
    subprocess.run([str(seatdyn_binary()), "-q", "fmu", str(MODELS / model), *args, "--out", str(out)], check=True)
    return out


@pytest.mark.parametrize(
    "model, inputs",
    [("suspension-seat.toml", ["floor"]), ("bus-seat.toml", ["floor_motion"]), ("pilot-cushion-5dof.toml", [])],
)
def test_fmpy_validation_finds_no_problem(tmp_path, model, inputs):
    args = [a for i in inputs for a in ("--input", i)]
    fmu = export(tmp_path, model, *args)
    assert validate_fmu(str(fmu)) == []
    md = read_model_description(str(fmu))
    assert [v.name for v in md.modelVariables if v.causality == "input"] == inputs
    units = {v.name: v.unit for v in md.modelVariables}
    assert all(units[v] == "m/s^2" for v in inputs)


def harmonic_seat(tmp_path, w):
    """The study 1 seat with its floor driven by cos(w t) m/s^2 (a generated signal),
    simulated whole by seatdyn at 1024 Hz for 4 s: the reference."""
    text = (MODELS / "suspension-seat.toml").read_text()
    start = text.index("[excitations.floor]")
    end = text.index("\n[", start + 5)
    block = (
        '[excitations.floor]\nnode = "base"\nquantity = "acceleration"\nsignal = "harmonic"\n'
        f"amplitude = 1.0\nfrequency = {w / (2 * np.pi)!r}\nphase = {np.pi / 2!r}\n"
    )
    (tmp_path / "harmonic.toml").write_text(text[:start] + block + text[end:])
    out = tmp_path / "whole"
    cmd = [str(seatdyn_binary()), "-q", "simulate", str(tmp_path / "harmonic.toml"), "--duration", "4", "--fs", "1024"]
    subprocess.run(cmd + ["--out", str(out)], check=True)
    header = (out / "timeseries.csv").read_text().split("\n", 1)[0].split(",")
    table = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1)
    return {h.split(" [")[0]: table[:, i] for i, h in enumerate(header)}


def test_fmpy_master_reproduces_the_whole_run(tmp_path):
    """Reference: `seatdyn simulate` of the same seat with the floor acceleration
    generated (cos 5 pi t). FMPy's master holds the input over each communication step
    (zero-order hold), so the FMU's seat acceleration converges to the whole run at
    first order in the step: 4x smaller steps, 4x smaller error; at 1/1024 s within
    2 % of the r.m.s."""
    w = 2 * np.pi * 2.5
    ref = harmonic_seat(tmp_path, w)
    fmu = export(tmp_path, "suspension-seat.toml", "--input", "floor")
    errors = []
    for h in (1 / 256, 1 / 1024):
        t = np.arange(0, 4 + h / 2, h)
        signal = np.zeros(len(t), dtype=[("time", float), ("floor", float)])
        signal["time"], signal["floor"] = t, np.cos(w * t)
        r = simulate_fmu(str(fmu), stop_time=4.0, step_size=h, input=signal, output=["x2.a"], output_interval=h)
        k = np.round(r["time"] * 1024).astype(int)
        keep = k < len(ref["t"])
        err = np.max(np.abs(r["x2.a"][keep] - ref["x2.a"][k[keep]]))
        errors.append(err / np.sqrt(np.mean(ref["x2.a"] ** 2)))
    assert 3.0 < errors[0] / errors[1] < 5.5, errors
    assert errors[1] < 0.02, errors


@pytest.mark.parametrize("fs", [256, 1024])
def test_fmpy_master_matches_simulate_with_the_same_record(tmp_path, fs):
    """Reference: `seatdyn simulate` of the study 1 seat driven by a record of floor
    acceleration read with `interpolation = "hold"` (each sample held until the next,
    integrated exactly), which is what FMPy's master does with the FMU's input at a
    communication step of one sample. Every output channel agrees within 1e-6 of its
    r.m.s. (both at rtol 1e-10: what is left is the integrators' error)."""
    text = (MODELS / "suspension-seat.toml").read_text()
    start = text.index("[excitations.floor]")
    end = text.index("\n[", start + 5)
    block = '[excitations.floor]\nnode = "base"\nquantity = "acceleration"\nsignal = "record"\ninterpolation = "hold"\n'
    (tmp_path / "held.toml").write_text(text[:start] + block + text[end:])
    h = 1.0 / fs
    t = np.arange(0, 2 + h / 2, h)
    u = np.sin(2 * np.pi * 2.5 * t) + 0.3 * np.random.default_rng(1).standard_normal(len(t))
    np.savetxt(tmp_path / "rec.csv", np.c_[t, u], delimiter=",", header="t,floor", comments="")
    tight = ["--rtol", "1e-10", "--atol", "1e-13"]
    cmd = [str(seatdyn_binary()), "-q", "simulate", str(tmp_path / "held.toml"), "--input", f"floor={tmp_path / 'rec.csv'}"]
    subprocess.run(cmd + ["--fs", str(fs), "--duration", "2", *tight, "--out", str(tmp_path / "whole")], check=True)
    header = [c.split(" [")[0] for c in (tmp_path / "whole/timeseries.csv").read_text().split("\n", 1)[0].split(",")]
    table = np.loadtxt(tmp_path / "whole/timeseries.csv", delimiter=",", skiprows=1)
    fmu = export(tmp_path, "suspension-seat.toml", "--input", "floor", "--set", "solver.rtol=1e-10", "--set", "solver.atol=1e-13")
    signal = np.zeros(len(t), dtype=[("time", float), ("floor", float)])
    signal["time"], signal["floor"] = t, u
    # The floor's acceleration is the held input itself: it jumps at each sample, where
    # the FMU reports the value of the step just taken (left limit) and the run the
    # next sample's (right limit). Every other channel is continuous there.
    outputs = [c for c in header[1:] if c != "base.a"]
    r = simulate_fmu(str(fmu), stop_time=2.0, step_size=h, input=signal, output=outputs, output_interval=h)
    k = np.round(r["time"] * fs).astype(int)
    keep = k < len(table)
    for c in outputs:
        ref = table[:, header.index(c)]
        rms = np.sqrt(np.mean(ref**2))
        assert np.max(np.abs(r[c][keep] - ref[k[keep]])) <= 1e-6 * rms, c


def test_start_values_match_set(tmp_path):
    """A parameter changed through FMPy's start_values gives the same run as an FMU
    exported with `--set` of that value."""
    t = np.arange(0, 2.0 + 1 / 512, 1 / 256)
    signal = np.zeros(len(t), dtype=[("time", float), ("floor", float)])
    signal["time"], signal["floor"] = t, np.sin(2 * np.pi * 3 * t)
    run = lambda fmu, **kw: simulate_fmu(str(fmu), stop_time=2.0, step_size=1 / 256, input=signal, output=["x2.a"], **kw)
    plain = export(tmp_path, "suspension-seat.toml", "--input", "floor", name="plain.fmu")
    changed = export(tmp_path, "suspension-seat.toml", "--input", "floor", "--set", "cushion_damper.c=900", name="set.fmu")
    a = run(plain, start_values={"cushion_damper.c": 900.0})
    b = run(changed)
    c = run(plain)
    assert np.array_equal(a["x2.a"], b["x2.a"])
    assert not np.array_equal(a["x2.a"], c["x2.a"])


def test_the_python_export_is_the_command_line_export(tmp_path):
    """`seatdyn.fmu` is the library job `seatdyn fmu` runs: the same archive entries,
    byte for byte but for the export's time stamp, and FMPy's validation finds no
    problem."""
    import zipfile

    import seatdyn

    cli = export(tmp_path, "suspension-seat.toml", "--input", "floor", "--set", "x2.mass=70", name="cli.fmu")
    py = tmp_path / "py.fmu"
    text = seatdyn.fmu(
        MODELS / "suspension-seat.toml", py, inputs=["floor"], set=["x2.mass=70"], library=fmu_library()
    )
    assert "inputs: floor" in text and text.endswith(f"wrote {py}\n")
    import re

    def content(z, name):
        # The export time stamps the description; everything else must be equal.
        return re.sub(rb'generationDateAndTime="[^"]*"', b"", z.read(name))

    with zipfile.ZipFile(cli) as a, zipfile.ZipFile(py) as b:
        assert sorted(a.namelist()) == sorted(b.namelist())
        for name in a.namelist():
            assert content(a, name) == content(b, name), name
    assert validate_fmu(str(py)) == []
    with pytest.raises(seatdyn.InputError, match="nosuch"):
        seatdyn.fmu(MODELS / "suspension-seat.toml", tmp_path / "x.fmu", inputs=["nosuch"], library=fmu_library())
