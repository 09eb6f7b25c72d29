"""The Python module against independent references: the command line's own output
files (bit for bit), scipy.signal (spectra, state-space frequency responses) and
closed forms; and the error surface (exceptions, never a crash)."""

import json
import os
import pickle
import subprocess
import threading
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.signal

import seatdyn

from helpers import MODELS, json_figures, seatdyn_binary


def test_simulate_equals_cli_timeseries_bit_for_bit(tmp_path):
    """Reference: `seatdyn simulate`'s timeseries.csv for the study 1 seat (60 s), every
    channel, compared as exact float64 values (the CSV holds shortest round-trip
    representations, so parsing it back is exact)."""
    out = tmp_path / "cli"
    subprocess.run(
        [str(seatdyn_binary()), "simulate", str(MODELS / "suspension-seat.toml"), "--out", str(out)],
        check=True,
        capture_output=True,
    )
    with open(out / "timeseries.csv") as f:
        header = f.readline().strip().split(",")
    table = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1)
    run = seatdyn.Model.load(MODELS / "suspension-seat.toml").simulate()
    # The header carries each channel's unit, as run.units gives it.
    assert header[0] == "t [s]" and header[1:] == [f"{c} [{run.units[c]}]" for c in run.channels]
    assert run.units["x2.a"] == "m/s^2" and run.units["cushion.f"] == "N"
    assert np.array_equal(table[:, 0], run.t)
    for i, name in enumerate(run.channels):
        assert np.array_equal(table[:, i + 1], run[name]), name

    cli_summary = json_figures(out / "summary.json")
    for name, figures in cli_summary["channels"].items():
        assert figures == run.summary["channels"][name], name


def random_config(rng):
    n = int(rng.integers(64, 5000))
    nperseg = int(rng.integers(8, min(n, 700)))
    cfg = dict(
        fs=float(rng.choice([1.0, 100.0, 256.0, 1000.0 / 3.0])),
        window=str(rng.choice(["hann", "hamming", "blackman", "boxcar", "flattop"])),
        nperseg=nperseg,
        noverlap=None if rng.random() < 0.3 else int(rng.integers(0, nperseg)),
        nfft=None if rng.random() < 0.5 else nperseg + int(rng.integers(0, 300)),
        detrend=[False, "constant", "linear"][int(rng.integers(0, 3))],
    )
    return n, cfg


@pytest.mark.parametrize("seed", range(24))
def test_spectra_equal_scipy(seed):
    """Reference: scipy.signal.welch, csd and coherence with the same arguments, on
    randomized configurations (odd and even lengths, overlaps, zero padding, windows,
    detrending, both scalings), within 1e-12 of the peak."""
    rng = np.random.default_rng(seed)
    n, cfg = random_config(rng)
    x = rng.standard_normal(n) + 0.3 * np.sin(np.arange(n) * 0.1) + 2.0
    y = np.convolve(x, [0.5, 0.3, -0.2], mode="same") + 0.1 * rng.standard_normal(n)
    scaling = "spectrum" if seed % 3 == 0 else "density"
    f, p = seatdyn.welch(x, scaling=scaling, **cfg)
    fr, pr = scipy.signal.welch(x, scaling=scaling, **cfg)
    assert np.array_equal(f, fr) or np.allclose(f, fr, rtol=1e-15, atol=0)
    assert np.max(np.abs(p - pr)) <= 1e-12 * np.max(np.abs(pr))
    f, pxy = seatdyn.csd(x, y, scaling=scaling, **cfg)
    _, pxyr = scipy.signal.csd(x, y, scaling=scaling, **cfg)
    assert np.max(np.abs(pxy - pxyr)) <= 1e-12 * np.max(np.abs(pxyr))
    f, c = seatdyn.coherence(x, y, **cfg)
    _, cr = scipy.signal.coherence(x, y, **cfg)
    # A detrended segment has no power at DC: there coherence is a ratio of rounding
    # errors (0/0) in either tool, so bins whose auto spectra are at rounding level are
    # left out.
    _, pxx = scipy.signal.welch(x, **cfg)
    _, pyy = scipy.signal.welch(y, **cfg)
    live = (pxx > 1e-9 * pxx.max()) & (pyy > 1e-9 * pyy.max())
    assert live.sum() > len(live) // 2
    assert np.max(np.abs(c - cr)[live]) <= 1e-12 * np.max(np.abs(cr))


