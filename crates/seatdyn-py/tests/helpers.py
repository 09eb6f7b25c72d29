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


def json_figures(path):
    """The figures of a JSON file a command wrote, without the `provenance` record the
    result set adds (checked here: what produced the file and the set's files)."""
    import json

    data = json.loads(Path(path).read_text())
    prov = data.pop("provenance")
    assert prov["seatdyn"] and prov["command"] and Path(path).name in prov["files"]
    return data
