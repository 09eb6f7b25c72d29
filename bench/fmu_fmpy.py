"""The exported study 1 seat driven by FMPy (the importer users would otherwise use) at
1/256 s communication steps for 60 s, against the same model inside `seatdyn simulate`
with the same floor acceleration as a record. Prints `name seconds`.

usage: python3 bench/fmu_fmpy.py SEATDYN_BIN MODEL FMU WORKDIR
"""

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

binary, model, fmu, work = sys.argv[1], sys.argv[2], sys.argv[3], Path(sys.argv[4])
fs, duration = 256.0, 60.0
t = np.arange(int(duration * fs) + 1) / fs
k = np.arange(1, 21)[:, None]
u = (0.32 * np.sin(2 * np.pi * 1.23 * k * t + k)).sum(axis=0)

# seatdyn simulate with the record held between samples as FMPy holds its input
# (integration time from summary.json, best of 5).
record = work / "floor.csv"
np.savetxt(record, np.column_stack([t, u]), delimiter=",", header="t,a", comments="")
text = Path(model).read_text()
head, rest = text.split("[excitations.floor]", 1)
body, tail = rest.split("\n[", 1)
held = 'node = "base"\nquantity = "acceleration"\nsignal = "record"\nfile = "floor.csv"\ncolumn = "a"\ntime_column = "t"\ninterpolation = "hold"\n'
model = str(work / "seat-record.toml")
Path(model).write_text(f"{head}[excitations.floor]\n{held}\n[{tail}")
best_sim = np.inf
for _ in range(5):
    subprocess.run([binary, "simulate", model, "--out", str(work / "sim")], check=True, capture_output=True)
    best_sim = min(best_sim, json.loads((work / "sim" / "summary.json").read_text())["solver"]["wall_time_s"])
print(f"seatdyn_simulate_integration {best_sim:.4f}")

# FMPy's simulate_fmu with the input array (whole call: unzip, load, run).
signal = np.array(list(zip(t, u)), dtype=[("time", np.float64), ("floor", np.float64)])
best = np.inf
for _ in range(3):
    s = time.perf_counter()
    simulate_fmu(fmu, stop_time=duration, step_size=1 / fs, input=signal, output=["x2.a"])
    best = min(best, time.perf_counter() - s)
print(f"fmpy_simulate_fmu {best:.4f}")

# FMPy's low-level loop: setReal, doStep, getReal of one output, per communication step.
md = read_model_description(fmu)
vr = {v.name: v.valueReference for v in md.modelVariables}
unzipped = extract(fmu)
best = np.inf
for run in range(3):
    s2 = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=f"b{run}")
    s2.instantiate()
    s2.setupExperiment(startTime=0.0)
    s2.enterInitializationMode()
    s2.exitInitializationMode()
    h = 1 / fs
    s = time.perf_counter()
    for j in range(len(t) - 1):
        s2.setReal([vr["floor"]], [u[j]])
        s2.doStep(currentCommunicationPoint=t[j], communicationStepSize=h)
        s2.getReal([vr["x2.a"]])
    best = min(best, time.perf_counter() - s)
    s2.terminate()
    s2.freeInstance()
n = len(t) - 1
print(f"fmpy_loop_per_step {best / n:.3e}")
print(f"fmpy_loop_total {best:.4f}")
