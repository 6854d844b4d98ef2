#!/usr/bin/env python3
"""Writes the report tables of docs/crowds.md from the study's run folders (no number by hand).

The block between `<!-- generated: crowds-report -->` and `<!-- end -->` is rewritten from
`RESULTS/paper-MODE-PEDESTRIANS/summary.json` (safety-filter's, one per perception and
pedestrian mode) and `RESULTS/replay-PEDESTRIANS/replay_summary.json` (ethucy --replay's),
with the issue's aims checked against them. A missing folder is an error naming it.

    python3 scripts/crowds-tables.py results/crowds/report
    python3 scripts/crowds-tables.py --mechanisms results/crowds/mech

With `--mechanisms`, the mechanisms' study's blocks (`crowds-tuning`, `crowds-mechanisms`,
`crowds-best`) and its figure (docs/crowds-tradeoff.svg) are written from
`MECH/tune/{paper,replay}-VARIANT-PEDESTRIANS`, `MECH/report/...` (the same, report sets) and
`MECH/full-VARIANT/` (the full protocol, laid out as the earlier report folder).

Python 3 standard library only.
"""

import argparse
import csv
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



# The mechanisms' study (docs/crowds.md, "The mechanisms' study, stated before its runs").
VARIANTS = ["best", "P", "C", "M", "R", "PCMR", "CMR", "PCM"]  # PMR and PCR: dropped (docs/crowds.md)
# On the report sets: today's best and each mechanism alone (all, PCMR, was dropped for compute),
# and the tuning rule's variant.
REPORTED = ["best", "P", "C", "M", "R"]
WORLDS = [("paper", "scripted"), ("paper", "reactive"), ("replay", "scripted"), ("replay", "reactive")]
WORLD_LABEL = {("paper", "scripted"): "paper, scripted", ("paper", "reactive"): "paper, reactive",
               ("replay", "scripted"): "replay, recorded", ("replay", "reactive"): "replay, reactive"}
DT = 0.1  # the study's step (s): every config of the study has dt = 0.1
# The aims for the replay's report halves (success floor, the earlier report's counts).
REPLAY_AIMS = {"scripted": {"success": 0.80, "max_collisions": 58},
               "reactive": {"success": 0.85, "max_collision_rate": 0.02}}


def counts(groups):
    """Episode counts of a run's groups (a paper variant's levels, a replay method's scenes)."""
    n = sum(g["episodes"] for g in groups)
    count = lambda rate: round(sum(g["episodes"] * rate(g) for g in groups))
    passive = [g["fair"].get("passive") or {} for g in groups]
    return {
        "episodes": n,
        "success": count(lambda g: g["success_rate"]),
        "collision": count(lambda g: g["collision_rate"]),
        "just seen": count(lambda g: g["fair"]["just_seen_rate"]),
        "stopped": count(lambda g: g["fair"]["timeout_stopped_rate"]),
        "moving": count(lambda g: g["fair"]["timeout_moving_rate"]),
        "freezing": sum(g["episodes"] * g["fair"]["freezing_mean"] for g in groups) / n,
        **{k: sum(p.get(k, 0) for p in passive) for k in ("moving_unobserved", "moving_outside_set", "moving_inside_set")},
    }


def world_runs(folder, variant, world, peds):
    """{filtered: (counts, seconds to goal)} of one variant in one world."""
    if world == "paper":
        root = folder / f"paper-{variant}-{peds}"
        groups = load(root / "summary.json")
        steps = success_steps(root / "episodes.csv")
        return {cbf: (counts([g for g in groups if g["variant"].endswith("+cbf") == cbf]), steps.get(cbf))
                for cbf in (False, True)}
    summary = load(folder / f"replay-{variant}-{peds}" / "replay_summary.json")
    out = {}
    for method in summary["methods"]:
        groups = [g for g in summary["summaries"] if g["method"] == method]
        if not groups:
            raise Missing(f"{folder / f'replay-{variant}-{peds}'} has no episodes of {method}: too few windows?")
        c = counts(groups)
        done = [g for g in groups if g["success_rate"] > 0]
        goal = sum(g["time_to_goal_mean"] * g["episodes"] * g["success_rate"] for g in done) / max(c["success"], 1)
        out[method.endswith("+cbf")] = (c, goal if c["success"] else None)
    return out


def success_steps(path):
    """Mean seconds to the goal of the successes in a paper run's episodes.csv, per filtered."""
    if not path.exists():
        raise Missing(f"{path} is missing: run the study's command for it (docs/crowds.md)")
    sums = {}
    with path.open() as f:
        for row in csv.DictReader(f):
            if row["outcome"] == "success":
                key = row["variant"].endswith("+cbf")
                total, n = sums.get(key, (0, 0))
                sums[key] = (total + int(row["steps"]), n + 1)
    return {k: DT * total / n for k, (total, n) in sums.items()}


