"""Sweeps from Python: seeds, jobs, result files (round trip, corruption), scan and
analysis, cancellation and exceptions in the progress callback."""
import os
import tempfile
import unittest

import shellfrag
from shellfrag import sweep


def L(v):
    return v.tolist() if hasattr(v, "tolist") else list(v)


def small(**kw):
    kw.setdefault("n_nodes", 80)
    kw.setdefault("n_realizations", 2)
    return shellfrag.Sweep([0.02, 0.3], sim=dict(dt_safety=0.3, t_max=6.0), **kw)


class TestSweep(unittest.TestCase):
    @unittest.skipUnless("sf_sweep_parse_values" in shellfrag._protos.PROTOS, "library without it")
    def test_parse_values(self):
        self.assertEqual(sweep.parse_values("1:3:3"), [1.0, 2.0, 3.0])
        self.assertEqual(sweep.parse_values("0.5,2"), [0.5, 2.0])
        with self.assertRaises(shellfrag.InvalidArgument):
            sweep.parse_values("1:x")

    def test_definition(self):
        self.assertEqual(sweep.result_name(3, 12), "res_v0003_r0012.sfr")
        seeds = {sweep.seed(1, k, r) for k in range(5) for r in range(5)}
        self.assertEqual(len(seeds), 25)  # injective in (k, r)
        with small() as sw:
            self.assertEqual(sw.n_jobs, 4)
            self.assertEqual([sw.job(j) for j in range(4)], [(0, 0), (1, 0), (0, 1), (1, 1)])
            import math
            self.assertAlmostEqual(sw.controls[1], 0.5 * 4 * math.pi * 0.3 ** 2, places=12)  # E0 = M v0^2/2
            self.assertEqual(sw.hash, small().hash)
            self.assertNotEqual(sw.hash, small(base_seed=2).hash)
            # the mesh placement is part of the configuration, given by name
            self.assertEqual(sw.hash, small(placement="mindist", min_dist_frac=0.3).hash)
            self.assertNotEqual(sw.hash, small(placement="uniform").hash)
            self.assertNotEqual(sw.hash, small(min_dist_frac=0.5).hash)
        with self.assertRaises(shellfrag.InvalidArgument):
            shellfrag.Sweep([0.1, 0.1])
        with self.assertRaises(ValueError):
            shellfrag.Sweep([0.1], load="explosion")

    def test_run_scan_analyse(self):
        sw = small()
        with tempfile.TemporaryDirectory() as d:
            res = sw.run_job(1, 0, d)
            info = res.info()
            self.assertEqual((info["value_index"], info["realization"]), (1, 0))
            self.assertEqual(info["seed"], sweep.seed(1, 1, 0))
            self.assertAlmostEqual(sum(L(res.masses)), 4 * 3.141592653589793, places=9)
            self.assertTrue(sw.matches(res, 1, 0))
            self.assertFalse(sw.matches(res, 0, 0))
            path = os.path.join(d, sweep.result_name(1, 0))
            back = shellfrag.SweepResult.load(path)
            self.assertEqual(L(back.masses), L(res.masses))
            ens, rep = sw.scan(d)
            self.assertEqual((rep["ok"], rep["missing"], len(ens)), (1, 3, 1))
            self.assertEqual(rep["status"], ["missing", "ok", "missing", "missing"])
            for j in range(sw.n_jobs):
                k, r = sw.job(j)
                if (k, r) != (1, 0):
                    sw.run_job(k, r, d)
            with open(os.path.join(d, sweep.result_name(0, 1)), "r+b") as fh:  # corrupt one
                fh.seek(60)
                fh.write(b"\xff\xff")
            ens, rep = sw.scan(d)
            self.assertEqual((rep["ok"], rep["corrupt"]), (3, 1))
            self.assertEqual(len(rep["problems"]), 1)
            self.assertEqual(rep["problems"][0][1], "corrupt")
            s = sw.analyse(ens, d)
            self.assertEqual(s["n_realizations"], 3)
            self.assertTrue(os.path.exists(os.path.join(d, "order_parameters.csv")))
            with self.assertRaises(shellfrag.FormatError):
                shellfrag.SweepResult.from_bytes(b"SFSWEEP\0 truncated")

    def test_progress_cancel_and_exception(self):
        sw = small()
        self.assertIsNone(sw.run_job(0, 0, progress=lambda p: True, every=10))

        def boom(p):
            raise KeyError("from the callback")

        with self.assertRaises(KeyError):
            sw.run_job(0, 0, progress=boom, every=10)
        self.assertIsNotNone(sw.run_job(0, 0, progress=lambda p: None, every=10))


if __name__ == "__main__":
    unittest.main()
