"""Specimens, analysis, gradings and shape from Python give what the CLI gives on the same input."""
import json
import os
import struct
import tomllib
import unittest
import zlib

import numpy as np

import grainlab
from support import DATA, SMALL_STUDY, TempDirCase, bits, cli

PREPARE = os.path.join(DATA, "small_prepare.toml")


def write_png(path, img):
    """An 8-bit grey PNG of a uint8 array (rows top to bottom), written with zlib only."""
    h, w = img.shape
    raw = b"".join(b"\x00" + img[y].tobytes() for y in range(h))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


class Specimens(TempDirCase):
    def test_prepare_gives_the_cli_specimen(self):
        rc, out, err = cli("prepare", PREPARE, "-o", self.path("cli"))
        self.assertIn(rc, (0, 1), err)  # 1: e0 outside the tolerance (saved anyway): same for both
        s = grainlab.prepare(PREPARE, self.path("py"), progress=False)
        cli_world = grainlab.World.load(self.path("cli", "specimen.ckpt"))
        self.assertEqual(s.world.state_hash(), cli_world.state_hash())
        with open(self.path("cli", "specimen.json")) as f:
            cli_record = json.load(f)
        for key in ("e0", "e0_target", "coordination", "spheres", "box_mm"):
            if key in cli_record:
                self.assertEqual(s.record[key], cli_record[key], key)
        self.assertIn("python: grainlab.prepare(", s.record["provenance"]["command"])
        for f in ("specimen.ckpt", "specimen.json", "config.resolved.toml", "packing.txt"):
            self.assertTrue(os.path.exists(self.path("py", f)), f)
        # The same keys from a dict give the same specimen; a folder that holds one is refused.
        with open(PREPARE, "rb") as f:
            d = tomllib.load(f)
        s2 = grainlab.prepare(d, self.path("dict"), progress=False)
        self.assertEqual(s2.world.state_hash(), cli_world.state_hash())
        with self.assertRaises(grainlab.Error) as e:
            grainlab.prepare(d, self.path("dict"), progress=False)
        self.assertIn("already exists", str(e.exception))
        # Load, save and the x y z r export.
        loaded = grainlab.Specimen.load(self.path("py"))
        self.assertEqual(loaded.world.state_hash(), cli_world.state_hash())
        self.assertEqual(loaded.facts["e0"], s.facts["e0"])
        loaded.save(self.path("copy"))
        self.assertEqual(grainlab.World.load(self.path("copy", "specimen.ckpt")).state_hash(), cli_world.state_hash())
        with self.assertRaises(grainlab.Error):
            loaded.save(self.path("copy"))
        loaded.export_packing(self.path("p.txt"))
        with open(self.path("p.txt")) as a, open(self.path("cli", "packing.txt")) as b:
            self.assertEqual(a.read(), b.read())
        pk = grainlab.read_packing(self.path("p.txt"))
        self.assertEqual(pk["radii_m"].shape, (100,))