def study(folder, variants=VARIANTS):
    """[(variant label, {world: (counts, seconds to goal)})] for each variant with and without the filter."""
    runs = {(v, w): world_runs(folder, v, *w) for v in variants for w in WORLDS}
    return [(v + ("+cbf" if cbf else ""), {w: runs[(v, w)][cbf] for w in WORLDS}) for v in variants for cbf in (False, True)]


def pooled_of(worlds):
    n = sum(c["episodes"] for c, _ in worlds.values())
    return n, sum(c["success"] for c, _ in worlds.values()), sum(c["collision"] for c, _ in worlds.values())


def choose(rows):
    """The pooled rule: fewer collisions than today's best and success at most 1 point lower;
    the fewest collisions (then the most successes) wins; none: today's best stays."""
    n0, s0, c0 = pooled_of(dict(rows)["best"])
    ok = [(c, -s, label) for label, worlds in rows for n, s, c in [pooled_of(worlds)]
          if c < c0 and s / n >= s0 / n0 - 0.01]
    return min(ok)[2] if ok else "best"


def tuning_table(rows):
    header = ["variant"] + [WORLD_LABEL[w] + " S / C" for w in WORLDS] + ["pooled success %", "pooled collisions"]
    out = []
    for label, worlds in rows:
        n, s, c = pooled_of(worlds)
        cells = [f"{worlds[w][0]['success']} / {worlds[w][0]['collision']}" for w in WORLDS]
        out.append([label] + cells + [pct(s / n), str(c)])
    return table(header, out)


def report_table(rows):
    header = ["variant", "world", "episodes", "success %", "collision %", "just seen", "timeouts stopped / moving",
              "freezing, % steps", "time to goal, s", "moving contacts unobserved / outside / inside"]
    out = []
    for label, worlds in rows:
        for w in WORLDS:
            c, goal = worlds[w]
            out.append([label, WORLD_LABEL[w], str(c["episodes"]), pct(c["success"] / c["episodes"]),
                        pct(c["collision"] / c["episodes"]), str(c["just seen"]), f"{c['stopped']} / {c['moving']}",
                        pct(c["freezing"]), "-" if goal is None else f"{goal:.1f}",
                        f"{c['moving_unobserved']} / {c['moving_outside_set']} / {c['moving_inside_set']}"])
    return table(header, out)


def full_aims(root, label):
    """The issue's aims on the full report protocol of one variant (laid out as the earlier report)."""
    lines = []
    for mode, peds in PAPER_RUNS:
        if mode == "cv-0.05":
            continue
        for g in load(root / f"paper-{mode}-{peds}" / "summary.json"):
            name = label + ("+cbf" if g["variant"].endswith("+cbf") else "")
            c = counts([g])
            max_c, min_s = (0.0, 1.0) if mode == "oracle" else (PAPER_MAX_COLLISION, PAPER_MIN_SUCCESS)
            lines.append(f"paper, {mode}, {peds}, {name}, {g['level']}: {verdict(aim_misses(c, min_s, max_c))}")
    for peds in PEDESTRIANS:
        summary = load(root / f"replay-{peds}" / "replay_summary.json")
        for method in summary["methods"]:
            c = counts([g for g in summary["summaries"] if g["method"] == method])
            aim = REPLAY_AIMS[peds]
            max_c = aim.get("max_collision_rate", aim.get("max_collisions", 0) / c["episodes"])
            name = label + ("+cbf" if method.endswith("+cbf") else "")
            lines.append(f"replay report halves, {peds}, {name}: {verdict(aim_misses(c, aim['success'], max_c))}")
    return lines


def aim_misses(c, min_success, max_collision_rate):
    n, misses = c["episodes"], []
    if c["collision"] / n > max_collision_rate + 1e-12:
        misses.append(f"collisions {pct(c['collision'] / n)} % ({c['collision']}; aim at most {pct(max_collision_rate)} %)")
    if c["success"] / n < min_success:
        misses.append(f"success {pct(c['success'] / n)} % (aim at least {pct(min_success, 0)} %)")
    if c["moving_inside_set"]:
        misses.append(f"{c['moving_inside_set']} moving contacts inside the stage's set (aim none)")
    return misses


