#!/usr/bin/env python3
"""Tests of scripts/perf-tables.py on a made-up criterion folder: `python3 scripts/test_perf_tables.py`."""

import importlib.util
import json
import tempfile
import unittest
from pathlib import Path

SCRIPT = Path(__file__).resolve().parent / "perf-tables.py"
SPEC = importlib.util.spec_from_file_location("perf_tables", SCRIPT)
perf = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(perf)

META = {"cpu": "Test CPU", "cores": 2, "load": "0.50"}


def write_estimate(root, group, bench_id, median_ns, baseline="new"):
    path = Path(root) / group / bench_id / baseline / "estimates.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    estimate = {"point_estimate": median_ns, "standard_error": 1.0}
    path.write_text(json.dumps({"mean": dict(estimate, point_estimate=2 * median_ns), "median": estimate}))


def paper_solve_rows(root, serial_ns):
    """Every paper_solve row, serial at `serial_ns`, the spin backend on 2 threads at half."""
    for peds in perf.PEDESTRIANS:
        times = {"scalar": 20 * serial_ns, "serial": serial_ns, "rayon1": serial_ns, "rayon2": serial_ns,
                 "spin1": serial_ns, "spin2": serial_ns / 2, "serial_fast": 0.8 * serial_ns,
                 "rayon2_fast": 0.8 * serial_ns, "spin2_fast": 0.4 * serial_ns,
                 "serial_fast_exp": 0.5 * serial_ns, "spin2_fast_exp": 0.25 * serial_ns}
        for name, ns in times.items():
            write_estimate(root, "paper_solve", f"{name}/{peds}", ns)


class PerfTables(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.root = self.dir.name

    def tearDown(self):
        self.dir.cleanup()

    def test_reads_the_median_not_the_mean(self):
        write_estimate(self.root, "paper_solve", "serial/7", 250_000.0)
        self.assertEqual(perf.median_ns(self.root, "paper_solve", "serial/7"), 250_000.0)

    def test_a_missing_estimate_names_its_file(self):
        with self.assertRaises(perf.Missing) as caught:
            perf.median_ns(self.root, "paper_solve", "spin2/7")
        self.assertIn(str(Path("paper_solve", "spin2/7", "new", "estimates.json")), str(caught.exception))

    def test_rewrites_only_the_generated_blocks(self):
        paper_solve_rows(self.root, 250_000.0)
        page = "intro\n<!-- generated: paper_solve -->\nold table\n<!-- end -->\noutro\n"
        out = perf.render(page, self.root, META)
        self.assertTrue(out.startswith("intro\n<!-- generated: paper_solve -->\n| pedestrians |"))
        self.assertTrue(out.endswith("<!-- end -->\noutro\n"))
        self.assertNotIn("old table", out)
        # 7 pedestrians: 5 ms scalar, 0.25 ms serial, 0.125 ms on 2 threads, ratio 0.50, 40x.
        self.assertIn("| 7 | 5 ms | 0.25 ms | 0.25 ms | 0.25 ms | 0.25 ms | 0.125 ms | 0.50 | 40x |", out)
        self.assertIn("Test CPU (2 cores); load average (1 min) 0.50", out)
        # Rendering its own output again changes nothing.
        self.assertEqual(perf.render(out, self.root, META), out)

    def test_the_fast_noise_rows_stand_beside_the_default(self):
        paper_solve_rows(self.root, 250_000.0)
        out = perf.render("<!-- generated: fast_noise -->\n<!-- end -->\n", self.root, META)
        self.assertIn("| pedestrians | serial | serial, fast | fast / standard | rayon, 2 threads |", out)
        # 7 pedestrians: fast at 0.8 of serial and rayon, spin 0.1 ms fast against 0.125 ms.
        self.assertIn("| 7 | 0.25 ms | 0.2 ms | 0.80 | 0.25 ms | 0.2 ms | 0.80 | 0.125 ms | 0.1 ms | 0.80 |", out)
        (Path(self.root) / "paper_solve" / "spin2_fast" / "7" / "new" / "estimates.json").unlink()
        with self.assertRaises(perf.Missing) as caught:
            perf.render("<!-- generated: fast_noise -->\n<!-- end -->\n", self.root, META)
        self.assertIn("spin2_fast", str(caught.exception))

    def test_the_fast_exponential_rows_give_the_ratios_to_scalar(self):
        paper_solve_rows(self.root, 250_000.0)
        out = perf.render("<!-- generated: fast_exp -->\n<!-- end -->\n", self.root, META)
        # 7 pedestrians: 0.2 ms and 0.125 ms on one thread, 0.1 and 0.0625 ms on two; scalar 5 ms.
        self.assertIn("| 7 | 0.2 ms | 0.125 ms | 0.62 | 0.1 ms | 0.0625 ms | 0.62 | 40x | 80x |", out)

    def test_the_paced_rows_carry_the_workers_cpu_time(self):
        for period in [2, 20]:
            group = f"paper_solve_paced_{period}ms"
            write_estimate(self.root, group, "serial", 500_000.0)
            write_estimate(self.root, group, "spin2", 300_000.0)
        page = "<!-- generated: paced -->\n<!-- end -->\n"
        with self.assertRaises(perf.Missing) as caught:
            perf.render(page, self.root, META)
        self.assertIn("worker_cpu.json", str(caught.exception))
        for period in [2, 20]:
            path = Path(self.root) / f"paper_solve_paced_{period}ms" / "spin2" / "worker_cpu.json"
            path.write_text(json.dumps({"periods": 10, "solve_ns": 310_000.0, "worker_cpu_ns": 600_000.0}))
        out = perf.render(page, self.root, META)
        self.assertIn("| 20 ms | 0.5 ms | 0.3 ms | 0.60 | 0.6 ms | 0.81 ms |", out)

    def test_a_block_without_its_estimates_fails(self):
        page = "<!-- generated: busy_core -->\n<!-- end -->\n"
        paper_solve_rows(self.root, 250_000.0)
        with self.assertRaises(perf.Missing) as caught:
            perf.render(page, self.root, META)
        self.assertIn(perf.BUSY_BASELINE, str(caught.exception))

    def test_an_unknown_block_or_none_fails(self):
        with self.assertRaises(perf.Missing):
            perf.render("<!-- generated: nonsense -->\n<!-- end -->\n", self.root, META)
        with self.assertRaises(perf.Missing):
            perf.render("no markers\n", self.root, META)

    def test_check_fails_on_a_stale_page_and_passes_on_a_fresh_one(self):
        paper_solve_rows(self.root, 250_000.0)
        page = Path(self.root) / "performance.md"
        page.write_text("<!-- generated: paper_solve -->\n<!-- end -->\n")
        args = ["--criterion", self.root, "--page", str(page)]
        with self.assertRaises(SystemExit):
            perf.main(args + ["--check"])
        perf.main(args)
        perf.main(args + ["--check"])
        paper_solve_rows(self.root, 300_000.0)
        with self.assertRaises(SystemExit):
            perf.main(args + ["--check"])


if __name__ == "__main__":
    unittest.main()