class Analysis(TempDirCase):
    @classmethod
    def setUpClass(cls):
        import tempfile
        cls.dir = tempfile.mkdtemp(prefix="grainlab-py-an-")
        with open(SMALL_STUDY, "rb") as f:
            d = tomllib.load(f)
        del d["tests"]["drained"]
        cls.study_run = grainlab.Study(d).run(os.path.join(cls.dir, "s"), progress=False)

    @classmethod
    def tearDownClass(cls):
        import shutil
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_analyze_a_file_equals_the_cli(self):
        t = self.study_run.tests[0]
        rc, out, err = cli("analyze", t.dir, "--json")
        self.assertEqual(rc, 0, err)
        expected = json.loads(out)["tests"][0]
        got = grainlab.analyze(t.dir)
        self.assertEqual(got.pop("warnings"), json.loads(out)["warnings"])
        self.assertEqual(got, expected)
        rc, out, err = cli("analyze", t.dir, "--json", "--q-s-strain", "0.002", "--window", "0.002")
        self.assertEqual(grainlab.analyze(t.dir, q_s_strain=0.002, window=0.002)["q_s"], json.loads(out)["tests"][0]["q_s"])

    def test_analyze_arrays(self):
        h = self.study_run.tests[0].history
        r = grainlab.analyze_curve(h["eps_a"], h["q_kPa"], h["p_kPa"], eps_v=h["eps_v"], loading="CIUC",
                                   q_s_strain=0.003, window=0.002)
        # q_s is q at eps_a = 0.003 (kPa, as the key says), interpolated in the history's rows.
        self.assertEqual(r["q_s"]["status"], "found")
        self.assertAlmostEqual(r["q_s"]["q_kPa"], float(np.interp(0.003, h["eps_a"], h["q_kPa"])), places=9)
        self.assertEqual(r["loading"], "CIUC")
        self.assertAlmostEqual(r["p0_kPa"], h["p_kPa"][0])

    def test_grading_equals_the_cli(self):
        # (grainlab grading writes its files into a new folder of the working directory: the scratch one)
        rc, out, err = cli("grading", "--d50", "0.9", "--cu", "2.5", "--n", "500", "--json", cwd=self.tmp)
        self.assertEqual(rc, 0, err)
        c = json.loads(out)
        entry = c["gradings"][0] if "gradings" in c else c
        g = grainlab.Grading(d50_mm=0.9, cu=2.5)
        self.assertEqual(g.characteristics, entry["target"])
        s = g.sample(500, seed=1)
        self.assertEqual(s["realised"], entry["sample"]["realised"] if "sample" in entry else entry["realised"])
        self.assertEqual(s["diameters_mm"].shape, (500,))
        self.assertAlmostEqual(g.passing_at(g.characteristics["d50_mm"]), 0.5, places=9)
        self.assertAlmostEqual(g.diameter_at(0.6) / g.diameter_at(0.1), 2.5, places=9)
        f = grainlab.Grading.from_file(os.path.join(os.path.dirname(DATA), "..", "..", "examples", "gradings", "cu_2.5.csv"))
        self.assertEqual(f.passing.shape, f.diameters_mm.shape)

    def test_shape_of_an_image_array(self):
        img = np.zeros((120, 160), dtype=np.uint8)
        img[30:51, 20:81] = 255     # a 61 x 21 px bar: beta = 61/21
        img[70:101, 100:131] = 255  # a 31 x 31 px square: beta = 1
        r = grainlab.shape(img, pixel_size_mm=0.01)
        self.assertEqual(r["width"], 160)
        self.assertEqual(len(r["grains"]), 2)
        betas = sorted(g["beta"] for g in r["grains"])
        self.assertAlmostEqual(betas[0], 1.0, delta=0.02)
        self.assertAlmostEqual(betas[1], 61 / 21, delta=0.1)
        self.assertEqual(r["summary"]["count"], 2)
        self.assertAlmostEqual(r["grains"][0]["L_M_mm"], r["grains"][0]["L_M_px"] * 0.01)
        # The same image as a PNG through the CLI: the same grains, summary and histogram.
        write_png(self.path("bars.png"), img)
        rc, out, err = cli("shape", self.path("bars.png"), "--pixel-size", "0.01", "--json", "-o", self.path("shape"))
        self.assertEqual(rc, 0, err)
        c = json.loads(out)
        self.assertEqual(r["grains"], [{k: v for k, v in g.items() if k != "image"} for g in c["grains"]])
        self.assertEqual(r["summary"], c["summary"])
        self.assertEqual(r["histogram"], c["histogram"])
        specks = np.zeros((40, 40), dtype=np.uint16)
        specks[10:13, 10:13] = 65535  # 9 px, below min_area_px: no grain
        self.assertIsNone(grainlab.shape(specks)["summary"])
        with self.assertRaises(grainlab.Error) as e:
            grainlab.shape(np.zeros((20, 20), dtype=np.uint8))
        self.assertIn("uniform", str(e.exception))


if __name__ == "__main__":
    unittest.main()
