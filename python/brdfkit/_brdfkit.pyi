"""Type stubs of the compiled module ``brdfkit._brdfkit`` (re-exported by ``brdfkit``)."""

from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
PathType = Union[str, PathLike[str]]
FixType = Union[None, str, Mapping[str, Union[float, str, Sequence[float]]]]

__version__: str
MONO_WAVELENGTH_NM: float
RGB_WAVELENGTHS_NM: List[float]

class BrdfkitError(ValueError):
    """Base of brdfkit's value errors."""

class ParamError(BrdfkitError):
    """A parameter, option or setting that is unknown, malformed or out of range."""

class ParseError(BrdfkitError):
    """A file that cannot be parsed (the message names the file and position)."""

class DataError(BrdfkitError):
    """Unusable data: arrays of different lengths, NaN, negative values, angles out of range."""

class FitError(BrdfkitError):
    """A fit that failed."""

class BrdfkitOSError(OSError):
    """A file that cannot be read or written."""

class SampleSet:
    """A table of BRDF measurements: direction pairs with one value per channel and a weight."""

    @staticmethod
    def from_arrays(
        theta_i: ArrayLike,
        phi_i: ArrayLike,
        theta_v: ArrayLike,
        phi_v: ArrayLike,
        values: ArrayLike,
        weight: Optional[ArrayLike] = None,
        lambda_nm: Optional[ArrayLike] = None,
    ) -> "SampleSet":
        """A table from arrays: angles (N,) in radians (θ ∈ [0, π/2]); ``values`` (N,)
        mono, (N, 3) RGB, or (N, L) spectral with ``lambda_nm`` (L,); ``weight`` (N,) ≥ 0.
        Raises ``DataError`` naming the array and index of a length mismatch, NaN,
        negative value or angle out of range."""
    def to_arrays(self) -> Dict[str, np.ndarray]:
        """The columns: ``theta_i, phi_i, theta_v, phi_v, weight`` (N,) and ``value`` (N,),
        ``rgb`` (N, 3), or ``value`` (N, L) with ``lambda_nm`` (L,)."""
    @property
    def layout(self) -> str:
        """``"mono"``, ``"rgb"`` or ``"spectral"``."""
    def sha256(self) -> str:
        """SHA-256 of the columns (the journal key of an in-memory input)."""
    def __len__(self) -> int: ...

class Material:
    """A reflection model with its parameters: ``Material("phong", rho_d=0.3, rho_s=0.5, f=50)``."""

    def __init__(self, model: str, **params: Union[float, str, Sequence[float]]) -> None:
        """Parameters and options as ``brdfkit eval --params`` takes them (an RGB value
        is a sequence of 3 numbers). Raises ``ParamError``."""
    @staticmethod
    def from_json(text: str) -> "Material":
        """A material from ``{"model", "params"}`` JSON or a ``fit --json`` report."""
    def to_json(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]: ...
    @property
    def model(self) -> str: ...
    @property
    def is_rgb(self) -> bool: ...
    def eval(
        self,
        theta_i: ArrayLike,
        phi_i: ArrayLike,
        theta_v: ArrayLike,
        phi_v: ArrayLike,
        lambda_nm: Optional[ArrayLike] = None,
    ) -> np.ndarray:
        """R in 1/sr: (N,) for mono/spectral (at ``lambda_nm``, default 550 nm) or (N, 3)
        for an RGB material without ``lambda_nm``. θ ∈ [0, π] (0 below the horizon);
        scalars broadcast. Raises ``DataError`` naming the array and index."""

class FitReport:
    """What a fit found: ``to_dict()`` is exactly ``brdfkit fit --json``'s object."""

    def to_dict(self) -> Dict[str, Any]: ...
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(text: str) -> "FitReport": ...
    @property
    def material(self) -> Material: ...
    @property
    def model(self) -> str: ...
    @property
    def converged(self) -> bool: ...
    @property
    def metric_rmse(self) -> float: ...

def load(path: PathType, max_theta_deg: Optional[float] = None, merl_cell: str = "lower") -> SampleSet:
    """A table from any format the CLI reads (CSV, MERL .binary, ASTM, EXR, RGL .bsdf).
    Raises ``ParseError`` (file and position) or ``BrdfkitOSError``."""

def fit(
    samples: Union[SampleSet, PathType],
    model: str,
    metric: str = "l2",
    fix: FixType = None,
    max_theta_deg: Optional[float] = None,
    solver: str = "brent",
    lobes: int = 1,
    merl_cell: str = "lower",
) -> FitReport:
    """Fits ``model`` (``lambert``, ``phong``, ``cook-torrance``) as ``brdfkit fit`` does.
    ``fix`` is ``"k=v,…"`` or a dict of fixed values and options. GIL released."""

def compare(
    samples: Union[SampleSet, PathType],
    models: Sequence[str] = ("lambert", "phong", "cook-torrance"),
    metric: str = "l2",
    fix: FixType = None,
    max_theta_deg: Optional[float] = None,
    solvers: Sequence[str] = ("brent", "nelder-mead"),
    lobes: int = 1,
    merl_cell: str = "lower",
) -> List[FitReport]:
    """Every model with every solver, sorted by the metric's RMSE (``compare --json``'s fits)."""

def synth(
    material: Material,
    samples: int = 10000,
    scheme: str = "uniform",
    noise: float = 0.0,
    additive_noise: float = 0.0,
    outliers: float = 0.0,
    seed: int = 1,
) -> SampleSet:
    """Synthetic measurements of ``material``, as ``brdfkit synth`` writes them."""

def _fit_many(inputs: List[Any], models: List[str], **options: Any) -> List[Union[FitReport, Tuple[str, str]]]: ...
def _settings_key(model: str, models: List[str], **options: Any) -> Tuple[str, str]: ...
def _input_sha256(input: Any) -> Optional[str]: ...
def _line_key(line: str) -> Optional[Tuple[str, str, str]]: ...
def _fit_record(input: Any, model: str, models: List[str], **options: Any) -> Tuple[str, Optional[str]]: ...
