"""Monte-Carlo comfort sweep on a Dask cluster: the study 1 seat with scattered cushion
damping, occupant mass and floor magnitude (Latin hypercube, 400 points of 10 s),
a_w at the seat pan per point, plotted against the floor magnitude.

    python examples/python/montecarlo_dask.py            # from the repository root
Needs `pip install "dask[distributed]" matplotlib`. For a real cluster, replace the
LocalCluster with Client("tcp://scheduler:8786") or a dask-jobqueue SLURMCluster.
"""

from pathlib import Path

from dask.distributed import Client, LocalCluster

import seatdyn

if __name__ == "__main__":
    seat = seatdyn.Model.load(Path(__file__).parents[2] / "models" / "suspension-seat.toml")
    design = seatdyn.latin_hypercube(
        {"floor.rms": (0.5, 2.0), "cushion_damper.c": (400.0, 1000.0), "x2.mass": (55.0, 95.0)}, n=400, seed=1
    )
    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        frame = seatdyn.sweep(
            seat, design, "simulate", client=client, seed=7, options={"duration": 10.0, "channels": ["x2.a"]}
        )
    print(frame[["floor.rms", "cushion_damper.c", "x2.mass", "x2.a.a_w"]].describe())

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    points = ax.scatter(frame["floor.rms"], frame["x2.a.a_w"], c=frame["x2.mass"], s=12, cmap="viridis")
    fig.colorbar(points, label="seat-pan mass, occupant included (kg)")
    ax.set_xlabel("floor acceleration r.m.s. (m/s²)")
    ax.set_ylabel("seat-pan a_w, Wk (m/s²)")
    ax.set_title("Study 1 seat: Monte-Carlo comfort sweep (400 points, 10 s each)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig("montecarlo_aw.png", dpi=120)
    print("wrote montecarlo_aw.png")
