"""The examples in examples/python run (small settings) and write their data; the figure is made
when Matplotlib is installed and otherwise reported as skipped."""
import importlib.util
import os
import subprocess
import sys
import unittest

import numpy as np

from support import SOURCE, TempDirCase

EXAMPLES = os.path.join(SOURCE, "examples", "python")
HAVE_MPL = importlib.util.find_spec("matplotlib") is not None


class Examples(TempDirCase):
    def run_example(self, name, out):
        p = subprocess.run([sys.executable, os.path.join(EXAMPLES, name), "--small", "-o", out],
                           capture_output=True, text=True, timeout=600)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        if HAVE_MPL:
            self.assertIn("figure: ", p.stdout)
        else:
            self.assertIn("figure skipped", p.stdout)
        return p.stdout

    def test_table2_quick(self):
        out = self.path("t2")
        text = self.run_example("table2_quick.py", out)
        self.assertIn("test1", text)  # the study table
        with open(os.path.join(out, "table2_q.csv")) as f:
            lines = f.read().splitlines()
        self.assertEqual(lines[0], "test,eps_a,q_kPa,p_kPa")
        self.assertEqual({l.split(",")[0] for l in lines[1:]}, {f"test{k}" for k in range(1, 6)})
        self.assertEqual(os.path.exists(os.path.join(out, "table2_q.png")), HAVE_MPL)

    def test_engine_script(self):
        out = self.path("eng")
        self.run_example("engine_script.py", out)
        data = np.loadtxt(os.path.join(out, "engine_shear.csv"), delimiter=",", skiprows=1)
        self.assertEqual(data.shape[1], 6)
        self.assertTrue(np.all(np.diff(data[:, 0]) > 0))  # eps_a grows
        self.assertGreater(data[-1, 1], 0)               # a positive deviator stress in compression
        self.assertEqual(os.path.exists(os.path.join(out, "engine_shear.png")), HAVE_MPL)


if __name__ == "__main__":
    unittest.main()
