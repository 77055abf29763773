#!/usr/bin/env python3
"""Fig. 6B of the paper: the crack pattern of an impact run (E0 = 2.8 E_c) and of a pressure
run (P0 = 4 P_c), projected on the initial sphere and coloured by fragment (front and back
hemispheres, orthographic view). E_c and P_c come from sweep.py's data when it exists."""
import math
import os

import numpy as np
from matplotlib.collections import PolyCollection

from _gallery import parser, plt, save, shellfrag

DEFAULT_EC, DEFAULT_PC = 0.025, 0.012  # this model's transitions at N ~ 1500 (sweep.py)


def definitions(data):
    """The sweep definitions (sweep.json) if the sweep has been run, else None."""
    path = os.path.join(data, "sweep.json")
    if not os.path.exists(path):
        return None
    import json
    with open(path) as f:
        return json.load(f)


def critical_values(data):
    if not os.path.exists(os.path.join(data, "sweep.json")):
        return DEFAULT_EC, DEFAULT_PC
    from fig7_critical import critical_point
    from sweep import load_ensemble
    return tuple(critical_point(load_ensemble(data, loading)[0].means(), loading)[0]
                 for loading in ("impact", "pressure"))


def fragment_colours(n_fragments, node_counts):
    rng = np.random.default_rng(7)
    colours = plt.get_cmap("tab20")(np.arange(n_fragments) % 20)
    colours[20:, :3] = plt.get_cmap("hsv")(rng.random(max(0, n_fragments - 20)))[:, :3] * 0.85
    colours[np.asarray(node_counts) == 1] = (0.85, 0.85, 0.85, 1.0)  # single nodes: dust
    return colours


def draw(ax, mesh, frags, flip):
    x = np.asarray(mesh.vertices)
    tilt = math.radians(25)  # look slightly from above
    rot = np.array([[1, 0, 0], [0, math.cos(tilt), -math.sin(tilt)], [0, math.sin(tilt), math.cos(tilt)]])
    if flip:
        rot = np.diag([-1.0, 1.0, -1.0]) @ rot
    y = x @ rot.T
    tri = np.asarray(mesh.triangles)
    label = np.asarray(frags.node_fragment)[tri]
    intact = (label[:, 0] == label[:, 1]) & (label[:, 1] == label[:, 2])
    front = y[tri][:, :, 2].mean(axis=1) > 0
    colours = fragment_colours(frags.count, frags.node_counts)
    face = np.where(intact[:, None], colours[label[:, 0]], (0.1, 0.1, 0.1, 1.0))
    keep = front
    # no antialiasing: no seams between triangles, and few colours keep the PNG small
    ax.add_collection(PolyCollection(y[tri[keep]][:, :, :2], facecolors=face[keep], edgecolors=face[keep],
                                     linewidths=0.3, antialiased=False))
    ax.set_xlim(-1.05, 1.05)
    ax.set_ylim(-1.05, 1.05)
    ax.set_aspect("equal")
    ax.axis("off")


def main():
    p = parser(__doc__)
    p.add_argument("--data", default=os.path.join("build", "figures", "sweep"))
    p.add_argument("--nodes", type=int, default=None,
                   help="N (default: the sweep's, else 4000; --paper: 23000)")
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    if a.paper:
        a.nodes = 23000
    ec, pc = critical_values(a.data)
    T = 2 * math.pi / math.sqrt(2.0)
    # the model options of the sweep that located E_c and P_c, so that the patterns are
    # of the same model (and its N unless --nodes is given)
    defs = definitions(a.data)
    sims = {"impact": dict(dt_safety=0.3, t_max=3 * T, quiet_time=T),
            "pressure": dict(dt_safety=0.3, t_max=3 * T, quiet_time=T, pressure_mode="intact")}
    if defs:
        sims = {ld: dict(defs["loads"][ld]["sim"]) for ld in sims}
        if a.nodes is None and not a.paper:
            a.nodes = defs["nodes"]
    if a.nodes is None:
        a.nodes = 4000
    mesh = shellfrag.Mesh(n_points=a.nodes, seed=a.seed)
    mass = sum(mesh.node_areas.tolist())
    loads = (("impact, $E_0 = 2.8\\,E_c$", dict(sims["impact"], v0=math.sqrt(2 * 2.8 * ec / mass))),
             ("pressure, $P_0 = 4\\,P_c$", dict(sims["pressure"], p0=4 * pc)))
    fig, axes = plt.subplots(2, 2, figsize=(6.4, 6.6))
    for row, (title, kw) in enumerate(loads):
        with shellfrag.Simulation(mesh, seed=a.seed, **kw) as sim:
            sim.run()
            frags = sim.fragments()
        s = frags.summary()
        for col in (0, 1):
            draw(axes[row][col], mesh, frags, flip=bool(col))
        axes[row][0].set_title("%s (front)" % title, fontsize=9)
        axes[row][1].set_title("%d fragments, $M_{max}/M_{tot}$ = %.2f (back)" % (
            s["n_fragments"], s["mmax_frac"]), fontsize=9)
        print("%s: %d fragments, Mmax/Mtot = %.3f" % (title, s["n_fragments"], s["mmax_frac"]))
        frags.close()
    fig.suptitle("Crack patterns on the initial sphere, N = %d (black: cracked triangles)" % a.nodes, fontsize=10)
    fig.tight_layout()
    save(fig, a.out, "fig6_cracks.png")


if __name__ == "__main__":
    main()
