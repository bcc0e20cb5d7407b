"""Ctrl-C in a run from Python: SIGINT stops the test at its next check, leaves its checkpoint as
the CLI does and raises KeyboardInterrupt; a run with resume=True finishes it, and its history is
bit-identical to an uninterrupted CLI run."""
import os
import signal
import subprocess
import sys
import time
import tomllib
import unittest

import grainlab
from support import SMALL_STUDY, TempDirCase, bits, cli, read_csv_columns


def long_study(path):
    """The small study's drained test, sheared long enough (a few seconds) to be interrupted."""
    with open(SMALL_STUDY) as f:
        text = f.read()
    text = text.replace("final_strain = 0.004", "final_strain = 0.02")  # jobs = 2: one thread per test
    text = text[:text.index("[tests.undrained]")]
    with open(path, "w") as f:
        f.write(text)


class CtrlC(TempDirCase):
    def test_sigint_leaves_a_checkpoint_and_resume_finishes_bit_identically(self):
        study = self.path("long.toml")
        long_study(study)
        out = self.path("run")
        test_dir = os.path.join(out, "drained")
        code = f"import grainlab; grainlab.Study({study!r}).run({out!r}, progress=False)"
        p = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True)
        # Interrupt as the shear starts (run.json is written when the consolidated specimen is saved;
        # the shear to 2 % takes about a second on an idle core, so the signal comes well before its end).
        t0 = time.time()
        while not os.path.exists(os.path.join(test_dir, "run.json")) and p.poll() is None and time.time() - t0 < 60:
            time.sleep(0.02)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
        self.assertNotEqual(p.returncode, 0, err)
        self.assertIn("KeyboardInterrupt", err)
        self.assertIn("interrupted; checkpoints are in", err)
        self.assertFalse(os.path.exists(os.path.join(test_dir, "summary.json")), "finished before the signal")
        # What the CLI leaves on SIGINT: the shear checkpoint (or, stopped before its first check, the
        # saved specimen the shear starts from).
        left = set(os.listdir(test_dir))
        self.assertTrue("shear.checkpoint" in left or {"specimen.ckpt", "run.json"} <= left, left)

        # Without resume the unfinished test is not touched: reported as the CLI reports it.
        again = grainlab.Study(study).run(out, progress=False)
        self.assertEqual(again.tests[0].status, "failed")
        self.assertIn("holds an unfinished test", again.tests[0].error)
        self.assertEqual(set(os.listdir(test_dir)), left)

        run = grainlab.Study(study).run(out, resume=True, progress=False)
        self.assertEqual(run.tests[0].status, "finished")
        rc, _, e = cli("study", study, "-o", self.path("cli"))
        self.assertEqual(rc, 0, e)
        ref = read_csv_columns(self.path("cli", "drained", "history.csv"))
        h = run.tests[0].history
        for name, col in ref.items():
            self.assertEqual(bits(h[name]), bits(col), name)


if __name__ == "__main__":
    unittest.main()
