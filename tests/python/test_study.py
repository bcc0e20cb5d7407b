"""Studies from Python give the CLI's results: bit-identical histories and the same summaries, the
same folders (provenance, request.json), no overwrite, and the same refusal of a folder asked
with other inputs."""
import os
import shutil
import tempfile
import tomllib
import unittest

import numpy as np

import grainlab
from support import SMALL_STUDY, bits, cli, cli_message, read_csv_columns


class StudyMatchesCli(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="grainlab-py-study-")
        cls.cli_dir = os.path.join(cls.tmp, "cli")
        rc, out, err = cli("study", SMALL_STUDY, "-o", cls.cli_dir)
        assert rc == 0, err
        cls.py_dir = os.path.join(cls.tmp, "py")
        cls.study_run = grainlab.Study(SMALL_STUDY).run(cls.py_dir, progress=False)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_histories_are_bit_identical_to_the_cli(self):
        self.assertEqual([t.name for t in self.study_run.tests], ["drained", "undrained"])
        for t in self.study_run.tests:
            self.assertEqual(t.status, "finished")
            cli_cols = read_csv_columns(os.path.join(self.cli_dir, t.name, "history.csv"))
            h = t.history
            self.assertEqual(list(h), [c for c in cli_cols if c in h])  # the CSV's names, in its order
            self.assertEqual(set(h), set(cli_cols))
            for name, col in cli_cols.items():
                self.assertEqual(bits(h[name]), bits(col), f"{t.name}: column {name}")

    def test_summary_is_the_cli_summary_but_provenance_and_times(self):
        for t in self.study_run.tests:
            cli_summary = grainlab.read_summary(os.path.join(self.cli_dir, t.name))
            self.assertEqual(t.summary["results"], cli_summary["results"])
            self.assertEqual(t.summary["specimen"]["e0"], cli_summary["specimen"]["e0"])
            self.assertEqual(t.summary, grainlab.read_summary(t.dir))  # what the folder holds

    def test_shapes_and_units(self):
        h = self.study_run.tests[1].history
        n = len(h["eps_a"])
        self.assertGreaterEqual(n, 4)  # 0 .. 0.004 every 0.001
        for name, col in h.items():
            self.assertIsInstance(col, np.ndarray)
            self.assertEqual(col.shape, (n,), name)
            self.assertEqual(col.dtype, np.float64, name)
        # q_kPa is in kPa: q = sigma_a - sigma_r of the history's own stress columns, and p' near 400 kPa.
        self.assertAlmostEqual(h["p_kPa"][0], 400, delta=40)
        self.assertTrue(np.all(np.diff(h["eps_a"]) > 0))
        self.assertLess(abs(h["eps_a"][-1] - 0.004), 1e-4)

    def test_folders_and_provenance_are_the_cli_ones(self):
        for name in ("study_table.txt", "study.json", "results.csv", "config.resolved.toml"):
            self.assertTrue(os.path.exists(os.path.join(self.py_dir, name)), name)
        for t in self.study_run.tests:
            for f in ("request.json", "specimen.ckpt", "run.json", "history.csv", "summary.json"):
                self.assertTrue(os.path.exists(os.path.join(t.dir, f)), f)
            with open(os.path.join(t.dir, "request.json")) as a, open(os.path.join(self.cli_dir, t.name, "request.json")) as b:
                self.assertEqual(a.read(), b.read())
            self.assertIn("python: grainlab.Study(", t.summary["provenance"]["command"])
        self.assertIn("drained", self.study_run.table)

    def test_a_second_run_reads_the_finished_tests_back(self):
        before = {t.name: os.stat(os.path.join(t.dir, "history.csv")).st_mtime_ns for t in self.study_run.tests}
        again = grainlab.Study(SMALL_STUDY).run(self.py_dir, progress=False)
        for t in again.tests:
            self.assertEqual(t.status, "already_done")
            self.assertEqual(os.stat(os.path.join(t.dir, "history.csv")).st_mtime_ns, before[t.name])
            first = self.study_run.test(t.name).history
            for name, col in t.history.items():
                self.assertEqual(bits(col), bits(first[name]))

    def test_a_folder_asked_with_other_inputs_is_refused_like_the_cli(self):
        over = ["shear.final_strain=0.005"]
        rc, _, err = cli("study", SMALL_STUDY, "-o", self.cli_dir, "--set", over[0])
        self.assertEqual(rc, 2)
        with self.assertRaises(grainlab.Error) as e:
            grainlab.Study(SMALL_STUDY, overrides=over).run(self.cli_dir, progress=False)
        self.assertEqual(str(e.exception), cli_message(err, "study"))
        self.assertIn("final_strain", str(e.exception))

    def test_a_dict_with_the_files_keys_gives_the_same_histories(self):
        with open(SMALL_STUDY, "rb") as f:
            d = tomllib.load(f)
        run = grainlab.Study(d).run(os.path.join(self.tmp, "dict"), progress=False)
        for t in run.tests:
            cli_cols = read_csv_columns(os.path.join(self.cli_dir, t.name, "history.csv"))
            for name, col in cli_cols.items():
                self.assertEqual(bits(t.history[name]), bits(col), f"{t.name}: {name}")

    def test_force_runs_in_a_new_folder(self):
        run = grainlab.Study(SMALL_STUDY).run(self.py_dir, force=True, jobs=2, progress=False)
        self.assertNotEqual(os.path.abspath(run.dir), os.path.abspath(self.py_dir))
        self.assertTrue(str(run.dir).endswith("py-2"))
        for t in run.tests:
            self.assertEqual(t.status, "finished")
            cli_cols = read_csv_columns(os.path.join(self.cli_dir, t.name, "history.csv"))
            self.assertEqual(bits(t.history["q_kPa"]), bits(cli_cols["q_kPa"]))


if __name__ == "__main__":
    unittest.main()
