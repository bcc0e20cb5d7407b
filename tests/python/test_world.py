"""The engine from Python: a World from a specimen, step(n), the measures, copies of the spheres'
state, the wall servo, checkpoints and packings; the GIL is released while it steps, and the
thread count does not change a bit."""
import os
import shutil
import tempfile
import threading
import tomllib
import unittest

import numpy as np

import grainlab
from support import SMALL_STUDY


class WorldFromSpecimen(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="grainlab-py-world-")
        with open(SMALL_STUDY, "rb") as f:
            d = tomllib.load(f)
        del d["tests"]["undrained"]
        d["shear"]["final_strain"] = 0.001
        run = grainlab.Study(d).run(os.path.join(cls.tmp, "s"), progress=False)
        cls.ckpt = os.path.join(run.tests[0].dir, "specimen.ckpt")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def world(self):
        return grainlab.World.load(self.ckpt)

    def test_arrays_are_copies_with_shapes_and_units(self):
        w = self.world()
        n = len(w)
        self.assertEqual(n, 80)
        x, v, r = w.positions, w.velocities, w.radii
        self.assertEqual(x.shape, (n, 3))
        self.assertEqual(v.shape, (n, 3))
        self.assertEqual(r.shape, (n,))
        self.assertTrue(np.all((r > 0.2e-3) & (r < 1e-3)))  # metres: d50 = 0.9 mm
        walls = w.walls
        self.assertTrue(np.all(x > walls["lo_m"]) and np.all(x < walls["hi_m"]))
        x[:] = 0  # a copy: the World is not changed
        self.assertFalse(np.all(w.positions == 0))

    def test_measures(self):
        w = self.world()
        m = w.measure()
        self.assertEqual(m["love_weber_stress_Pa"].shape, (3, 3))
        self.assertEqual(m["boundary_stress_Pa"].shape, (3,))
        p = m["boundary_stress_Pa"].mean()
        self.assertAlmostEqual(p / 400e3, 1, delta=0.05)  # consolidated at p0' = 400 kPa (Pa here)
        self.assertAlmostEqual(np.trace(m["love_weber_stress_Pa"]) / 3 / p, 1, delta=0.1)
        self.assertAlmostEqual(m["coordination"], 2 * m["contacts"] / len(w))  # Z = 2C/N
        self.assertGreater(m["coordination"], 2)
        self.assertGreater(m["void_ratio"], 0.3)
        self.assertAlmostEqual(m["volume_m3"], w.volume)
        self.assertTrue(np.array_equal(m["boundary_stress_Pa"], w.boundary_stress()))

    def test_step_advances_time_and_thread_count_changes_no_bit(self):
        a, b = self.world(), self.world()
        self.assertEqual(a.state_hash(), b.state_hash())
        b.threads = 2
        t0, s0 = a.time, a.step_count
        a.step(300)
        b.step(300)
        self.assertEqual(a.step_count, s0 + 300)
        self.assertAlmostEqual(a.time - t0, 300 * a.time_step, delta=1e-12)
        self.assertEqual(a.state_hash(), b.state_hash())

    def test_the_gil_is_released_while_stepping(self):
        w = self.world()
        ticks = []
        done = threading.Event()

        def count():
            while not done.is_set():
                ticks.append(1)
                done.wait(0.001)

        t = threading.Thread(target=count)
        t.start()
        before = len(ticks)
        w.step(20000)
        during = len(ticks) - before
        done.set()
        t.join()
        self.assertGreater(during, 5, "another Python thread ran while step() ran")

    def test_servo_targets(self):
        w = self.world()
        target = 300e3  # unload from 400 kPa to 300 kPa on every axis
        w.set_servo((target, target, target))
        w.step(20000)
        s = w.boundary_stress()
        self.assertTrue(np.all(np.abs(s / target - 1) < 0.05), s)
        w.set_servo((target, target, None))  # z under strain control: its walls keep the set velocity
        w.hold()
        w.set_wall_velocity("z-", 0.001)
        w.set_wall_velocity("z+", -0.001)
        lz = w.boundary_lengths()[2]
        w.step(2000)
        self.assertAlmostEqual(lz - w.boundary_lengths()[2], 0.002 * 2000 * w.time_step, delta=1e-12)
        self.assertEqual(list(w.walls["velocity_m_per_s"][4:]), [0.001, -0.001])
        with self.assertRaises(grainlab.Error):
            w.set_servo((1, 2))
        with self.assertRaises(grainlab.Error):
            w.set_wall_velocity("z", 1)

    def test_checkpoint_and_packing_round_trip(self):
        w = self.world()
        w.step(100)
        p = os.path.join(self.tmp, "w.ckpt")
        w.save_checkpoint(p)
        with self.assertRaises(grainlab.Error):
            w.save_checkpoint(p)  # never overwritten
        w2 = grainlab.World.load(p)
        self.assertEqual(w.state_hash(), w2.state_hash())
        w.step(50)
        w2.step(50)
        self.assertEqual(w.state_hash(), w2.state_hash())
        txt = os.path.join(self.tmp, "w.txt")
        w.export_packing(txt)
        pk = grainlab.read_packing(txt)
        self.assertEqual(pk["centres_m"].shape, (80, 3))
        np.testing.assert_allclose(pk["radii_m"], w.radii, rtol=1e-12)
        np.testing.assert_allclose(pk["centres_m"], w.positions, rtol=1e-12)
        w3 = grainlab.World.from_packing(txt, material={"mu": 0.3})
        self.assertEqual(len(w3), 80)
        with self.assertRaises(grainlab.Error) as e:
            grainlab.World.from_packing(txt, material={"muu": 0.3})
        self.assertIn("unknown key 'material.muu'", str(e.exception))


if __name__ == "__main__":
    unittest.main()
