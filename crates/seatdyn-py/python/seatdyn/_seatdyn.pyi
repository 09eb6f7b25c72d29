"""Type stubs of the native module (units: SI; frequencies Hz, times s)."""

from os import PathLike
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

from .results import (
    BifurcationFigures,
    BoucWenStudy,
    BusSeatStudy,
    CaseFigures,
    ComfortFigures,
    ContinuationFigures,
    CosimFigures,
    CushionFigures,
    CushionStiffnessStudy,
    FullSeatStudy,
    IdentifyFigures,
    LyapunovFigures,
    OrbitFigures,
    PilotStudy,
    RunSummary,
    SectionFigures,
    SuspensionSeatStudy,
    ValidationFigures,
)

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]

class ModelCheck(TypedDict):
    """What `Model.check()` finds in a model."""

    name: str
    nodes: List[str]
    elements: List[str]
    excitations: List[str]
    states: List[str]
    parameters: Dict[str, float]

class Equilibrium(TypedDict):
    """The static equilibrium: node positions (m, up), element forces (N, tension
    positive) and extensions (m); Newton's iterations and residual (N), None after an
    [initial] state."""

    positions: Dict[str, float]
    forces: Dict[str, float]
    extensions: Dict[str, float]
    iterations: Optional[int]
    residual: Optional[float]

class LinearMode(TypedDict):
    """A linear mode at the static equilibrium (frequencies Hz, shape by mass node)."""

    eigenvalue: complex
    natural_frequency: float
    damped_frequency: float
    damping_ratio: float
    shape: Dict[str, complex]

class Model:
    """A seat, cushion and occupant model (a seatdyn model file, TOML)."""

    @staticmethod
    def load(path: Union[str, PathLike]) -> "Model": ...
    @staticmethod
    def from_str(text: str, name: str = "<string>", dir: Union[str, PathLike] = ".") -> "Model": ...
    @property
    def name(self) -> str: ...
    def set(self, path: str, value: float, unit: Optional[str] = None) -> float:
        """Changes a parameter; returns its SI value."""
    def set_params(self, path: Union[str, PathLike]) -> Dict[str, float]:
        """Applies a parameters file (`"PATH" = VALUE` lines, as an identification's best.toml); returns the SI values applied."""
    def parameters(self) -> Dict[str, float]:
        """Every parameter path and its SI value."""
    def copy(self) -> "Model": ...
    def reseed(self, seed: int) -> int: ...
    def _point(self, point: Sequence[Tuple[str, float]], index: int, seed: int) -> "Model": ...
    def toml(self) -> str: ...
    def check(self) -> ModelCheck: ...
    def equilibrium(self) -> Equilibrium:
        """positions (m), forces (N, tension positive), extensions (m), iterations, residual (N)."""
    def simulate(
        self,
        duration: Optional[float] = None,
        fs: Optional[float] = None,
        inputs: Optional[Dict[str, Union[ArrayLike, Tuple[ArrayLike, ArrayLike]]]] = None,
        method: Optional[str] = None,
        rtol: Optional[float] = None,
        atol: Optional[float] = None,
        max_steps: Optional[int] = None,
    ) -> "Run": ...
    def frf(
        self,
        input: str,
        output: Optional[str] = None,
        kind: str = "transmissibility",
        frequencies: Optional[ArrayLike] = None,
        reference: Optional[str] = None,
    ) -> ComplexArray: ...
    def modes(self) -> List[LinearMode]: ...
    def linearize(self, inputs: Sequence[str], outputs: Sequence[str]) -> "StateSpace": ...

class Run:
    t: FloatArray
    channels: List[str]
    summary: RunSummary
    def __getitem__(self, channel: str) -> FloatArray: ...
    def __contains__(self, channel: str) -> bool: ...
    def __len__(self) -> int: ...
    def to_pandas(self) -> Any: ...

class StateSpace:
    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    states: List[str]
    inputs: List[str]
    outputs: List[str]
    def __len__(self) -> int: ...
    def __getitem__(self, i: int) -> FloatArray: ...
    def __iter__(self) -> Iterator[FloatArray]: ...

