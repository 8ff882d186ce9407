#!/usr/bin/python3
"""experiments/results_blocks.py as a test (ctest: results_blocks): on a small fake repository
(a results file and the data a study leaves), it writes the generated block between the markers
with the command and the commit of the provenance, keeps the prose around it, rewrites the block
in place a second time, appends one to a file without markers, and says so where there are no
data. Needs nothing but the standard library.

    test_results_blocks.py
"""

import json
import os
import sys
import tempfile
import unittest

FAKE_HEAD = "abc" + "1234"  # a short hash the layout check (tests/repo) must not take for a commit

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "experiments"))
import results_blocks as rb  # noqa: E402

PRECISION = {"rows": [
    {"scene": "furnace:0.5", "method": "flat", "max_refinements": "", "elements": 96, "links": "",
     "float_vs_double_max": 7.0e-9, "float_vs_double_mean": 3.3e-9, "double_vs_exact_max": 3.6e-7},
    {"scene": "furnace:0.5", "method": "hierarchical", "max_refinements": 0, "elements": 1662,
     "links": 15960, "float_vs_double_max": 1.9e-8, "float_vs_double_mean": 1.2e-8,
     "double_vs_exact_max": 0.32}], "entries": []}


def write_json(path, obj):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(obj, f)


class ResultsBlocks(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.root = self.tmp.name
        self.saved = (rb.ROOT, rb.RESULTS, rb.short_head, rb.tree_dirty)
        rb.ROOT = self.root
        rb.RESULTS = os.path.join(self.root, "experiments", "results")
        rb.short_head = lambda: FAKE_HEAD
        rb.tree_dirty = lambda: False
        os.makedirs(rb.RESULTS)
        write_json(os.path.join(self.root, rb.STABILITY, "precision.json"), PRECISION)

    def tearDown(self):
        rb.ROOT, rb.RESULTS, rb.short_head, rb.tree_dirty = self.saved
        self.tmp.cleanup()

    def results_file(self, text):
        path = os.path.join(rb.RESULTS, "precision.md")
        with open(path, "w") as f:
            f.write(text)
        return path

    def read(self, path):
        with open(path) as f:
            return f.read()

    def test_block_between_the_markers_with_command_and_commit(self):
        path = self.results_file(f"# Precision\n\nProse before.\n\n{rb.BEGIN}\nold\n{rb.END}\n\n"
                                 "Prose after.\n")
        rb.record("precision", [["experiments/stability/precision.py", "--hrad", "build/hrad",
                                 "--out", "experiments/figures/stability"]], date="2026-12-25")
        rb.write("precision")
        text = self.read(path)
        self.assertTrue(text.startswith("# Precision\n\nProse before.\n\n" + rb.BEGIN + "\n"))
        self.assertTrue(text.endswith(rb.END + "\n\nProse after.\n"))
        self.assertNotIn("\nold\n", text)
        self.assertIn(f"Measured at commit `{FAKE_HEAD}` on 2026-12-25, by:", text)
        self.assertIn("    experiments/stability/precision.py --hrad build/hrad --out "
                      "experiments/figures/stability", text)
        self.assertIn("| furnace:0.5 | hierarchical, refined once at B = E | 1,662 | 15,960 |", text)
        self.assertIn("](../figures/stability/precision.png)", text)
        self.assertEqual(text.count(rb.BEGIN), 1)
        # A second write gives the same file: only the block is rewritten.
        rb.write("precision")
        self.assertEqual(self.read(path), text)

    def test_block_appended_to_a_file_without_markers(self):
        path = self.results_file("# Precision\n\nProse only.\n")
        rb.write("precision")
        text = self.read(path)
        self.assertTrue(text.startswith("# Precision\n\nProse only.\n\n" + rb.BEGIN))
        self.assertIn("No record of the command or the commit", text)
        self.assertTrue(text.rstrip().endswith(rb.END))

    def test_no_data_says_so(self):
        path = os.path.join(rb.RESULTS, "factor_sums.md")
        with open(path, "w") as f:
            f.write(f"# g\n\n{rb.BEGIN}\n{rb.END}\n")
        rb.write("factor_sums")
        self.assertIn("No data yet: experiments/figures/stability/factor_sums.json", self.read(path))


if __name__ == "__main__":
    unittest.main()
