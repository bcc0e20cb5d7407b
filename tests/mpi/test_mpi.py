"""Studies over MPI (docs/scaling.md), driven through the CLI as a user would: `mpirun -np 3
--oversubscribe build/grainlab study ...` gives every test the history.csv and summary.json of a
serial run; a rank killed with SIGKILL loses only its own test, named in the log and by the
resumed run, and --resume (with or without MPI) finishes only what is missing; processes that
cannot see the study folder run nothing; commands that do not run over MPI refuse to."""
import glob
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

CLI = os.environ.get("GRAINLAB_CLI", "build/grainlab")
MPIRUN = os.environ.get("GRAINLAB_MPIRUN", "mpirun")
DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data")
SOURCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
TWIN = os.path.join(SOURCE, "examples", "calibration", "twin.toml")
SMALL_STUDY = os.path.join(SOURCE, "tests", "python", "data", "small_study.toml")  # two tests, no sweep
# A 2 x 2 initial grid and one step of the optimiser: 5 design points (10 runs) over the farm.
TWIN_SMALL = ["--set", "optimiser.initial_grid=2", "--set", "optimiser.max_evaluations=6"]
CAMPAIGN = os.path.join(DATA, "campaign.toml")  # a [sweep]
TESTS = [f"t-cu{cu}-{l}" for cu in ("1_2", "1_5", "2") for l in ("CIDC", "CIUC")]
# Longer tests for the kill: 150 spheres to 3 % strain (about a second or two each).
LONG = ["--set", "shear.final_strain=0.03", "--set", "specimens.a.spheres=150"]


def mpi(n, *args, cwd=None, wait=True):
    cmd = [MPIRUN, "-np", str(n), "--oversubscribe", CLI, *map(str, args)]
    if not wait:
        return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=cwd)
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, timeout=600)
    return p.returncode, p.stdout, p.stderr


def serial(*args, cwd=None):
    p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=600)
    return p.returncode, p.stdout, p.stderr


def comparable(summary):
    """A summary.json without what may differ between runs: wall times, provenance, host."""
    if isinstance(summary, dict):
        return {k: comparable(v) for k, v in summary.items()
                if k != "provenance" and not k.startswith("wall") and not k.endswith("_utc")}
    if isinstance(summary, list):
        return [comparable(v) for v in summary]
    return summary


def read(path, mode="r"):
    with open(path, mode) as f:
        return f.read()


TMP = None


def setUpModule():
    global TMP
    TMP = tempfile.mkdtemp(prefix="grainlab-mpi-")
    # The serial reference runs of both sizes, once.
    for name, extra in (("serial", []), ("serial-long", LONG)):
        code, _, err = serial("study", CAMPAIGN, *extra, "-o", os.path.join(TMP, name))
        assert code == 0, err


def tearDownModule():
    shutil.rmtree(TMP, ignore_errors=True)


class MpiCase(unittest.TestCase):
    @property
    def tmp(self):
        return TMP

    def path(self, *p):
        return os.path.join(self.tmp, *p)

    def assert_same_tests(self, ref, run, tests=TESTS):
        for t in tests:
            self.assertEqual(read(self.path(ref, t, "history.csv"), "rb"), read(self.path(run, t, "history.csv"), "rb"),
                             f"{t}: history.csv differs from the serial run's")
            a = json.loads(read(self.path(ref, t, "summary.json")))
            b = json.loads(read(self.path(run, t, "summary.json")))
            self.assertEqual(comparable(a), comparable(b), f"{t}: summary.json differs from the serial run's")


