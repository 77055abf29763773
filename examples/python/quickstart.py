#!/usr/bin/env python3
"""Quick start: break a shell by impact and look at its fragments (the README's example).

Usage: quickstart.py [--nodes N] [--v0 V]   (prints one JSON line)"""
import argparse
import json

import shellfrag


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--nodes", type=int, default=2000)
    p.add_argument("--v0", type=float, default=0.1, help="radial impact velocity")
    a = p.parse_args()

    mesh = shellfrag.Mesh(n_points=a.nodes, seed=1)  # random points on the unit sphere
    with shellfrag.Simulation(mesh, v0=a.v0, dt_safety=0.3) as sim:
        sim.run(progress=lambda pr: print("t = %.2f, %d springs broken" % (pr.time, pr.broken))
                if pr.step % 1000 == 0 else None, every=500)
        frags = sim.fragments()  # connected components over the intact springs
    s = frags.summary()
    # F(m) ~ m^-tau: maximum-likelihood fit above x_min (Clauset, Shalizi, Newman)
    masses = frags.masses.tolist()
    fit = shellfrag.stats.fit_powerlaw(masses, min_tail=10) if len(masses) > 20 else {"tau": None}
    print(json.dumps({"fragments": s["n_fragments"], "mmax_frac": s["mmax_frac"], "mavg": s["mavg"],
                      "tau": fit["tau"]}))


if __name__ == "__main__":
    main()
