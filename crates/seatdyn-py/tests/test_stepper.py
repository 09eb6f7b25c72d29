"""seatdyn.Stepper: a model stepped from Python with its inputs set at each
communication step, against scipy.signal.lsim of the same linear system."""

import numpy as np
import pytest
import scipy.signal

import seatdyn
from helpers import REPO


def one_dof(floor="signal = \"input\"", force=""):
    """The README's one-degree-of-freedom seat (60 kg, 20 kN/m, 600 N s/m) with its floor
    excitation replaced and an excitation added."""
    text = (REPO / "examples/identify/one-dof.toml").read_text()
    head, tail = text.split('signal = "random"')
    rest = tail.split("[output]")[1]
    text = f"{head}{floor}\n{force}\n[solver]\nrtol = 1e-10\natol = 1e-12\n[output]{rest}"
    return seatdyn.Model.from_str(text, name="one-dof.toml")


PUSH = '[excitations.push]\nnode = "body"\nquantity = "force"\nsignal = "input"'


def test_force_input_matches_lsim_of_the_same_system():
    """Reference: scipy.signal.lsim of m x'' + c x' + k x = F(t), F linear between the
    communication points (lsim's first-order hold is what a value with its derivative
    gives), from the static equilibrium."""
    m, c, k = 60.0, 600.0, 20000.0
    s = seatdyn.Stepper(one_dof(force=PUSH))
    assert s.inputs == ["floor_motion", "push"]
    assert s.units["push"] == "N" and s.units["floor_motion"] == "m/s^2" and s.units["body.x"] == "m"
    x0 = s["body.x"]
    h = 1.0 / 256.0
    t = np.arange(513) * h
    force = 80.0 * np.sin(2 * np.pi * 3.0 * t) + 20.0
    x = [0.0]
    for n in range(512):
        slope = (force[n + 1] - force[n]) / h
        s.set_input("push", force[n], derivative=slope)
        s.step(h)
        x.append(s["body.x"] - x0)
    assert s.t == pytest.approx(2.0, abs=1e-12)
    sys = scipy.signal.lti([1.0 / m], [1.0, c / m, k / m])
    _, ref, _ = scipy.signal.lsim(sys, force, t, interp=True)
    assert np.max(np.abs(np.array(x) - ref)) < 1e-6 * np.max(np.abs(ref))


def test_snapshot_restores_and_bad_input_is_refused():
    s = seatdyn.Stepper(one_dof(force=PUSH))
    s.set_input("push", 50.0)
    s.step(0.01)
    snap = s.snapshot()
    s.step(0.01)
    first = s.outputs()
    s.restore(snap)
    s.step(0.01)
    assert np.array_equal(s.outputs(), first)
    with pytest.raises(KeyError, match="floor_motion, push"):
        s.set_input("nosuch", 1.0)
    with pytest.raises(seatdyn.InputError, match="push"):
        s.set_input("push", float("nan"))
    with pytest.raises(seatdyn.InputError):
        s.step(0.0)
