#!/usr/bin/env python3
"""Checks that a refactor left benchmark results unchanged.

Usage: scripts/compare-results.py BEFORE_DIR AFTER_DIR

Compares every file of BEFORE_DIR (recursively) with the same path under AFTER_DIR:

- JSON: every key present before must have the same value after (new keys are allowed);
- CSV: every column present before must have the same cells after (new columns allowed);
- Markdown: every table column present before (by header) must have the same cells after,
  and every line outside tables must be unchanged;
- anything else: byte for byte.

Wall-clock measurements are skipped: JSON keys and CSV/markdown columns whose names mention
milliseconds or microseconds per step, QP times or wall time, and the `in N s` of a line.
Exits 1 and lists the differences if there are any.
"""

import csv
import io
import json
import re
import sys
from pathlib import Path

TIMING_KEY = re.compile(r"(^|_)(ms|us|wall)(_|$)|step_ms|qp_us|wall_s")
TIMING_HEADER = re.compile(r"ms/step|QP us|ms_per_step|qp_us")
WALL_TIME = re.compile(r"in \d+(\.\d+)? s\b")


def compare_json(before, after, path, out):
    if isinstance(before, dict):
        if not isinstance(after, dict):
            out.append(f"{path}: object became {type(after).__name__}")
            return
        for key, value in before.items():
            if TIMING_KEY.search(key):
                continue
            if key not in after:
                out.append(f"{path}.{key}: missing")
            else:
                compare_json(value, after[key], f"{path}.{key}", out)
    elif isinstance(before, list):
        if not isinstance(after, list) or len(before) != len(after):
            out.append(f"{path}: list length {len(before)} became {len(after) if isinstance(after, list) else after!r}")
            return
        for i, (b, a) in enumerate(zip(before, after)):
            compare_json(b, a, f"{path}[{i}]", out)
    elif before != after:
        out.append(f"{path}: {before!r} became {after!r}")


def compare_columns(name, before_rows, after_rows, out):
    """Rows are lists of cells, the first row the header."""
    if not before_rows:
        return
    header, rows = before_rows[0], before_rows[1:]
    after_header, after_body = (after_rows[0], after_rows[1:]) if after_rows else ([], [])
    if len(rows) != len(after_body):
        out.append(f"{name}: {len(rows)} rows became {len(after_body)}")
        return
    for c, column in enumerate(header):
        if TIMING_HEADER.search(column):
            continue
        if column not in after_header:
            out.append(f"{name}: column {column!r} missing")
            continue
        a = after_header.index(column)
        for r, (b_row, a_row) in enumerate(zip(rows, after_body)):
            if b_row[c] != a_row[a]:
                out.append(f"{name} row {r + 1} {column!r}: {b_row[c]!r} became {a_row[a]!r}")


def markdown_parts(text):
    """Tables (lists of rows of cells, separator rows dropped) and the other lines."""
    tables, lines, current = [], [], None
    for line in text.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if current is None:
                current = []
                tables.append(current)
            if not all(re.fullmatch(r":?-+:?", c) for c in cells):
                current.append(cells)
        else:
            current = None
            lines.append(WALL_TIME.sub("in N s", line))
    return tables, lines


def compare_file(before, after, name, out):
    if not after.exists():
        out.append(f"{name}: missing")
        return
    suffix = before.suffix
    if suffix == ".json":
        compare_json(json.loads(before.read_text()), json.loads(after.read_text()), name, out)
    elif suffix == ".csv":
        read = lambda p: list(csv.reader(io.StringIO(p.read_text())))
        compare_columns(name, read(before), read(after), out)
    elif suffix == ".md":
        (bt, bl), (at, al) = markdown_parts(before.read_text()), markdown_parts(after.read_text())
        if bl != al:
            out.append(f"{name}: text outside the tables differs")
        if len(bt) != len(at):
            out.append(f"{name}: {len(bt)} tables became {len(at)}")
        for k, (b, a) in enumerate(zip(bt, at)):
            compare_columns(f"{name} table {k + 1}", b, a, out)
    elif before.read_bytes() != after.read_bytes():
        out.append(f"{name}: differs")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    before_dir, after_dir = Path(sys.argv[1]), Path(sys.argv[2])
    out, files = [], 0
    for before in sorted(p for p in before_dir.rglob("*") if p.is_file()):
        name = str(before.relative_to(before_dir))
        compare_file(before, after_dir / name, name, out)
        files += 1
    for line in out[:200]:
        print(line)
    if len(out) > 200:
        print(f"... and {len(out) - 200} more")
    print(f"{files} files compared, {len(out)} differences")
    sys.exit(1 if out or files == 0 else 0)


if __name__ == "__main__":
    main()
