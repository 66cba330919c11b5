from os import PathLike
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

from distributed import Client

from . import FitReport

def read_journal(path: Union[str, PathLike[str]]) -> Dict[Tuple[str, str, str], str]: ...
def fit_many(
    inputs: Sequence[Any],
    models: Iterable[str],
    client: Client,
    *,
    output: Optional[Union[str, PathLike[str]]] = None,
    errors: str = "raise",
    **fit_options: Any,
) -> List[Union[FitReport, Exception]]:
    """``brdfkit.fit_many`` over a Dask cluster, with an optional resumable JSONL journal."""
