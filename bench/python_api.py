"""The Python module's overhead and speed, against the command line and scipy in the same run.

usage: python bench/python_api.py [path/to/seatdyn]   (the seatdyn package installed, with scipy;
       the binary defaults to target/release/seatdyn)

1. Study 1 seat, 60 s: `Model.simulate` wall time (the whole call: equilibrium, input
   generation, integration, summary, conversion to numpy) against the integration time
   the CLI reports in summary.json, best of five each.
2. `seatdyn.welch` against `scipy.signal.welch` on 2^24 samples (nperseg 4096), best of
   three each, with the largest difference relative to the peak.
"""

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy.signal

import seatdyn

REPO = Path(__file__).resolve().parents[1]
MODEL = REPO / "models" / "suspension-seat.toml"


def best(n, f):
    t = float("inf")
    for _ in range(n):
        s = time.perf_counter()
        r = f()
        t = min(t, time.perf_counter() - s)
    return t, r


def simulate_overhead(binary):
    model = seatdyn.Model.load(MODEL)
    py_call, run = best(5, lambda: model.simulate())
    py_integration = min(model.simulate().summary["solver"]["wall_time_s"] for _ in range(5))
    cli = float("inf")
    with tempfile.TemporaryDirectory() as out:
        for _ in range(5):
            subprocess.run([str(binary), "simulate", str(MODEL), "--out", out], check=True, capture_output=True)
            cli = min(cli, json.loads((Path(out) / "summary.json").read_text())["solver"]["wall_time_s"])
    print("== study 1 seat, 60 s, Model.simulate against the CLI's integration time")
    print(f"CLI integration (summary.json wall_time_s) {cli:.4f} s")
    print(f"Python integration (run.summary wall_time_s) {py_integration:.4f} s")
    print(f"Python Model.simulate, whole call {py_call:.4f} s ({len(run.channels)} channels, {len(run.t)} samples)")
    print(f"ratio whole Python call / CLI integration: {py_call / cli:.3f}")
    print(f"ratio Python integration / CLI integration: {py_integration / cli:.3f}")


def welch_speed():
    rng = np.random.default_rng(1)
    x = rng.standard_normal(2**24)
    t_sd, (_, p_sd) = best(3, lambda: seatdyn.welch(x, fs=1000.0, nperseg=4096))
    t_sp, (_, p_sp) = best(3, lambda: scipy.signal.welch(x, fs=1000.0, nperseg=4096))
    err = np.max(np.abs(p_sd - p_sp)) / np.max(p_sp)
    print("== welch, 2^24 samples, nperseg 4096, hann, 50 % overlap")
    print(f"seatdyn.welch {t_sd:.3f} s, scipy.signal.welch {t_sp:.3f} s, ratio scipy/seatdyn {t_sp / t_sd:.2f}x")
    print(f"largest difference {err:.2e} of the peak")


if __name__ == "__main__":
    binary = Path(sys.argv[1]) if len(sys.argv) > 1 else REPO / "target" / "release" / "seatdyn"
    simulate_overhead(binary)
    welch_speed()
