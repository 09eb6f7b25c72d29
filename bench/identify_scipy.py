"""scipy's differential_evolution driving a solve_ivp simulation of the one-dof seat
(bench/identify/one-dof.toml) on the record bench/run.sh generated: the same model,
objective (NRMS of the body acceleration over 2-9.99 s), budget (10 generations of
popsize 15 x 2, no polish) and tolerances (RK45 rtol 1e-6) as seatdyn identify.
usage: python3 bench/identify_scipy.py RECORD.csv"""
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline
from scipy.optimize import differential_evolution

# Column names carry their unit ("t [s]", "floor.a [m/s^2]"): matched without it.
with open(sys.argv[1]) as f:
    names = [n.split(" [")[0] for n in f.readline().strip().split(",")]
rec = np.loadtxt(sys.argv[1], delimiter=",", skiprows=1)
t, a_floor, measured = (rec[:, names.index(n)] for n in ("t", "floor.a", "body.a"))
m, g = 60.0, 9.81
floor = CubicSpline(t, a_floor)
win = (t >= 2.0 - 1e-9) & (t <= 9.99 + 1e-9)
runs = 0


def body_acceleration(k, c):
    # Relative coordinate z = body - floor: m z'' = -k z - c z' - m a_floor.
    def rhs(tt, y):
        return [y[1], -(k * y[0] + c * y[1]) / m - floor(tt)]

    sol = solve_ivp(rhs, (t[0], t[-1]), [-m * g / k, 0.0], t_eval=t, rtol=1e-6, atol=1e-9)
    z, v = sol.y
    return -(k * z + c * v) / m


def nrms(x):
    global runs
    runs += 1
    y = body_acceleration(*x)
    e = y[win] - measured[win]
    return np.sqrt(np.mean(e**2)) / np.sqrt(np.mean(measured[win] ** 2))


start = time.perf_counter()
r = differential_evolution(nrms, [(5000.0, 50000.0), (100.0, 3000.0)], maxiter=10, popsize=15, tol=0.0,
                           seed=2, polish=False, updating="deferred", init="latinhypercube")
elapsed = time.perf_counter() - start
print(f"scipy_seconds {elapsed:.3f}")
print(f"scipy_runs {runs}")
print(f"scipy_best k={r.x[0]:.1f} c={r.x[1]:.2f} nrms={r.fun:.3e}")
