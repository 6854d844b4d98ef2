#!/usr/bin/env python3
"""Tests of crowds-tables.py on run folders written here (Python 3 standard library)."""

import importlib.util
import json
import tempfile
import unittest
from pathlib import Path

spec = importlib.util.spec_from_file_location("crowds", Path(__file__).with_name("crowds-tables.py"))
crowds = importlib.util.module_from_spec(spec)
spec.loader.exec_module(crowds)

PAGE = "# Page\n\n<!-- generated: crowds-report -->\nSTALE\n<!-- end -->\n\nAfter.\n"


def fair(at_fault=0.0, just_seen=0.0, freezing=0.1, stopped=0.0, moving=0.0):
    return {"at_fault_rate": at_fault, "just_seen_rate": just_seen, "freezing_mean": freezing,
            "timeout_stopped_rate": stopped, "timeout_moving_rate": moving}


def write(path, value):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(value))


class CrowdsTables(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.root = Path(self.dir.name)
        for mode, peds in crowds.PAPER_RUNS:
            groups = [
                {"variant": "m", "level": "hard", "episodes": 500, "success_rate": 0.96, "collision_rate": 0.002,
                 "timeout_rate": 0.038, "fair": fair(at_fault=0.002, moving=0.038)},
                {"variant": "m+cbf", "level": "hard", "episodes": 500, "success_rate": 0.94, "collision_rate": 0.0,
                 "timeout_rate": 0.06, "fair": fair(moving=0.06)},
            ]
            write(self.root / f"paper-{mode}-{peds}" / "summary.json", groups)
        for peds in crowds.PEDESTRIANS:
            # Two scenes of 40 and 60 episodes: pooled, 100 episodes.
            groups = [
                {"method": "m@c", "episodes": 40, "success_rate": 0.9, "collision_rate": 0.05, "timeout_rate": 0.05,
                 "fair": fair(at_fault=0.025, just_seen=0.05, freezing=0.2, stopped=0.025)},
                {"method": "m@c", "episodes": 60, "success_rate": 0.95, "collision_rate": 0.0, "timeout_rate": 0.05,
                 "fair": fair(freezing=0.1)},
                {"method": "m@c+cbf", "episodes": 100, "success_rate": 0.91, "collision_rate": 0.0,
                 "timeout_rate": 0.09, "fair": fair()},
            ]
            write(self.root / f"replay-{peds}" / "replay_summary.json", {"methods": ["m@c", "m@c+cbf"], "summaries": groups})

    def tearDown(self):
        self.dir.cleanup()

    def test_rows_pool_the_replay_and_keep_the_rest_of_the_page(self):
        out = crowds.render(PAGE, self.root)
        self.assertTrue(out.startswith("# Page\n\n<!-- generated: crowds-report -->\n"))
        self.assertTrue(out.endswith("<!-- end -->\n\nAfter.\n"))
        self.assertNotIn("STALE", out)
        self.assertIn("| cv-0.1 | reactive | best | hard | 500 | 96.0 | 0.2 | 3.8 | 0.2 | 10.0 | 0.0 / 3.8 |", out)
        # 40 x 0.9 + 60 x 0.95 = 93 successes; 2 collisions, 1 at fault, 2 just seen; freezing (8 + 6) / 100.
        self.assertIn("| scripted | best | 100 | 93.0 | 2 (1 / 2) | 5 (1) | 14.0 |", out)
        self.assertEqual(crowds.render(out, self.root), out)

    def test_the_aims_are_checked_against_the_runs(self):
        out = crowds.render(PAGE, self.root)
        # 0.2 % collisions is within the aim; 94 % success is not.
        self.assertIn("- paper, cv-0.1, scripted, best, hard: met", out)
        self.assertIn("- paper, cv-0.1, scripted, best+cbf, hard: missed: success 94.0 % (aim at least 95 %)", out)
        self.assertIn("- replay report halves, scripted, best: missed: 1 at-fault collisions (aim none)", out)
        self.assertIn("- replay report halves, scripted, best+cbf: met", out)
        self.assertIn("- replay report halves, reactive, best: missed: 2 collisions (aim none)", out)
        self.assertNotIn("oracle, scripted, best, hard: met", out)

    def test_a_missing_run_is_named(self):
        (self.root / "replay-reactive" / "replay_summary.json").unlink()
        with self.assertRaises(crowds.Missing) as caught:
            crowds.render(PAGE, self.root)
        self.assertIn("replay-reactive", str(caught.exception))

    def test_a_page_without_the_block_fails(self):
        with self.assertRaises(ValueError):
            crowds.render("# No block\n", self.root)


if __name__ == "__main__":
    unittest.main()