def test_transmissibility_is_h1_and_h2():
    """Reference: H1 = Pxy / Pxx and H2 = Pyy / Pyx from scipy's spectra; a pure gain
    of 2 gives H = 2 and unit coherence."""
    rng = np.random.default_rng(7)
    x = rng.standard_normal(8192)
    y = np.convolve(x, [1.0, 0.5], mode="same") + 0.2 * rng.standard_normal(8192)
    f, h1, coh = seatdyn.transmissibility(x, y, fs=200.0, nperseg=512)
    _, pxy = scipy.signal.csd(x, y, fs=200.0, nperseg=512)
    _, pxx = scipy.signal.welch(x, fs=200.0, nperseg=512)
    _, pyy = scipy.signal.welch(y, fs=200.0, nperseg=512)
    _, cr = scipy.signal.coherence(x, y, fs=200.0, nperseg=512)
    assert np.allclose(h1, pxy / pxx, rtol=1e-11)
    assert np.allclose(coh, cr, rtol=1e-11)
    _, h2, _ = seatdyn.transmissibility(x, y, fs=200.0, nperseg=512, estimator="h2")
    assert np.allclose(h2, pyy / np.conj(pxy), rtol=1e-11)
    _, g, c = seatdyn.transmissibility(x, 2.0 * x, fs=200.0, nperseg=512)
    assert np.allclose(g, 2.0, rtol=1e-12) and np.allclose(c, 1.0, rtol=1e-12)


@pytest.mark.parametrize(
    "model,inputs,outputs,frf_args",
    [
        ("suspension-seat-linear.toml", ["base.x"], ["mass.x"], dict(input="base", output="mass")),
        ("suspension-seat-linear.toml", ["base.a"], ["mass.a"], dict(input="base", output="mass.a")),
        ("suspension-seat-linear.toml", ["base.v"], ["mass.x"], dict(input="base", output="mass")),
        ("bus-seat.toml", ["floor.x"], ["driver.x"], dict(input="floor", output="driver")),
        ("bus-seat.toml", ["floor.a"], ["driver.a"], dict(input="floor", output="driver.a")),
        ("bus-seat.toml", ["driver.f"], ["driver.x"], dict(input="driver", output="driving", kind="dynamic-stiffness")),
    ],
)
def test_linearize_freqresp_equals_exact_frf(model, inputs, outputs, frf_args):
    """Reference: scipy.signal.freqresp of linearize()'s (A, B, C, D) against the exact
    frequency response seatdyn computes by solving (i w I - A) Y = b at each frequency,
    within 1e-10 of the peak modulus. A velocity input is divided by i w, a force input's
    dynamic stiffness is the inverse of the receptance.

    scipy evaluates a StateSpace through its transfer function (ss2tf), whose numerator
    poly(A - B C) - poly(A) cancels where the transmissibility is near 1: on the bus
    seat with a displacement input that conversion alone is 1.1e-10 off at 0.1 Hz
    (its BadCoefficients warning), while C (i w I - A)^-1 B + D by numpy agrees with
    seatdyn to 1e-11. Both are checked, within 1e-10 of the response's peak."""
    m = seatdyn.Model.load(MODELS / model)
    A, B, C, D = m.linearize(inputs, outputs)
    f = np.logspace(-1, np.log10(40.0), 200)
    w = 2 * np.pi * f
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", scipy.signal.BadCoefficients)
        _, h = scipy.signal.freqresp(scipy.signal.StateSpace(A, B, C, D), w)
    direct = np.array([(C @ np.linalg.solve(1j * wi * np.eye(len(A)) - A, B) + D)[0, 0] for wi in w])
    exact = m.frf(frequencies=f, **frf_args)
    if inputs[0].endswith(".v"):
        h = h * (1j * w)
        direct = direct * (1j * w)
    if frf_args.get("kind") == "dynamic-stiffness":
        exact = 1.0 / exact
    peak = np.max(np.abs(exact))
    assert np.max(np.abs(direct - exact)) < 1e-10 * peak
    assert np.max(np.abs(h - exact)) < 1e-10 * peak


