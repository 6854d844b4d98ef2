#!/usr/bin/env python3
"""Tests of scripts/check-deps.py on made-up `cargo metadata`: `python3 scripts/test_check_deps.py`."""

import importlib.util
import json
import tempfile
import unittest
from pathlib import Path

SCRIPT = Path(__file__).resolve().parent / "check-deps.py"
SPEC = importlib.util.spec_from_file_location("check_deps", SCRIPT)
check = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(check)

ROOT = Path("/repo")


def package(name, folder, kinds):
    """A metadata package `name` at `ROOT/folder` with one target of each of `kinds`."""
    return {
        "id": f"{name} 0.1.0",
        "name": name,
        "manifest_path": str(ROOT / folder / "Cargo.toml"),
        "targets": [{"kind": [kind], "name": name} for kind in kinds],
    }


def metadata(packages, edges):
    """Metadata of `packages` whose resolve graph has the `(from, to)` name pairs of `edges`."""
    ids = {p["name"]: p["id"] for p in packages}
    nodes = [
        {"id": p["id"], "deps": [{"pkg": ids[to], "dep_kinds": [{"kind": None}]} for src, to in edges if src == p["name"]]}
        for p in packages
    ]
    return {"packages": packages, "resolve": {"nodes": nodes}}


LIB = package("mppi-social", "libs/social", ["lib"])
APP = package("social-nav", "examples/social-nav", ["lib", "bin"])
PLOT = package("mppi-plot", "examples/plot", ["lib"])
OTHER_APP = package("safety-filter", "examples/safety-filter", ["bin"])
OUTSIDE = package("serde", "../registry/serde", ["lib"])
OUTSIDE["manifest_path"] = "/home/cargo/registry/serde/Cargo.toml"


class Violations(unittest.TestCase):
    def test_layered_workspace_passes(self):
        packages = [LIB, APP, PLOT, OTHER_APP, OUTSIDE]
        edges = [("social-nav", "mppi-social"), ("safety-filter", "mppi-social"), ("safety-filter", "mppi-plot"),
                 ("mppi-social", "serde")]
        self.assertEqual(check.violations(metadata(packages, edges), ROOT), [])

    def test_a_dependency_on_an_application_is_named(self):
        packages = [LIB, APP, OTHER_APP]
        edges = [("safety-filter", "social-nav"), ("mppi-social", "social-nav")]
        self.assertEqual(check.violations(metadata(packages, edges), ROOT),
                         ["mppi-social -> social-nav", "safety-filter -> social-nav"])

    def test_an_example_without_a_binary_is_a_library(self):
        self.assertEqual(check.violations(metadata([APP, PLOT], [("social-nav", "mppi-plot")]), ROOT), [])

    def test_crates_outside_the_repository_are_not_checked(self):
        registry_app = package("tool", "x", ["bin"])
        registry_app["manifest_path"] = "/home/cargo/registry/tool/Cargo.toml"
        self.assertEqual(check.violations(metadata([OUTSIDE, registry_app], [("serde", "tool")]), ROOT), [])

    def test_main_exits_1_on_an_edge_and_0_without(self):
        with tempfile.TemporaryDirectory() as tmp:
            bad, good = Path(tmp) / "bad.json", Path(tmp) / "good.json"
            real_root = check.ROOT
            lib, app = (dict(p, manifest_path=str(real_root / Path(p["manifest_path"]).relative_to(ROOT)))
                        for p in (LIB, APP))
            bad.write_text(json.dumps(metadata([lib, app], [("mppi-social", "social-nav")])))
            good.write_text(json.dumps(metadata([lib, app], [("social-nav", "mppi-social")])))
            self.assertEqual(check.main([str(bad)]), 1)
            self.assertEqual(check.main([str(good)]), 0)


if __name__ == "__main__":
    unittest.main()
