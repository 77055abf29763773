"""The binary break-up model from Python: tau = 2 + ln p / ln 2, exact rectangle shapes."""
import math
import unittest

import shellfrag


def L(v):
    return v.tolist() if hasattr(v, "tolist") else list(v)


class TestBreakup(unittest.TestCase):
    def test_tau_matches_theory(self):
        for p in (0.6, 0.75):
            with shellfrag.Breakup(p=p, generations=20, n_initial=2000, seed=3) as b:
                r = b.run().results()
                self.assertAlmostEqual(r["tau_theory"], 2 + math.log(p) / math.log(2), places=12)
                self.assertLess(abs(r["tau"] - r["tau_theory"]), 0.05, r)
                self.assertEqual(r["mass_final"], r["mass_initial"])

    def test_tables_and_fragments(self):
        b = shellfrag.Breakup(p=0.7, generations=12, n_initial=300, aspect_ratio=1.0,
                              initial_mass="fixed").run()
        n = b.n_fragments
        self.assertEqual(sum(L(b.generation_counts())), n)
        t = b.table("mass")
        self.assertEqual(sum(L(t["count"])), n)
        mass = L(b.fragments("mass"))
        gen = L(b.fragments("generation"))
        self.assertEqual(len(mass), n)
        for m, g in zip(mass, gen):  # fixed m0 = 1: m = 2^-g exactly
            self.assertEqual(m, 2.0 ** -g)
        a, bb, s = L(b.fragments("a")), L(b.fragments("b")), L(b.fragments("s"))
        for x, y, z in zip(a[:50], bb[:50], s[:50]):
            self.assertAlmostEqual(z, (x + y) * math.sqrt(x * x + y * y) / (math.sqrt(3) * x * y), places=12)
        self.assertEqual(len(L(b.fragments("rg", first=n - 3))), 3)
        mm = b.table("mean_mass")
        self.assertEqual(len(L(mm["mean"])), len(L(mm["center"])))

    def test_rectangle(self):
        sq = shellfrag.rectangle(1.0, 1.0)
        self.assertAlmostEqual(sq["s"], 2 * math.sqrt(2) / math.sqrt(3), places=14)
        self.assertAlmostEqual(sq["rg"], math.sqrt(2) / (2 * math.sqrt(3)), places=14)
        with self.assertRaises(shellfrag.InvalidArgument):
            shellfrag.rectangle(0.0, 1.0)

    def test_errors(self):
        with self.assertRaises(shellfrag.InvalidArgument) as cm:
            shellfrag.Breakup(p=1.5)
        self.assertIn("p=", str(cm.exception))
        with self.assertRaises(ValueError):
            shellfrag.Breakup(mode="lazy")
        b = shellfrag.Breakup(generations=5, n_initial=10)
        with self.assertRaises(shellfrag.StateError):
            b.results()
        s = shellfrag.Breakup(generations=5, n_initial=10, mode="stream").run()
        with self.assertRaises(shellfrag.StateError):
            s.fragments("mass")
        self.assertEqual(s.options()["mode"], shellfrag.breakup.ENUMS["mode"]["stream"])


if __name__ == "__main__":
    unittest.main()
