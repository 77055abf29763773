#!/usr/bin/env python3
"""Impact and pressure sweeps of the shell simulation (data for Fig. 7 and Fig. 8).

For each control value (impact energy E0 = M v0^2 / 2, or internal pressure P0) and each
realization (mesh and threshold seeds), one simulation runs until relaxed; its fragments'
order parameters and masses go to a JSON file that fig7_critical.py and fig8_collapse.py read.
The small default (N = 3000, 5 realizations, 12 values per loading, three breathing periods)
takes under a minute on two idle cores (a few minutes on a busy machine); --paper runs N = 23000 with 20 realizations."""
import json
import math
import os
import sys
import time

from _gallery import parser, shellfrag

MASS_TOTAL = 4 * math.pi  # rho h 4 pi R^2 with R = rho = h = 1: E0 = M v0^2 / 2


def run_one(mesh, loading, value, seed, sim_kw):
    kw = dict(sim_kw, seed=seed)
    if loading == "impact":
        kw["v0"] = value
    else:
        kw.update(p0=value, pressure_mode="intact")
    with shellfrag.Simulation(mesh, **kw) as sim:
        sim.run()
        with sim.fragments() as fr:
            s = fr.summary()
            masses = fr.masses.tolist()
            e = sim.energy()
    return s, masses, e


def main():
    p = parser(__doc__)
    p.add_argument("--data", default=os.path.join("build", "figures", "sweep.json"),
                   help="JSON output (default build/figures/sweep.json)")
    p.add_argument("--nodes", type=int, default=3000)
    p.add_argument("--realizations", type=int, default=5)
    p.add_argument("--values", type=int, default=12, help="control values per loading")
    p.add_argument("--periods", type=float, default=3.0, help="t_max in breathing periods")
    a = p.parse_args()
    if a.paper:
        a.nodes, a.realizations, a.values, a.periods = 23000, 20, 16, 10.0
    T = 2 * math.pi / math.sqrt(2.0)  # breathing period for R = E = rho = 1
    sim_kw = dict(dt_safety=0.3, t_max=a.periods * T, quiet_time=T)
    # geometric grids that straddle the transitions of the default model
    grids = {"impact": [0.04 * (4.0 ** (i / (a.values - 1))) for i in range(a.values)],
             "pressure": [0.008 * (6.0 ** (i / (a.values - 1))) for i in range(a.values)]}
    runs = []
    t0 = time.time()
    for r in range(a.realizations):
        mesh = shellfrag.Mesh(n_points=a.nodes, seed=1 + r)
        for loading, grid in grids.items():
            for value in grid:
                s, masses, e = run_one(mesh, loading, value, 1 + r, sim_kw)
                control = 0.5 * MASS_TOTAL * value ** 2 if loading == "impact" else value
                runs.append({"loading": loading, "value": value, "control": control, "realization": r,
                             "summary": s, "masses": masses, "energy_input": e["input"] + e["pressure_work"]})
                print("%-8s %.4g  r=%d  Mmax/Mtot=%.3f  fragments=%d  (%.0f s)" % (
                    loading, control, r, s["mmax_frac"], s["n_fragments"], time.time() - t0), file=sys.stderr)
    os.makedirs(os.path.dirname(os.path.abspath(a.data)), exist_ok=True)
    tmp = a.data + ".tmp"
    with open(tmp, "w") as f:
        json.dump({"nodes": a.nodes, "realizations": a.realizations, "runs": runs, "sim": sim_kw}, f)
    os.replace(tmp, a.data)
    print("wrote %s (%d runs, %.0f s)" % (a.data, len(runs), time.time() - t0))


if __name__ == "__main__":
    main()
