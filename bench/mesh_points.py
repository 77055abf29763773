"""Write N uniform points on the unit sphere (normalised Gaussian vectors, numpy
default_rng(seed)) as raw little-endian float64 [N][3], the common input of every tool
in bench_mesh.sh."""
import sys

import numpy as np


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: mesh_points.py N SEED OUT.f64")
    n, seed, out = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
    x = np.random.default_rng(seed).standard_normal((n, 3))
    x /= np.linalg.norm(x, axis=1)[:, None]
    x.astype("<f8").tofile(out)


if __name__ == "__main__":
    main()
