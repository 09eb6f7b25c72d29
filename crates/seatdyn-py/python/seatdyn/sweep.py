"""Parameter sweeps of a seatdyn model on local threads or a Dask cluster.

The numerics live in the native module: the design (``grid``, ``latin_hypercube``),
each point's random seed (``point_seed``) and each point's task (``_evaluate``, which
releases the GIL). This module cuts the points into chunks, hands the chunks to a
thread pool or to a ``dask.distributed.Client`` and assembles the rows into a pandas
DataFrame. A point's figures depend only on the model, the point, its index and the
sweep seed, so the frame is the same wherever and in whatever order the chunks ran,
and after Dask re-ran the chunks of a lost worker.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Callable, Mapping, Sequence, Union

from . import _seatdyn
from .errors import InputError

Point = Mapping[str, float]
Task = Union[str, Callable[..., Any]]


def grid(factors: Mapping[str, Sequence[float]]) -> list[dict[str, float]]:
    """Full factorial design: every combination of the levels of ``factors``
    (parameter path -> levels, in the model file's unit for that field), the last
    factor varying fastest, as ``itertools.product`` orders them."""
    pairs = [(str(k), [float(v) for v in vals]) for k, vals in factors.items()]
    return [dict(p) for p in _seatdyn.grid(pairs)]


def latin_hypercube(bounds: Mapping[str, tuple[float, float]], n: int, seed: int = 0) -> list[dict[str, float]]:
    """``n`` Latin hypercube samples of the box ``bounds`` (parameter path ->
    (low, high)): every parameter's range is cut into ``n`` equal strata holding one
    sample each (McKay, Beckman and Conover 1979). The same seed gives the same
    samples on any machine."""
    b = []
    for k, v in bounds.items():
        try:
            lo, hi = v
        except (TypeError, ValueError):
            raise InputError(f"bounds of `{k}`: expected a (low, high) pair, found {v!r}") from None
        b.append((str(k), float(lo), float(hi)))
    return [dict(p) for p in _seatdyn.latin_hypercube(b, int(n), int(seed))]


def point_seed(seed: int, index: int) -> int:
    """The random seed of point ``index`` of a sweep seeded with ``seed``."""
    return _seatdyn.point_seed(int(seed), int(index))


def _points(design: Any) -> list[dict[str, float]]:
    if isinstance(design, Mapping):
        return grid(design)
    if hasattr(design, "to_dict") and hasattr(design, "columns"):  # a pandas DataFrame
        design = design.to_dict("records")
    points = []
    for i, p in enumerate(design):
        if not isinstance(p, Mapping):
            raise InputError(f"point {i}: expected a dict of parameter path -> value, found {type(p).__name__}")
        try:
            points.append({str(k): float(v) for k, v in p.items()})
        except (TypeError, ValueError) as e:
            raise InputError(f"point {i}: {e}") from None
    return points


def _run_chunk(model, points, indices, seed, task, options, on_error):
    """Evaluates one chunk; runs on a thread or a Dask worker. Returns one
    ``(index, figures, error)`` triple per point, error ``None`` or the exception."""
    if callable(task):
        out = []
        for p, i in zip(points, indices):
            try:
                if model is None:
                    value = task(dict(p), **(options or {}))
                else:
                    value = task(model._point(list(p.items()), i, seed), **(options or {}))
                if not isinstance(value, Mapping):
                    value = {"value": value}
                out.append((i, dict(value), None))
            except Exception as e:  # noqa: BLE001 - returned to the caller, raised there or recorded
                if on_error == "raise":
                    raise
                out.append((i, {}, e))
        return out
    rows = _seatdyn._evaluate(model, [list(p.items()) for p in points], list(indices), seed, task, options)
    return [(i, {}, r) if isinstance(r, BaseException) else (i, r, None) for i, r in zip(indices, rows)]


def _run_local(args, workers):
    """Runs the chunks on a thread pool. On Ctrl-C (``KeyboardInterrupt`` in the
    waiting thread) the chunks not begun are dropped, the running ones are asked to
    stop at their next integration step, and the interrupt is raised once they have."""
    pool = ThreadPoolExecutor(max_workers=workers)
    futures = []
    try:
        futures = [pool.submit(_run_chunk, *a) for a in args]
        return [f.result() for f in futures]
    except KeyboardInterrupt:
        _seatdyn._request_stop()
        for f in futures:
            f.cancel()
        pool.shutdown(wait=True)
        _seatdyn._clear_stop()
        raise
    finally:
        pool.shutdown(wait=True)


def sweep(
    model,
    design,
    task: Task = "simulate",
    client=None,
    *,
    seed: int = 0,
    options: Mapping[str, Any] | None = None,
    chunk_size: int | None = None,
    max_workers: int | None = None,
    on_error: str = "raise",
):
    """Evaluates ``task`` at every point of ``design`` and returns a pandas DataFrame,
    one row per point (index ``point``, in design order).

    ``design``: a dict of parameter path -> levels (full factorial, see ``grid``), or
    a list of dicts (Monte Carlo or ``latin_hypercube`` samples), or a DataFrame with
    one column per parameter path. Values are in the model file's unit for the field.

    ``task`` and its ``options`` (a dict):

    - ``"simulate"``: a dynamic run; options ``duration`` (s), ``fs`` (Hz),
      ``method``, ``rtol``, ``atol``, ``channels`` (default: all) and ``weighting``
      (default "Wk"). Columns ``CH.rms``, ``CH.peak``, ``CH.crest_factor`` per
      channel and, for accelerations, ``CH.a_w``, ``CH.mtvv`` (m/s^2), ``CH.vdv``
      (m/s^1.75), ``CH.msdv`` (m/s^1.5); ``steps`` (accepted integration steps).
    - ``"frf"``: options as ``Model.frf`` (``input`` required, ``output``, ``kind``,
      ``reference``, ``frequencies``); columns ``peak_frequency`` (Hz),
      ``peak_magnitude`` and the complex ``H(f Hz)`` per frequency.
    - ``"equilibrium"``: ``NODE.x`` (m), ``ELEMENT.f`` (N), ``ELEMENT.u`` (m).
    - ``"lyapunov"``: options as ``seatdyn.lyapunov``; columns ``lambda1``... (1/s).
    - ``"poincare"``: options as ``seatdyn.poincare`` (``channel`` required);
      columns ``regime``, ``period_k``, ``CH.amplitude`` (m), ``dominant_frequency``
      (Hz) and ``largest_exponent`` (1/s) with ``lyapunov=True``.
    - a callable ``f(model, **options)`` receiving the point's ``Model`` and returning
      a dict of figures (or one value, column ``value``); it must be picklable (a
      module-level function) to run on a Dask cluster. With ``model=None`` the
      callable receives the point itself, ``f(point_dict, **options)``: a sweep over
      something other than one model file, such as study 2's FE cases
      (``seatdyn.cushion_case``).

    Every point's random excitations are reseeded from ``point_seed(seed, index)``,
    so a Monte-Carlo sweep draws a new excitation per point and the same numbers on
    any machine, thread or worker count. Columns: the parameters, ``seed``, the
    figures, and ``error`` when ``on_error="record"`` (the message of a point that
    failed, its figures NaN); with ``on_error="raise"`` (default) the first failing
    point's exception is raised.

    Without ``client`` the chunks run on ``max_workers`` threads (default: the CPU
    count); with a ``dask.distributed.Client`` they are submitted to its cluster,
    each chunk carrying the model as its text plus the changes made to it.
    ``chunk_size`` points go in one task (default: about eight tasks per worker).
    """
    import pandas as pd

    if on_error not in ("raise", "record"):
        raise InputError(f"on_error `{on_error}`: expected 'raise' or 'record'")
    if model is None and not callable(task):
        raise InputError("model=None needs a callable task (it receives each point as a dict)")
    if model is not None and not isinstance(model, _seatdyn.Model):
        raise InputError(f"model: expected a seatdyn.Model or None, found {type(model).__name__}")
    options = dict(options or {})
    if isinstance(task, str):
        _seatdyn._check_task(task, options)
    elif not callable(task):
        raise InputError(f"task: expected a task name or a callable, found {type(task).__name__}")
    seed = int(seed)
    if not 0 <= seed < 2**64:
        raise InputError(f"seed must be in [0, 2^64), found {seed}")
    points = _points(design)
    n = len(points)
    if client is not None:
        workers = max(1, len(client.scheduler_info().get("workers", {})))
    else:
        workers = max_workers or os.cpu_count() or 1
    if chunk_size is None:
        chunk_size = max(1, min(100, math.ceil(n / (8 * workers))))
    if chunk_size < 1:
        raise InputError(f"chunk_size must be >= 1, found {chunk_size}")
    chunks = [range(k, min(k + chunk_size, n)) for k in range(0, n, chunk_size)]
    args = [(model, [points[i] for i in c], list(c), seed, task, options, on_error) for c in chunks]

    if client is None:
        results = _run_local(args, workers)
    else:
        futures = [client.submit(_run_chunk, *a, pure=False) for a in args]
        results = client.gather(futures)

    rows, errors = [], []
    for chunk in results:
        for i, figures, err in chunk:
            if err is not None and on_error == "raise":
                raise err
            rows.append({**points[i], "seed": point_seed(seed, i), **figures})
            errors.append("" if err is None else str(err))
    frame = pd.DataFrame(rows, index=pd.RangeIndex(n, name="point"))
    if n:
        frame["seed"] = frame["seed"].astype("uint64")
    if on_error == "record":
        frame["error"] = errors
    return frame
