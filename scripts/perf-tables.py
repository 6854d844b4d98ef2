#!/usr/bin/env python3
"""Writes the tables of docs/performance.md from criterion's estimates (no number by hand).

Each table sits between `<!-- generated: NAME -->` and `<!-- end -->` in the page; only those
blocks are rewritten. Times are criterion's median point estimates
(target/criterion/<group>/<id>/<baseline>/estimates.json, in ns). A missing estimate is an
error that names the file and the command that makes it.

    python3 scripts/perf-tables.py --run   # runs the benches (quiet, then with a busy core), then writes
    python3 scripts/perf-tables.py         # writes from the estimates already in target/criterion
    python3 scripts/perf-tables.py --check # fails if the page differs from what the estimates give

Python 3 standard library only.
"""

import argparse
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "performance.md"
CRITERION = ROOT / "target" / "criterion"

BENCH = "cargo bench -p mppi-benches --bench solve --"
PENDULUM_BENCH = "cargo bench -p mppi-benches --bench pendulum"
# The rows every table reads; the busy-core run repeats the 7-pedestrian paper solve.
QUIET_FILTER = "paper_solve|handoff|scaling_T|mppi_generic_diff_drive_T100|nav2_like_K2000_T56"
BUSY_FILTER = "paper_solve/(serial|rayon2|spin1|spin2)/7"
BUSY_BASELINE = "busy"
SPINNER = ["sh", "-c", "while :; do :; done"]

PEDESTRIANS = [1, 4, 7]
SAMPLES = [128, 512, 2048, 8192, 16384]

# Published peer numbers: constants with their source, on other hardware than ours.
MPPI_GENERIC_SOURCE = (
    "MPPI-Generic (Vlahov et al., 2024, arXiv:2409.07563), differential-drive case, T = 100"
)
MPPI_GENERIC_RTX4090_MS = {1024: 0.131, 2048: 0.146, 4096: 0.170, 16384: 0.389}
NAV2_I9_13900K_MS = {1024: 3.36, 2048: 6.74, 4096: 13.9, 16384: 62.3}
NAV2_DEFAULT_SOURCE = "Nav2 MPPI controller pull requests (ros-navigation/navigation2)"
NAV2_DEFAULT_MS = [
    ("2000 x 56, all critics", 9.0),
    ("2000 x 50, after the Eigen port", 7.5),
]


class Missing(Exception):
    """An estimate file that is not there."""


def median_ns(criterion, group, bench_id, baseline="new"):
    """Criterion's median point estimate (ns) of `group/bench_id`."""
    path = Path(criterion) / group / bench_id / baseline / "estimates.json"
    try:
        text = path.read_text()
    except OSError as e:
        raise Missing(f"{path}: {e.strerror}; run `{BENCH} \"{group}\"` first") from None
    try:
        return float(json.loads(text)["median"]["point_estimate"])
    except (ValueError, KeyError, TypeError) as e:
        raise Missing(f"{path}: no median point estimate ({e!r})") from None


def ms(ns):
    """A time in ms with three significant digits."""
    value = ns / 1e6
    return f"{value:.3g} ms" if value < 100 else f"{value:.0f} ms"


def us(ns):
    """A time in us with one decimal."""
    return f"{ns / 1e3:.1f} us"


def ratio(a, b):
    return f"{a / b:.2f}"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def paper_solve(est):
    rows = []
    for peds in PEDESTRIANS:
        t = {name: est("paper_solve", f"{name}/{peds}") for name in
             ["scalar", "serial", "rayon1", "rayon2", "spin1", "spin2"]}
        steps_per_s = 512 * 40 / (t["spin2"] / 1e9)
        rows.append([str(peds)] + [ms(t[n]) for n in ["scalar", "serial", "rayon1", "rayon2", "spin1", "spin2"]]
                    + [ratio(t["spin2"], t["serial"]), f"{t['scalar'] / t['spin2']:.0f}x",
                       f"{steps_per_s / 1e6:.0f} M"])
    header = ["pedestrians", "scalar", "serial", "rayon, 1 thread", "rayon, 2 threads",
              "spin, 1 thread", "spin, 2 threads", "spin 2 threads / serial",
              "scalar / spin 2 threads", "rollout-steps/s, spin 2 threads"]
    return table(header, rows)


