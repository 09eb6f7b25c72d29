"""seatdyn.sweep against independent references: each row recomputed point by point
through the documented single-run API and numpy; the same frame on threads, on a
2-worker Dask LocalCluster (processes, loopback) and after a worker was killed
mid-sweep; the design helpers against their definitions."""

import itertools
import os
import signal
import threading
import time

import numpy as np
import pandas as pd
import pytest

import seatdyn
from helpers import MODELS

SEAT = MODELS / "suspension-seat.toml"
OPTIONS = {"duration": 10.0, "channels": ["x2.a", "base.a"]}


@pytest.fixture(scope="module")
def seat():
    return seatdyn.Model.load(SEAT)


@pytest.fixture(scope="module")
def design():
    return seatdyn.latin_hypercube({"floor.rms": (0.5, 2.0), "cushion_damper.c": (400.0, 1000.0)}, 60, seed=11)


@pytest.fixture(scope="module")
def local(seat, design):
    return seatdyn.sweep(seat, design, "simulate", seed=5, options=OPTIONS)


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("dask.distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    )
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_grid_is_the_full_factorial():
    """Reference: itertools.product (every combination, the last factor fastest)."""
    g = seatdyn.grid({"a": [1, 2], "b": [10.0, 20.0, 30.0]})
    assert g == [{"a": a, "b": b} for a, b in itertools.product([1.0, 2.0], [10.0, 20.0, 30.0])]
    with pytest.raises(ValueError):
        seatdyn.grid({"a": []})


def test_latin_hypercube_strata_and_seed():
    """Reference: McKay et al. (1979): one sample in each of the n strata per parameter."""
    n = 40
    s = seatdyn.latin_hypercube({"k": (10.0, 20.0), "c": (-1.0, 1.0)}, n, seed=2)
    for name, (lo, hi) in {"k": (10.0, 20.0), "c": (-1.0, 1.0)}.items():
        strata = np.floor((np.array([p[name] for p in s]) - lo) / (hi - lo) * n).astype(int)
        assert sorted(strata) == list(range(n))
    assert s == seatdyn.latin_hypercube({"k": (10.0, 20.0), "c": (-1.0, 1.0)}, n, seed=2)
    assert s != seatdyn.latin_hypercube({"k": (10.0, 20.0), "c": (-1.0, 1.0)}, n, seed=3)
    with pytest.raises(ValueError):
        seatdyn.latin_hypercube({"k": (2.0, 1.0)}, 3)


def test_simulate_rows_equal_single_runs(seat, design, local):
    """Reference: each point run on its own through Model.simulate with the point's
    seed, its r.m.s. and peak from numpy and its a_w from seatdyn.comfort."""
    assert list(local.index) == list(range(len(design)))
    for i in (0, 17, 59):
        p = design[i]
        m = seat.copy()
        m.reseed(seatdyn.point_seed(5, i))
        for k, v in p.items():
            m.set(k, v)
        run = m.simulate(duration=10.0)
        row = local.loc[i]
        assert row["floor.rms"] == p["floor.rms"] and row["seed"] == seatdyn.point_seed(5, i)
        a = run["x2.a"]
        assert row["x2.a.rms"] == pytest.approx(np.sqrt(np.mean(a**2)), rel=1e-12)
        assert row["x2.a.peak"] == np.max(np.abs(a))
        assert row["x2.a.a_w"] == pytest.approx(seatdyn.comfort(a, fs=256.0)["aw"], rel=1e-12)
        # The base input follows the point's floor.rms (exact over the 60 s record, within
        # the scatter of a 10 s stretch of a 0.5-25 Hz band-limited noise here).
        assert row["base.a.rms"] == pytest.approx(p["floor.rms"], rel=0.1)
    # Each point drew its own excitation: the crest factors of the input all differ.
    assert local["base.a.crest_factor"].nunique() == len(design)


def test_thread_count_and_chunking_do_not_change_the_frame(seat, design, local):
    serial = seatdyn.sweep(seat, design, "simulate", seed=5, options=OPTIONS, max_workers=1, chunk_size=7)
    pd.testing.assert_frame_equal(local, serial, check_exact=True)
    other = seatdyn.sweep(seat, design[:5], "simulate", seed=6, options=OPTIONS)
    assert not np.array_equal(other["x2.a.rms"], local["x2.a.rms"][:5])


def test_dask_cluster_equals_local(seat, design, local, client):
    remote = seatdyn.sweep(seat, design, "simulate", client=client, seed=5, options=OPTIONS)
    pd.testing.assert_frame_equal(local, remote, check_exact=True)


class ChunkCounter:
    """A scheduler plugin counting the sweep's chunks that finished (each chunk task's
    transition to memory), however soon the client then releases them."""

    name = "seatdyn-chunk-counter"

    def __init__(self):
        self.done = 0

    def transition(self, key, start, finish, *args, **kwargs):
        name = key[0] if isinstance(key, tuple) else str(key)
        if finish == "memory" and name.startswith("_run_chunk"):
            self.done += 1


def test_worker_killed_mid_sweep_gives_the_same_frame(seat, design, local, client):
    """One worker process is killed (SIGKILL) once some chunks are done; Dask re-runs
    its chunks elsewhere and the frame is the same value for value."""
    pids = list(client.run(os.getpid).values())
    result = {}
    client.run_on_scheduler(lambda dask_scheduler: dask_scheduler.add_plugin(ChunkCounter()))

    def finished():
        return client.run_on_scheduler(lambda dask_scheduler: dask_scheduler.plugins[ChunkCounter.name].done)

    def run():
        result["frame"] = seatdyn.sweep(seat, design, "simulate", client=client, seed=5, options=OPTIONS, chunk_size=2)

    t = threading.Thread(target=run)
    t.start()
    deadline = time.monotonic() + 120
    while finished() < 3 and time.monotonic() < deadline:
        time.sleep(0.005)
    done_at_kill = finished()
    os.kill(pids[0], signal.SIGKILL)
    t.join(timeout=300)
    client.run_on_scheduler(lambda dask_scheduler: dask_scheduler.remove_plugin(name=ChunkCounter.name))
    assert not t.is_alive()
    assert 3 <= done_at_kill < len(design) // 2, "the kill must land mid-sweep"
    pd.testing.assert_frame_equal(local, result["frame"], check_exact=True)
    client.wait_for_workers(2, timeout=60)


def stiffness_ratio(model, scale=1.0):
    """A user task: a figure computed from the point's model by the public API."""
    eq = model.equilibrium()
    return {"deflection": scale * eq["extensions"]["cushion"], "k1": model.parameters()["cushion.k1"]}


def test_callable_task_locally_and_on_dask(seat, client):
    design = {"cushion.k1": [2.0e4, 3.0e4, 5.0e4]}
    here = seatdyn.sweep(seat, design, stiffness_ratio, options={"scale": 1000.0})
    there = seatdyn.sweep(seat, design, stiffness_ratio, client=client, options={"scale": 1000.0})
    pd.testing.assert_frame_equal(here, there, check_exact=True)
    assert list(here["k1"]) == [2.0e4, 3.0e4, 5.0e4]
    builtin = seatdyn.sweep(seat, design, "equilibrium")
    assert np.array_equal(here["deflection"], 1000.0 * builtin["cushion.u"])
    assert list(seatdyn.sweep(seat, design, lambda m: 1.0)["value"]) == [1.0, 1.0, 1.0]


def test_frf_task_equals_model_frf(seat):
    f = [0.5, 2.0, 8.0]
    rows = seatdyn.sweep(seat, {"cushion.k1": [2.0e4, 5.0e4]}, "frf", options={"input": "base", "output": "x2", "frequencies": f})
    for i, k in enumerate([2.0e4, 5.0e4]):
        # The point's model (its seed sets the base's state at t = 0, where the model is
        # linearized).
        m = seat._point([("cushion.k1", k)], i, 0)
        h = m.frf("base", "x2", frequencies=f)
        assert [rows.loc[i, f"H({x} Hz)"] for x in ("0.5", "2", "8")] == list(h)
        assert rows.loc[i, "peak_magnitude"] == pytest.approx(np.max(np.abs(h)), rel=1e-15)


def test_dynamics_tasks_equal_the_functions():
    duffing = seatdyn.Model.load(MODELS / "duffing.toml")
    design = {"forcing.amplitude": [0.2, 0.5]}
    opts = {"channel": "mass", "points": 40, "transient": 60}
    rows = seatdyn.sweep(duffing, design, "poincare", options=opts)
    lyap = seatdyn.sweep(duffing, design, "lyapunov", options={"exponents": 1, "periods": 60, "transient": 20})
    for i, a in enumerate([0.2, 0.5]):
        m = duffing._point([("forcing.amplitude", a)], i, 0)
        p = seatdyn.poincare(m, "mass", points=40, transient=60)
        assert rows.loc[i, "regime"] == p["regime"]
        assert rows.loc[i, "dominant_frequency"] == p["dominant_frequencies_hz"][0]
        assert rows.loc[i, "mass.amplitude"] == np.max(np.abs(p["x"]))
        assert lyap.loc[i, "lambda1"] == seatdyn.lyapunov(m, exponents=1, periods=60, transient=20)["exponents_per_s"][0]
    assert rows.loc[0, "regime"] == "period-1" and rows.loc[0, "period_k"] == 1
    assert rows.loc[1, "regime"] != "period-1"


def test_errors_raise_or_are_recorded(seat):
    with pytest.raises(seatdyn.ModelError):
        seatdyn.sweep(seat, [{"nope.k": 1.0}], "equilibrium")
    rec = seatdyn.sweep(seat, [{"cushion.k1": 3.0e4}, {"nope.k": 1.0}], "equilibrium", on_error="record")
    assert rec.loc[0, "error"] == "" and "unknown parameter path" in rec.loc[1, "error"]
    assert np.isnan(rec.loc[1, "cushion.f"]) and np.isfinite(rec.loc[0, "cushion.f"])
    for bad in [
        lambda: seatdyn.sweep(seat, [{}], "nonsense"),
        lambda: seatdyn.sweep(seat, [{}], "simulate", options={"durration": 1.0}),
        lambda: seatdyn.sweep(seat, [{}], "frf"),
        lambda: seatdyn.sweep(seat, [{}], "simulate", options={"duration": "long"}),
        lambda: seatdyn.sweep(seat, [1.0], "simulate"),
        lambda: seatdyn.sweep(seat, [{}], "simulate", on_error="ignore"),
        lambda: seatdyn.sweep(seat, [{}], "simulate", seed=-1),
        lambda: seatdyn.sweep(seat, [{}], "simulate", chunk_size=0),
        lambda: seatdyn.sweep("model.toml", [{}], "simulate"),
    ]:
        with pytest.raises(ValueError):
            bad()
    assert len(seatdyn.sweep(seat, [], "equilibrium")) == 0
