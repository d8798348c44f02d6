"""Dynamic stiffness against frequency for three clearances, plotted with matplotlib.

    python examples/python/clearance_sweep.py [out.png]

Each curve is one `stiffness` run of the analyser (time-domain runs under a harmonic axial
force of 16 kN about zero mean, the paper's experiment 4) on the embedded default screw with
its clearance changed. Units: frequency Hz, stiffness N/m (plotted in N/um).
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import rollerscrew

freqs = np.geomspace(10.0, 2000.0, 12)
fig, ax = plt.subplots(figsize=(7, 4.5))
for b_um in (5.0, 10.0, 20.0):
    screw = rollerscrew.Screw(clearance=b_um * 1e-6)
    r = screw.stiffness(freqs=freqs.tolist(), amplitude=16e3)
    ok = r.converged
    ax.semilogx(r.f[ok], r.k[ok] / 1e6, "o-", label=f"clearance {b_um:g} um")
    print(f"b = {b_um:4g} um: k at {r.f[0]:.0f} Hz = {r.k[0] / 1e6:.1f} N/um, "
          f"{int((~ok).sum())} points at their cycle limit")
ax.set_xlabel("forcing frequency (Hz)")
ax.set_ylabel("dynamic stiffness (N/um)")
ax.set_title("PRS dynamic stiffness against clearance (F0 = 16 kN)")
ax.grid(True, which="both", alpha=0.3)
ax.legend()
out = sys.argv[1] if len(sys.argv) > 1 else "clearance_sweep.png"
fig.tight_layout()
fig.savefig(out, dpi=120)
print("written", out)
