"""Typed results: what the library's result structs hold, as Python objects.

A result is a dict (so ``r["aw"]``, ``json.dump(r)`` and ``pandas.DataFrame(r)`` work as
before) whose keys also read as attributes (``r.aw``), with ``to_dict()`` giving plain
dicts back. Each class names the Rust struct it is built from (``seatdyn::run::
RunSummary``); its fields, units in their names or docs, are the struct's.
"""

from typing import Any, Dict, List, Optional


#: Names a dict has as methods, which a field may shadow.
_DICT_NAMES = frozenset(n for n in dir(dict) if not n.startswith("_"))


class Result(dict):
    """A result: a dict whose keys read as attributes; nested results are results."""

    #: Field name -> the class of its value, ("map", class) for a dict of them or
    #: ("list", class) for a list of them.
    _fields: Dict[str, Any] = {}

    def __init__(self, data: Dict[str, Any]):
        super().__init__()
        for key, value in data.items():
            kind = self._fields.get(key)
            if isinstance(kind, tuple) and kind[0] == "map" and isinstance(value, dict):
                value = {k: kind[1](v) if isinstance(v, dict) else v for k, v in value.items()}
            elif isinstance(kind, tuple) and kind[0] == "list" and isinstance(value, list):
                value = [kind[1](v) if isinstance(v, dict) else v for v in value]
            elif kind is not None and not isinstance(kind, tuple) and isinstance(value, dict):
                value = kind(value)
            self[key] = value

    def __getattribute__(self, name: str) -> Any:
        # A field named like a dict method (`values`) reads as the field: the result's
        # fields come first; `dict.values(r)` still gives the method's answer.
        if name in _DICT_NAMES and dict.__contains__(self, name):
            return dict.__getitem__(self, name)
        return super().__getattribute__(name)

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
                return {k: plain(x) for k, x in dict.items(v)}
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


# --- Nonlinear dynamics (seatdyn::jobs::dynamics, seatdyn::jobs::continuation) ---


class LyapunovFigures(Result):
    """``lyapunov.json`` (``seatdyn::jobs::dynamics::LyapunovFigures``), plus the running
    averages. The sum of the exponents is ``sum_per_s`` when all were computed (the
    flow's mean divergence), else ``sum_of_{N}_largest_per_s``."""

    model: str
    period_s: float
    exponents_per_s: List[float]
    exponents_per_period: List[float]
    averaged_s: float
    transient_s: float
    states: List[str]
    t_averaged: Any  # FloatArray, s
    history: Any  # FloatArray (rows: times, columns: exponents), 1/s


class SectionFigures(Result):
    """``poincare.json`` (``seatdyn::jobs::dynamics::SectionFigures``), plus the section
    points and the channel's trajectory."""

    model: str
    period_s: float
    regime: str
    period_k: Optional[int]
    largest_exponent_per_s: Optional[float]
    dominant_frequencies_hz: List[float]
    regime_reason: Optional[str]  # only when the regime could not be told
    sections: Any  # FloatArray, one state per row (SI)
    states: List[str]
    x: Any  # FloatArray, m
    v: Any  # FloatArray, m/s
    fs: float  # Hz


class OrbitRegime(Result):
    """The regime at one value of an orbit diagram (``seatdyn::jobs::dynamics::OrbitRegime``)."""

    parameter: float
    forward: bool
    regime: str
    largest_exponent_per_s: Optional[float]
    reason: Optional[str]


class BifurcationFigures(Result):
    """``bifurcation.json`` (``seatdyn::jobs::dynamics::BifurcationFigures``). In Python
    ``parameter`` holds the diagram's points (with ``forward`` and ``value``) and
    ``param`` the model path swept (the JSON's ``parameter``)."""

    _fields = {"regimes": ("list", OrbitRegime)}
    model: str
    param: str
    channel: str
    period_s: float
    regimes: List[OrbitRegime]
    seconds: float
    parameter: Any  # FloatArray
    forward: Any  # BoolArray
    value: Any  # FloatArray, SI


