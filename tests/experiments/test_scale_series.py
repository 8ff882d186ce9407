#!/usr/bin/python3
"""The scale series as a test (ctest: scale_series_small): experiments/scale/scale_series.py
on two tiny halls (300 and 600 faces) writes its table, its JSON with the fitted slopes and
its figure, resumes without redoing finished runs, records a failing and a timed-out run
instead of dropping them, and refuses bad arguments. Needs study_write_scale_scene beside hrad.

    test_scale_series.py --hrad build/hrad
"""

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SERIES = os.path.join(ROOT, "experiments", "scale", "scale_series.py")
PYTHON = "/usr/bin/python3"
HRAD = None


def series(out, *extra):
    return subprocess.run([PYTHON, SERIES, "--hrad", HRAD, "--out", out] + list(extra),
                          capture_output=True, text=True, timeout=120)


def runs(out):
    found = {}
    for name in sorted(os.listdir(os.path.join(out, "runs"))):
        path = os.path.join(out, "runs", name, "run.json")
        if os.path.exists(path):
            with open(path) as f:
                found[name] = json.load(f)
    return found


class ScaleSeriesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="test_scale_series.")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_two_sizes_tables_figure_and_resume(self):
        out = os.path.join(self.tmp.name, "small")
        r = series(out, "--faces", "300,600", "--timeout", "60")
        self.assertEqual(r.returncode, 0, r.stderr)
        for name in ("scale.csv", "scale.json", "scale.png", "scale.pdf"):
            self.assertGreater(os.path.getsize(os.path.join(out, name)), 0, name)
        with open(os.path.join(out, "scale.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual([int(row["faces_target"]) for row in rows], [300, 600])
        for row in rows:
            self.assertEqual(row["status"], "ok", row)
            self.assertEqual(row["clustering"], "default")
            # The nearest hall: within a few faces of the target.
            self.assertLess(abs(int(row["faces"]) - int(row["faces_target"])), 10)
            for key in ("wall_seconds", "cpu_seconds", "hrad_seconds", "refinement_seconds"):
                self.assertGreater(float(row[key]), 0, key)
            self.assertLessEqual(float(row["hrad_seconds"]), float(row["wall_seconds"]))
            self.assertGreater(int(row["links"]), int(row["faces"]))
            self.assertGreater(int(row["elements"]), int(row["faces"]) - 1)
            # Peak resident size is hrad's own (not this test's nor the script's Python) and
            # hrad's figure agrees with it.
            rss, peak = int(row["max_rss_bytes"]), int(row["peak_memory_bytes"])
            self.assertTrue(10e6 < rss < 2e9, rss)
            self.assertLess(abs(rss - peak), 0.1 * rss)
            self.assertLess(float(row["power_imbalance"]), 1e-3)
            self.assertEqual(row["converged"], "True")
        self.assertLess(int(rows[0]["links"]), int(rows[1]["links"]))
        with open(os.path.join(out, "scale.json")) as f:
            result = json.load(f)
        self.assertEqual(len(result["rows"]), 2)
        self.assertEqual(result["settings"]["clustering"], ["default"])
        # Below 10^4 faces only: the slope is fitted over all (both) sizes.
        for key in ("wall_seconds", "links", "max_rss_bytes", "peak_memory_bytes"):
            fit = result["slopes"]["default"][key]
            self.assertEqual(fit["faces"], sorted(int(row["faces"]) for row in rows), key)
            self.assertEqual(fit["over"], "all")
            self.assertTrue(math.isfinite(fit["slope"]), (key, fit))
            # Sub-second runs on a shared machine: the time's slope over two sizes is noise
            # (-0.5 was seen beside another job), so only the counts' slopes are bounded.
            if key != "wall_seconds":
                self.assertTrue(0 < fit["slope"] < 3, (key, fit))
        found = runs(out)
        self.assertEqual(len(found), 2)
        for rid, run in found.items():
            # No --clustering with the default mode: today's hrad has no such option.
            self.assertNotIn("--clustering", run["command"])
            self.assertEqual(run["command"][1], "solve")
            self.assertTrue(os.path.exists(os.path.join(out, "runs", rid, "solve.json")))

        # Resume: nothing is redone, the tables are written again.
        stamps = {rid: os.stat(os.path.join(out, "runs", rid, "run.json")).st_mtime_ns
                  for rid in found}
        r = series(out, "--faces", "300,600", "--timeout", "60")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("2 already finished, 0 to run", r.stdout)
        for rid in found:
            self.assertEqual(os.stat(os.path.join(out, "runs", rid, "run.json")).st_mtime_ns,
                             stamps[rid])
        r = series(out, "--faces", "300", "--plot-only")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "scale.json")) as f:
            self.assertEqual(len(json.load(f)["rows"]), 1)

    def test_failed_and_timed_out_runs_are_recorded(self):
        out = os.path.join(self.tmp.name, "bad_runs")
        r = series(out, "--faces", "300", "--extra", "--rays 0")
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("failed", r.stdout)
        r = series(out, "--faces", "600", "--timeout", "0.3")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "scale.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual([(row["faces_target"], row["status"]) for row in rows],
                         [("600", "timeout")])
        statuses = sorted(run["status"] for run in runs(out).values())
        self.assertEqual(statuses, ["failed", "timeout"])
        self.assertTrue(os.path.exists(os.path.join(out, "scale.png")))
        # A recorded failure is kept on resume, redone with --retry-failed.
        r = series(out, "--faces", "300", "--extra", "--rays 0")
        self.assertIn("1 already finished, 0 to run", r.stdout)
        r = series(out, "--faces", "300", "--extra", "--rays 0", "--retry-failed")
        self.assertIn("0 already finished, 1 to run", r.stdout)

    def test_bad_arguments_are_refused(self):
        out = os.path.join(self.tmp.name, "refused")
        for args, message in [(["--faces", "300,x"], "comma-separated"),
                              (["--faces", "0"], "comma-separated"),
                              (["--clustering", "spherical"], "not one of"),
                              (["--extra", "--threads 1"], "set by the series"),
                              (["--timeout", "-1"], "--timeout")]:
            r = series(out, *args)
            self.assertEqual(r.returncode, 2, (args, r.stderr))
            self.assertIn(message, r.stderr)
        options = json.loads(subprocess.run([HRAD, "options"], capture_output=True, text=True,
                                            check=True).stdout)
        if not any(o["name"] == "clustering" for o in options):
            r = series(out, "--clustering", "none,isotropic")
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn("no --clustering option", r.stderr)
        self.assertFalse(os.path.isdir(os.path.join(out, "runs")))


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--hrad", required=True)
    args, rest = parser.parse_known_args()
    HRAD = os.path.abspath(args.hrad)
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
