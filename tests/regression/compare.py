"""Runs a fixed list of seatdyn commands with two builds, the work tree's and a base
commit's, and diffs every number the result sets hold: the CSV files byte for byte,
the JSON files value for value with what is expected to differ left out (wall times,
provenance: command line, paths, clock times). HTML, SVG and PNG are drawings of the
same numbers and are not compared.

usage: python3 tests/regression/compare.py BASE [--studies] [--keep DIR]

BASE is a commit (a tag, a hash, HEAD~3): it is checked out into a temporary work tree
and built there (cargo's dev profile, in target/regression-base: the first run builds
the dependencies again, later runs reuse them). --studies adds the four studies (about 15 minutes
more). Prints one line per command, "same" or the files and fields that differ, and
exits 1 when anything differs.

A change meant to move numbers (a fixed defect) shows here as a difference; say so in
its commit. A changed text (a message in a JSON field, a comment of a TOML file, the
words of a printed table around the same numbers) is listed and marked "(text)", and
does not count as a difference of numbers.
"""

import argparse
import json
import math
import re
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

# Fields whose values differ between two runs of the same build.
VOLATILE = {"provenance", "wall_time_s", "seconds", "wall_s", "elapsed_s", "started", "finished", "identification_seconds", "assembly_s", "solve_s"}

# The fixed command list: (label, arguments); every path is relative to the checkout
# the binary belongs to, so each build reads its own bundled models.
COMMANDS = [
    ("simulate suspension seat", ["simulate", "models/suspension-seat.toml", "--duration", "10"]),
    ("simulate linear seat", ["simulate", "models/suspension-seat-linear.toml", "--duration", "10"]),
    ("simulate bus seat", ["simulate", "models/bus-seat.toml", "--duration", "10"]),
    ("simulate quarter car", ["simulate", "models/quarter-car.toml", "--duration", "5"]),
    ("simulate Wan-Schimmels", ["simulate", "models/wan-schimmels-4dof.toml", "--duration", "5"]),
    ("simulate pilot", ["simulate", "models/pilot-cushion-5dof.toml", "--duration", "5"]),
    ("simulate pilot contact", ["simulate", "models/pilot-cushion-contact.toml", "--duration", "5"]),
    ("simulate full seat", ["simulate", "models/full-seat-suspension.toml", "--duration", "5"]),
    ("simulate mechanism", ["simulate", "models/suspension-mechanism.toml", "--duration", "5"]),
    ("simulate duffing", ["simulate", "models/duffing.toml", "--duration", "20"]),
    ("simulate seat on road", ["simulate", "models/seat-on-road.toml", "--duration", "10"]),
    ("equilibrium seat", ["equilibrium", "models/suspension-seat.toml"]),
    ("modes seat", ["modes", "models/suspension-seat.toml"]),
    ("frf seat", ["frf", "models/suspension-seat.toml", "--input", "base", "--output", "x2"]),
    ("frf seat sine", ["frf", "models/suspension-seat.toml", "--input", "base", "--output", "x2", "--method", "sine", "--amplitudes", "0.5,1.0"]),
    ("frf pilot apparent mass", ["frf", "models/wan-schimmels-4dof.toml", "--input", "seat", "--kind", "apparent-mass"]),
    ("spectrum record", ["spectrum", "examples/identify/rec.csv", "--channel", "body.a", "--nperseg", "256"]),
    ("transmissibility record", ["transmissibility", "examples/identify/rec.csv", "--input", "floor.a", "--output", "body.a", "--nperseg", "256"]),
    ("comfort record", ["comfort", "examples/identify/rec.csv", "--channel", "body.a", "--reference", "floor.a"]),
    ("lyapunov duffing", ["lyapunov", "models/duffing.toml", "--periods", "50", "--transient", "20"]),
    ("poincare duffing", ["poincare", "models/duffing.toml", "--channel", "mass", "--points", "50", "--transient", "20"]),
    ("bifurcation duffing", ["bifurcation", "models/duffing.toml", "--param", "forcing.amplitude", "--from", "0.2", "--to", "0.4", "--steps", "10", "--samples", "20", "--transient", "50", "--channel", "mass"]),
    ("orbit duffing", ["orbit", "models/duffing.toml", "--set", "forcing.amplitude=0.25"]),
    ("continue duffing", ["continue", "models/duffing.toml", "--param", "forcing.amplitude", "--from", "0.25", "--to", "0.3", "--max-points", "30"]),
    ("identify example", ["identify", "examples/identify/identify.toml"]),
    ("cosim example", ["cosim", "examples/cosim/dual-mass/dual-mass.toml"]),
]
STUDIES = [(f"study {s}", ["study", s]) for s in ["suspension-seat", "cushion-dynamic-stiffness", "bus-seat", "pilot-cushion-chaos"]]


def build(checkout, target):
    env = dict(os.environ, CARGO_TARGET_DIR=str(target))
    subprocess.run(["cargo", "build", "-q", "-p", "seatdyn-cli"], cwd=checkout, env=env, check=True)
    return target / "debug" / "seatdyn"


# Folders that appear in what the runs write (a study writes absolute paths into the
# identification files it generates): each build's own are replaced by one name, so
# that only what the runs computed is compared. Set by main().
ROOTS = []


def placed(text):
    """`text` with each run's checkout and output folder named alike."""
    for old, new in ROOTS:
        text = text.replace(old, new)
    return text


