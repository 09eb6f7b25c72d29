"""A generated corpus of hostile inputs against the `seatdyn` command line.

usage: python3 tests/hostile/corpus.py [--bin target/debug/seatdyn] [--jobs 2]
                                       [--report out/hostile.json] [--limit N]

Every case runs under a 30 s time limit and a 4 GB address-space limit. Outcomes:

- "refused": exit 2 with a message naming the file, option or field at fault;
- "failed":  exit 1 with a message (a run that cannot finish, said so);
- "ok":      exit 0 with finite results (no NaN, infinity or null figure in the JSON
             written, no "NaN"/"inf" on stdout);
- defects:   "panic" (exit 101), "hang" (time limit), "memory" (abort or kill under
             the memory limit), "nonfinite" (exit 0 with a non-finite figure),
             "unlocated" (a refusal that names nothing), "accepted" (a case that
             must be refused, such as a model with nothing free to move, that ran),
             "other" (any other exit).

The corpus: every parameter of several bundled models set to extreme values (1e308,
-1e308, 0, 1e-300, -1, 1e6) through `simulate --set`; hostile values of every numeric
option of simulate, spectrum, transmissibility, comfort, cushion, frf, lyapunov,
poincare, bifurcation, orbit and continue (and damaged orbit guesses); damaged CSV records (empty, NaN, duplicate or quoted column
names, uneven time, huge values, all zeros); and damaged model files (lines dropped,
values replaced); hostile FMU exports; and co-simulation files (`seatdyn cosim`):
extreme master settings, names with commas and quotes, damaged copies, and FMUs that
are not FMUs, damaged, or lack the variables asked for; structural nonsense that must
be refused (empty and duplicate names, no free node, amplitude 0, absurd work sizes in
every dynamics command, a MAT record without its rate). Exits 1 when any defect occurs;
prints the counts per class.
"""

import argparse
import json
import math
import os
import random
import re
import resource
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
MODELS = REPO / "models"
TIME_LIMIT = 30.0
MEMORY_LIMIT = 4 * 1024**3
EXTREMES = ["1e308", "-1e308", "0", "1e-300", "-1", "1e6"]
OPTION_VALUES = ["0", "-1", "1e308", "nan", "inf", "1e-300", "99999999"]
DEFECTS = ("panic", "hang", "memory", "nonfinite", "unlocated", "accepted", "other")


def limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def parameters(binary, model):
    out = subprocess.run([binary, "check", str(model)], capture_output=True, text=True, check=True).stdout
    return [m.group(1) for m in re.finditer(r"^\s{2}(\S+\.\S+)\s+\S+$", out, re.M)]


def write_records(folder):
    """Damaged and awkward CSV records, each a (name, text) pair."""
    t = [k / 256 for k in range(1024)]
    rng = random.Random(3)
    x = [math.sin(2 * math.pi * 5 * v) + 0.1 * rng.gauss(0, 1) for v in t]
    y = [0.8 * a + 0.05 * rng.gauss(0, 1) for a in x]

    def table(header, rows):
        return header + "\n" + "\n".join(",".join(repr(c) if isinstance(c, float) else str(c) for c in r) for r in rows) + "\n"

    good = list(zip(t, x, y))
    records = {
        "good.csv": table("t,a,b", good),
        "empty.csv": "",
        "header_only.csv": "t,a,b\n",
        "three_rows.csv": table("t,a,b", good[:3]),
        "nan_cell.csv": table("t,a,b", good[:500] + [(good[500][0], "nan", 0.0)] + good[501:]),
        "inf_cell.csv": table("t,a,b", good[:10] + [(good[10][0], "inf", 0.0)] + good[11:]),
        "text_cell.csv": table("t,a,b", good[:10] + [(good[10][0], "abc", 0.0)] + good[11:]),
        "duplicate_columns.csv": table("t,a,a", good),
        "quoted_names.csv": table('t,"a,1","b""q"', good),
        "uneven_time.csv": table("t,a,b", good[:100] + [(good[100][0] + 0.5, 0.0, 0.0)] + good[101:]),
        "decreasing_time.csv": table("t,a,b", list(reversed(good))),
        "huge.csv": table("t,a,b", [(r[0], 1e308 * (1 if k % 2 else -1), 1e308) for k, r in enumerate(good)]),
        "zeros.csv": table("t,a,b", [(r[0], 0.0, 0.0) for r in good]),
        "short_row.csv": "t,a,b\n0,1\n",
        "binary.csv": "\x00\x01\x02\xff" * 64,
    }
    records.update(uff_records(t, x, y))
    for name, text in records.items():
        (folder / name).write_text(text, encoding="latin-1")
    return sorted(records) + mat_records(folder, t, x, y)


