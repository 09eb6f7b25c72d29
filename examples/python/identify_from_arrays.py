"""Identification from numpy arrays: a "measured" seat record (here made by the model
itself with 2 % noise; in practice, arrays from your lab's files) fitted without writing
a CSV. The identification file names the record `lab-record`; `tables` supplies it.

    python examples/python/identify_from_arrays.py       # from the repository root
"""

import tempfile
from pathlib import Path

import numpy as np

import seatdyn

models = Path(__file__).parents[2] / "models"
seat = seatdyn.Model.load(models / "suspension-seat.toml")
truth = {k: seat.parameters()[k] for k in ("cushion.k5", "cushion_damper.c")}

# The record: time, floor acceleration (the input) and seat-pan acceleration (measured).
run = seat.simulate(duration=20.0)
rng = np.random.default_rng(1)
seat_a = run["x2.a"] + 0.02 * run["x2.a"].std() * rng.standard_normal(len(run.t))
record = {"t": run.t, "floor_a": run["base.a"], "seat_a": seat_a}

fit = f"""
[identify]
model = "{models / 'suspension-seat.toml'}"
optimizer = "lm"
objective = "rms"
[[parameters]]
path = "cushion.k5"
lo = 1e9
hi = 1e12
log = true
start = {1.3 * truth['cushion.k5']}
[[parameters]]
path = "cushion_damper.c"
lo = 10.0
hi = 5000.0
start = {0.7 * truth['cushion_damper.c']}
[[records]]
file = "lab-record"
excitation = "floor"
input = "floor_a"
output = "x2.a"
measured = "seat_a"
"""
with tempfile.TemporaryDirectory() as tmp:
    (Path(tmp) / "fit.toml").write_text(fit)
    found = seatdyn.identify(Path(tmp) / "fit.toml", out=Path(tmp) / "out", tables={"lab-record": record})
for path, value in zip(found["parameters"], found["values"]):
    print(f"{path:18s} fitted {value:12.5g}   true {truth[path]:12.5g}   ({100 * (value / truth[path] - 1):+.2f} %)")