def figure(rows, title):
    """An SVG scatter: success % against collision %, one point per variant and world."""
    width, height, left, bottom, top, right = 760, 480, 60, 50, 30, 190
    colours = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"]
    points = [(label, wi, 100 * c["collision"] / c["episodes"], 100 * c["success"] / c["episodes"])
              for label, worlds in rows for wi, w in enumerate(WORLDS) for c, _ in [worlds[w]]]
    xmax = max(5.0, max(p[2] for p in points) * 1.05)
    ymin = min(50.0, min(p[3] for p in points) - 2)
    sx = lambda x: left + (width - left - right) * x / xmax
    sy = lambda y: top + (height - top - bottom) * (100 - y) / (100 - ymin)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" font-size="11">',
           f'<rect width="{width}" height="{height}" fill="white"/>',
           f'<text x="{left}" y="18" font-size="13">{title}</text>',
           f'<line x1="{left}" y1="{sy(ymin)}" x2="{sx(xmax)}" y2="{sy(ymin)}" stroke="black"/>',
           f'<line x1="{left}" y1="{sy(ymin)}" x2="{left}" y2="{sy(100)}" stroke="black"/>',
           f'<text x="{(left + sx(xmax)) / 2}" y="{height - 12}" text-anchor="middle">collisions, % of episodes</text>',
           f'<text x="14" y="{(top + sy(ymin)) / 2}" transform="rotate(-90 14 {(top + sy(ymin)) / 2})" '
           f'text-anchor="middle">success, % of episodes</text>']
    for k in range(6):
        x, y = xmax * k / 5, ymin + (100 - ymin) * k / 5
        out.append(f'<text x="{sx(x):.1f}" y="{sy(ymin) + 14}" text-anchor="middle">{x:.1f}</text>')
        out.append(f'<text x="{left - 6}" y="{sy(y) + 4:.1f}" text-anchor="end">{y:.0f}</text>')
    for label, wi, x, y in points:
        shape = "rect" if label.endswith("+cbf") else "circle"
        attrs = (f'x="{sx(x) - 3:.1f}" y="{sy(y) - 3:.1f}" width="6" height="6"' if shape == "rect"
                 else f'cx="{sx(x):.1f}" cy="{sy(y):.1f}" r="3.5"')
        out.append(f'<{shape} {attrs} fill="{colours[wi]}"><title>{label}, {WORLD_LABEL[WORLDS[wi]]}: '
                   f'{y:.1f} % success, {x:.1f} % collisions</title></{shape}>')
        out.append(f'<text x="{sx(x) + 5:.1f}" y="{sy(y) - 4:.1f}" font-size="9" fill="{colours[wi]}">{label}</text>')
    for wi, w in enumerate(WORLDS):
        y = top + 20 + 18 * wi
        out.append(f'<circle cx="{width - right + 20}" cy="{y}" r="4" fill="{colours[wi]}"/>')
        out.append(f'<text x="{width - right + 30}" y="{y + 4}">{WORLD_LABEL[w]}</text>')
    y = top + 20 + 18 * len(WORLDS)
    out.append(f'<text x="{width - right + 14}" y="{y + 4}">circle: planner; square: +cbf</text>')
    return "\n".join(out + ["</svg>", ""])


def replace_block(page, name, body):
    block = re.compile(rf"(<!-- generated: {name} -->\n).*?(<!-- end -->)", re.S)
    if not block.search(page):
        raise ValueError(f"the page has no `<!-- generated: {name} -->` ... `<!-- end -->` block")
    return block.sub(lambda m: m.group(1) + body + m.group(2), page)


def render_mechanisms(page, folder):
    """The page with the mechanisms' blocks rewritten from `folder`, and the figure's SVG."""
    note = "\n_Generated by `python3 scripts/crowds-tables.py --mechanisms` from the run folders._\n"
    tuned = study(folder / "tune")
    chosen = choose(tuned)
    page = replace_block(page, "crowds-tuning", f"{tuning_table(tuned)}\n\nBy the pooled rule: **{chosen}**.\n{note}")
    base = chosen.removesuffix("+cbf")
    reported = study(folder / "report", REPORTED + ([base] if base not in REPORTED else []))
    page = replace_block(page, "crowds-mechanisms", f"{report_table(reported)}\n{note}")
    aims = full_aims(folder / f"full-{base}", base)
    page = replace_block(page, "crowds-best", "The aims:\n\n" + "\n".join(f"- {a}" for a in aims) + "\n" + note)
    return page, figure(reported, "Report sets (cv-0.1, one noise seed; replay report halves)")

def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", type=Path, nargs="?", help="the earlier study's report folder")
    parser.add_argument("--mechanisms", type=Path, help="the mechanisms' study folder (tune/, report/, full-*/)")
    parser.add_argument("--choice", action="store_true", help="with --mechanisms: print the tuning rule's variant only")
    parser.add_argument("--page", type=Path, default=PAGE)
    args = parser.parse_args(argv)
    if args.choice:
        if args.mechanisms is None:
            parser.error("--choice needs --mechanisms FOLDER")
        print(choose(study(args.mechanisms / "tune")).removesuffix("+cbf"))
        return
    if args.results is None and args.mechanisms is None:
        parser.error("name a report folder, --mechanisms FOLDER, or both")
    page = args.page.read_text()
    if args.results is not None:
        page = render(page, args.results)
    if args.mechanisms is not None:
        page, figure = render_mechanisms(page, args.mechanisms)
        figure_path = args.page.parent / "crowds-tradeoff.svg"
        figure_path.write_text(figure)
        print(f"wrote {figure_path}")
    args.page.write_text(page)
    print(f"wrote {args.page}")


if __name__ == "__main__":
    main()
