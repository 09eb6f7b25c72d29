"""Study 4 pilot-cushion model (models/pilot-cushion-5dof.toml, cushion law in kN/mm)
with scipy solve_ivp: 300 transient + 100 sampled forcing periods at one beta1, the
work of one point of the orbit diagram. Prints seconds per point.

usage: python3 pilot_scipy.py RTOL [METHOD]   (METHOD: DOP853, the default, or Radau)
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


def jac(t, y, b1):
    """The exact Jacobian (given to Radau, as seatdyn's model provides its own)."""
    j = np.zeros((10, 10))
    j[:5, 5:] = np.eye(5)
    m = np.array([m1, m2, m3, m4, mc])
    for (a, b, k, c) in [(0, 1, k1, c1), (1, 2, k2, c2), (2, 3, k3, c3), (1, 3, k5, c5), (3, 4, k4, c4)]:
        for (r, s) in [(a, 1.0), (b, -1.0)]:
            j[5 + r, a] -= s * k / m[r]
            j[5 + r, b] += s * k / m[r]
            j[5 + r, 5 + a] -= s * c / m[r]
            j[5 + r, 5 + b] += s * c / m[r]
    j[9, 4] -= (a1 + 3 * b1 * 1e12 * y[4] ** 2) / mc
    return j


rtol = float(sys.argv[1]) if len(sys.argv) > 1 else 1e-6
method = sys.argv[2] if len(sys.argv) > 2 else "DOP853"
extra = {"jac": jac} if method == "Radau" else {}
T = 1 / f
t0 = time.perf_counter()
sol = solve_ivp(rhs, (0, 400 * T), np.zeros(10), method=method, rtol=rtol, atol=1e-12, args=(0.25,),
                t_eval=(300 + np.arange(100)) * T, **extra)
el = time.perf_counter() - t0
print(f"scipy_{method}_seconds_per_point {el:.3f}  (rhs evaluations {sol.nfev}, m1 section spread {np.ptp(sol.y[0]):.3e} m)")