def mat_records(folder, t, x, y):
    """A good MAT-file record (vectors t, a and b), level 5 (scipy) and version 7.3
    (hdf5storage), and damaged copies of each: cut, bytes overwritten, a NaN."""
    import numpy as np
    import scipy.io
    import hdf5storage

    good = {"t": np.array(t), "a": np.array(x), "b": np.array(y)}
    nan = dict(good, a=np.where(np.arange(len(x)) == 7, np.nan, x))
    written = {}
    for tag, save in [
        ("v5", lambda p, d: scipy.io.savemat(p, d, do_compression=True)),
        ("v73", lambda p, d: hdf5storage.savemat(p, d, format="7.3", matlab_compatible=True)),
    ]:
        for name, data in [("good", good), ("nan", nan)]:
            p = folder / f"{name}_{tag}.mat"
            save(str(p), data)
            written[p.name] = p.read_bytes()
        b = written[f"good_{tag}.mat"]
        rng = random.Random(len(b))
        for name, damaged in [
            ("cut", b[: len(b) // 2]),
            ("header", b[:600]),
            ("flipped", bytes(v ^ 0xFF if 600 <= k < 1400 else v for k, v in enumerate(b))),
            ("scrambled", bytes(rng.randrange(256) if k > 512 and rng.random() < 0.01 else v for k, v in enumerate(b))),
        ]:
            (folder / f"{name}_{tag}.mat").write_bytes(damaged)
            written[f"{name}_{tag}.mat"] = damaged
    return sorted(written)


def uff58(name, values, dt, points=None, ordinate=4):
    """One UFF dataset 58 (a time history, real double, even spacing) as text."""
    n = len(values) if points is None else points
    head = [f"{-1:6d}", f"{58:6d}", name, "NONE", "NONE", "NONE", "NONE",
            f"{1:5d}{0:10d}{0:5d}{0:10d} {'NONE':>10s}{1:10d}{3:4d} {'NONE':>10s}{0:10d}{0:4d}",
            f"{ordinate:10d}{n:10d}{1:10d}{0.0:13.5e}{dt:13.5e}{0.0:13.5e}"]
    head += [f"{17:10d}{0:5d}{0:5d}{0:5d} {'NONE':20s} {'NONE':20s}"] + [f"{0:10d}{0:5d}{0:5d}{0:5d} {'NONE':20s} {'NONE':20s}"] * 3
    rows = ["".join(f"{v:20.11e}" for v in values[k:k + 4]) for k in range(0, len(values), 4)]
    return "\n".join(head + rows + [f"{-1:6d}"]) + "\n"


def uff_records(t, x, y):
    """A good UFF record (functions a and b) and damaged ones."""
    dt = t[1] - t[0]
    good = uff58("a", x, dt) + uff58("b", y, dt)
    return {
        "good.uff": good,
        "truncated.uff": good[: len(good) // 3],
        "huge_count.uff": uff58("a", x, dt, points=10**12) + uff58("b", y, dt),
        "bad_ordinate.uff": uff58("a", x, dt, ordinate=9) + uff58("b", y, dt),
        "nan_value.uff": uff58("a", x[:10] + [float("nan")] + x[11:], dt) + uff58("b", y, dt),
        "other_sampling.uff": uff58("a", x, dt) + uff58("b", y[:500], dt / 2),
        "no_closing.uff": good.rstrip().rsplit("\n", 1)[0],
        "not_58.uff": "    -1\n    15\n    1 0 0 0\n    -1\n",
        "garbage.uff": "    -1\n    58\n" + "\x00\xff" * 400,
    }


def model_mutations(model_text, n, seed):
    """`n` damaged copies of a model file: a line dropped, a value replaced by a
    string, an array, a huge number or nothing, a table duplicated."""
    rng = random.Random(seed)
    lines = model_text.splitlines()
    out = []
    for _ in range(n):
        mutated = list(lines)
        i = rng.randrange(len(mutated))
        kind = rng.randrange(5)
        if kind == 0:
            del mutated[i]
        elif kind == 1 and "=" in mutated[i]:
            key = mutated[i].split("=")[0]
            mutated[i] = key + "= " + rng.choice(['"x"', "[1, 2]", "1e999", "", "-0", "nan", "{ value = 1 }", '""'])
        elif kind == 2:
            mutated.insert(i, mutated[i])
        elif kind == 3:
            mutated[i] = mutated[i][: rng.randrange(len(mutated[i]) + 1)]
        else:
            mutated.insert(i, rng.choice(["[nodes.]", "[elements.x]\ntype = \"spring\"", "[[excitations]]", "= 1"]))
        out.append("\n".join(mutated) + "\n")
    return out


def cases(binary, work):
    """Every case: (class, name, argv)."""
    out = []
    short = ["--duration", "0.5", "--max-steps", "200000"]
    for model in ["suspension-seat", "bus-seat", "quarter-car", "wan-schimmels-4dof", "duffing"]:
        path = MODELS / f"{model}.toml"
        for p in parameters(binary, path):
            for v in EXTREMES:
                # A 1 MHz output rate is legitimate heavy work, not hostile input: the ISO
                # 2631 weighting of each mass acceleration pads 20 s, a 2e7-point FFT
                # (about 16 s in a debug build). 1e308 covers the extreme (refused).
                if p == "output.fs" and v == "1e6":
                    continue
                out.append(("parameter", f"{model} {p}={v}", ["simulate", str(path), "--set", f"{p}={v}", *short]))
    seat = str(MODELS / "suspension-seat.toml")
    for opt in ["--duration", "--fs", "--rtol", "--atol", "--max-steps"]:
        for v in OPTION_VALUES:
            out.append(("simulate option", f"{opt} {v}", ["simulate", seat, opt, v] + ([] if opt == "--duration" else ["--duration", "2"])))
    out.append(("simulate option", "--method bogus", ["simulate", seat, "--method", "bogus", "--duration", "2"]))
    out.append(("simulate option", "--input missing", ["simulate", seat, "--input", "floor=/nonexistent.csv"]))
    out.append(("simulate option", "--set nan", ["simulate", seat, "--set", "floor.rms=nan"]))
    records = write_records(work)
    for r in records:
        f = str(work / r)
        out += [
            ("record", f"spectrum {r}", ["spectrum", f, "--channel", "a", "--nperseg", "256"]),
            ("record", f"transmissibility {r}", ["transmissibility", f, "--input", "a", "--output", "b", "--nperseg", "256"]),
            ("record", f"comfort {r}", ["comfort", f, "--channel", "a", "--reference", "b"]),
            ("record", f"cushion {r}", ["cushion", f, "--deflection", "a", "--force", "b", "--deflection-unit", "m", "--force-unit", "N"]),
        ]
    good = str(work / "good.csv")
    for opt, extra in [
        ("--nperseg", []),
        ("--noverlap", []),
        ("--nfft", []),
    ]:
        for v in OPTION_VALUES:
            out.append(("record option", f"spectrum {opt} {v}", ["spectrum", good, "--channel", "a", opt, v, *extra]))
            out.append(("record option", f"transmissibility {opt} {v}", ["transmissibility", good, "--input", "a", "--output", "b", opt, v]))
    for v in OPTION_VALUES + ["2"]:
        out.append(("record option", f"transmissibility --min-coherence {v}", ["transmissibility", good, "--input", "a", "--output", "b", "--min-coherence", v]))
        out.append(("record option", f"comfort --k {v}", ["comfort", good, "--channel", "a", "--k", v]))
        out.append(("record option", f"comfort --tau {v}", ["comfort", good, "--channel", "a", "--tau", v]))
    for fit in ["poly:99", "poly:", "poly:a", "hyperfoam:0", "hyperfoam:99", "bogus"]:
        out.append(("record option", f"cushion --fit {fit}", ["cushion", good, "--deflection", "a", "--force", "b", "--deflection-unit", "m", "--force-unit", "N", "--fit", fit]))
    for v in OPTION_VALUES:
        out.append(("record option", f"cushion --thickness {v}", ["cushion", good, "--deflection", "a", "--force", "b", "--deflection-unit", "m", "--force-unit", "N", "--fit", "hyperfoam:1", "--thickness", v, "--area", "0.1"]))
    duffing = str(MODELS / "duffing.toml")
    dyn = ["--transient", "5"]
    for v in OPTION_VALUES:
        out += [
            ("dynamics option", f"lyapunov --exponents {v}", ["lyapunov", duffing, "--exponents", v, "--periods", "5", *dyn]),
            ("dynamics option", f"lyapunov --periods {v}", ["lyapunov", duffing, "--periods", v, *dyn]),
            ("dynamics option", f"lyapunov --period {v}", ["lyapunov", duffing, "--period", v, "--periods", "5", *dyn]),
            ("dynamics option", f"poincare --points {v}", ["poincare", duffing, "--channel", "mass", "--points", v, *dyn]),
            ("dynamics option", f"poincare --phase {v}", ["poincare", duffing, "--channel", "mass", "--phase", v, "--points", "5", *dyn]),
            ("dynamics option", f"bifurcation --steps {v}", ["bifurcation", duffing, "--param", "forcing.amplitude", "--from", "0.2", "--to", "0.3", "--steps", v, "--samples", "4", "--channel", "mass", *dyn]),
            ("dynamics option", f"bifurcation --from {v}", ["bifurcation", duffing, "--param", "forcing.amplitude", "--from", v, "--to", "0.3", "--steps", "2", "--samples", "4", "--channel", "mass", *dyn]),
            ("dynamics option", f"frf --f-min {v}", ["frf", seat, "--input", "base", "--output", "x2", "--f-min", v]),
        ]
    out += orbit_cases(work, duffing)
    out += structure_cases(work, seat, duffing)
    # Result folders: a file in the way, a name with commas and quotes, the root
    # (it contains the working directory), an empty name.
    (work / "a-file").write_text("not a folder")
    for label, folder in [("a file", work / "a-file"), ("commas and quotes", work / "o,1 \"q\" 'x'"),
                          ("the root", Path("/")), ("empty", "")]:
        out.append(("output folder", f"simulate --out {label}", ["simulate", seat, "--duration", "0.5", "--out", str(folder)]))
        out.append(("output folder", f"spectrum --out {label}", ["spectrum", good, "--channel", "a", "--out", str(folder)]))
    # FMU export: hostile options and names (the FMU goes to a folder of the run).
    fmu = ["fmu", seat, "--out", str(work / "seat.fmu")]
    for v in OPTION_VALUES:
        out.append(("fmu option", f"fmu --step {v}", [*fmu, "--input", "floor", "--step", v]))
        out.append(("fmu option", f"fmu --set x2.mass={v}", [*fmu, "--input", "floor", "--set", f"x2.mass={v}"]))
    for name in ["nosuch", "", "floor,\"q\"", "x2"]:
        out.append(("fmu option", f"fmu --input {name!r}", [*fmu, "--input", name]))
    out.append(("fmu option", "fmu --library missing", [*fmu, "--input", "floor", "--library", "/nonexistent.so"]))
    out.append(("fmu option", "fmu --out a file's folder", ["fmu", seat, "--input", "floor", "--out", str(work / "a-file" / "x.fmu")]))
    out += cosim_cases(work)
    text = (MODELS / "suspension-seat.toml").read_text()
    for k, m in enumerate(model_mutations(text, 120, 11)):
        f = work / f"mutated-{k}.toml"
        f.write_text(m)
        out.append(("model file", f"mutation {k}", ["simulate", str(f), *short]))
    return out


ONE_DOF = """[model]
name = "one"
[nodes.base]
kind = "base"
[nodes.seat]
mass = 70.0
[elements.cushion]
type = "spring"
a = "seat"
b = "base"
k = 50000.0
[excitations.floor]
node = "base"
quantity = "acceleration"
signal = "random"
rms = 1.0
f_lo = 0.5
f_hi = 20.0
duration = 2.0
"""


def structure_cases(work, seat, duffing):
    """Structural nonsense, each of which must be refused (exit 2, located): empty,
    blank and duplicate names, nothing free to move, a stepped sine of amplitude 0 (or
    NaN), absurd work in every dynamics command, a MAT record without its rate."""
    out = []
    models = {
        "empty node name": ONE_DOF.replace("[nodes.seat]", '[nodes.""]').replace('a = "seat"', 'a = ""'),
        "blank node name": ONE_DOF.replace("[nodes.seat]", '[nodes."  "]').replace('a = "seat"', 'a = "  "'),
        "empty element name": ONE_DOF.replace("[elements.cushion]", '[elements.""]'),
        "empty excitation name": ONE_DOF.replace("[excitations.floor]", '[excitations.""]'),
        "node and element of one name": ONE_DOF.replace("[elements.cushion]", "[elements.seat]"),
        "element and excitation of one name": ONE_DOF.replace("[excitations.floor]", "[excitations.cushion]"),
        "every node fixed": ONE_DOF.replace("mass = 70.0", 'kind = "fixed"').replace('kind = "base"', 'kind = "fixed"'),
        "no elements, no mass": '[model]\nname = "x"\n[nodes.a]\nkind = "fixed"\n',
        "record rate 0": ONE_DOF.replace(
            'signal = "random"\nrms = 1.0\nf_lo = 0.5\nf_hi = 20.0\nduration = 2.0',
            'signal = "record"\nfile = "r.mat"\nsample_rate = 0',
        ),
    }
    for label, text in models.items():
        f = work / f"structure {label}.toml"
        f.write_text(text)
        for command in (["simulate", str(f)], ["check", str(f)]):
            out.append(("structure", f"{command[0]}: {label}", command, True))
    frf = ["frf", seat, "--input", "base", "--output", "x2", "--method", "sine"]
    for v in ["0", "-0", "nan", "0,0.5"]:
        out.append(("structure", f"frf --amplitudes {v}", [*frf, "--amplitudes", v], True))
    dyn = ["--transient", "5"]
    huge = [
        ["lyapunov", duffing, "--periods", "1000000000", *dyn],
        ["lyapunov", duffing, "--periods", "10", "--transient", "18446744073709551615"],
        ["poincare", duffing, "--channel", "mass", "--points", "1000000000", *dyn],
        ["poincare", duffing, "--channel", "mass", "--points", "10", "--transient", "999999999999"],
        ["bifurcation", duffing, "--param", "forcing.amplitude", "--from", "0.2", "--to", "0.3", "--steps", "100000000", "--channel", "mass", *dyn],
        ["bifurcation", duffing, "--param", "forcing.amplitude", "--from", "0.2", "--to", "0.3", "--steps", "2", "--samples", "1000000000", "--channel", "mass", *dyn],
        ["bifurcation", duffing, "--param", "forcing.amplitude", "--from", "0.2", "--to", "0.3", "--steps", "2", "--start", "forward-backward", "--transient", "999999999999", "--channel", "mass"],
        ["orbit", duffing, "--transient", "999999999999"],
        ["continue", duffing, "--param", "forcing.amplitude", "--from", "0.25", "--to", "0.26", "--transient", "999999999999"],
    ]
    for argv in huge:
        out.append(("structure", f"huge work: {' '.join(a for a in argv if a != duffing)}", argv, True))
    # The Bouc-Wen benchmark's MAT-file has no time vector: refused without a rate.
    bw = work / "structure boucwen.toml"
    bw.write_text((MODELS / "boucwen-benchmark.toml").read_text().replace('column = "u"', 'column = "uval_sinesweep"'))
    mat = REPO / "data" / "boucwen" / "uval_sinesweep.mat"
    out.append(("structure", "MAT record without its rate", ["simulate", str(bw), "--input", f"u={mat}", "--duration", "0.1"], True))
    for v in ["u=0", "u=nan", "u=-1", "u=1e308x", "=750", "u"]:
        out.append(("structure", f"simulate --input-rate {v}", ["simulate", str(bw), "--input", f"u={mat}", "--input-rate", v, "--duration", "0.1"], True))
    return out


def orbit_cases(work, duffing):
    """`seatdyn orbit` and `seatdyn continue`: hostile numbers for every option, and
    guess files that are empty, not JSON, missing a state, NaN, or name states with
    commas and quotes."""
    out = []
    orbit = ["orbit", duffing, "--transient", "5"]
    # At most 20 points a branch: a continuation to an extreme value is legitimate
    # heavy work (as the orbit diagram's cases use 2 steps).
    cont = ["continue", duffing, "--param", "forcing.amplitude", "--transient", "5", "--max-points", "20"]
    for v in OPTION_VALUES:
        out += [
            ("orbit option", f"orbit --period {v}", [*orbit, "--period", v]),
            ("orbit option", f"orbit --forcing-period {v}", [*orbit, "--forcing-period", v]),
            ("orbit option", f"orbit --rtol {v}", [*orbit, "--rtol", v]),
            ("orbit option", f"orbit --atol {v}", [*orbit, "--atol", v]),
            ("orbit option", f"continue --from {v}", [*cont, "--from", v, "--to", "0.26"]),
            ("orbit option", f"continue --to {v}", [*cont, "--from", "0.25", "--to", v]),
            ("orbit option", f"continue --ds {v}", [*cont, "--from", "0.25", "--to", "0.26", "--ds", v]),
            ("orbit option", f"continue --ds-max {v}", [*cont, "--from", "0.25", "--to", "0.26", "--ds-max", v]),
            ("orbit option", f"continue --max-points {v}", [*cont[:-2], "--from", "0.25", "--to", "0.26", "--max-points", v]),
            ("orbit option", f"continue --doublings {v}", [*cont, "--from", "0.25", "--to", "0.26", "--doublings", v]),
            ("orbit option", f"orbit --set forcing.amplitude={v}", [*orbit, "--set", f"forcing.amplitude={v}"]),
        ]
    guesses = {
        "empty": "",
        "not json": "{ not json",
        "no state": '{"state": 3}',
        "missing state": '{"state": {"mass.x": 1.0}}',
        "nan state": '{"state": {"mass.x": NaN, "mass.v": 0}}',
        "huge state": '{"state": {"mass.x": 1e308, "mass.v": -1e308}}',
        "csv header only": "mass.x,mass.v\n",
        "csv quoted names": '"mass.x, \"q\"",mass.v\n1,2\n',
        "csv text": "mass.x,mass.v\nabc,1\n",
        "csv ragged": "mass.x,mass.v\n1\n",
    }
    for label, text in guesses.items():
        f = work / f"guess {label}.{'csv' if label.startswith('csv') else 'json'}"
        f.write_text(text)
        out.append(("orbit guess", f"orbit --guess {label}", [*orbit, "--guess", str(f)]))
        out.append(("orbit guess", f"continue --guess {label}", [*cont, "--from", "0.25", "--to", "0.26", "--guess", str(f)]))
    return out


def cosim_cases(work):
    """Co-simulation files: the dual-mass example with extreme master settings, hostile
    names, damaged copies, and FMU units that are not FMUs or lack what is asked."""
    src = REPO / "examples" / "cosim" / "dual-mass"
    folder = work / "cosim"
    folder.mkdir()
    for f in ("half1.toml", "half2.toml"):
        shutil.copy(src / f, folder / f)
    text = (src / "dual-mass.toml").read_text().replace("duration = 8.0", "duration = 0.5")
    out = []

    def case(name, body):
        f = folder / f"case-{len(out)}.toml"
        f.write_text(body)
        out.append(("cosim file", name, ["cosim", str(f)]))

    for key, old in [("duration", "duration = 0.5"), ("step", "step = 0.002"), ("extrapolation", "extrapolation = 2")]:
        for v in EXTREMES + ["nan", "inf", '"x"']:
            case(f"{key} = {v}", text.replace(old, f"{key} = {v}"))
    for v in EXTREMES + ["nan"]:
        case(f"error_target = {v}", text.replace("extrapolation = 2", f"extrapolation = 2\nerror_target = {v}\nmin_step = 1e-300"))
    for name in ['o,1 "q"', "", "a.b", "half1"]:
        case(f"unit name {name!r}", text.replace("[units.half2]", f"[units.{json.dumps(name)}]"))
        case(f"variable {name!r}", text.replace('to = "half2.m1_motion"', f"to = {json.dumps('half2.' + name)}"))
    case("order with a unit twice", text.replace('extrapolation = 2', 'extrapolation = 2\norder = ["half1", "half1"]'))
    case("no connections", text.split("[[connections]]")[0])
    case("a self loop", text.replace('to = "half2.m1_motion"', 'to = "half1.coupling"').replace('to = "half1.coupling"\n\n[output]', 'to = "half2.m1_motion"\n\n[output]'))
    for k, m in enumerate(model_mutations(text, 40, 23)):
        case(f"mutation {k}", m)
    # FMU units: not a zip, a truncated reference FMU, an entry escaping its folder,
    # a real FMU without the variables asked for.
    ref = REPO / "crates" / "seatdyn-fmi" / "tests" / "fixtures" / "reference-fmus" / "Dahlquist.fmu"
    (folder / "text.fmu").write_text("not a zip")
    (folder / "cut.fmu").write_bytes(ref.read_bytes()[:5000])
    import zipfile
    with zipfile.ZipFile(folder / "slip.fmu", "w") as z:
        z.writestr("../../escape.txt", "x")
        z.writestr("modelDescription.xml", "<fmiModelDescription/>")
    shutil.copy(ref, folder / "dahlquist.fmu")
    for fmu in ["text.fmu", "cut.fmu", "slip.fmu", "dahlquist.fmu", "missing.fmu"]:
        case(f"fmu unit {fmu}", text.replace('kind = "model"\nfile = "half2.toml"', f'kind = "fmu"\nfile = "{fmu}"'))
    case("fmu start value NaN", text.replace('kind = "model"\nfile = "half2.toml"', 'kind = "fmu"\nfile = "dahlquist.fmu"\nstart = ["k=nan"]'))
    return out


def non_finite_json(folder):
    """The first non-finite figure (null, or a number that is not finite) in the JSON
    files of an output folder, as 'file: path', or None."""
    for f in sorted(Path(folder).glob("*.json")):
        try:
            doc = json.loads(f.read_text(), parse_constant=lambda c: float("nan"))
        except ValueError:
            return f"{f.name}: not JSON"
        stack = [("", doc)]
        while stack:
            path, v = stack.pop()
            if isinstance(v, dict):
                stack += [(f"{path}.{k}", x) for k, x in v.items()]
            elif isinstance(v, list):
                stack += [(f"{path}[{i}]", x) for i, x in enumerate(v)]
            elif isinstance(v, float) and not math.isfinite(v):
                return f"{f.name}: {path} = {v}"
            elif v is None and re.search(r"(rms|peak|aw|vdv|msdv|mtvv|crest|stiffness|modulus|exponents_per)", path):
                return f"{f.name}: {path} = null"
    return None


def located(stderr, argv):
    """Whether a refusal names what is at fault: a file it was given, an option or
    a field."""
    # An option by its flag, or by its argument name as the library says it (`periods = 5`).
    options = [a for a in argv if a.startswith("--")]
    words = [Path(a).name for a in argv if "/" in a] + options + [f"{a[2:].replace('-', '_')} =" for a in options]
    return any(w and w in stderr for w in words) or "field" in stderr or "line" in stderr


def run_case(binary, work, case):
    kind, name, argv = case[:3]
    must_refuse = len(case) > 3 and case[3]
    out = Path(tempfile.mkdtemp(dir=work))
    full = [binary, *argv, "--out", str(out)] if argv[0] != "check" and "--out" not in argv else [binary, *argv]
    try:
        r = subprocess.run(full, capture_output=True, text=True, timeout=TIME_LIMIT, preexec_fn=limit_memory, errors="replace")
    except subprocess.TimeoutExpired:
        return kind, name, "hang", ""
    err = r.stderr.strip()
    if r.returncode == 0:
        bad = non_finite_json(out) or (re.search(r"\b(NaN|inf)\b", r.stdout) and "stdout: " + r.stdout[:200])
        outcome = ("nonfinite", bad) if bad else ("ok", "")
    elif r.returncode == 2:
        outcome = ("refused", err[-300:]) if err and located(err, argv) else ("unlocated", err[-300:])
    elif r.returncode == 1:
        outcome = ("failed", err[-300:]) if err else ("other", "exit 1 without a message")
    elif r.returncode == 101:
        outcome = ("panic", err[-500:])
    elif r.returncode in (134, -6, -9, 137) or "memory allocation" in err:
        outcome = ("memory", err[-300:])
    else:
        outcome = ("other", f"exit {r.returncode}: {err[-300:]}")
    shutil.rmtree(out, ignore_errors=True)
    if must_refuse and outcome[0] in ("ok", "failed"):
        outcome = ("accepted", f"exit {r.returncode} where a refusal (exit 2) was due: {err[-300:]}")
    return kind, name, *outcome


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.environ.get("SEATDYN_BIN", str(REPO / "target" / "debug" / "seatdyn")))
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--report")
    ap.add_argument("--limit", type=int)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        all_cases = cases(a.bin, work)[: a.limit]
        with ThreadPoolExecutor(a.jobs) as pool:
            results = list(pool.map(lambda c: run_case(a.bin, work, c), all_cases))
    counts = {}
    for kind, _, outcome, _ in results:
        counts.setdefault(kind, {}).setdefault(outcome, 0)
        counts[kind][outcome] += 1
    print(f"{len(results)} hostile inputs")
    for kind, c in counts.items():
        print(f"  {kind:16s} " + ", ".join(f"{k} {v}" for k, v in sorted(c.items())))
    defects = [r for r in results if r[2] in DEFECTS]
    for kind, name, outcome, detail in defects:
        print(f"DEFECT {outcome}: {kind}: {name}: {detail}")
    if a.report:
        Path(a.report).parent.mkdir(parents=True, exist_ok=True)
        Path(a.report).write_text(json.dumps([dict(zip(("class", "case", "outcome", "detail"), r)) for r in results], indent=1))
    sys.exit(1 if defects else 0)


if __name__ == "__main__":
    main()