class MultiplierFigures(Result):
    """A Floquet multiplier (``seatdyn::jobs::continuation::MultiplierFigures``)."""

    re: float
    im: float
    modulus: float
    angle_rad: float


class OrbitFigures(Result):
    """``orbit.json`` (``seatdyn::jobs::continuation::OrbitFigures``), plus the orbit as arrays."""

    _fields = {"multipliers": ("list", MultiplierFigures)}
    model: str
    period_k: int
    forcing_period_s: float
    state: Dict[str, float]
    sections: List[Dict[str, float]]
    amplitude: Dict[str, float]
    multipliers: List[MultiplierFigures]
    stable: bool
    residual: float
    newton_iterations: int
    states: List[str]
    state_array: Any
    section_array: Any
    monodromy: Any
    floquet_multipliers: Any


class BifurcationPoint(Result):
    """A bifurcation on a branch (``seatdyn::jobs::continuation::BifurcationPoint``)."""

    _fields = {"multiplier": MultiplierFigures, "multipliers": ("list", MultiplierFigures)}
    kind: str
    parameter: float
    branch: int
    period_k: int
    multiplier: MultiplierFigures
    multipliers: List[MultiplierFigures]
    state: Dict[str, float]


class BranchFigures(Result):
    """A branch of periodic orbits (``seatdyn::jobs::continuation::BranchFigures``)."""

    period_k: int
    points: int
    end: str
    parameter_range: List[float]
    from_bifurcation: Optional[int]


class ContinuationFigures(Result):
    """``bifurcations.json`` (``seatdyn::jobs::continuation::ContinuationFigures``), plus
    ``states`` and ``points`` (the branch points as arrays)."""

    _fields = {"bifurcations": ("list", BifurcationPoint), "branches": ("list", BranchFigures)}
    model: str
    parameter: str
    to: float
    bifurcations: List[BifurcationPoint]
    branches: List[BranchFigures]
    feigenbaum_ratios: List[float]
    shooting_evaluations: int
    seconds: float
    states: List[str]
    points: Dict[str, Any]


# --- Identification (seatdyn_fit) ---


class IdentifiabilityFigures(Result):
    """The local identifiability analysis (``seatdyn_fit::identifiability_report::IdentifiabilityFigures``)."""

    condition_number: Optional[float]
    singular_values: List[float]
    residual_std: float
    degrees_of_freedom: int
    std_errors: List[Optional[float]]
    ci95: List[List[Optional[float]]]
    correlations: List[List[Optional[float]]]
    redundant: List[str]
    undetermined_threshold: float
    gauss_newton_step: List[Optional[float]]
    step_in_std_errors: List[float]
    at_optimum: bool


class PolishFigures(Result):
    """The local polish after the global search (``seatdyn_fit::identify::PolishFigures``)."""

    method: str
    iterations: int
    evaluations: int
    converged: bool
    objective: float


class IdentifyFigures(Result):
    """``result.json`` of an identification (``seatdyn_fit::identify::IdentifyFigures``)."""

    _fields = {"polish": PolishFigures, "identifiability": IdentifiabilityFigures}
    parameters: List[str]
    values: List[float]  # SI
    objective: float
    reason: str
    generations: int
    evaluations: int
    global_objective: float
    polish: Optional[PolishFigures]
    per_record: Dict[str, float]
    identifiability: Optional[IdentifiabilityFigures]


class FittedValue(Result):
    """A parameter change, path and SI value (``seatdyn_fit::validate::FittedValue``)."""

    path: str
    value: float


class RecordValidation(Result):
    """One validation record's deviations (``seatdyn_fit::validate::RecordValidation``)."""

    name: str
    output: str
    time_max_abs_deviation: float
    time_rms_deviation: float
    psd_max_abs_deviation: float
    rms_simulated: float
    rms_measured: float
    rms_relative_difference: float
    peak_simulated: float
    peak_measured: float
    peak_relative_difference: float


