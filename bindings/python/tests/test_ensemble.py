"""The ensemble (sf_ensemble) from Python: means, pooled histograms, order independence,
critical point and collapse on synthetic realizations with known answers."""
import math
import unittest

import shellfrag


def L(v):
    return v.tolist() if hasattr(v, "tolist") else list(v)


class TestEnsemble(unittest.TestCase):
    def test_means_and_histogram(self):
        with shellfrag.Ensemble() as ens:
            self.assertEqual(ens.add(1.0, [1, 2, 3, 4]), 0)
            self.assertEqual(ens.add(1.0, [2, 2, 6]), 1)
            ens.add(2.0, shellfrag.Fragments.from_graph([1, 1], [[0, 0, 0], [1, 0, 0]]))
            self.assertEqual(len(ens), 3)
            self.assertIn((1.0, 1), ens)
            self.assertEqual(ens.controls(), [1.0, 2.0])
            m = ens.means()
            self.assertEqual([d["control"] for d in m], [1.0, 2.0])
            self.assertAlmostEqual(m[0]["mmax_frac"], (0.4 + 0.6) / 2, places=14)
            self.assertAlmostEqual(m[0]["mmax_frac_err"], 0.1, places=14)  # sd / sqrt(2)
            self.assertEqual(m[0]["n"], 2)
            self.assertAlmostEqual(m[0]["mavg"], ((1 + 4 + 9) / 6.0 + (4 + 4) / 4.0) / 2, places=14)
            h = ens.histogram(1.0, lo=0.5, base=2.0)
            self.assertEqual(sum(L(h["count"])), 7)
            self.assertEqual(sorted(L(ens.values(shellfrag.ensemble.POOLED))), [1, 1, 1, 2, 2, 2, 3, 4, 6])
            with self.assertRaises(shellfrag.NotFound):
                ens.histogram(3.0)
            with self.assertRaises(shellfrag.InvalidArgument):
                ens.add(1.0, [1, 2], realization=0)  # duplicate key
            self.assertEqual(len(ens), 3)

    def test_order_independent_merge(self):
        rows = [(0.5 + 0.1 * i, [1.0 + i, 2.0, 0.5 * i + 0.1]) for i in range(6)]
        a, b, c = shellfrag.Ensemble(), shellfrag.Ensemble(), shellfrag.Ensemble()
        for x, m in rows:
            a.add(x, m)
        for x, m in reversed(rows[:3]):
            b.add(x, m)
        for x, m in rows[3:]:
            c.add(x, m)
        b.merge(c)
        self.assertEqual(a.means(), b.means())
        self.assertEqual(a.realizations(), b.realizations())

    def test_critical_point(self):
        # M_max/M_tot = (x - 0.5)^-0.66 / 10 exactly: one heavy fragment plus many equal ones
        ens2 = shellfrag.Ensemble()
        for i in range(12):
            x = 0.6 + 0.1 * i
            y = (x - 0.5) ** -0.66 / 10.0
            n = int(round(1 / y))
            ens2.add(x, [y] + [(1 - y) / n] * n)
        f = ens2.critical(side="above", n_bootstrap=10)
        self.assertAlmostEqual(f["xc"], 0.5, delta=0.01)
        self.assertAlmostEqual(f["alpha_mmax"], 0.66, delta=0.03)

    def test_collapse(self):
        ens = shellfrag.Ensemble(dust_mass=0.0)
        for M in (8.0, 32.0):
            # masses 2^k with counts ~ M^-delta (m/M)^-1.5 exp(-m/M) * width: exact collapse
            masses = []
            for k in range(0, 9):
                m = 2.0 ** k
                n = int(round(2e5 * M ** -1.0 * (m / M) ** -1.5 * math.exp(-m / M) * m))
                masses += [m] * n
            ens.add(M, [1e9] + masses)  # one huge fragment: the largest, excluded from <M>
        f = ens.collapse(lo=0.75, base=2.0)
        # <M> is M2/M1 of the synthetic masses, not M itself, so only the plumbing is exact
        self.assertTrue(math.isfinite(f["delta"]) and f["n_pairs"] > 0)
        self.assertEqual(set(L(f["curves"]["control"])), {8.0, 32.0})


if __name__ == "__main__":
    unittest.main()