class Snapshot:
    """A stepper's state at one time, for `Stepper.restore` (a co-simulation master's
    rollback)."""

class Stepper:
    """A model stepped from Python: set its `signal = "input"` excitations, advance by a
    communication step, read its channels."""

    def __init__(self, model: Model) -> None: ...
    @property
    def inputs(self) -> List[str]: ...
    @property
    def channels(self) -> List[str]: ...
    @property
    def units(self) -> Dict[str, str]: ...
    @property
    def t(self) -> float:
        """The current time, s."""
    def set_input(self, name: str, value: float, derivative: Optional[float] = None) -> None:
        """Raises UnknownNameError (a KeyError) for a name that is not an input."""
    def step(self, h: float) -> None:
        """Advances by `h` s with the inputs as set."""
    def outputs(self) -> FloatArray: ...
    def __getitem__(self, channel: str) -> float: ...
    def snapshot(self) -> Snapshot: ...
    def restore(self, snapshot: Snapshot) -> None: ...

def welch(
    x: ArrayLike,
    fs: float = 1.0,
    window: Union[str, ArrayLike] = "hann",
    nperseg: Optional[int] = None,
    noverlap: Optional[int] = None,
    nfft: Optional[int] = None,
    detrend: Union[str, bool] = "constant",
    return_onesided: bool = True,
    scaling: str = "density",
    axis: int = -1,
    average: str = "mean",
) -> Tuple[FloatArray, FloatArray]: ...
def csd(
    x: ArrayLike,
    y: ArrayLike,
    fs: float = 1.0,
    window: Union[str, ArrayLike] = "hann",
    nperseg: Optional[int] = None,
    noverlap: Optional[int] = None,
    nfft: Optional[int] = None,
    detrend: Union[str, bool] = "constant",
    return_onesided: bool = True,
    scaling: str = "density",
    axis: int = -1,
    average: str = "mean",
) -> Tuple[FloatArray, ComplexArray]: ...
def coherence(
    x: ArrayLike,
    y: ArrayLike,
    fs: float = 1.0,
    window: Union[str, ArrayLike] = "hann",
    nperseg: Optional[int] = None,
    noverlap: Optional[int] = None,
    nfft: Optional[int] = None,
    detrend: Union[str, bool] = "constant",
    axis: int = -1,
) -> Tuple[FloatArray, FloatArray]: ...
def transmissibility(
    x: ArrayLike,
    y: ArrayLike,
    fs: float,
    estimator: str = "h1",
    window: Union[str, ArrayLike] = "hann",
    nperseg: Optional[int] = None,
    noverlap: Optional[int] = None,
    nfft: Optional[int] = None,
    detrend: Union[str, bool] = "constant",
) -> Tuple[FloatArray, ComplexArray, FloatArray]: ...
def weighting(name: str, f: ArrayLike) -> ComplexArray: ...
def comfort(
    a: ArrayLike,
    fs: float,
    weighting: str = "Wk",
    k: float = 1.0,
    method: str = "fft",
    tau: float = 1.0,
    reference: Optional[ArrayLike] = None,
) -> ComfortFigures: ...  # with k and k_aw (m/s^2)

Path = Union[str, PathLike]
Table = Union[Dict[str, ArrayLike], Any]  # a dict of column -> array, or a pandas DataFrame

