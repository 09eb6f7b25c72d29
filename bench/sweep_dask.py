"""A 2 000-point Monte-Carlo sweep of the study 1 seat on a 2-worker Dask LocalCluster,
against the ideal (the sum of the task times over 2 workers), in the same run.

usage: python bench/sweep_dask.py [points]   (the seatdyn package and dask[distributed]
       installed)

Each point: a 10 s run of models/suspension-seat.toml with a fresh random floor input
(its seed from the sweep seed and the point index), a_w (Wk) at the seat pan; design:
Latin hypercube over floor.rms, cushion_damper.c and x2.mass.

1. The sweep in this process on one thread (one chunk), and on two threads.
2. The sweep on LocalCluster(n_workers=2, threads_per_worker=1, processes=True), with
   the default chunking and with one point per task. The sum of the task times is
   Dask's own record of each task's compute time on the workers (the task stream);
   the ideal is that sum / 2, the ratio is wall / ideal, and the overhead per task is
   (wall - ideal) * 2 / tasks. The ratio to the one-thread time / 2 is printed too.
The frames are checked equal to the local one, value for value.
"""

import math
import sys
import time
from pathlib import Path

from dask.distributed import Client, LocalCluster, get_task_stream

import seatdyn

REPO = Path(__file__).resolve().parents[1]
OPTIONS = {"duration": 10.0, "channels": ["x2.a"]}


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 2000
    seat = seatdyn.Model.load(REPO / "models" / "suspension-seat.toml")
    design = seatdyn.latin_hypercube(
        {"floor.rms": (0.5, 2.0), "cushion_damper.c": (400.0, 1000.0), "x2.mass": (55.0, 95.0)}, n, seed=1
    )
    s = time.perf_counter()
    local = seatdyn.sweep(seat, design, "simulate", seed=7, options=OPTIONS, max_workers=1, chunk_size=n)
    serial = time.perf_counter() - s
    print(f"{n} points, one thread in this process: {serial:.2f} s ({1e3 * serial / n:.2f} ms a point)")
    s = time.perf_counter()
    threads = seatdyn.sweep(seat, design, "simulate", seed=7, options=OPTIONS, max_workers=2)
    print(f"two threads in this process: {time.perf_counter() - s:.2f} s")
    assert threads.equals(local)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            seatdyn.sweep(seat, design[:8], "simulate", client=client, seed=7, options=OPTIONS)  # warm the workers
            for chunk in (None, 1):
                tasks = math.ceil(n / (chunk or max(1, min(100, math.ceil(n / 16)))))
                with get_task_stream(client) as stream:
                    s = time.perf_counter()
                    frame = seatdyn.sweep(
                        seat, design, "simulate", client=client, seed=7, options=OPTIONS, chunk_size=chunk
                    )
                    wall = time.perf_counter() - s
                assert frame.equals(local), "the Dask frame differs from the local one"
                busy = sum(
                    p["stop"] - p["start"] for t in stream.data for p in t["startstops"] if p["action"] == "compute"
                )
                ideal = busy / 2
                label = "default chunks" if chunk is None else "1 point a task"
                print(
                    f"2 workers, {label} ({tasks} tasks): {wall:.2f} s; task times {busy:.2f} s, ideal {ideal:.2f} s, "
                    f"{wall / ideal:.3f}x the ideal, {1e3 * (wall - ideal) * 2 / tasks:.2f} ms overhead a task; "
                    f"{wall / (serial / 2):.3f}x the one-thread time / 2"
                )
    print(f"a_w over the sweep: {local['x2.a.a_w'].min():.3f} to {local['x2.a.a_w'].max():.3f} m/s^2")


if __name__ == "__main__":
    main()
