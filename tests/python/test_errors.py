"""Bad input raises grainlab.Error (a ValueError) with the CLI's message: file, line or key, and
what is expected. A dict names the key's place in the dict."""
import os
import tomllib
import unittest

import numpy as np

import grainlab
from support import SMALL_STUDY, TempDirCase, cli, cli_message


def small_dict():
    with open(SMALL_STUDY, "rb") as f:
        return tomllib.load(f)


class Errors(TempDirCase):
    def write(self, name, text):
        p = self.path(name)
        with open(p, "w") as f:
            f.write(text)
        return p

    def assert_same_as_cli(self, command, cli_args, call):
        rc, _, err = cli(command, *cli_args)
        self.assertEqual(rc, 2, err)
        with self.assertRaises(grainlab.Error) as e:
            call()
        self.assertEqual(str(e.exception), cli_message(err, command))
        return str(e.exception)

    def test_error_is_a_value_error(self):
        self.assertTrue(issubclass(grainlab.Error, ValueError))

    def test_a_wrong_key_in_a_file_names_file_and_line(self):
        with open(SMALL_STUDY) as f:
            text = f.read().replace('loading = "CIUC"', 'loading = "CIUC"\nstrain_rat = 1')
        p = self.write("typo.toml", text)
        msg = self.assert_same_as_cli("study", [p, "-o", self.path("out")], lambda: grainlab.Study(p))
        line = text.splitlines().index("strain_rat = 1") + 1
        self.assertEqual(msg, f"{p}:{line}: unknown key 'tests.undrained.strain_rat'")
        self.assertFalse(os.path.exists(self.path("out")))

    def test_a_wrong_key_in_a_dict_names_its_place(self):
        d = small_dict()
        d["tests"]["undrained"]["strain_rat"] = 1
        with self.assertRaises(grainlab.Error) as e:
            grainlab.Study(d)
        self.assertEqual(str(e.exception), "dict['tests']['undrained']['strain_rat']: unknown key 'tests.undrained.strain_rat'")

    def test_a_sweep_in_a_dict_expands_as_in_a_file(self):
        # Lists of strings (a sweep's loading) as well as of numbers; the same tests as the file.
        d = small_dict()
        d["sweep"] = {"template": "undrained", "loading": ["CIDC", "CIUC"], "cu": [1.1, 1.5]}
        s = grainlab.Study(d)
        # (A dict's keys reach the configuration without lines, so a sweep's keys go in name order.)
        self.assertEqual(sorted(s.tests), ["drained", "undrained-cu1_1-CIDC", "undrained-cu1_1-CIUC",
                                           "undrained-cu1_5-CIDC", "undrained-cu1_5-CIUC"])
        d["sweep"]["loading"] = ["CIDC", "CIXC"]
        with self.assertRaises(grainlab.Error) as e:
            grainlab.Study(d)
        self.assertIn("dict['sweep']['loading']", str(e.exception))
        self.assertIn('expected one of "CIDC", "CIUC", got "CIXC"', str(e.exception))

    def test_a_negative_sphere_count_is_refused_like_the_cli(self):
        with open(SMALL_STUDY) as f:
            text = f.read().replace("spheres = 80", "spheres = -5")
        p = self.write("neg.toml", text)
        msg = self.assert_same_as_cli("study", [p, "-o", self.path("out")], lambda: grainlab.Study(p))
        self.assertIn("specimens.a.spheres: expected an integer", msg)
        d = small_dict()
        d["specimens"]["a"]["spheres"] = -5
        with self.assertRaises(grainlab.Error) as e:
            grainlab.Study(d)
        self.assertEqual(str(e.exception), msg.replace(f"{p}:{text.splitlines().index('spheres = -5') + 1}",
                                                       "dict['specimens']['a']['spheres']"))

    def test_a_value_of_the_wrong_type_in_a_dict(self):
        d = small_dict()
        d["shear"]["final_strain"] = "much"
        with self.assertRaises(grainlab.Error) as e:
            grainlab.Study(d)
        self.assertIn("dict['shear']['final_strain']: shear.final_strain: expected a number", str(e.exception))
        d["shear"]["final_strain"] = object()
        with self.assertRaises(grainlab.Error) as e:
            grainlab.Study(d)
        self.assertIn("dict['shear']['final_strain']: shear.final_strain: expected a number, string", str(e.exception))

    def test_an_override_is_named_as_the_cli_names_it(self):
        msg = self.assert_same_as_cli("study", [SMALL_STUDY, "--set", "shear.final_strain=-1", "-o", self.path("o")],
                                      lambda: grainlab.Study(SMALL_STUDY, overrides=["shear.final_strain=-1"]))
        self.assertIn("--set shear.final_strain=-1", msg)

    def test_a_missing_file(self):
        with self.assertRaises(grainlab.Error) as e:
            grainlab.Study(self.path("none.toml"))
        self.assertIn("none.toml", str(e.exception))

    def test_analyze_of_a_missing_file_is_the_cli_message(self):
        p = self.path("missing.csv")
        rc, _, err = cli("analyze", p)
        self.assertEqual(rc, 2)
        with self.assertRaises(grainlab.Error) as e:
            grainlab.analyze(p)
        self.assertEqual(str(e.exception), cli_message(err, "analyze"))

    def test_prepare_refuses_a_state_parameter_with_the_cli_message(self):
        p = self.write("psi.toml", "[specimen]\nspheres = 50\nstate_parameter = -0.05\n")
        self.assert_same_as_cli("prepare", [p, "-o", self.path("o")], lambda: grainlab.prepare(p, self.path("o2")))

    def test_other_bad_values(self):
        with self.assertRaises(grainlab.Error):
            grainlab.Grading(d50_mm=0.9, cu=0.5)
        with self.assertRaises(grainlab.Error):
            grainlab.Grading(d50_mm=0.9, cu=2, family="no-such")
        with self.assertRaises(grainlab.Error):
            grainlab.shape(np.zeros((4, 4), dtype=np.float32))
        with self.assertRaises(grainlab.Error):
            grainlab.analyze_curve([0, 0.1, 0.2], [0, 1, 2], [400, 400, 400])  # no loading
        for jobs in (-1, 10 ** 5):  # the CLI's --jobs bounds: [0, 4 x the cores]
            with self.assertRaises(grainlab.Error) as e:
                grainlab.Study(SMALL_STUDY).run(self.path("o"), jobs=jobs)
            self.assertIn(f"jobs: expected an integer in [0, ", str(e.exception))
            self.assertFalse(os.path.exists(self.path("o")))
        with self.assertRaises(grainlab.Error):
            grainlab.World.load(self.path("none.ckpt"))
        with self.assertRaises(grainlab.Error):
            grainlab.Study.builtin("slow")


if __name__ == "__main__":
    unittest.main()