def test_linearize_names_states_and_refuses_improper_outputs():
    m = seatdyn.Model.load(MODELS / "suspension-seat-linear.toml")
    ss = m.linearize(["base.a"], ["mass.a", "k_s.f"])
    assert ss.states[-2:] == ["base.x", "base.v"]
    assert ss.inputs == ["base.a"] and ss.outputs == ["mass.a", "k_s.f"]
    # A damper to the base makes an acceleration under a displacement input improper.
    still = seatdyn.Model.from_str(RECORD_MODEL.replace('signal = "record"\ncolumn = "a"', 'signal = "constant"\nvalue = 0.0'))
    with pytest.raises(seatdyn.InputError, match="derivative"):
        still.linearize(["base.x"], ["seat.a"])
    A, B, C, D = still.linearize(["base.a"], ["seat.a"])
    # Reference: at high frequency the seat follows the damper: |T| -> c / (m w).
    w = 2 * np.pi * 200.0
    h = (C @ np.linalg.solve(1j * w * np.eye(len(A)) - A, B) + D)[0, 0]
    assert abs(abs(h) - 800.0 / (70.0 * w)) < 0.01 * abs(h)
    with pytest.raises(ValueError):
        m.linearize(["nowhere.x"], ["mass.x"])


def test_bad_model_file_raises_model_error_with_location(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[model]\nname = "x"\n[nodes.base]\nkind = "base"\n[nodes.seat]\nmass = -70.0\n')
    with pytest.raises(seatdyn.ModelError) as e:
        seatdyn.Model.load(bad)
    assert e.value.file == str(bad)
    assert e.value.line == 6
    assert e.value.field == "nodes.seat.mass"
    assert isinstance(e.value, ValueError) and isinstance(e.value, seatdyn.SeatdynError)
    # The same message as the command line's.
    cli = subprocess.run([str(seatdyn_binary()), "check", str(bad)], capture_output=True, text=True)
    assert cli.returncode == 2
    assert cli.stderr.strip() == f"error: {e.value}"
    with pytest.raises(seatdyn.ModelError) as e:
        seatdyn.Model.load(MODELS / "suspension-seat.toml").set("cushion.k3", 1.0, unit="kg")
    assert e.value.argument == "set" and e.value.field == "cushion.k3"
    assert "--" not in str(e.value)


@pytest.mark.parametrize(
    "call",
    [
        lambda: seatdyn.welch(np.ones(100), nperseg=1),
        lambda: seatdyn.welch(np.array([1.0, np.nan] * 50)),
        lambda: seatdyn.welch(np.ones((4, 50))),
        lambda: seatdyn.welch(np.ones(100), fs=float("nan")),
        lambda: seatdyn.welch(np.ones(10), nperseg=64),
        lambda: seatdyn.welch(np.ones(100), window="nope"),
        lambda: seatdyn.csd(np.ones(100), np.ones(99)),
        lambda: seatdyn.coherence(np.ones(100), np.ones((2, 50))),
        lambda: seatdyn.transmissibility(np.ones(100), np.ones(100), fs=0.0),
        lambda: seatdyn.comfort(np.array([np.inf] * 100), 100.0),
        lambda: seatdyn.comfort(np.ones(100), 100.0, k=-1.0),
        lambda: seatdyn.weighting("Wz", [1.0]),
        lambda: seatdyn.weighting("Wk", [float("nan")]),
        lambda: seatdyn.Model.load(MODELS / "suspension-seat.toml").simulate(duration=-1.0),
        lambda: seatdyn.Model.load(MODELS / "suspension-seat.toml").simulate(method="euler"),
        lambda: seatdyn.Model.load(MODELS / "suspension-seat.toml").frf("base", "x2", frequencies=[float("nan")]),
        lambda: seatdyn.Model.load(MODELS / "suspension-seat.toml").frf("base", "x2", kind="nope"),
    ],
)
def test_bad_arguments_raise_value_errors(call):
    with pytest.raises(ValueError) as e:
        call()
    assert isinstance(e.value, seatdyn.SeatdynError)


def test_hostile_values_raise_and_never_crash():
    """Values that once panicked inside the library (a random excitation shorter than
    one sample) end as a SeatdynError, not an abort of the interpreter."""
    m = seatdyn.Model.load(MODELS / "suspension-seat.toml")
    m.set("floor.duration", 0.001)
    with pytest.raises(seatdyn.SeatdynError):
        m.simulate()


RECORD_MODEL = """
[model]
name = "sdof on a recorded floor"
[nodes.base]
kind = "base"
[nodes.seat]
mass = 70.0
[elements.cushion]
type = "spring"
a = "seat"
b = "base"
k = 60000.0
[elements.cushion_damper]
type = "damper"
a = "seat"
b = "base"
c = 800.0
[excitations.floor]
node = "base"
quantity = "acceleration"
signal = "record"
column = "a"
[output]
fs = 256.0
"""


def test_record_inputs_as_arrays_equal_the_cli_record(tmp_path):
    """Reference: `seatdyn simulate --input floor=FILE` with the same samples as a CSV;
    an array at fs and a (t, y) pair give the same run, bit for bit."""
    rng = np.random.default_rng(3)
    fs = 256.0
    y = rng.standard_normal(1024)
    t = np.arange(1024) / fs
    model_file = tmp_path / "sdof.toml"
    model_file.write_text(RECORD_MODEL)
    record = tmp_path / "floor.csv"
    record.write_text("t,a\n" + "".join(f"{float(ti)!r},{float(yi)!r}\n" for ti, yi in zip(t, y)))
    out = tmp_path / "cli"
    subprocess.run(
        [str(seatdyn_binary()), "simulate", str(model_file), "--input", f"floor={record}", "--out", str(out)],
        check=True,
        capture_output=True,
    )
    table = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1)
    m = seatdyn.Model.from_str(RECORD_MODEL, name="sdof")
    run_a = m.simulate(inputs={"floor": y}, fs=fs)
    run_b = m.simulate(inputs={"floor": (t, y)}, fs=fs)
    for i, name in enumerate(run_a.channels):
        assert np.array_equal(run_a[name], table[:, i + 1]), name
        assert np.array_equal(run_a[name], run_b[name]), name
    with pytest.raises(seatdyn.ModelError):
        m.simulate(inputs={"floor": np.array([0.0, np.nan, 1.0, 2.0, 3.0])}, fs=fs)
    with pytest.raises(seatdyn.ModelError):
        m.simulate(inputs={"nothing": y}, fs=fs)
    with pytest.raises(ValueError):
        m.simulate(inputs={"floor": np.ones((3, 4))}, fs=fs)


