"""Co-simulation with an FMU from another producer: pythonfmu (PyPI) builds, in the test,
the dual mass oscillator's second half as an FMU, which seatdyn's importer couples
with the first half as a seatdyn model (`seatdyn.cosim`, as `seatdyn cosim`).

Reference: the same oscillator in one seatdyn model (examples/cosim/dual-mass/
mono.toml) run by `Model.simulate`. The pythonfmu FMU cannot interpolate inputs, so
its input is held over each step and the co-simulation converges at first order in
the communication step: halving the step halves the error, and at 1 ms the first
mass's velocity is within 5e-4 m/s (of a 0.86 m/s peak) of the monolithic run."""

import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import seatdyn
from helpers import REPO

pythonfmu = pytest.importorskip("pythonfmu")

EXAMPLE = REPO / "examples" / "cosim" / "dual-mass"

SLAVE = '''
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class SecondMass(Fmi2Slave):
    """m2 on k3, c3 to the ground and on k2, c2 to the first mass, whose velocity is
    the input (its displacement integrated from it); output: the force k2 and c2 exert
    on the first mass. Classical RK4, 20 substeps per step, the input held."""

    author = "seatdyn tests"
    description = "second half of the dual mass oscillator"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.k2, self.c2, self.k3, self.c3, self.m2 = 10.0, 0.5, 20.0, 0.3, 1.0
        self.v1 = 0.0
        self.force = 0.0
        self.x1 = self.x2 = self.v2 = 0.0
        self.register_variable(Real("v1", causality=Fmi2Causality.input))
        self.register_variable(Real("force", causality=Fmi2Causality.output))

    def _rhs(self, s):
        x1, x2, v2 = s
        f = self.k2 * (x2 - x1) + self.c2 * (v2 - self.v1)
        return (self.v1, v2, (-self.k3 * x2 - self.c3 * v2 - f) / self.m2)

    def do_step(self, current_time, step_size):
        n = 20
        h = step_size / n
        s = (self.x1, self.x2, self.v2)
        for _ in range(n):
            a = self._rhs(s)
            b = self._rhs(tuple(si + 0.5 * h * ai for si, ai in zip(s, a)))
            c = self._rhs(tuple(si + 0.5 * h * bi for si, bi in zip(s, b)))
            d = self._rhs(tuple(si + h * ci for si, ci in zip(s, c)))
            s = tuple(si + h / 6 * (ai + 2 * bi + 2 * ci + di) for si, ai, bi, ci, di in zip(s, a, b, c, d))
        self.x1, self.x2, self.v2 = s
        self.force = self.k2 * (self.x2 - self.x1) + self.c2 * (self.v2 - self.v1)
        return True
'''


@pytest.fixture(scope="module")
def second_mass_fmu(tmp_path_factory):
    d = tmp_path_factory.mktemp("pythonfmu")
    (d / "secondmass.py").write_text(SLAVE)
    subprocess.run(
        [sys.executable, "-m", "pythonfmu", "build", "-f", str(d / "secondmass.py"), "-d", str(d)],
        check=True,
        capture_output=True,
    )
    return d / "SecondMass.fmu"


def cosim_file(tmp_path, fmu, step):
    shutil.copy(EXAMPLE / "half1.toml", tmp_path / "half1.toml")
    f = tmp_path / f"py-{step}.toml"
    f.write_text(
        textwrap.dedent(
            f"""
            [cosim]
            name = "dual-mass, second half by pythonfmu"
            duration = 8.0
            step = {step}
            scheme = "gauss-seidel"
            extrapolation = 0

            [units.half1]
            kind = "model"
            file = "half1.toml"

            [units.mass2]
            kind = "fmu"
            file = "{fmu}"

            [[connections]]
            from = "half1.m1.v"
            to = "mass2.v1"

            [[connections]]
            from = "mass2.force"
            to = "half1.coupling"

            [output]
            channels = ["half1.m1.v", "mass2.force"]
            """
        )
    )
    return f


def test_a_pythonfmu_fmu_couples_with_a_seatdyn_model(tmp_path, second_mass_fmu):
    mono = seatdyn.Model.load(str(EXAMPLE / "mono.toml")).simulate(duration=8.5, fs=100.0)
    k = int(round(8.0 * 100.0))
    assert abs(mono.t[k] - 8.0) < 1e-12
    v1_mono = mono["m1.v"][k]
    errors = []
    for step in (0.002, 0.001):
        r = seatdyn.cosim(cosim_file(tmp_path, second_mass_fmu, step), out=tmp_path / f"out-{step}")
        assert r["units"][1]["kind"] == "fmu"
        # The FMU's force carries no unit; the link passes it unchanged and says so.
        assert r["connections"][1]["conversion"].startswith("not checked")
        t, v1 = r["t"], r["timeseries"]["half1.m1.v"]
        assert t[-1] == 8.0 and len(t) == len(v1) == int(round(8.0 / step)) + 1
        errors.append(abs(v1[-1] - v1_mono))
        # The whole trajectory follows the monolithic one, not only the end.
        sampled = np.interp(mono.t[: k + 1], t, v1)
        assert np.max(np.abs(sampled - mono["m1.v"][: k + 1])) < 20 * step
    ratio = errors[0] / errors[1]
    assert 1.6 < ratio < 2.6, errors
    assert errors[1] < 5e-4, errors
