"""Batch fitting on a Dask cluster: ``brdfkit.dask.fit_many``.

Needs the ``dask`` extra (``pip install ./python[dask]``). One task per
(input, model) is mapped over a ``dask.distributed`` cluster; the client
gathers the reports in input order and, with ``output=``, appends each
finished fit to the same resumable JSON-lines journal that ``brdfkit batch``
writes (and reads: the two can resume each other's journals).

The same code runs on one machine or a cluster; only the client changes::

    from dask.distributed import Client, LocalCluster
    import brdfkit.dask

    client = Client(LocalCluster(n_workers=2, threads_per_worker=1))
    # or, on a real cluster started with `dask scheduler` / `dask worker`:
    # client = Client("tcp://scheduler-host:8786")
    reports = brdfkit.dask.fit_many(paths, ["phong", "cook-torrance"], client,
                                    metric="cosine", output="fits.jsonl")

On a cluster the workers read the input paths themselves, so paths must be
visible to every worker (a shared file system); ``SampleSet`` inputs are
scattered to the workers once each.
"""

from __future__ import annotations

import json
import os
import uuid
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

from distributed import Client, as_completed

from . import FitReport, ParamError, SampleSet, _brdfkit, _error

__all__ = ["fit_many"]

Key = Tuple[str, str, str]


def _task(input: Any, model: str, models: List[str], options: Dict[str, Any]) -> Tuple[str, Optional[str]]:
    """A worker's fit: the journal line and, for a failure, the error's class name."""
    return _brdfkit._fit_record(input, model, models, **options)


def read_journal(path: Union[str, "os.PathLike[str]"]) -> Dict[Key, str]:
    """The fits recorded in a journal: (sha256, model, settings) → line.
    Failures and lines cut short are not fits; a missing file records none."""
    out: Dict[Key, str] = {}
    try:
        with open(path, "r", encoding="utf-8", errors="replace") as f:
            for line in f:
                key = _brdfkit._line_key(line)
                if key is not None:
                    out[key] = line.rstrip("\n")
    except FileNotFoundError:
        pass
    return out


def _open_journal(path: Union[str, "os.PathLike[str]"]):
    f = open(path, "ab")
    if f.tell() > 0:
        with open(path, "rb") as r:
            r.seek(-1, os.SEEK_END)
            if r.read(1) != b"\n":
                # A line cut short by an interruption: start a new one.
                f.write(b"\n")
                f.flush()
    return f


def fit_many(
    inputs: Sequence[Any],
    models: Iterable[str],
    client: Client,
    *,
    output: Optional[Union[str, "os.PathLike[str]"]] = None,
    errors: str = "raise",
    **fit_options: Any,
) -> List[Union[FitReport, Exception]]:
    """``brdfkit.fit_many`` on a Dask cluster: the same reports in the same
    (input-major) order, one task per (input, model).

    ``output``: a JSON-lines journal, appended to by the client as each fit
    ends (flushed line by line) — the format of ``brdfkit batch -o``. The
    (sha256, model, settings) already recorded there are not fitted again:
    their reports are read back from the journal, so a rerun after an
    interruption (a killed worker, ``client.restart()``, a crash of the
    client) completes the rest and returns the whole list.

    ``errors`` and ``fit_options`` are as for ``brdfkit.fit_many``.
    """
    if errors not in ("raise", "return"):
        raise ParamError(f"parameter `errors`: `{errors}` is not one of raise|return")
    if isinstance(inputs, (str, bytes, os.PathLike, SampleSet)):
        raise TypeError("inputs: a list of paths or SampleSets, not a single input")
    if isinstance(models, str):
        raise TypeError("models: a list of model names, not a single string")
    inputs = list(inputs)
    models = list(models)
    # Validates the settings (a ParamError before any task is sent).
    named = [_brdfkit._settings_key(m, models, **fit_options) for m in models]
    recorded = read_journal(output) if output is not None else {}
    hashes = [_brdfkit._input_sha256(x) for x in inputs] if output is not None else [None] * len(inputs)
    nm = len(models)
    results: List[Any] = [None] * (len(inputs) * nm)
    run = uuid.uuid4().hex[:8]
    pending = {}
    shipped: Dict[int, Any] = {}
    for i, x in enumerate(inputs):
        for j, m in enumerate(models):
            key = (hashes[i], named[j][0], named[j][1])
            if hashes[i] is not None and key in recorded:
                results[i * nm + j] = FitReport.from_json(recorded[key])
                continue
            if isinstance(x, SampleSet) and i not in shipped:
                shipped[i] = client.scatter(x)
            arg = shipped.get(i, x if not isinstance(x, os.PathLike) else os.fspath(x))
            fut = client.submit(
                _task, arg, m, models, fit_options, pure=False, key=f"brdfkit-fit-{run}-{i}-{j}"
            )
            pending[fut] = i * nm + j
    journal = _open_journal(output) if output is not None and pending else None
    try:
        for fut in as_completed(list(pending)):
            line, kind = fut.result()
            if journal is not None:
                journal.write(line.encode("utf-8") + b"\n")
                journal.flush()
            idx = pending[fut]
            if kind is None:
                results[idx] = FitReport.from_json(line)
            else:
                results[idx] = _error(kind, json.loads(line)["error"])
    finally:
        if journal is not None:
            journal.close()
    if errors == "raise":
        for r in results:
            if isinstance(r, Exception):
                raise r
    return results
