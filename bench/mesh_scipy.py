"""SciPy peer of the mesh benchmark: ConvexHull, then SphericalVoronoi with
calculate_areas, on the points of a raw float64 [N][3] file. Prints one line:
'hull_s voronoi_areas_s total_s' (best of REPS runs each)."""
import sys
import time

import numpy as np
from scipy.spatial import ConvexHull, SphericalVoronoi


def best(fn, reps):
    t = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        t = min(t, time.perf_counter() - t0)
    return t


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: mesh_scipy.py POINTS.f64 REPS")
    x = np.fromfile(sys.argv[1], dtype="<f8").reshape(-1, 3)
    reps = int(sys.argv[2])
    n = len(x)

    def hull():
        h = ConvexHull(x)
        assert len(h.simplices) == 2 * n - 4

    def voronoi():
        sv = SphericalVoronoi(x, radius=1.0, center=np.zeros(3))
        a = sv.calculate_areas()
        assert abs(a.sum() - 4 * np.pi) < 1e-9

    th = best(hull, reps)
    tv = best(voronoi, reps)
    print(f"{th:.6f} {tv:.6f} {th + tv:.6f}")


if __name__ == "__main__":
    main()