class ValidationFigures(Result):
    """``validation.json`` (``seatdyn_fit::validate::ValidationFigures``)."""

    _fields = {"parameters": ("list", FittedValue), "records": ("list", RecordValidation)}
    parameters: List[FittedValue]
    psd_band: List[float]  # Hz
    records: List[RecordValidation]


# --- Cushion records (seatdyn::jobs::cushion) ---


class CushionFit(Result):
    """A fit of the central line (``seatdyn::jobs::cushion::CushionFit``): ``kind`` is
    "polynomial" (``powers``, ``coefficients_si`` in N/m^p, ``rms_residual_n``,
    ``coefficients_in_units``) or "hyperfoam" (``mu_pa``, ``alpha``, ``beta``,
    ``rms_residual_pa``)."""

    kind: str


class DynamicLoopFigures(Result):
    """The loop at the test frequency (``seatdyn::jobs::cushion::DynamicLoopFigures``):
    stiffnesses in N/m, damping in N s/m."""

    tangent_stiffness: float
    frequency_hz: float
    amplitude_m: float
    mean_deflection_m: float
    mean_force_n: float
    secant_stiffness: float
    storage_stiffness: float
    loss_stiffness: float
    loss_factor: float
    energy_per_cycle_j: float
    equivalent_damping: float


class Iso2439Figures(Result):
    """ISO 2439 figures (``seatdyn::jobs::cushion::Iso2439Figures``)."""

    forces_n_25_40_65: Optional[List[float]]
    hysteresis_loss_percent: float


class CushionFigures(Result):
    """``cushion.json`` (``seatdyn::jobs::cushion::CushionFigures``)."""

    _fields = {"fits": ("list", CushionFit), "dynamic": DynamicLoopFigures, "iso2439": Iso2439Figures}
    file: str
    branches: int
    central_line_range_m: List[float]
    static_deflection_m: Optional[float]
    fits: List[CushionFit]
    dynamic: Optional[DynamicLoopFigures]
    iso2439: Optional[Iso2439Figures]
    iso3386_cv40_pa: Optional[float]


# --- Co-simulation (seatdyn::jobs::cosim) ---


class MasterFigures(Result):
    """How the master algorithm ran (``seatdyn::jobs::cosim::MasterFigures``)."""

    scheme: str
    extrapolation: int
    step_s: float
    adaptive: bool
    steps: int
    rejected_steps: int
    min_step_s: float
    max_step_s: float
    order: List[str]


class UnitFigures(Result):
    """A unit of a co-simulation (``seatdyn::jobs::cosim::UnitFigures``)."""

    name: str
    kind: str
    file: str
    inputs: List[str]
    outputs: List[str]


class ConnectionFigures(Result):
    """A connection and its coupling error (``seatdyn::jobs::cosim::ConnectionFigures``)."""

    to: str
    gain: float
    conversion: str
    unit: Optional[str]
    extrapolated_steps: int
    coupling_error_max: float
    coupling_error_rms: float
    coupling_error_max_at_s: float


class CosimChannel(Result):
    """An output channel's statistics (``seatdyn::jobs::cosim::ChannelFigures``)."""

    rms: float
    peak: float
    crest_factor: float
    unit: Optional[str]


class CosimFigures(Result):
    """``summary.json`` of a co-simulation (``seatdyn::jobs::cosim::CosimFigures``),
    plus ``t``, ``timeseries`` and ``coupling_error`` (arrays)."""

    _fields = {
        "master": MasterFigures,
        "units": ("list", UnitFigures),
        "connections": ("list", ConnectionFigures),
        "channels": ("map", CosimChannel),
    }
    name: str
    duration_s: float
    master: MasterFigures
    units: List[UnitFigures]
    connections: List[ConnectionFigures]
    channels: Dict[str, CosimChannel]
    wall_time_s: float
    t: Any
    timeseries: Dict[str, Any]
    coupling_error: Dict[str, Any]


