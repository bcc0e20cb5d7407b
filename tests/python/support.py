"""Shared helpers of the Python module's tests (run by ctest: tests/python/CMakeLists.txt)."""
import csv
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import grainlab

CLI = os.environ.get("GRAINLAB_CLI", "build/grainlab")
SOURCE = os.environ.get("GRAINLAB_SOURCE", os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data")
SMALL_STUDY = os.path.join(DATA, "small_study.toml")


def cli(*args, cwd=None):
    """Runs the grainlab CLI; returns (exit code, stdout, stderr)."""
    p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, cwd=cwd)
    return p.returncode, p.stdout, p.stderr


def cli_message(stderr, command):
    """The CLI's error message without its 'grainlab CMD: ' prefix (the text grainlab.Error carries)."""
    lines = [l for l in stderr.splitlines() if l.startswith(f"grainlab {command}: ")]
    assert lines, f"no 'grainlab {command}:' line in: {stderr}"
    first = stderr.index(lines[0]) + len(f"grainlab {command}: ")
    return stderr[first:].rstrip("\n")


def read_csv_columns(path):
    """history.csv parsed here, independently of grainlab: {name: float64 array} (empty cells: NaN)."""
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    header, body = rows[0], rows[1:]
    cols = {}
    for k, name in enumerate(header):
        try:
            cols[name] = np.array([float(r[k]) if r[k] != "" else np.nan for r in body])
        except ValueError:
            pass  # a text column
    return cols


def bits(a):
    """The array's bytes: equal bits, NaN included (np.array_equal would call NaN != NaN)."""
    return np.ascontiguousarray(a, dtype=np.float64).tobytes()


class TempDirCase(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="grainlab-py-")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def path(self, *parts):
        return os.path.join(self.tmp, *parts)
