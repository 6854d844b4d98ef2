#!/usr/bin/env python3
"""Checks the layering: no crate depends on an application crate.

Usage: scripts/check-deps.py [METADATA_JSON ...]

An application is a crate under examples/ with a binary target. Every local crate (one whose
manifest lies in this repository) of the workspace, of the Python package (`python/`, its
own workspace and lock file) and of the fuzz targets (`fuzz/`, likewise) is checked: none of its dependencies (normal, dev or build) may be
an application. Without arguments, it reads `cargo metadata --locked` of the three workspaces;
with arguments, the given `cargo metadata --format-version 1` outputs. Exits 1 naming every
offending edge (`crate -> application`), 0 when there is none.
"""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MANIFESTS = [ROOT / "Cargo.toml", ROOT / "python" / "Cargo.toml", ROOT / "fuzz" / "Cargo.toml"]


def is_application(package, root):
    """Whether `package` (a metadata package) lies under `root`/examples and has a binary."""
    manifest = Path(package["manifest_path"])
    under_examples = (root / "examples") in manifest.parents
    return under_examples and any("bin" in target["kind"] for target in package["targets"])


def violations(metadata, root):
    """The `crate -> application` edges of `metadata` among the crates under `root`."""
    by_id = {package["id"]: package for package in metadata["packages"]}
    local = [p for p in metadata["packages"] if root in Path(p["manifest_path"]).parents]
    resolved = {node["id"]: node for node in (metadata.get("resolve") or {}).get("nodes", [])}
    edges = []
    for package in local:
        node = resolved.get(package["id"], {"deps": []})
        for dep in node["deps"]:
            target = by_id[dep["pkg"]]
            if target["id"] != package["id"] and is_application(target, root):
                edges.append(f"{package['name']} -> {target['name']}")
    return sorted(set(edges))


def cargo_metadata(manifest):
    """`cargo metadata` of the workspace of `manifest`, parsed (its errors go to stderr)."""
    out = subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--locked", "--manifest-path", str(manifest)],
        stdout=subprocess.PIPE, text=True,
    )
    if out.returncode != 0:
        sys.exit(f"error: cargo metadata --manifest-path {manifest} failed")
    return json.loads(out.stdout)


def main(argv):
    if argv:
        metadatas = [json.loads(Path(path).read_text()) for path in argv]
    else:
        metadatas = [cargo_metadata(manifest) for manifest in MANIFESTS]
    edges = sorted({edge for metadata in metadatas for edge in violations(metadata, ROOT)})
    for edge in edges:
        print(f"error: {edge}: a crate depends on an application (a crate under examples/ with a binary)",
              file=sys.stderr)
    return 1 if edges else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
