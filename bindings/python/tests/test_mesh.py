"""Mesh from Python: geometry invariants, views, errors (against analytic facts)."""
import gc
import math
import os
import tempfile
import unittest

import shellfrag


class TestMesh(unittest.TestCase):
    def test_counts_and_area(self):
        with shellfrag.Mesh(n_points=500, seed=3) as m:
            self.assertEqual(m.n_vertices, 500)
            self.assertEqual(m.n_triangles, 2 * 500 - 4)
            self.assertEqual(m.n_springs, 3 * 500 - 6)
            self.assertAlmostEqual(sum(m.node_areas.tolist()), 4 * math.pi, places=9)
            q = m.quality()
            self.assertLessEqual(q["spring_min"], q["spring_mean"])
            self.assertGreaterEqual(q["degree_min"], 3)

    def test_view_keeps_mesh_alive_and_is_read_only(self):
        v = shellfrag.Mesh(n_points=200, seed=1).vertices
        gc.collect()
        row = v.tolist()[7]
        self.assertAlmostEqual(sum(x * x for x in row), 1.0, places=12)
        with self.assertRaises((ValueError, TypeError)):
            v[0, 0] = 2.0

    def test_same_seed_same_mesh(self):
        a = shellfrag.Mesh(n_points=300, seed=9).vertices.tolist()
        b = shellfrag.Mesh(n_points=300, seed=9).vertices.tolist()
        self.assertEqual(a, b)

    def test_from_points_and_save_load(self):
        m = shellfrag.Mesh(n_points=100, seed=2, placement="uniform")
        pts = m.vertices.tolist()
        m2 = shellfrag.Mesh.from_points(pts)
        self.assertEqual(m2.n_springs, 3 * 100 - 6)
        with tempfile.TemporaryDirectory() as d:
            p = os.path.join(d, "m.sfm")
            m.save(p)
            m3 = shellfrag.Mesh.load(p)
            self.assertEqual(m3.springs.tolist(), m.springs.tolist())

    def test_errors(self):
        with self.assertRaises(shellfrag.InvalidArgument) as cm:
            shellfrag.Mesh(n_points=3)
        self.assertIn("n_points=3", str(cm.exception))
        with self.assertRaises(TypeError):
            shellfrag.Mesh(n_pionts=10)
        with self.assertRaises(ValueError):
            shellfrag.Mesh(placement="hexagonal")
        with self.assertRaises(shellfrag.ShellfragError):
            shellfrag.Mesh.from_points([[0, 0, 1], [0, 0, 1], [1, 0, 0], [0, 1, 0]])
        with self.assertRaises(shellfrag.ShellfragError):
            shellfrag.Mesh.load("/nonexistent/file.sfm")


if __name__ == "__main__":
    unittest.main()
