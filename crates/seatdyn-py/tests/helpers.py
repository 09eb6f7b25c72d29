"""What the test files share: where the checkout's models and binary are."""

import os
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
MODELS = REPO / "models"


def seatdyn_binary():
    """The `seatdyn` binary of this checkout (built by `cargo test` or `cargo build`)."""
    env = os.environ.get("SEATDYN_BIN")
    if env:
        return Path(env)
    for profile in ("debug", "release"):
        p = REPO / "target" / profile / "seatdyn"
        if p.is_file():
            return p
    subprocess.run(["cargo", "build", "-p", "seatdyn-cli"], cwd=REPO, check=True)
    return REPO / "target" / "debug" / "seatdyn"


def fmu_library():
    """The FMU binary beside the `seatdyn` binary (where `seatdyn fmu` looks for it),
    built with cargo when it is not there."""
    binary = seatdyn_binary()
    lib = binary.parent / "libseatdyn_fmu.so"
    if not lib.is_file():
        profile = ["--release"] if binary.parent.name == "release" else []
        subprocess.run(["cargo", "build", "-p", "seatdyn-fmu", *profile], cwd=REPO, check=True)
    return lib


def json_figures(path):
    """The figures of a JSON file a command wrote, without the `provenance` record the
    result set adds (checked here: what produced the file and the set's files)."""
    import json

    data = json.loads(Path(path).read_text())
    prov = data.pop("provenance")
    assert prov["seatdyn"] and prov["command"] and Path(path).name in prov["files"]
    return data


def small_pilot_study(tmp_path):
    """Study 4's file cut down to seconds (as the CLI's smoke test cuts it)."""
    text = (REPO / "studies" / "pilot-cushion-chaos.toml").read_text()
    for a, b in [
        ("steps = 80 ", "steps = 2 "),
        ("transient = 300 ", "transient = 20 "),
        ("samples = 100", "samples = 8"),
        ("diagnostics = [0.2, 0.52, 0.59]", "diagnostics = [0.59]"),
        ("betas = [0.0, 0.2, 0.4, 0.6, 0.8]", "betas = [0.0, 0.8]"),
        ("amplitudes = [100.0, 500.0, 1000.0, 2000.0, 3000.0]", "amplitudes = [100.0]"),
        ("frequencies = [5.0, 7.5, 10.0, 12.5, 15.0]", "frequencies = [10.0]"),
        ("transient = 200", "transient = 20"),
        ("samples = 32", "samples = 8"),
        ("to = 100000.0", "to = 1000.0"),
        ("to = 40.0", "to = 12.0"),
        ("../models/", f"{MODELS}/"),
    ]:
        assert a in text, a
        text = text.replace(a, b)
    p = tmp_path / "pilot-cushion-chaos.toml"
    p.write_text(text)
    return p
