from os import PathLike
from typing import Any, Iterable, List, Sequence, Union

from ._brdfkit import (
    MONO_WAVELENGTH_NM as MONO_WAVELENGTH_NM,
    RGB_WAVELENGTHS_NM as RGB_WAVELENGTHS_NM,
    BrdfkitError as BrdfkitError,
    BrdfkitOSError as BrdfkitOSError,
    DataError as DataError,
    FitError as FitError,
    FitReport as FitReport,
    Material as Material,
    ParamError as ParamError,
    ParseError as ParseError,
    SampleSet as SampleSet,
    __version__ as __version__,
    compare as compare,
    fit as fit,
    load as load,
    synth as synth,
)

Input = Union[str, PathLike[str], SampleSet]

def fit_many(
    inputs: Sequence[Input],
    models: Iterable[str],
    *,
    errors: str = "raise",
    **fit_options: Any,
) -> List[Union[FitReport, Exception]]:
    """One report per (input, model), input-major; ``errors="return"`` keeps failures in place."""
