"""Typed results: what the library's result structs hold, as Python objects.

A result is a dict (so ``r["aw"]``, ``json.dump(r)`` and ``pandas.DataFrame(r)`` work as
before) whose keys also read as attributes (``r.aw``), with ``to_dict()`` giving plain
dicts back. Each class names the Rust struct it is built from (``seatdyn::run::
RunSummary``); its fields, units in their names or docs, are the struct's.
"""

from typing import Any, Dict, Optional


class Result(dict):
    """A result: a dict whose keys read as attributes; nested results are results."""

    #: Field name -> the class of its value, or ("map", class) for a dict of them.
    _fields: Dict[str, Any] = {}

    def __init__(self, data: Dict[str, Any]):
        super().__init__()
        for key, value in data.items():
            kind = self._fields.get(key)
            if isinstance(kind, tuple) and isinstance(value, dict):
                value = {k: kind[1](v) if isinstance(v, dict) else v for k, v in value.items()}
            elif kind is not None and isinstance(value, dict):
                value = kind(value)
            self[key] = value

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(f"{type(self).__name__} has no field `{name}` (fields: {', '.join(self)})") from None

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self))

    def to_dict(self) -> Dict[str, Any]:
        """The result as plain dicts and lists (what its JSON file holds)."""

        def plain(v: Any) -> Any:
            if isinstance(v, dict):
                return {k: plain(x) for k, x in v.items()}
            if isinstance(v, list):
                return [plain(x) for x in v]
            return v

        return plain(self)


class ComfortUnits(Result):
    """The units of the comfort figures (``seatdyn::comfort::ComfortUnits``)."""

    aw: str
    peak: str
    vdv: str
    msdv: str
    mtvv: str


class ComfortFigures(Result):
    """ISO 2631-1 figures of one acceleration channel (``seatdyn::comfort::ComfortFigures``):
    a_w, peak and MTVV in m/s^2, VDV in m/s^1.75, MSDV in m/s^1.5, SEAT in %."""

    _fields = {"units": ComfortUnits}
    units: ComfortUnits
    weighting: str
    aw: float
    peak: float
    crest_factor: float
    vdv: float
    msdv: float
    mtvv_linear: float
    mtvv_exponential: float
    mtvv_over_aw: float
    vdv_over_aw_t4: float
    comfort_reaction: str
    seat_percent: Optional[float]  # only with a reference channel
    reference_aw: Optional[float]
    filter_error: Optional[float]  # only with method="filter"


class ChannelSummary(Result):
    """r.m.s., peak (in ``unit``) and crest factor of a run's channel
    (``seatdyn::run::ChannelSummary``)."""

    unit: str
    rms: float
    peak: float
    crest_factor: float


class SolverSummary(Result):
    """How a run's integration went (``seatdyn::run::SolverSummary``)."""

    method: str
    rtol: float
    atol: float
    steps_accepted: int
    steps_rejected: int
    rhs_evals: int
    jacobian_evals: int
    lu_decompositions: int
    events: int
    wall_time_s: float


class EquilibriumSummary(Result):
    """The static solve a run started from (``seatdyn::run::EquilibriumSummary``)."""

    iterations: int
    residual_n: float


class RunSummary(Result):
    """``summary.json`` of a run (``seatdyn::run::RunSummary``)."""

    _fields = {
        "solver": SolverSummary,
        "equilibrium": EquilibriumSummary,
        "channels": ("map", ChannelSummary),
        "comfort": ("map", ComfortFigures),
    }
    model: str
    model_file: str
    duration_s: float
    fs_hz: float
    samples: int
    solver: SolverSummary
    equilibrium: Optional[EquilibriumSummary]  # None after an [initial] state
    channels: Dict[str, ChannelSummary]
    comfort: Dict[str, ComfortFigures]
