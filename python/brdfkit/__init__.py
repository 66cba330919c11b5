"""brdfkit: fit, compare and evaluate reflection models (BRDFs) on measured data.

Python bindings of the brdfkit Rust crate (PyO3 + maturin, numpy in and out).
Conventions are the crate's: local frame with the normal +z, angles in
radians, wavelengths in nm, R in 1/sr (no cosine factor).

    >>> import brdfkit
    >>> truth = brdfkit.Material("phong", rho_d=0.3, rho_s=0.5, f=50)
    >>> s = brdfkit.synth(truth, samples=5000, seed=1)
    >>> r = brdfkit.fit(s, "phong")
    >>> round(r.to_dict()["params"]["f"], 3)
    50.0

Every function raises brdfkit's errors with the CLI's messages:
``ParamError``, ``ParseError``, ``DataError`` and ``FitError`` are
``ValueError`` subclasses (through ``BrdfkitError``); ``BrdfkitOSError`` is an
``OSError`` subclass (a file that cannot be read). Fits and batched
evaluation release the GIL.
"""

from __future__ import annotations

import copyreg
import os
from typing import Any, Iterable, List, Optional, Sequence, Union

from . import _brdfkit
from ._brdfkit import (
    MONO_WAVELENGTH_NM,
    RGB_WAVELENGTHS_NM,
    BrdfkitError,
    BrdfkitOSError,
    DataError,
    FitError,
    FitReport,
    Material,
    ParamError,
    ParseError,
    SampleSet,
    __version__,
    compare,
    fit,
    load,
    synth,
)

__all__ = [
    "MONO_WAVELENGTH_NM",
    "RGB_WAVELENGTHS_NM",
    "BrdfkitError",
    "BrdfkitOSError",
    "DataError",
    "FitError",
    "FitReport",
    "Material",
    "ParamError",
    "ParseError",
    "SampleSet",
    "compare",
    "fit",
    "fit_many",
    "load",
    "synth",
]

_ERRORS = {
    "ParamError": ParamError,
    "ParseError": ParseError,
    "DataError": DataError,
    "FitError": FitError,
    "BrdfkitOSError": BrdfkitOSError,
}


def _error(kind: str, message: str) -> Exception:
    """The brdfkit exception called ``kind`` with ``message``."""
    return _ERRORS.get(kind, BrdfkitError)(message)


# The compiled classes are immutable; these helpers are attached through
# copyreg (pickling, for Dask and multiprocessing) and module functions.
def _restore_samples(arrays: dict) -> SampleSet:
    values = arrays["rgb"] if "rgb" in arrays else arrays["value"]
    return SampleSet.from_arrays(
        arrays["theta_i"],
        arrays["phi_i"],
        arrays["theta_v"],
        arrays["phi_v"],
        values,
        weight=arrays["weight"],
        lambda_nm=arrays.get("lambda_nm"),
    )


copyreg.pickle(SampleSet, lambda s: (_restore_samples, (s.to_arrays(),)))
copyreg.pickle(FitReport, lambda r: (FitReport.from_json, (r.to_json(),)))
copyreg.pickle(Material, lambda m: (Material.from_json, (m.to_json(),)))

Input = Union[str, "os.PathLike[str]", SampleSet]


def fit_many(
    inputs: Sequence[Input],
    models: Iterable[str],
    *,
    errors: str = "raise",
    **fit_options: Any,
) -> List[Union[FitReport, Exception]]:
    """Fits every input with every model, in parallel (Rust threads, GIL
    released), and returns one ``FitReport`` per (input, model) in
    input-major order: ``out[i * len(models) + j]``.

    ``inputs`` are paths or ``SampleSet``s; ``fit_options`` are ``fit``'s
    keywords (``metric``, ``fix``, ``max_theta_deg``, ``solver``, ``lobes``,
    ``merl_cell``); fixed values apply to the models that have them, as in
    ``brdfkit batch``. A bad input does not stop the others: with
    ``errors="raise"`` (the default) the first failure, in order, is raised
    once all fits are done; with ``errors="return"`` its place holds the
    exception instead.
    """
    if errors not in ("raise", "return"):
        raise ParamError(f"parameter `errors`: `{errors}` is not one of raise|return")
    if isinstance(inputs, (str, bytes, os.PathLike, SampleSet)):
        raise TypeError("inputs: a list of paths or SampleSets, not a single input")
    if isinstance(models, str):
        raise TypeError("models: a list of model names, not a single string")
    out = _brdfkit._fit_many(list(inputs), list(models), **fit_options)
    results: List[Union[FitReport, Exception]] = [
        r if isinstance(r, FitReport) else _error(*r) for r in out
    ]
    if errors == "raise":
        for r in results:
            if isinstance(r, Exception):
                raise r
    return results