# --- Studies (seatdyn_studies) ---


class CaseFigures(Result):
    """One FE cushion case (``seatdyn_studies::cushion_stiffness::CaseFigures``)."""

    preload_n: float
    magnitude_ms2: float
    static_deflection_m: float
    seconds: float
    assembly_s: float
    solve_s: float
    newton_iterations: int
    factorizations: int
    max_coupling_error_n: float
    frequencies_hz: List[float]
    modulus_n_per_m: List[float]
    phase_deg: List[float]
    coherence: List[float]


class Recovered(Result):
    """A parameter against its true value (``seatdyn_studies::Recovered``); the true
    value is ``r["true"]`` (``true`` is a Python keyword)."""

    path: str
    fitted: float
    relative_error: float


class NonlinearFit(Result):
    """``seatdyn_studies::suspension_calibration::NonlinearFit``."""

    _fields = {"parameters": ("list", Recovered)}
    parameters: List[Recovered]
    objective: float
    objective_at_truth: float


class MagnitudeResonance(Result):
    """``seatdyn_studies::suspension_calibration::MagnitudeResonance``: resonances as
    [Hz, |T|], misfits in decades."""

    magnitude: float
    measured_resonance: List[float]
    nonlinear_resonance: List[float]
    linear_resonance: List[float]
    nonlinear_misfit: float
    linear_misfit: float


class SuspensionSeatStudy(Result):
    """The suspension-seat study's summary (``SuspensionFigures``; empty when the study
    file asks for no calibration)."""

    _fields = {"nonlinear": NonlinearFit, "transmissibility": ("list", MagnitudeResonance)}
    nonlinear: NonlinearFit
    linear: Dict[str, float]
    transmissibility: List[MagnitudeResonance]


class CushionStiffnessStudy(Result):
    """The dynamic-stiffness study's summary (``StiffnessFigures``)."""

    _fields = {"cases": ("list", CaseFigures), "trends": Result, "fit": Result}
    title: str
    elements: int
    nodes: int
    seconds: float
    cases: List[CaseFigures]
    trends: Result
    fit: Optional[Result]


class BusSeatStudy(Result):
    """The bus-seat study's summary (``BusSeatFigures``)."""

    _fields = {"parameters": ("list", Recovered), "validation": ("list", RecordValidation)}
    parameters: List[Recovered]
    largest_relative_error: float
    tolerance: float
    within_tolerance: bool
    identification_seconds: float
    validation: List[RecordValidation]


class PilotStudy(Result):
    """The pilot study's summary (``PilotFigures``)."""

    _fields = {
        "body_transmissibility_peak": Result,
        "orbit_diagram": ("list", Result),
        "regime_map_amplitude": Result,
        "regime_map_frequency": Result,
        "continuation": Result,
    }
    parameter: str
    body_transmissibility_peak: Result
    orbit_diagram: List[Result]
    largest_exponent_per_s: float
    regime_map_amplitude: Result
    regime_map_frequency: Result
    continuation: Result


class BoucWenStudy(Result):
    """The Bouc-Wen benchmark's summary (``BoucWenFigures``): test RMSEs in m."""

    _fields = {"test_rmse": Result, "true_model_test_rmse": Result}
    parameters: List[str]
    fitted: List[float]
    test_rmse: Result
    true_model_test_rmse: Result
    redundant: List[str]
    identification_seconds: float


class FullSeatStudy(Result):
    """The full-seat study's summary (``FullSeatFigures``)."""

    _fields = {"cases": ("list", Result)}
    title: str
    elements: int
    seated_mass_kg: float
    seconds: float
    coupling_limit: float
    largest_relative_coupling_error: float
    cases: List[Result]