def fast_noise(est):
    """The opt-in fast noise generator (`*_fast`) beside the default, per backend."""
    backends = [("serial", "serial"), ("rayon2", "rayon, 2 threads"), ("spin2", "spin, 2 threads")]
    rows = []
    for peds in PEDESTRIANS:
        row = [str(peds)]
        for name, _ in backends:
            standard, fast = est("paper_solve", f"{name}/{peds}"), est("paper_solve", f"{name}_fast/{peds}")
            row += [ms(standard), ms(fast), ratio(fast, standard)]
        rows.append(row)
    header = ["pedestrians"]
    for _, label in backends:
        header += [label, f"{label}, fast", "fast / standard"]
    return table(header, rows)


def busy_core(est):
    names = ["serial", "rayon2", "spin1", "spin2"]
    quiet = {n: est("paper_solve", f"{n}/7") for n in names}
    busy = {n: est("paper_solve", f"{n}/7", BUSY_BASELINE) for n in names}
    rows = [[label] + [ms(t[n]) for n in names] + [ratio(t["spin2"], t["serial"]), ratio(t["spin2"], t["spin1"])]
            for label, t in [("idle", quiet), ("busy (spinner)", busy)]]
    header = ["other core", "serial", "rayon, 2 threads", "spin, 1 thread", "spin, 2 threads",
              "spin 2 threads / serial", "spin 2 threads / spin 1 thread"]
    return table(header, rows)


def fast_exp(est):
    """The PGIF cost's opt-in fast exponential with the fast noise (`*_fast_exp`)."""
    rows = []
    for peds in PEDESTRIANS:
        t = {n: est("paper_solve", f"{n}/{peds}") for n in
             ["scalar", "serial_fast", "serial_fast_exp", "spin2_fast", "spin2_fast_exp"]}
        rows.append([str(peds), ms(t["serial_fast"]), ms(t["serial_fast_exp"]),
                     ratio(t["serial_fast_exp"], t["serial_fast"]), ms(t["spin2_fast"]), ms(t["spin2_fast_exp"]),
                     ratio(t["spin2_fast_exp"], t["spin2_fast"]),
                     f"{t['scalar'] / t['serial_fast_exp']:.0f}x", f"{t['scalar'] / t['spin2_fast_exp']:.0f}x"])
    header = ["pedestrians", "serial, fast noise", "serial, fast noise and exp", "ratio",
              "spin, 2 threads, fast noise", "spin, 2 threads, fast noise and exp", "ratio",
              "scalar / serial, both fast", "scalar / spin 2 threads, both fast"]
    return table(header, rows)


def worker_cpu(criterion, group):
    """The paced run's mean solve and worker CPU time per period (ns), from worker_cpu.json."""
    path = Path(criterion) / group / "spin2" / "worker_cpu.json"
    try:
        data = json.loads(path.read_text())
        return data["solve_ns"], data["worker_cpu_ns"]
    except (OSError, ValueError, KeyError) as e:
        raise Missing(f"{path}: {e!r}; run `{BENCH} \"{group}\"` first") from None


def paced(est, criterion):
    rows = []
    for period in [2, 20]:
        group = f"paper_solve_paced_{period}ms"
        t = {n: est(group, n) for n in ["serial", "spin2"]}
        solve, worker = worker_cpu(criterion, group)
        rows.append([f"{period} ms", ms(t["serial"]), ms(t["spin2"]), ratio(t["spin2"], t["serial"]),
                     ms(worker), ms(solve + 0.5e6)])
    header = ["period", "serial", "spin, 2 threads", "spin 2 threads / serial",
              "worker's CPU time per period", "limit: spin solve + 0.5 ms"]
    return table(header, rows)


