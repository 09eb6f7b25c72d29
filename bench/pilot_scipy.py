"""Study 4 pilot-cushion model (models/pilot-cushion-5dof.toml, cushion law in kN/mm)
with scipy solve_ivp DOP853: 300 transient + 100 sampled forcing periods at one beta1,
the work of one point of the orbit diagram. Prints seconds per point.

usage: python3 pilot_scipy.py RTOL
"""
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

m1, m2, m3, m4, mc = 8.3, 30.5, 12.7, 18.5, 0.25
k1, k2, k3, k4, k5 = 325e3, 183e3, 162e3, 190e3, 90e3
c1, c2, c3, c4, c5 = 400.0, 4850.0, 4550.0, 2100.0, 2100.0
a1 = 0.21e6          # 0.21 kN/mm in N/m
F0, f = 100.0, 10.0


def rhs(t, y, b1):
    z1, z2, z3, z4, zc, v1, v2, v3, v4, vc = y
    f12 = k1 * (z1 - z2) + c1 * (v1 - v2)
    f23 = k2 * (z2 - z3) + c2 * (v2 - v3)
    f34 = k3 * (z3 - z4) + c3 * (v3 - v4)
    f24 = k5 * (z2 - z4) + c5 * (v2 - v4)
    f4c = k4 * (z4 - zc) + c4 * (v4 - vc)
    fc = a1 * zc + b1 * 1e12 * zc ** 3   # beta1 kN/mm^3 in N/m^3
    return [v1, v2, v3, v4, vc,
            -f12 / m1,
            (f12 - f23 - f24) / m2,
            (f23 - f34) / m3,
            (f34 + f24 - f4c) / m4,
            (f4c - fc + F0 * np.sin(2 * np.pi * f * t)) / mc]


rtol = float(sys.argv[1]) if len(sys.argv) > 1 else 1e-6
T = 1 / f
t0 = time.perf_counter()
sol = solve_ivp(rhs, (0, 400 * T), np.zeros(10), method="DOP853", rtol=rtol, atol=1e-12, args=(0.25,), t_eval=(300 + np.arange(100)) * T)
el = time.perf_counter() - t0
print(f"scipy_seconds_per_point {el:.3f}  (rhs evaluations {sol.nfev}, m1 section spread {np.ptp(sol.y[0]):.3e} m)")
