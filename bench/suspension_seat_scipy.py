"""Study 1 suspension seat (models/suspension-seat.toml) written directly in Python and
integrated with scipy's solve_ivp (RK45), as a user without seatdyn would.

The base motion is read from the seatdyn run being compared (its timeseries.csv at
256 Hz), interpolated linearly with numpy, and the start state is seatdyn's static
equilibrium, so both integrate the same problem. Prints the integration time and the
r.m.s. of the seat-pan acceleration for the cross-check.

usage: python3 suspension_seat_scipy.py OUT_DIR_OF_SEATDYN_RUN
"""
import csv
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

G = 9.81
M1, M2 = 14.6, 70.0
KS, CS = 32300.36, 514.11
A_BW, GAMMA, BETA = 210661.89, 8449.14, -121.69
K1, K3, K5, C = 100.04, -8255.13, 2.23e10, 677.60
A1, AL1, A2, AL2 = 79811.91, 0.45, -79676.07, 1.00


def main(out_dir):
    with open(f"{out_dir}/timeseries.csv") as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(f"{out_dir}/timeseries.csv", delimiter=",", skiprows=1)
    # Column names carry their unit: "t [s]", "x2.a [m/s^2]".
    col = {n.split(" [")[0]: i for i, n in enumerate(header)}
    t = data[:, col["t"]]
    xb, vb = data[:, col["base.x"]], data[:, col["base.v"]]
    u_ref = data[0, col["cushion.u"]]

    def rhs(tt, y):
        x1, v1, x2, v2, r, s1, s2 = y
        x0 = np.interp(tt, t, xb)
        v0 = np.interp(tt, t, vb)
        yr, yv = x1 - x0, v1 - v0
        u, w = x2 - x1, v2 - v1
        f_bw = r
        dr = A_BW * yv - GAMMA * abs(yv) * r - BETA * yv * abs(r)
        f_c = K1 * u + K3 * u**3 + K5 * u**5 + C * w + A1 * s1 + A2 * s2
        dw = u - u_ref
        f_s = KS * yr + CS * yv + f_bw
        a1 = (-M1 * G - f_s + f_c) / M1
        a2 = (-M2 * G - f_c) / M2
        return [v1, a1, v2, a2, dr, -AL1 * s1 + dw, -AL2 * s2 + dw]

    y0 = [data[0, col["x1.x"]], 0.0, data[0, col["x2.x"]], 0.0, 0.0, 0.0, 0.0]
    t0 = time.perf_counter()
    sol = solve_ivp(rhs, (t[0], t[-1]), y0, method="RK45", rtol=1e-6, atol=1e-9, t_eval=t)
    elapsed = time.perf_counter() - t0
    assert sol.success, sol.message
    a2 = np.gradient(sol.y[3], t)
    ref = data[:, col["x2.a"]]
    print(f"scipy_seconds {elapsed:.4f}")
    print(f"scipy_nfev {sol.nfev}")
    print(f"x2_a_rms_scipy {np.sqrt(np.mean(a2**2)):.6f}")
    print(f"x2_a_rms_seatdyn {np.sqrt(np.mean(ref**2)):.6f}")
    print(f"x2_x_max_abs_diff {np.max(np.abs(sol.y[2] - data[:, col['x2.x']])):.3e}")


if __name__ == "__main__":
    main(sys.argv[1])