def pendulum(est):
    """pytorch_mppi's pendulum on one thread, each form, standard and fast noise."""
    rows = []
    for k in [1000, 4096]:
        t = {n: est("pendulum_T15", f"{n}/{k}") for n in
             ["closures", "lanes", "batched", "lanes_fast", "batched_fast"]}
        rows.append([str(k)] + [ms(t[n]) for n in ["closures", "lanes", "batched", "lanes_fast", "batched_fast"]]
                    + [ratio(t["lanes"], t["batched"]), ratio(t["lanes_fast"], t["lanes"]),
                       ratio(t["batched_fast"], t["batched"])])
    header = ["K", "closures (`FnDynamics`/`FnCost`, libm)", "lane form", "hand-written batched",
              "lane form, fast noise", "batched, fast noise", "lane / batched", "lanes fast / standard",
              "batched fast / standard"]
    return table(header, rows)


def handoff(est):
    t = {n: est("handoff_K128_T1", n) for n in ["serial", "rayon2", "spin2"]}
    return table(["serial", "rayon, 2 threads", "spin, 2 threads", "rayon - serial", "spin - serial"],
                 [[us(t["serial"]), us(t["rayon2"]), us(t["spin2"]), us(t["rayon2"] - t["serial"]),
                   us(t["spin2"] - t["serial"])]])


def scaling(est):
    rows = []
    for horizon in [40, 100]:
        group = f"scaling_T{horizon}"
        rayon2 = [est(group, str(k)) for k in SAMPLES]
        spin1 = [est(group, f"spin1/{k}") for k in SAMPLES]
        spin2 = [est(group, f"spin2/{k}") for k in SAMPLES]
        rows += [
            [f"T = {horizon}, rayon, 2 threads"] + [ms(t) for t in rayon2],
            [f"T = {horizon}, spin, 1 thread"] + [ms(t) for t in spin1],
            [f"T = {horizon}, spin, 2 threads"] + [ms(t) for t in spin2],
            [f"T = {horizon}, spin 2 threads / 1 thread"] + [ratio(b, a) for a, b in zip(spin1, spin2)],
        ]
    return table(["K"] + [str(k) for k in SAMPLES], rows)


def peers(est):
    group = "mppi_generic_diff_drive_T100"
    rows = []
    for k, gpu in MPPI_GENERIC_RTX4090_MS.items():
        rows.append([str(k), ms(est(group, f"spin2/{k}")), ms(est(group, str(k))),
                     f"{gpu} ms", f"{NAV2_I9_13900K_MS[k]} ms"])
    header = ["K (T = 100)", "ours, spin, 2 threads", "ours, rayon, 2 threads",
              "MPPI-Generic, RTX 4090 (published)", "Nav2, i9-13900K (published in the same paper)"]
    diff_drive = table(header, rows)
    nav_group = "nav2_like_K2000_T56"
    nav_rows = [["ours, 2000 x 56, spin, 2 threads", ms(est(nav_group, "spin2"))],
                ["ours, 2000 x 56, rayon, 2 threads", ms(est(nav_group, "rayon2"))]]
    nav_rows += [[f"Nav2 (published), {what}", f"about {t} ms"] for what, t in NAV2_DEFAULT_MS]
    nav2 = table(["Nav2's default size", "time per solve"], nav_rows)
    return "\n".join([
        f"Source of the published rows: {MPPI_GENERIC_SOURCE}; {NAV2_DEFAULT_SOURCE}.",
        "They ran on other hardware (an RTX 4090 GPU, an i9-13900K CPU) than our rows.",
        "",
        diff_drive,
        "",
        nav2,
    ])


TABLES = {"paper_solve": paper_solve, "fast_noise": fast_noise, "fast_exp": fast_exp, "busy_core": busy_core,
          "paced": paced, "handoff": handoff, "scaling": scaling, "peers": peers, "pendulum": pendulum}
