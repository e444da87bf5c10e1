"""slipsearch from Python: an orbit, a gain table (plotted when matplotlib is
installed) and a push recovery in closed loop.

    pip install ./python            # once, from a checkout
    python examples/python/quickstart.py [table.png]
"""

import sys

import numpy as np

import slipsearch

# One periodic orbit of PogoX at a 1.1 m apex and 0.5 m/s, with its S2S
# dynamics and the deadbeat gain; a stiffer leg for comparison.
o = slipsearch.orbit(1.1, 0.5)
stiff = slipsearch.orbit(1.1, 0.5, k=6000)
print(f"u* = {o.u_star:.6f} rad, A = {o.A:.6f}, B = {o.B:.6f} m/s/rad, K = {o.K:.6f} rad/(m/s)")
print(f"with k = 6000 N/m:  u* = {stiff.u_star:.6f} rad, K = {stiff.K:.6f} rad/(m/s)")

# A gain table over a small grid, solved on every core.
heights = np.round(np.arange(0.8, 1.4001, 0.05), 2)
vels = np.round(np.arange(-1.0, 1.0001, 0.1), 2)
t = slipsearch.table(heights, vels)
print(f"table: {t['converged'].sum()} of {t['converged'].size} cells solved; "
      f"K from {np.nanmin(t['K']):.4f} to {np.nanmax(t['K']):.4f} rad/(m/s)")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("(matplotlib not installed: no plot)")
else:
    fig, ax = plt.subplots(figsize=(6, 4))
    mesh = ax.pcolormesh(vels, heights, t["K"], shading="nearest")
    fig.colorbar(mesh, ax=ax, label="K (rad/(m/s))")
    ax.set_xlabel("v_d (m/s)")
    ax.set_ylabel("h_d (m)")
    ax.set_title("deadbeat gain of PogoX")
    out = sys.argv[1] if len(sys.argv) > 1 else "table.png"
    fig.savefig(out, dpi=120, bbox_inches="tight")
    print(f"wrote {out}")

# The controller in closed loop: a 10 N push for 0.1 s at t = 3 s.
run = slipsearch.sim(1.1, 0.5, duration=8, push=(10, 3, 0.1))
last = run["apexes"][-1]
print(f"sim: {'fell' if run['fell'] else 'hopped'} {run['hops']} hops; last apex "
      f"{last['z']:.4f} m at {last['vx']:.4f} m/s; "
      f"peak speed {run['trajectory']['xd'].max():.3f} m/s")