def test_two_threads_simulate_concurrently_as_serial():
    """Reference: the serial runs; the GIL is released during each run."""
    m = seatdyn.Model.load(MODELS / "suspension-seat.toml")
    serial = [m.simulate(duration=20.0)["x2.a"] for _ in range(2)]
    results = [None, None]

    def work(i):
        results[i] = m.simulate(duration=20.0)["x2.a"]

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    for r, s in zip(results, serial):
        assert np.array_equal(r, s)


def test_model_parameters_set_and_pickle():
    m = seatdyn.Model.load(MODELS / "suspension-seat.toml")
    p = m.parameters()
    assert "cushion.k3" in p
    si = m.set("cushion.k1", 120.0)
    assert m.parameters()["cushion.k1"] == si
    clone = pickle.loads(pickle.dumps(m))
    assert clone.parameters() == m.parameters()
    a = clone.simulate(duration=2.0)["x2.a"]
    b = m.simulate(duration=2.0)["x2.a"]
    assert np.array_equal(a, b)


def test_equilibrium_closed_form():
    """Reference: the static balance of study 1's cushion, k1 d + k3 d^3 + k5 d^5
    = (m_c2 + m0) g, d = 0.0315 m (the CLI test checks the same root by bisection)."""
    eq = seatdyn.Model.load(MODELS / "suspension-seat.toml").equilibrium()
    assert abs(eq["extensions"]["cushion"] + 0.0315) < 1e-4
    assert eq["iterations"] >= 1 and eq["residual"] < 1e-6


