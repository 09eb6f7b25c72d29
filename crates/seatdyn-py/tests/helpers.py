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
