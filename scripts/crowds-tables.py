#!/usr/bin/env python3
"""Writes the report tables of docs/crowds.md from the study's run folders (no number by hand).

The block between `<!-- generated: crowds-report -->` and `<!-- end -->` is rewritten from
`RESULTS/paper-MODE-PEDESTRIANS/summary.json` (safety-filter's, one per perception and
pedestrian mode) and `RESULTS/replay-PEDESTRIANS/replay_summary.json` (ethucy --replay's),
with the issue's aims checked against them. A missing folder is an error naming it.

    python3 scripts/crowds-tables.py results/crowds/report

Python 3 standard library only.
"""

import argparse
import json
import re
from pathlib import Path

PAGE = Path(__file__).resolve().parent.parent / "docs" / "crowds.md"
BLOCK = re.compile(r"(<!-- generated: crowds-report -->\n).*?(<!-- end -->)", re.S)
# Perception and pedestrian modes of the paper runs, in the page's order.
PAPER_RUNS = [("oracle", "scripted"), ("cv-0.05", "scripted"), ("cv-0.05", "reactive"),
              ("cv-0.1", "scripted"), ("cv-0.1", "reactive")]
PEDESTRIANS = ["scripted", "reactive"]
# The aims, stated in the issue before the work.
PAPER_MAX_COLLISION, PAPER_MIN_SUCCESS = 0.002, 0.95
REPLAY_MIN_SUCCESS = {"scripted": 0.85, "reactive": 0.90}


class Missing(Exception):
    """A run folder or file that is not there."""


def load(path):
    if not path.exists():
        raise Missing(f"{path} is missing: run the study's command for it (docs/crowds.md)")
    return json.loads(path.read_text())


def pct(x, digits=1):
    return f"{100 * x:.{digits}f}"


def variant_label(name):
    return "best+cbf" if name.endswith("+cbf") else "best"


def paper_table(root):
    header = ["perception", "pedestrians", "variant", "level", "episodes", "success %", "collision %", "timeout %",
              "at fault %", "freezing, % steps", "timeout stopped / moving %"]
    rows, aims = [], []
    for mode, peds in PAPER_RUNS:
        for g in load(root / f"paper-{mode}-{peds}" / "summary.json"):
            f = g["fair"]
            label = variant_label(g["variant"])
            rows.append([mode, peds, label, g["level"], str(g["episodes"]), pct(g["success_rate"]), pct(g["collision_rate"]),
                         pct(g["timeout_rate"]), pct(f["at_fault_rate"]), pct(f["freezing_mean"]),
                         f"{pct(f['timeout_stopped_rate'])} / {pct(f['timeout_moving_rate'])}"])
            if mode == "cv-0.1":
                aims.append(paper_aim(peds, label, g))
    return table(header, rows), aims


def paper_aim(peds, label, g):
    misses = []
    if g["collision_rate"] > PAPER_MAX_COLLISION:
        misses.append(f"collisions {pct(g['collision_rate'])} % (aim at most {pct(PAPER_MAX_COLLISION)} %)")
    if g["success_rate"] < PAPER_MIN_SUCCESS:
        misses.append(f"success {pct(g['success_rate'])} % (aim at least {pct(PAPER_MIN_SUCCESS, 0)} %)")
    return f"paper, cv-0.1, {peds}, {label}, {g['level']}: {verdict(misses)}"


def pooled(groups):
    """Episode counts summed over a replay variant's scenes and kinds."""
    n = sum(g["episodes"] for g in groups)
    count = lambda rate: round(sum(g["episodes"] * rate(g) for g in groups))
    return n, {
        "success": count(lambda g: g["success_rate"]),
        "collision": count(lambda g: g["collision_rate"]),
        "at fault": count(lambda g: g["fair"]["at_fault_rate"]),
        "just seen": count(lambda g: g["fair"]["just_seen_rate"]),
        "timeout": count(lambda g: g["timeout_rate"]),
        "stopped": count(lambda g: g["fair"]["timeout_stopped_rate"]),
    }, sum(g["episodes"] * g["fair"]["freezing_mean"] for g in groups) / n


def replay_table(root):
    header = ["pedestrians", "variant", "episodes", "success %", "collisions (at fault / just seen)",
              "timeouts (stopped)", "freezing, % steps"]
    rows, aims = [], []
    for peds in PEDESTRIANS:
        summary = load(root / f"replay-{peds}" / "replay_summary.json")
        for method in summary["methods"]:
            n, c, freezing = pooled([g for g in summary["summaries"] if g["method"] == method])
            label = variant_label(method)
            rows.append([peds, label, str(n), pct(c["success"] / n), f"{c['collision']} ({c['at fault']} / {c['just seen']})",
                         f"{c['timeout']} ({c['stopped']})", pct(freezing)])
            aims.append(replay_aim(peds, label, n, c))
    return table(header, rows), aims


def replay_aim(peds, label, n, c):
    misses = []
    faults, what = (c["at fault"], "at-fault collisions") if peds == "scripted" else (c["collision"], "collisions")
    if faults:
        misses.append(f"{faults} {what} (aim none)")
    success = c["success"] / n
    if success < REPLAY_MIN_SUCCESS[peds]:
        misses.append(f"success {pct(success)} % (aim at least {pct(REPLAY_MIN_SUCCESS[peds], 0)} %)")
    return f"replay report halves, {peds}, {label}: {verdict(misses)}"


def verdict(misses):
    return "met" if not misses else "missed: " + ", ".join(misses)


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])


def render(page, root):
    paper, paper_aims = paper_table(root)
    replay, replay_aims = replay_table(root)
    aims = "\n".join(f"- {a}" for a in paper_aims + replay_aims)
    body = (f"Paper benchmark:\n\n{paper}\n\n"
            f"Replay, pooled over its scenes and kinds:\n\n{replay}\n\n"
            f"The aims:\n\n{aims}\n\n_Generated by `python3 scripts/crowds-tables.py` from the run folders._\n")
    if not BLOCK.search(page):
        raise ValueError("the page has no `<!-- generated: crowds-report -->` ... `<!-- end -->` block")
    return BLOCK.sub(lambda m: m.group(1) + body + m.group(2), page)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", type=Path, help="the study's report folder")
    parser.add_argument("--page", type=Path, default=PAGE)
    args = parser.parse_args(argv)
    args.page.write_text(render(args.page.read_text(), args.results))
    print(f"wrote {args.page}")


if __name__ == "__main__":
    main()