def test_weighting_and_comfort_closed_forms():
    """References: ISO 2631-1 Table 3 (Wk = 1.0 at 6.3 Hz within 1 dB... tabulated 1.054
    at 6.3 Hz: |Wk| within 2 %); the r.m.s. of a weighted sine of amplitude A at a
    frequency where |W| = g is A g / sqrt(2)."""
    h = seatdyn.weighting("Wk", [6.3])
    assert abs(abs(h[0]) - 1.054) < 0.02 * 1.054
    fs, f0, a0 = 512.0, 6.3, 1.5
    t = np.arange(int(120 * fs)) / fs
    fig = seatdyn.comfort(a0 * np.sin(2 * np.pi * f0 * t), fs, weighting="Wk", k=1.4)
    g = abs(seatdyn.weighting("Wk", [f0])[0])
    assert abs(fig["aw"] - a0 * g / np.sqrt(2)) < 2e-3 * fig["aw"]
    assert abs(fig["k_aw"] - 1.4 * fig["aw"]) < 1e-12


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    run = seatdyn.Model.load(MODELS / "suspension-seat.toml").simulate(duration=1.0)
    df = run.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == run.channels
    assert np.array_equal(df.index.values, run.t)


def test_step_budget_and_diverging_runs_fail_cleanly():
    """A negative damper makes the seat diverge: the run stops with RunError (its step
    budget, or a non-finite channel named with its time), never returns NaN or hangs."""
    m = seatdyn.Model.load(MODELS / "suspension-seat.toml")
    m.set("suspension_damper.c", -5000.0)
    with pytest.raises(seatdyn.RunError):
        m.simulate(duration=1.0, max_steps=20000)
    with pytest.raises(ValueError):
        seatdyn.Model.load(MODELS / "suspension-seat.toml").simulate(max_steps=0)


def test_results_are_typed_and_read_as_dicts_and_attributes():
    """Reference: the library's summary.json of the same run (the command line's), and
    the dict access every caller used before."""
    m = seatdyn.Model.load(MODELS / "suspension-seat-linear.toml")
    run = m.simulate(duration=4.0)
    s = run.summary
    assert isinstance(s, seatdyn.RunSummary) and isinstance(s, dict)
    assert s.fs_hz == s["fs_hz"] and s.solver.method == s["solver"]["method"]
    mass = s.comfort["mass.a"]
    assert isinstance(mass, seatdyn.ComfortFigures) and mass.units.vdv == "m/s^1.75"
    assert mass.seat_percent > 0.0
    assert s.channels["mass.x"].unit == "m"
    plain = s.to_dict()
    assert type(plain) is dict and type(plain["comfort"]["mass.a"]) is dict
    assert json.loads(json.dumps(plain)) == plain
    with pytest.raises(AttributeError, match="no field `nope`"):
        s.nope
    a = run["mass.a"]
    c = seatdyn.comfort(a, fs=run.summary.fs_hz)
    assert isinstance(c, seatdyn.ComfortFigures) and c.aw == c["aw"] and c.k == 1.0