def strip(value):
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items() if k not in VOLATILE}
    if isinstance(value, list):
        return [strip(v) for v in value]
    if isinstance(value, str):
        return placed(value)
    return value


def differences(a, b, path=""):
    """The dotted paths where two JSON values differ (NaN equals NaN); a changed text
    (a message, a label) is marked "(text)", apart from the numbers."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}.{k} (only in {'base' if k in a else 'work tree'})")
            else:
                out += differences(a[k], b[k], f"{path}.{k}")
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path} (lengths {len(a)} and {len(b)})"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in differences(x, y, f"{path}[{i}]")]
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return []
    if a == b:
        return []
    text = isinstance(a, str) and isinstance(b, str)
    return [f"{path} (text): {a!r} -> {b!r}" if text else f"{path}: {a!r} -> {b!r}"]


NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
# A duration in a printed report ("wall time 12.3 s", "Identification 99.1 s"): a
# clock reading, not a result.
DURATION = re.compile(r"(?:wall time|Identification|Total|evaluations,|cases?,) [-+]?\d+(?:\.\d+)? s\b")


def text_differences(a, b):
    """A text file (a TOML, a printed table) whose bytes differ: the same numbers in
    the same order once comments (`#` lines) are left out is a text change; else the
    numbers differ."""
    strip_comments = lambda t: [DURATION.sub("<duration>", l) for l in placed(t).splitlines() if not l.lstrip().startswith("#")]
    la, lb = strip_comments(a.decode(errors="replace")), strip_comments(b.decode(errors="replace"))
    if placed(a.decode(errors="replace")) == placed(b.decode(errors="replace")):
        return None
    if la == lb:
        return "comments (text)"
    if NUMBER.findall("\n".join(la)) == NUMBER.findall("\n".join(lb)):
        return "words around the same numbers (text)"
    return "differs"


def compare_sets(base, work):
    out = []
    names = sorted({p.relative_to(base).as_posix() for p in base.rglob("*") if p.is_file()}
                   | {p.relative_to(work).as_posix() for p in work.rglob("*") if p.is_file()})
    for name in names:
        # Drawings, hidden files, and the record of the inputs a checkpoint was written
        # from (digests of generated files that hold their folder's path: provenance).
        if name.endswith((".html", ".svg", ".png", ".inputs.json")) or "/." in f"/{name}":
            continue
        a, b = base / name, work / name
        if not a.exists() or not b.exists():
            out.append(f"{name}: only in {'base' if a.exists() else 'work tree'}")
        elif name.endswith(".json"):
            d = differences(strip(json.loads(a.read_text())), strip(json.loads(b.read_text())))
            out += [f"{name}{x}" for x in d[:5]] + ([f"{name}: {len(d) - 5} more"] if len(d) > 5 else [])
        elif a.read_bytes() != b.read_bytes():
            d = "differs" if name.endswith(".csv") else text_differences(a.read_bytes(), b.read_bytes())
            if d:
                out.append(f"{name}: {d}")
    return out


def run(binary, checkout, args, dest):
    r = subprocess.run([str(binary), *args, "--out", str(dest)] if args[0] not in ("equilibrium", "modes") else [str(binary), *args],
                       cwd=checkout, capture_output=True, text=True)
    if args[0] in ("equilibrium", "modes"):
        dest.mkdir(parents=True, exist_ok=True)
        (dest / "stdout.txt").write_text(r.stdout)
    return r.returncode


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("base")
    ap.add_argument("--studies", action="store_true")
    ap.add_argument("--keep")
    a = ap.parse_args()
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    tmp = Path(a.keep) if a.keep else Path(tempfile.mkdtemp())
    tree = tmp / "base-tree"
    if tree.exists():
        subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=REPO)
    subprocess.run(["git", "worktree", "add", "--detach", str(tree), a.base], cwd=REPO, check=True, capture_output=True)
    # Longest first: the base checkout's folder begins like the base's output folder.
    ROOTS.extend([(str(tree), "<checkout>"), (str(REPO), "<checkout>"),
                  (str(tmp / "base"), "<out>"), (str(tmp / "work"), "<out>")])
    try:
        # The base in a target folder of its own: cargo names a workspace crate's
        # artifacts without its path, so two checkouts in one folder overwrite each other.
        base_bin = tmp / "seatdyn-base"
        shutil.copy2(build(tree, target / "regression-base"), base_bin)
        work_bin = build(REPO, target)
        differing = 0
        for label, args in COMMANDS + (STUDIES if a.studies else []):
            slug = label.replace(" ", "-")
            codes = (run(base_bin, tree, args, tmp / "base" / slug), run(work_bin, REPO, args, tmp / "work" / slug))
            if codes != (0, 0):
                # A command that fails proves nothing: the list must be kept runnable.
                differing += 1
                print(f"{label}: exit {codes[0]} -> {codes[1]}")
                continue
            d = compare_sets(tmp / "base" / slug, tmp / "work" / slug)
            numbers = [x for x in d if "(text)" not in x]
            differing += bool(numbers)
            verdict = "DIFFERS" if numbers else ("same numbers, text changed" if d else "same")
            print(f"{label}: {verdict}" + ("".join(f"\n  {x}" for x in d)), flush=True)
        total = len(COMMANDS) + (len(STUDIES) if a.studies else 0)
        print(f"{total - differing} of {total} commands give the same numbers as {a.base}")
        sys.exit(1 if differing else 0)
    finally:
        subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=REPO, capture_output=True)
        if not a.keep:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
