#!/usr/bin/env python3
"""Impact and pressure sweeps of the shell simulation (data for Fig. 7 and Fig. 8).

Runs the library's sweeps (sf_sweep): for each value (radial impact velocity v0, control
E0 = M v0^2 / 2; or internal pressure P0) and realization, one simulation runs until
relaxed and its fragments go to a small checksummed result file in DATA/impact or
DATA/pressure. Jobs whose file is already there are skipped, so an interrupted run resumes
(and `sf-sweep` runs the same jobs with the same seeds). DATA/sweep.json records the sweep
definitions for fig7_critical.py, fig8_collapse.py and fig6_cracks.py.

The small default (N = 3000, 5 realizations, 12 values per loading, three breathing
periods) takes under a minute on two idle cores (a few minutes on a busy machine);
--paper runs N = 23000 with 20 realizations and 16 values (hours; resumable)."""
import json
import math
import os
import sys
import time

from _gallery import parser, shellfrag


def definitions(a):
    T = 2 * math.pi / math.sqrt(2.0)  # breathing period for R = E = rho = 1
    sim = dict(dt_safety=0.3, t_max=a.periods * T, quiet_time=T)
    k = a.values
    return {"nodes": a.nodes, "realizations": a.realizations, "sim": sim, "loads": {
        # geometric grids that straddle the transitions of the default model
        "impact": {"values": [0.04 * 4.0 ** (i / (k - 1)) for i in range(k)], "sim": sim},
        "pressure": {"values": [0.008 * 6.0 ** (i / (k - 1)) for i in range(k)],
                     "sim": dict(sim, pressure_mode="intact")}}}


def make_sweep(defs, loading):
    d = defs["loads"][loading]
    # a load may have its own number of realizations (the reproduction study's do)
    return shellfrag.Sweep(d["values"], load=loading, n_nodes=defs["nodes"],
                           n_realizations=d.get("realizations", defs["realizations"]), sim=d["sim"])


def load_ensemble(data, loading, analyse=False):
    """(Ensemble, definitions) of a finished sweep in directory `data`; with analyse=True
    also the library's own fits (sf_sweep_analyse) as a third item."""
    with open(os.path.join(data, "sweep.json")) as f:
        defs = json.load(f)
    sw = make_sweep(defs, loading)
    ens, report = sw.scan(os.path.join(data, loading))
    if report["ok"] == 0:
        raise SystemExit("%s: no results in %s (run sweep.py first)" % (loading, data))
    return (ens, defs, sw.analyse(ens)) if analyse else (ens, defs)


def main():
    p = parser(__doc__)
    p.add_argument("--data", default=os.path.join("build", "figures", "sweep"),
                   help="result directory (default build/figures/sweep)")
    p.add_argument("--nodes", type=int, default=3000)
    p.add_argument("--realizations", type=int, default=5)
    p.add_argument("--values", type=int, default=12, help="control values per loading")
    p.add_argument("--periods", type=float, default=3.0, help="t_max in breathing periods")
    a = p.parse_args()
    if a.paper:
        a.nodes, a.realizations, a.values, a.periods = 23000, 20, 16, 10.0
    defs = definitions(a)
    t0 = time.time()
    for loading in defs["loads"]:
        sw = make_sweep(defs, loading)
        out = os.path.join(a.data, loading)
        os.makedirs(out, exist_ok=True)
        _, report = sw.scan(out)  # resume: keep the good files of this configuration
        todo = [j for j, s in enumerate(report["status"]) if s != "ok"]
        for n, j in enumerate(todo):
            k, r = sw.job(j)
            info = sw.run_job(k, r, out).info()
            print("%-8s %.4g  r=%d  fragments=%d  (%d/%d, %.0f s)" % (
                loading, info["control"], r, info["n_fragments"], n + 1, len(todo), time.time() - t0),
                file=sys.stderr)
    tmp = os.path.join(a.data, "sweep.json.tmp")
    with open(tmp, "w") as f:
        json.dump(defs, f, indent=1)
    os.replace(tmp, os.path.join(a.data, "sweep.json"))
    print("sweeps in %s (%.0f s)" % (a.data, time.time() - t0))


if __name__ == "__main__":
    main()
