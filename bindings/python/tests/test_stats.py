"""Statistics from Python against synthetic data with known answers."""
import math
import random
import unittest

import shellfrag
from shellfrag import stats


def L(v):
    return v.tolist() if hasattr(v, "tolist") else list(v)


def pareto(n, tau, xmin, seed):
    rng = random.Random(seed)
    return [xmin * (1.0 - rng.random()) ** (-1.0 / (tau - 1.0)) for _ in range(n)]


class TestStats(unittest.TestCase):
    def test_mass_summary(self):
        s = stats.mass_summary([1, 2, 3, 4])
        self.assertEqual(s["n_fragments"], 4)
        self.assertAlmostEqual(s["mmax_frac"], 0.4)
        self.assertAlmostEqual(s["m2nd_frac"], 0.3)
        self.assertAlmostEqual(s["mavg"], (1 + 4 + 9) / 6.0)
        self.assertAlmostEqual(stats.mass_summary([1, 2, 3, 4], include_largest=True)["mavg"], 3.0)
        with self.assertRaises(shellfrag.InvalidArgument):
            stats.mass_summary([1, float("nan")])

    def test_histogram_of_uniform_values_is_flat(self):
        rng = random.Random(1)
        x = [rng.uniform(1.0, 1024.0) for _ in range(20000)]
        h = stats.histogram(x, lo=1.0, hi=1024.0, base=2.0, n_realizations=2.0)
        self.assertEqual(len(L(h["lo"])), 10)
        self.assertEqual(sum(L(h["count"])), 20000)
        for d, e in zip(L(h["density"]), L(h["err"])):
            self.assertAlmostEqual(d, 20000 / 1023.0 / 2.0, delta=5 * e)  # 10000 per unit, 2 realizations

    def test_binned_mean(self):
        x = [1.0, 1.1, 4.0, 4.2]
        b = stats.binned_mean(x, [2 * v for v in x], lo=1.0, base=2.0)
        self.assertEqual(L(b["count"]), [2, 2])
        for xm, ym in zip(L(b["xmean"]), L(b["mean"])):
            self.assertAlmostEqual(ym, 2 * xm, places=12)

    def test_fit_loglog_exact_power(self):
        x = [1.0, 2.0, 4.0, 8.0, 16.0]
        f = stats.fit_loglog(x, [3 * v ** -1.5 for v in x])
        self.assertAlmostEqual(f["slope"], -1.5, places=12)
        self.assertAlmostEqual(f["intercept"], math.log(3), places=12)

    def test_mle_powerlaw_recovers_tau(self):
        x = pareto(5000, 1.6, 1.0, seed=2)
        f = stats.fit_powerlaw(x, xmin=1.0)
        self.assertLess(abs(f["tau"] - 1.6), 4 * f["tau_err"])
        self.assertAlmostEqual(f["tau_err"], (f["tau"] - 1) / math.sqrt(5000), places=12)
        g = stats.fit_powerlaw(x, n_bootstrap=0)  # x_min by KS
        self.assertLess(abs(g["tau"] - 1.6), 0.1)
        ls = stats.fit_powerlaw_ls(x, xmin=2.0, xmax=200.0)
        self.assertLess(abs(ls["tau"] - 1.6), 0.1)

    def test_cutoff_fit(self):
        # p(m) ~ m^-1.5 exp(-m/50) by rejection from the pure power law
        rng = random.Random(3)
        x = [m for m in pareto(60000, 1.5, 1.0, seed=4) if rng.random() < math.exp(-m / 50.0)]
        f = stats.fit_cutoff(x, 1.0)
        self.assertLess(abs(f["tau"] - 1.5), 4 * f["tau_err"] + 0.02)
        self.assertLess(abs(f["m_star"] - 50.0), 4 * f["m_star_err"] + 2.0)
        # integer data p(k) ~ k^-1.5 exp(-k/50), k >= 1, drawn exactly from the weights
        ks = list(range(1, 3000))
        ints = [float(k) for k in random.Random(5).choices(ks, [k ** -1.5 * math.exp(-k / 50.0) for k in ks],
                                                             k=20000)]
        d = stats.fit_cutoff(ints, 1, discrete=True)
        self.assertLess(abs(d["tau"] - 1.5), 4 * d["tau_err"] + 0.01)
        self.assertLess(abs(d["m_star"] - 50.0), 4 * d["m_star_err"] + 1.0)
        with self.assertRaises(shellfrag.InvalidArgument):
            stats.fit_cutoff([1.5] * 20, 1, discrete=True)

    def test_critical_point(self):
        xc = 0.3
        x = [0.35 + 0.05 * i for i in range(15)]
        y = [(v - xc) ** -0.66 for v in x]
        f = stats.fit_critical(x, y, side="above", n_bootstrap=20)
        self.assertAlmostEqual(f["xc"], xc, delta=2e-3)
        self.assertAlmostEqual(f["exponent_above"], 0.66, delta=0.01)
        with self.assertRaises(ValueError):
            stats.fit_critical(x, y, side="left")

    def collapse(self, delta, cutoff, step):
        curves, mavg = [], []
        for M in (10.0, 30.0, 100.0):
            m = [2.0 ** (k * step) for k in range(int(1 / step), int(12 / step))]
            F = [M ** -delta * (v / M) ** -1.3 * (math.exp(-v / M) if cutoff else 1.0) for v in m]
            curves.append((m, F))
            mavg.append(M)
        return stats.fit_collapse(curves, mavg)

    def test_collapse_recovers_delta(self):
        # straight in log-log: the linear interpolation is exact, so is delta
        f = self.collapse(1.6, False, 0.5)
        self.assertAlmostEqual(f["delta"], 1.6, delta=1e-9)
        xs, _ = f["scaled"][0]
        self.assertAlmostEqual(L(xs)[0], 2.0 / 10.0, places=12)
        # with the exponential cut-off only the interpolation error remains
        self.assertAlmostEqual(self.collapse(1.6, True, 0.125)["delta"], 1.6, delta=2e-3)

    def test_group_means_and_csv(self):
        g = stats.group_means([2, 1, 2, 1], [[1, 10], [3, 30], [3, 10], [5, float("nan")]])
        self.assertEqual([d["control"] for d in g], [1.0, 2.0])
        self.assertEqual(g[0]["mean"], [4.0, 30.0])
        self.assertEqual(g[0]["count"], [2, 1])
        self.assertAlmostEqual(g[1]["err"][0], 1.0)
        import os, tempfile
        with tempfile.TemporaryDirectory() as d:
            p = os.path.join(d, "t.csv")
            stats.write_csv(p, ["a", "b"], [[1, 2], [3, 4]], comment="test")
            with open(p) as fh:
                lines = fh.read().splitlines()
            self.assertEqual(lines[1], "a,b")
            self.assertEqual(len(lines), 4)


if __name__ == "__main__":
    unittest.main()
