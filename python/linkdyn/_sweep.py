"""Parameter sweeps (:func:`sweep`) in the Rust thread pool or on a cluster, and the
source study (:func:`paper`)."""

import math
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from . import _native, _progress
from ._inputs import ScenarioLike, source
from ._progress import Progress
from .errors import ScenarioError

__all__ = ["sweep", "paper"]

#: What a cluster's worker receives: the scenario's text, origin and overrides, the
#: ``--vary`` arguments, the sampling and its seed. Strings and numbers only: it pickles
#: small, and each worker rebuilds the same plan from it (plans are deterministic).
Spec = Tuple[str, str, List[str], List[str], Optional[str], int]


def _run_batch(spec: Spec, indices: Sequence[int]) -> List[str]:
    """Run the sweep's runs ``indices`` on this worker (one thread: the cluster's
    workers are the parallelism) and return their rows (JSON text)."""
    return _native.sweep_rows(spec, indices=list(indices), jobs=1)


def _whole(name: str, value: Any, low: int, high: int = 2**64 - 1, unit: str = "") -> int:
    """``value`` as a whole number in [low, high], or a ScenarioError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ScenarioError(f"{name}: {value!r} is not a whole number")
    if int(value) < low:
        raise ScenarioError(f"{name}: {int(value)}{unit}; expected at least {low}")
    if int(value) > high:
        raise ScenarioError(f"{name}: {int(value)}{unit}; expected at most {high}")
    return int(value)


def _batches(n: int, size: int) -> List[List[int]]:
    return [list(range(k, min(k + size, n))) for k in range(0, n, size)]


def _workers(client: Any) -> int:
    info = getattr(client, "scheduler_info", None)
    if callable(info):
        try:
            return max(1, len(info().get("workers", {})))
        except Exception:  # noqa: BLE001 - any failure: fall back to the local count
            pass
    return os.cpu_count() or 1


def _frame(columns: List[Tuple[str, Any]]) -> "Any":
    import pandas as pd

    data: Dict[str, Any] = {}
    for name, values in columns:
        data[name] = np.asarray(values) if isinstance(values, _native.Float64Buffer) else values
    return pd.DataFrame(data)


def sweep(
    scenario: ScenarioLike = None,
    *,
    vary: Mapping[str, Any],
    set: Optional[Mapping[str, Any]] = None,
    sample: Optional[str] = None,
    seed: int = 1,
    jobs: Optional[int] = None,
    client: Any = None,
    batch_size: Optional[int] = None,
    progress: Progress = False,
) -> "Any":
    """Run a parameter sweep; the table of ``linkdyn sweep``, as a pandas DataFrame.

    Args:
        scenario, set: the scenario every run starts from, as for :func:`run`.
        vary: the varied keys: key path → a list of values (``[1e-4, 2e-4, 5e-4]``) or a
            range string ``"START:STOP:COUNT"`` (linear) or ``"START:STOP:COUNTlog"``.
            Several keys make a full grid, the last varying fastest.
        sample: ``"random:N"`` or ``"lhs:N"`` (Latin hypercube) draws N points of the
            ranges instead of the grid, seeded by ``seed``.
        jobs: threads of the local pool (default: one per core); ignored with a client.
        client: a ``dask.distributed.Client``, or any executor with
            ``concurrent.futures``-style ``submit`` (``ProcessPoolExecutor``, Ray's
            executor): batches of runs go to its workers, which need linkdyn installed.
        batch_size: runs per task sent to ``client`` (default: about four tasks per
            worker).
        progress: ``True`` writes ``done/total runs`` on stderr (local pool only); a
            callable gets ``(done, total)``.

    Returns:
        One row per run, ordered by ``run``: ``run``, each varied key, ``status`` (``ok``
        or ``error``), ``error`` (the run's message), ``scenario_hash``, the summary's
        texts, then every number of ``summary.json`` flattened (``current.max``,
        ``contact.impacts``, ``solver.accepted_steps``, …). A failed run is a row with
        its error, never a lost sweep.

    Raises:
        ScenarioError: an invalid ``vary``, ``sample`` or shared scenario (checked before
            any run, as ``linkdyn sweep`` does).
        KeyboardInterrupt: Ctrl-C stops the local pool's runs within a step.
    """
    if not isinstance(vary, Mapping) or not vary:
        raise ScenarioError(
            "vary: expected a dict of key paths → values, with at least one key"
        )
    seed = _whole("seed", seed, 0)
    if jobs is not None:
        jobs = _whole("jobs", jobs, 1, unit=" threads")
    text, origin, sets = source(scenario, set)
    varies = _native.vary_arguments(dict(vary))
    spec: Spec = (text, origin, sets, varies, sample, seed)
    if client is None:
        report = _progress.callback(progress, "runs")
        try:
            rows = _native.sweep_rows(spec, jobs=jobs, progress=report)
        finally:
            _progress.close(report)
    else:
        n = _native.sweep_size(spec)
        if batch_size is not None:
            batch_size = _whole("batch_size", batch_size, 1)
        size = batch_size or max(1, math.ceil(n / (4 * _workers(client))))
        futures = [client.submit(_run_batch, spec, batch) for batch in _batches(n, size)]
        rows = [row for future in futures for row in future.result()]
    return _frame(_native.sweep_table(rows))


def paper(
    out: "Optional[os.PathLike[str] | str]" = None,
    quick: bool = False,
    *,
    jobs: Optional[int] = None,
    progress: Progress = False,
) -> Dict[str, Any]:
    """Reproduce the source paper's study, as ``linkdyn paper``: every case in
    parallel, one CSV and JSON per case, the figures (PNG and SVG) and ``report.md``.

    Args:
        out: the output folder (default ``out/paper``).
        quick: run every case for a tenth of a revolution only (checks the pipeline).
        jobs: threads (default: one per core).
        progress: ``True`` writes ``done/total cases`` on stderr; a callable gets
            ``(done, total)``.

    Returns:
        ``{"out", "files", "wall_time_s", "threads", "cases"}``, each case a dict with
        ``id``, ``current_min``, ``current_max`` (A) and ``wall_time_s``.
    """
    folder = os.fspath(out) if out is not None else os.path.join("out", "paper")
    if jobs is not None:
        jobs = _whole("jobs", jobs, 1, unit=" threads")
    report = _progress.callback(progress, "cases")
    try:
        files, wall, threads, cases = _native.paper(folder, bool(quick), jobs, report)
    finally:
        _progress.close(report)
    return {
        "out": folder,
        "files": files,
        "wall_time_s": wall,
        "threads": threads,
        "cases": [
            {"id": i, "current_min": lo, "current_max": hi, "wall_time_s": w}
            for i, lo, hi, w in cases
        ],
    }