class StudyOverMpi(MpiCase):
    def test_a_study_without_a_sweep_equals_the_serial_run(self):
        code, _, err = serial("study", SMALL_STUDY, "-o", self.path("small-serial"))
        self.assertEqual(code, 0, err)
        code, _, err = mpi(3, "study", SMALL_STUDY, "-o", self.path("small-mpi"))
        self.assertEqual(code, 0, err)
        self.assert_same_tests("small-serial", "small-mpi", tests=["drained", "undrained"])
        self.assertEqual(read(self.path("small-serial", "results.csv")), read(self.path("small-mpi", "results.csv")))

    def test_every_test_equals_the_serial_run_and_the_record_says_where_it_ran(self):
        code, out, err = mpi(3, "study", CAMPAIGN, "-o", self.path("mpi"), "--json")
        self.assertEqual(code, 0, err)
        self.assert_same_tests("serial", "mpi")
        # Rank 0 wrote the study's own files; stdout is its one JSON document.
        doc = json.loads(out)
        self.assertEqual(sorted(t["name"] for t in doc["tests"]), sorted(TESTS))
        self.assertEqual(read(self.path("serial", "results.csv")), read(self.path("mpi", "results.csv")))
        rec = json.loads(read(self.path("mpi", "campaign.json")))
        self.assertEqual(rec["processes"], 3)
        self.assertEqual(sorted(rec["jobs"]), sorted(TESTS))
        for t, j in rec["jobs"].items():
            self.assertEqual(j["state"], "returned", t)
            self.assertEqual(j["report"]["status"], "finished", t)
            self.assertIn(j["rank"], (0, 1, 2))
        # Three processes on six tests: more than one of them ran tests.
        self.assertGreater(len({j["rank"] for j in rec["jobs"].values()}), 1)
        # A second MPI run finds every test finished and keeps the first run's record.
        code, _, err = mpi(3, "study", CAMPAIGN, "-o", self.path("mpi"))
        self.assertEqual(code, 0, err)
        self.assertTrue(os.path.exists(self.path("mpi", "campaign.earlier-1.json")))
        self.assert_same_tests("serial", "mpi")

    def test_a_killed_rank_loses_only_its_test_and_resume_finishes_the_rest(self):
        for resume_with_mpi in (True, False):
            with self.subTest(resume_with_mpi=resume_with_mpi):
                run = self.path(f"kill-{resume_with_mpi}")
                p = mpi(3, "study", CAMPAIGN, *LONG, "-o", run, wait=False)
                record = os.path.join(run, "campaign.json")
                victim = None
                t0 = time.time()
                # Kill a worker once one test is finished and a worker is running another.
                while victim is None and time.time() - t0 < 120 and p.poll() is None:
                    time.sleep(0.05)
                    try:
                        rec = json.loads(read(record))
                    except (OSError, ValueError):
                        continue
                    jobs = rec["jobs"]
                    if not any(j["state"] == "returned" for j in jobs.values()):
                        continue
                    running = [(t, j) for t, j in jobs.items() if j["state"] == "running" and j["rank"] > 0]
                    if running:
                        victim = running[0]
                self.assertIsNotNone(victim, "no worker was running a test")
                _, job = victim
                os.kill(job["pid"], signal.SIGKILL)
                out, err = p.communicate(timeout=120)
                self.assertNotEqual(p.returncode, 0)
                # The test lost is the one that process held when the signal came: it may have
                # finished the one it was running when the record was read and taken the next
                # (a loaded machine: seen in CI). The record still lists it as running there.
                rec = json.loads(read(record))
                held = [t for t, j in rec["jobs"].items()
                        if j["state"] == "running" and j["rank"] == job["rank"] and j["pid"] == job["pid"]]
                self.assertEqual(len(held), 1, rec["jobs"])
                lost = held[0]
                self.assertIn(f"its test {lost} is lost", err)
                finished = {t: os.path.getmtime(os.path.join(run, t, "summary.json"))
                            for t in TESTS if os.path.exists(os.path.join(run, t, "summary.json"))}
                self.assertNotIn(lost, finished)
                self.assertGreater(len(finished), 0)
                args = ("study", CAMPAIGN, *LONG, "-o", run, "--resume")
                code, _, err = mpi(3, *args) if resume_with_mpi else serial(*args)
                self.assertEqual(code, 0, err)
                self.assertIn(f"test {lost} was running on rank {job['rank']}", err)
                # Finished tests were not run again; every test equals the serial run's.
                for t, m in finished.items():
                    self.assertEqual(os.path.getmtime(os.path.join(run, t, "summary.json")), m, t)
                self.assert_same_tests("serial-long", os.path.basename(run))


class CalibrationOverMpi(MpiCase):
    def test_the_evaluation_log_equals_the_serial_run(self):
        logs = {}
        for name, run in (("serial", serial), ("mpi", lambda *a: mpi(3, *a))):
            code, out, err = run("calibrate", TWIN, *TWIN_SMALL, "-o", self.path(f"cal-{name}"), "--json")
            self.assertEqual(code, 0, err)
            with open(self.path(f"cal-{name}", "evaluations.jsonl")) as f:
                rows = [json.loads(l) for l in f][1:]
            logs[name] = [(r["params"], r["total"], r["terms"], r["folder"]) for r in rows]
            best = json.loads(out)["best"]
            logs[name + "-best"] = (best["params"], best["total"], best["folder"])
            if name == "mpi":
                rec = json.loads(read(self.path("cal-mpi", "campaign.json")))
                self.assertEqual(len(rec["jobs"]), 10)  # 5 points x 2 tests
                self.assertGreater(len({j["rank"] for j in rec["jobs"].values()}), 1)
        self.assertGreaterEqual(len(logs["serial"]), 5)  # the design points (a replayed value is not logged again)
        self.assertEqual(logs["serial"], logs["mpi"])
        self.assertEqual(logs["serial-best"], logs["mpi-best"])
        # --evaluate is one evaluation: it does not run over MPI.
        code, _, err = mpi(2, "calibrate", TWIN, "--evaluate", "mu=0.4", "-o", self.path("cal-eval"))
        self.assertEqual(code, 2)
        self.assertIn("run it without mpirun", err)


class Refusals(MpiCase):
    def test_ranks_that_cannot_see_the_folder_run_nothing(self):
        # Rank 0 in one working directory, ranks 1 and 2 in another: the relative study folder
        # is not the same folder for them, as on machines without a shared file system.
        a, b = self.path("host-a"), self.path("host-b")
        os.makedirs(a)
        os.makedirs(b)
        cmd = [MPIRUN, "--oversubscribe", "-np", "1", "-wdir", a, CLI, "study", CAMPAIGN, "-o", "run", ":",
               "-np", "2", "-wdir", b, CLI, "study", CAMPAIGN, "-o", "run"]
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(p.stderr.count("runs no job"), 2, p.stderr)
        self.assertIn("shares", p.stderr)
        rec = json.loads(read(os.path.join(a, "run", "campaign.json")))
        self.assertEqual({j["rank"] for j in rec["jobs"].values()}, {0})
        self.assertFalse(os.path.exists(os.path.join(b, "run", TESTS[0])))
        self.assert_same_tests("serial", os.path.join(a, "run"))

    def test_commands_that_run_in_one_process_refuse_mpi(self):
        code, _, err = mpi(2, "grading", "--cu", "1.5", "--d50", "1", "-o", self.path("g"))
        self.assertEqual(code, 2)
        self.assertIn("only study and calibrate run over MPI", err)
        code, _, err = mpi(2, "study", CAMPAIGN, "--force", "-o", self.path("f"))
        self.assertEqual(code, 2)
        self.assertIn("--force cannot be used over MPI", err)


if __name__ == "__main__":
    unittest.main()
