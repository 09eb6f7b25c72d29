"""Study 1's suspension seat: seat-pan transmissibility (H1 from the simulated base and
seat accelerations) at the study's three vibration magnitudes.

    python examples/python/study1_transmissibility.py    # from the repository root
"""

from pathlib import Path

import seatdyn

seat = seatdyn.Model.load(Path(__file__).parents[2] / "models" / "suspension-seat.toml")
for rms in (1.0, 1.5, 2.0):  # m/s^2 r.m.s. at the floor
    seat.set("floor.rms", rms)
    run = seat.simulate()
    f, h, coh = seatdyn.transmissibility(run["base.a"], run["x2.a"], fs=256.0, nperseg=2048)
    band = (f >= 0.5) & (f <= 20.0)  # inside the floor's 0.5-25 Hz excitation band
    f, h, coh = f[band], h[band], coh[band]
    k = abs(h).argmax()
    print(f"{rms} m/s^2: peak |T| = {abs(h[k]):.2f} at {f[k]:.2f} Hz (coherence {coh[k]:.3f})")