def lyapunov(
    model: Model,
    exponents: Optional[int] = None,
    periods: int = 1000,
    period: Optional[float] = None,
    transient: Optional[int] = None,  # 300
    method: Optional[str] = None,
    rtol: Optional[float] = None,  # 1e-9
    atol: Optional[float] = None,  # 1e-12
) -> LyapunovFigures: ...
def poincare(
    model: Model,
    channel: str,
    points: int = 200,
    phase: float = 0.0,
    lyapunov: bool = False,
    period: Optional[float] = None,
    transient: Optional[int] = None,  # 300
    method: Optional[str] = None,
    rtol: Optional[float] = None,  # 1e-9
    atol: Optional[float] = None,  # 1e-12
) -> SectionFigures: ...
def bifurcation(
    model: Model,
    param: str,
    values: ArrayLike,
    channel: str,
    start: str = "fresh",
    samples: int = 100,
    lyapunov: bool = False,
    period: Optional[float] = None,
    transient: Optional[int] = None,  # 300
    method: Optional[str] = None,
    rtol: Optional[float] = None,  # 1e-9
    atol: Optional[float] = None,  # 1e-12
) -> BifurcationFigures: ...
def periodic_orbit(
    model: Model,
    period_k: int = 1,
    guess: Optional[ArrayLike] = None,
    forcing_period: Optional[float] = None,
    transient: Optional[int] = None,  # 300
    method: Optional[str] = None,  # dop853
    rtol: Optional[float] = None,  # 1e-10
    atol: Optional[float] = None,  # 1e-13
) -> OrbitFigures: ...
def continuation(
    model: Model,
    param: str,
    interval: Tuple[float, float],
    period_k: int = 1,
    guess: Optional[ArrayLike] = None,
    ds: Optional[float] = None,
    ds_max: Optional[float] = None,
    max_points: int = 1000,
    doublings: int = 0,
    forcing_period: Optional[float] = None,
    transient: Optional[int] = None,  # 300
    method: Optional[str] = None,  # dop853
    rtol: Optional[float] = None,  # 1e-10
    atol: Optional[float] = None,  # 1e-13
) -> ContinuationFigures: ...
def identify(
    file: Path, out: Path = "out/identify", resume: bool = False, png: bool = False, tables: Optional[Dict[str, Table]] = None
) -> IdentifyFigures: ...
def validate(
    file: Path, params: Path, out: Path = "out/validate", png: bool = False, tables: Optional[Dict[str, Table]] = None
) -> ValidationFigures: ...
def cushion(
    file: Path,
    deflection_unit: str,
    force_unit: str,
    deflection: str = "deflection",
    force: str = "force",
    time: Optional[str] = None,
    frequency: Optional[float] = None,
    preload: Optional[float] = None,
    fit: Sequence[str] = (),
    monotonic: bool = False,
    coefficient_units: Optional[str] = None,
    static_deflection: Optional[float] = None,
    thickness: Optional[float] = None,
    area: Optional[float] = None,
    out: Path = "out",
    png: bool = False,
) -> CushionFigures: ...
StudyFigures = Union[SuspensionSeatStudy, CushionStiffnessStudy, BusSeatStudy, PilotStudy, BoucWenStudy, FullSeatStudy]

def study(name: str, out: Path = "out", png: bool = False) -> StudyFigures: ...
def cushion_case(study: str, preload: float, magnitude: float) -> CaseFigures: ...
def cosim(file: Path, out: Path = "out/cosim", png: bool = False) -> CosimFigures: ...
def fmu(
    model: Path,
    out: Path,
    inputs: Sequence[str] = (),
    set: Sequence[str] = (),
    step: float = 1.0 / 256.0,
    library: Optional[Path] = None,
) -> str: ...
def grid(factors: Sequence[Tuple[str, Sequence[float]]]) -> List[List[Tuple[str, float]]]: ...
def latin_hypercube(bounds: Sequence[Tuple[str, float, float]], n: int, seed: int = 0) -> List[List[Tuple[str, float]]]: ...
def point_seed(seed: int, index: int) -> int: ...
def _request_stop() -> None: ...
def _clear_stop() -> None: ...
def _check_task(name: str, options: Optional[Dict[str, Any]] = None) -> None: ...
def _evaluate(
    model: Model,
    points: Sequence[Sequence[Tuple[str, float]]],
    indices: Sequence[int],
    seed: int,
    name: str,
    options: Optional[Dict[str, Any]] = None,
) -> List[Union[Dict[str, Any], BaseException]]: ...
