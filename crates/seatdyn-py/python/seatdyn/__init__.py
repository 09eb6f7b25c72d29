"""seatdyn: vertical vibration of vehicle seats, cushions and seated people.

A thin Python front end over the seatdyn Rust library: numpy arrays in and out, SI
units (m, m/s, m/s^2, N, s, Hz), scipy.signal's names and conventions where scipy has
an equivalent, and the GIL released during every computation.

>>> import seatdyn
>>> model = seatdyn.Model.load("models/suspension-seat.toml")
>>> run = model.simulate(duration=10.0)
>>> run["seat.a"]            # numpy array, m/s^2 at run.t
>>> f, pxx = seatdyn.welch(run["seat.a"], fs=256.0, nperseg=1024)
"""

from ._seatdyn import (
    Model,
    Run,
    Snapshot,
    StateSpace,
    Stepper,
    bifurcation,
    coherence,
    comfort,
    continuation,
    cosim,
    csd,
    cushion,
    cushion_case,
    fmu,
    identify,
    lyapunov,
    periodic_orbit,
    poincare,
    study,
    transmissibility,
    validate,
    weighting,
    welch,
)
from .results import ComfortFigures, Result, RunSummary
from .errors import InputError, InternalError, ModelError, RunError, SeatdynError, UnknownNameError
from .sweep import grid, latin_hypercube, point_seed, sweep

__all__ = [
    "Model",
    "Run",
    "StateSpace",
    "Stepper",
    "Snapshot",
    "welch",
    "csd",
    "coherence",
    "transmissibility",
    "weighting",
    "comfort",
    "lyapunov",
    "poincare",
    "bifurcation",
    "periodic_orbit",
    "continuation",
    "identify",
    "validate",
    "cushion",
    "cushion_case",
    "study",
    "cosim",
    "fmu",
    "sweep",
    "grid",
    "latin_hypercube",
    "point_seed",
    "SeatdynError",
    "ModelError",
    "InputError",
    "RunError",
    "InternalError",
    "UnknownNameError",
    "Result",
    "RunSummary",
    "ComfortFigures",
]
