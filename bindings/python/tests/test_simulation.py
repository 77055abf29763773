"""Simulation from Python: analytic two-node oscillation, callbacks, checkpoints, views."""
import gc
import math
import os
import tempfile
import unittest

import shellfrag


def two_nodes(m1=1.0, m2=3.0, k=2.0, **options):
    options.setdefault("zeta", 0.0)
    options.setdefault("eps_c", 5.0)  # never breaks
    return shellfrag.Simulation.from_network([[0, 0, 0], [1, 0, 0]], [m1, m2], [[0, 1]], [k], **options)


def extension(sim):
    (x0, y0, z0), (x1, y1, z1) = sim.positions.tolist()
    return math.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2 + (z1 - z0) ** 2) - 1.0


class TestSimulation(unittest.TestCase):
    def test_two_node_period(self):
        m1, m2, k = 1.0, 3.0, 2.0
        mu = m1 * m2 / (m1 + m2)
        with two_nodes(m1, m2, k, dt_safety=0.02) as s:
            s.set_velocities([[-0.003, 0, 0], [0.001, 0, 0]])
            prev, tprev, first, last, crossings = extension(s), 0.0, None, None, 0
            while s.time < 30:
                s.step(1)
                e, t = extension(s), s.time
                if prev < 0 <= e:
                    tc = tprev + (t - tprev) * (-prev) / (e - prev)
                    if first is None:
                        first = tc
                    else:
                        last, crossings = tc, crossings + 1
                prev, tprev = e, t
            self.assertGreaterEqual(crossings, 3)
            self.assertAlmostEqual((last - first) / crossings / (2 * math.pi * math.sqrt(mu / k)), 1.0, delta=1e-3)
            # velocity Verlet: the energy error stays bounded, ~ (omega dt)^2 / 8
            e = s.energy()
            self.assertLess(abs(e["balance_error"]), 1e-3 * e["input"])

    def test_spring_breaks_above_threshold(self):
        with two_nodes(1, 1, 0.01, eps_c=0.01, dt_safety=0.05) as s:
            s.set_velocities([[-0.01, 0, 0], [0.01, 0, 0]])
            while s.n_broken == 0 and s.time < 100:
                s.step(10)
            self.assertEqual(s.broken.tolist(), [1])
            (b,) = s.breaks()
            self.assertEqual(b["spring"], 0)
            self.assertGreater(b["strain"], 0.01)
            f = s.fragments()
            self.assertEqual(len(f), 2)
            self.assertEqual(f.node_fragment.tolist(), [0, 1])

    def test_callback_true_cancels_and_resumes(self):
        seen = []
        with two_nodes() as s:
            s.set_progress(lambda p: seen.append(p.step) or p.step >= 30, every=10)
            self.assertFalse(s.step(100))
            self.assertEqual(s.steps, 30)
            self.assertEqual(seen, [10, 20, 30])
            s.set_progress(None)
            self.assertTrue(s.step(70))
            self.assertEqual(s.steps, 100)

    def test_callback_exception_is_reraised(self):
        class Boom(Exception):
            pass

        def cb(p):
            if p.step == 20:
                raise Boom("at step %d" % p.step)

        with two_nodes() as s:
            s.set_progress(cb, every=5)
            with self.assertRaises(Boom) as cm:
                s.step(1000)
            self.assertIn("at step 20", str(cm.exception))
            self.assertEqual(s.steps, 20)  # consistent, resumable
            s.set_progress(None)
            self.assertTrue(s.step(5))

    def test_freed_on_del_with_a_callback(self):
        import weakref
        s = two_nodes()
        s.set_progress(lambda p: False, every=1)
        s.step(3)
        r = weakref.ref(s)
        del s  # no reference cycle through the callback: freed without the collector
        self.assertIsNone(r())

    def test_request_stop_from_callback_and_run_progress(self):
        with two_nodes(stop_rule="tmax", t_max=50.0) as s:
            def cb(p):
                if p.step >= 40:
                    s.request_stop()
            self.assertFalse(s.run(progress=cb, every=20))
            self.assertEqual(s.steps, 40)
            s.set_progress(None)
            self.assertTrue(s.run())
            self.assertGreaterEqual(s.time, 50.0 - s.dt)

    def test_output_files(self):
        mesh = shellfrag.Mesh(n_points=60, seed=2)
        with shellfrag.Simulation(mesh, v0=0.05) as s, tempfile.TemporaryDirectory() as d:
            s.set_output(d, vtp_every=10, csv_every=5)
            s.step(20)
            s.set_output(None)
            names = sorted(os.listdir(d))
            self.assertIn("sim.pvd", names)
            self.assertIn("series.csv", names)
            f = s.fragments()
            s.write_vtp(os.path.join(d, "frag.vtp"), labels=f.node_fragment)
            f.write_csv(os.path.join(d, "frag.csv"))
            with open(os.path.join(d, "frag.csv")) as fh:
                self.assertEqual(len([l for l in fh if l[0].isdigit()]), len(f))
            with self.assertRaises(shellfrag.InvalidArgument):
                s.write_vtp(os.path.join(d, "bad.vtp"), labels=[0, 1])

    def test_checkpoint_continues_bitwise(self):
        mesh = shellfrag.Mesh(n_points=150, seed=4)
        with shellfrag.Simulation(mesh, v0=0.08, seed=2) as a, tempfile.TemporaryDirectory() as d:
            a.step(200)
            path = os.path.join(d, "s.sfs")
            a.save(path)
            b = shellfrag.Simulation.load(path, mesh)
            with open(path, "rb") as fh:
                c = shellfrag.Simulation.from_bytes(fh.read(), mesh)
            for s in (a, b, c):
                s.step(300)
            self.assertEqual(a.positions.tolist(), b.positions.tolist())
            self.assertEqual(a.positions.tolist(), c.positions.tolist())
            self.assertEqual(a.broken.tolist(), b.broken.tolist())
            self.assertGreater(a.n_broken, 0)
            self.assertEqual(a.fragments().summary(), b.fragments().summary())
            with self.assertRaises(shellfrag.FormatError):
                shellfrag.Simulation.from_bytes(b"not a checkpoint at all, really not")

    def test_impact_mesh_views_and_energy(self):
        mesh = shellfrag.Mesh(n_points=120, seed=1)
        s = shellfrag.Simulation(mesh, v0=0.01, eps_c=1.0)
        self.assertEqual(s.n_nodes, 120)
        self.assertEqual(s.n_springs, mesh.n_springs)
        # radial velocity v0 x/|x| on every node, so E_kin = M v0^2 / 2
        e = s.energy()
        self.assertAlmostEqual(e["kinetic"], 0.5 * sum(s.masses.tolist()) * 0.01 ** 2, places=12)
        self.assertAlmostEqual(s.breathing_omega, math.sqrt(2.0), places=12)
        self.assertLessEqual(s.dt, s.dt_limit)
        x = s.positions
        del s
        gc.collect()
        self.assertEqual(len(x.tolist()), 120)  # the view keeps the simulation alive
        with self.assertRaises((ValueError, TypeError)):
            x[0, 0] = 1.0

    def test_errors(self):
        mesh = shellfrag.Mesh(n_points=50, seed=1)
        with self.assertRaises(shellfrag.InvalidArgument) as cm:
            shellfrag.Simulation(mesh, eps_c=-1.0)
        self.assertIn("eps_c", str(cm.exception))
        with self.assertRaises(TypeError):
            shellfrag.Simulation(mesh, eps=0.1)
        with self.assertRaises(ValueError):
            shellfrag.Simulation(mesh, threshold_rule="gaussian")
        with self.assertRaises(shellfrag.InvalidArgument):
            two_nodes(m1=-1.0)
        s = two_nodes()
        with self.assertRaises(shellfrag.InvalidArgument):
            s.set_positions([[0, 0, 0]])
        s.close()
        with self.assertRaises(ValueError):
            s.step()


if __name__ == "__main__":
    unittest.main()