# The tables that also read files beside criterion's estimates.
NEEDS_CRITERION_DIR = {"paced"}


def cpu_name(cpuinfo="/proc/cpuinfo"):
    try:
        for line in Path(cpuinfo).read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "an unknown CPU"


def caption(meta, name):
    command = f"`{PENDULUM_BENCH}`" if name == "pendulum" else f"`{BENCH} \"{QUIET_FILTER}\"`"
    text = f"_Generated by `python3 scripts/perf-tables.py` from criterion medians of {command}"
    if name == "busy_core":
        text += (f" and, for the busy row, `{BENCH} --save-baseline {BUSY_BASELINE} \"{BUSY_FILTER}\"` "
                 f"beside `{' '.join(SPINNER[:2])} '{SPINNER[2]}'`")
    text += f", on {meta['cpu']} ({meta['cores']} cores)"
    if meta.get("load"):
        text += f"; load average (1 min) {meta['load']}"
    return text + "._"


def render(page, criterion, meta):
    """`page` with every generated block rewritten; raises Missing for an absent estimate."""
    def est(group, bench_id, baseline="new"):
        return median_ns(criterion, group, bench_id, baseline)

    def block(match):
        name = match.group(1)
        if name not in TABLES:
            raise Missing(f"{PAGE.name}: no table named {name!r} (known: {', '.join(TABLES)})")
        body = TABLES[name](est, criterion) if name in NEEDS_CRITERION_DIR else TABLES[name](est)
        return f"<!-- generated: {name} -->\n{body}\n\n{caption(meta, name)}\n<!-- end -->"

    out, count = re.subn(r"<!-- generated: (\w+) -->.*?<!-- end -->", block, page, flags=re.S)
    if count == 0:
        raise Missing(f"{PAGE.name}: no `<!-- generated: NAME -->` block")
    return out


def loadavg():
    return Path("/proc/loadavg").read_text().split()[0]


def run_benches():
    """Busy first, then quiet (the solve bench, then the pendulum's): a saved baseline also
    writes `new`, which the quiet run replaces."""
    loads = []
    spinner = subprocess.Popen(SPINNER)
    try:
        time.sleep(1)
        loads.append(loadavg())
        subprocess.run(f'{BENCH} --save-baseline {BUSY_BASELINE} "{BUSY_FILTER}"', shell=True, check=True, cwd=ROOT)
    finally:
        spinner.kill()
        spinner.wait()
    loads.append(loadavg())
    subprocess.run(f'{BENCH} "{QUIET_FILTER}"', shell=True, check=True, cwd=ROOT)
    subprocess.run(PENDULUM_BENCH, shell=True, check=True, cwd=ROOT)
    loads.append(loadavg())
    return f"{loads[1]}-{loads[2]} for the quiet run, {loads[0]} at the start of the busy one"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--run", action="store_true", help="run the benches first")
    parser.add_argument("--check", action="store_true", help="fail if the page is not what the estimates give")
    parser.add_argument("--criterion", default=os.environ.get("CARGO_TARGET_DIR", str(ROOT / "target")) + "/criterion")
    parser.add_argument("--page", default=str(PAGE))
    args = parser.parse_args(argv)
    meta = {"cpu": cpu_name(), "cores": os.cpu_count()}
    if args.run:
        meta["load"] = run_benches()
    page = Path(args.page)
    text = page.read_text()
    if not args.run:
        # The load is the one thing not in the estimates: keep what the last --run recorded.
        old_loads = re.findall(r"; load average \(1 min\) ([^_]*)\._", text)
        meta["load"] = old_loads[0] if old_loads else None
    try:
        out = render(text, args.criterion, meta)
    except Missing as e:
        sys.exit(f"perf-tables: {e}")
    if args.check:
        if out != text:
            sys.exit(f"perf-tables: {page} differs from the estimates in {args.criterion}")
        return
    page.write_text(out)


if __name__ == "__main__":
    main()
