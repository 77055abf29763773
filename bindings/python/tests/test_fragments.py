"""Fragments of hand-made graphs and of a broken mesh, against exact values."""
import gc
import math
import unittest

import shellfrag


def L(v):
    return v.tolist() if hasattr(v, "tolist") else list(v)


class TestFragments(unittest.TestCase):
    def chain(self):
        # 0 - 1 - 2 | 3 - 4 - 5 along x, edge (2, 3) broken; masses 1, 1, 1, 2, 2, 2
        x = [[float(i), 0.0, 0.0] for i in range(6)]
        edges = [[i, i + 1] for i in range(5)]
        return shellfrag.Fragments.from_graph([1, 1, 1, 2, 2, 2], x, edges, broken=[0, 0, 1, 0, 0],
                                              edge_weight=[1, 1, 0.5, 1, 1])

    def test_chain(self):
        with self.chain() as f:
            self.assertEqual(len(f), 2)
            self.assertEqual(f.n_nodes, 6)
            self.assertEqual(L(f.masses), [6.0, 3.0])  # heaviest first
            self.assertEqual(L(f.node_fragment), [1, 1, 1, 0, 0, 0])
            self.assertEqual(L(f.node_counts), [3, 3])
            self.assertEqual(L(f.first_nodes), [3, 0])
            self.assertEqual(L(f.com_initial), [[4.0, 0, 0], [1.0, 0, 0]])
            # three equal masses at spacing 1: R_g^2 = 2/3
            for rg in L(f.rg_initial):
                self.assertAlmostEqual(rg, math.sqrt(2.0 / 3.0), places=14)
            self.assertEqual(L(f.fracture_area), [0.5, 0.5])
            self.assertEqual(L(f.broken_boundary), [1, 1])
            S = L(f.shape)
            self.assertAlmostEqual(S[0], math.sqrt(2.0 / 3.0) * 0.5 / 6.0, places=14)
            g = L(f.gyration_initial)[0]
            self.assertAlmostEqual(g[0], 2.0 / 3.0, places=14)
            self.assertAlmostEqual(g[1], 0.0, places=14)
            s = f.summary()
            self.assertEqual(s["n_fragments"], 2)
            self.assertEqual(s["n_broken"], 1)
            self.assertAlmostEqual(s["mmax_frac"], 6.0 / 9.0, places=14)
            self.assertAlmostEqual(s["mavg_with_largest"], (36 + 9) / 9.0, places=14)
            self.assertAlmostEqual(s["mavg"], 3.0, places=14)  # without the largest

    def test_velocities_momentum_energy(self):
        f = shellfrag.Fragments.from_graph([1, 3], [[0, 0, 0], [1, 0, 0]], [[0, 1]],
                                           velocities=[[1, 0, 0], [0, 2, 0]])
        self.assertEqual(len(f), 1)
        self.assertEqual(L(f.momentum), [[1.0, 6.0, 0.0]])
        self.assertEqual(L(f.kinetic_energy), [0.5 + 6.0])

    def test_no_edges_every_node_a_fragment(self):
        f = shellfrag.Fragments.from_graph([3, 1, 2], [[0, 0, 0]] * 3)
        self.assertEqual(L(f.masses), [3.0, 2.0, 1.0])
        self.assertEqual(f.summary()["n_dust"], 3)

    def test_mesh_all_broken_and_none_broken(self):
        mesh = shellfrag.Mesh(n_points=200, seed=5)
        whole = shellfrag.Fragments.from_mesh(mesh, [0] * mesh.n_springs)
        self.assertEqual(len(whole), 1)
        self.assertAlmostEqual(whole.summary()["mass_total"], 4 * math.pi, places=9)
        dust = shellfrag.Fragments.from_mesh(mesh, [1] * mesh.n_springs, thickness=2.0)
        self.assertEqual(len(dust), 200)
        self.assertAlmostEqual(sum(L(dust.masses)), 8 * math.pi, places=9)
        # every spring is on two boundaries: sum of A = 2 h sum(w)
        self.assertAlmostEqual(sum(L(dust.fracture_area)), 4.0 * sum(L(mesh.spring_dual_lengths)), places=9)

    def test_view_keeps_owner_alive(self):
        m = self.chain().masses
        gc.collect()
        self.assertEqual(L(m), [6.0, 3.0])

    def test_errors(self):
        with self.assertRaises(shellfrag.InvalidArgument):
            shellfrag.Fragments.from_graph([1, -1], [[0, 0, 0], [1, 0, 0]])
        with self.assertRaises(shellfrag.InvalidArgument):
            shellfrag.Fragments.from_graph([1, 1], [[0, 0, 0], [1, 0, 0]], [[0, 5]])
        with self.assertRaises(ValueError):
            shellfrag.Fragments.from_graph([1, 1], [[0, 0, 0]])
        with self.assertRaises(ValueError):
            shellfrag.Fragments.from_mesh(shellfrag.Mesh(n_points=20), [0, 1])
        with self.assertRaises(TypeError):
            shellfrag.Fragments.from_graph([1], [[0, 0, 0]], dust=3)


if __name__ == "__main__":
    unittest.main()
