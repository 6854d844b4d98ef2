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


def mech_fair(passive=None):
    out = fair(stopped=0.0, moving=0.0)
    if passive is not None:
        out["passive"] = passive
    return out


def write_variant(folder, variant, success, collisions):
    """One variant's four worlds: 100 episodes each, `success` and `collisions` of them."""
    def group(name, **extra):
        return {"episodes": 100, "success_rate": success / 100, "collision_rate": collisions / 100,
                "timeout_rate": (100 - success - collisions) / 100,
                "fair": mech_fair({"moving_unobserved": 1, "moving_outside_set": 0, "moving_inside_set": 0}), **extra}
    for peds in crowds.PEDESTRIANS:
        paper = folder / f"paper-{variant}-{peds}"
        write(paper / "summary.json", [group("m", variant="m", level="hard"), group("m", variant="m+cbf", level="hard")])
        rows = ["variant,outcome,steps"] + [f"m,success,{120 + 20 * k}" for k in range(2)] + ["m+cbf,timeout,200"]
        (paper / "episodes.csv").write_text("\n".join(rows) + "\n")
        write(folder / f"replay-{variant}-{peds}" / "replay_summary.json",
              {"methods": [f"m@{variant}", f"m@{variant}+cbf"],
               "summaries": [group(None, method=f"m@{variant}", time_to_goal_mean=8.0),
                             group(None, method=f"m@{variant}+cbf", time_to_goal_mean=9.0)]})


class Mechanisms(unittest.TestCase):
    BLOCKS = "".join(f"<!-- generated: {b} -->\nSTALE\n<!-- end -->\n" for b in ("crowds-tuning", "crowds-mechanisms", "crowds-best"))

    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.root = Path(self.dir.name)
        # Today's best: 90 successes and 5 collisions per world. P: fewer collisions, success
        # 1.5 points lower (fails the rule); R: fewer collisions, 0.5 points lower (passes);
        # PCMR: the fewest collisions but 10 points lower.
        outcomes = {"best": (90, 5), "P": (88, 1), "R": (90, 3), "PCMR": (80, 0)}
        for where in ("tune", "report"):
            for v in crowds.VARIANTS:
                write_variant(self.root / where, v, *outcomes.get(v, (90, 6)))
        write_variant(self.root / "full-R", "x", 90, 3)
        for mode, peds in crowds.PAPER_RUNS:
            src = self.root / "full-R" / f"paper-x-{peds}"
            dst = self.root / "full-R" / f"paper-{mode}-{peds}"
            dst.mkdir(parents=True, exist_ok=True)
            (dst / "summary.json").write_text((src / "summary.json").read_text())
        for peds in crowds.PEDESTRIANS:
            (self.root / "full-R" / f"replay-x-{peds}").rename(self.root / "full-R" / f"replay-{peds}")

    def tearDown(self):
        self.dir.cleanup()

    def test_the_pooled_rule_picks_the_fewest_collisions_within_a_point_of_success(self):
        rows = crowds.study(self.root / "tune")
        self.assertEqual(crowds.choose(rows), "R")
        page, svg = crowds.render_mechanisms(self.BLOCKS, self.root)
        self.assertNotIn("STALE", page)
        self.assertIn("By the pooled rule: **R**.", page)
        # Pooled over 4 worlds of 100: 360 successes, 12 collisions; P's 352 and 4.
        self.assertIn("| R | 90 / 3 | 90 / 3 | 90 / 3 | 90 / 3 | 90.0 | 12 |", page)
        self.assertIn("| P | 88 / 1 | 88 / 1 | 88 / 1 | 88 / 1 | 88.0 | 4 |", page)
        # Seconds to the goal: the paper's two successes, 120 and 140 steps of 0.1 s.
        self.assertIn("| R | paper, scripted | 100 | 90.0 | 3.0 | 0 | 0 / 0 | 10.0 | 13.0 | 1 / 0 / 0 |", page)
        self.assertIn("| R+cbf | replay, reactive | 100 | 90.0 | 3.0 | 0 | 0 / 0 | 10.0 | 9.0 | 1 / 0 / 0 |", page)
        # Reported: the five, R among them; with and without the filter, four worlds each.
        self.assertEqual(svg.count("<circle") - len(crowds.WORLDS), 4 * len(crowds.REPORTED))
        self.assertEqual(svg.count("<rect ") - 1, 4 * len(crowds.REPORTED))
        self.assertNotIn("| CMR | paper", page)
        self.assertEqual(crowds.render_mechanisms(page, self.root)[0], page)

    def test_the_issue_s_aims_on_the_full_protocol(self):
        page, _ = crowds.render_mechanisms(self.BLOCKS, self.root)
        self.assertIn("- paper, oracle, scripted, R, hard: missed: collisions 3.0 % (3; aim at most 0.0 %), "
                      "success 90.0 % (aim at least 100 %)", page)
        self.assertIn("- paper, cv-0.1, reactive, R+cbf, hard: missed: collisions 3.0 % (3; aim at most 0.2 %), "
                      "success 90.0 % (aim at least 95 %)", page)
        # Recorded pedestrians: at most 58 collisions is met, 90 % success is over 80 %.
        self.assertIn("- replay report halves, scripted, R: met", page)
        self.assertIn("- replay report halves, reactive, R: missed: collisions 3.0 % (3; aim at most 2.0 %)", page)
        self.assertNotIn("cv-0.05", page)

    def test_a_missing_variant_is_named(self):
        (self.root / "report" / "replay-C-reactive" / "replay_summary.json").unlink()
        with self.assertRaises(crowds.Missing) as caught:
            crowds.render_mechanisms(self.BLOCKS, self.root)
        self.assertIn("replay-C-reactive", str(caught.exception))


if __name__ == "__main__":
    unittest.main()
