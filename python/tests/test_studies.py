"""The ablation study and the safety-filter benchmark from Python: plain data, shards and merges."""

from __future__ import annotations

import pathlib
from typing import Any

import pytest

import mppi
from conftest import untimed

PRESETS = pathlib.Path(__file__).resolve().parents[2] / "examples" / "social-nav" / "configs" / "ablation"


def study(shard: str | None = None) -> dict[str, Any]:
    """Two rows under two perception modes on easy scenes 5, 6 and 7, or a shard of them."""
    return mppi.run_ablation(PRESETS, rows=["vanilla", "pgif"], modes=["oracle", "cv-0.05"], levels=["easy"],
                             seeds=3, first_seed=5, threads=1, shard=shard)


def filtered(shard: str | None = None) -> dict[str, Any]:
    """Vanilla without and with the filter on medium scenes 0, 1 and 2, or a shard of them."""
    return mppi.run_safety_filter(methods=["vanilla"], levels=["medium"], seeds=3, threads=1, shard=shard)


@pytest.fixture(scope="module")
def full_study() -> dict:
    return study()


@pytest.fixture(scope="module")
def full_filtered() -> dict:
    return filtered()


def test_a_study_gives_a_row_per_preset_mode_and_level(full_study):
    rows = full_study["rows"]
    assert [(r["perception"]["mode"], r["method"], r["level"]) for r in rows] == [
        (mode, method, "easy") for mode in ("oracle", "observed") for method in ("vanilla", "pgif")
    ]
    assert rows[2]["perception"]["sigma"] == 0.05 and rows[0]["preset"].endswith("01-vanilla.toml")
    assert list(full_study["episodes"]) == ["oracle", "cv-0.05"]
    for episodes in full_study["episodes"].values():
        assert [(e["seed"], e["method"]) for e in episodes] == [
            (s, m) for m in ("vanilla", "pgif") for s in (5, 6, 7)
        ], "preset by preset, each in seed order"
    for r in rows:
        mine = [e for e in full_study["episodes"]["oracle" if r["perception"]["mode"] == "oracle" else "cv-0.05"]
                if e["method"] == r["method"]]
        assert r["episodes"] == 3
        assert r["success_rate"] == [e["result"]["outcome"] for e in mine].count("success") / 3
    assert "shard_file" not in full_study


def test_two_study_shards_merged_equal_the_full_run(full_study, tmp_path):
    shards = [study(shard=f"{i}/2") for i in range(2)]
    assert [len(s["episodes"]["oracle"]) for s in shards] == [4, 2], "seeds 5, 6 and then 7"
    path = tmp_path / "shard-0-of-2.toml"
    path.write_text(shards[0]["shard_file"])
    merged = mppi.merge_ablation([shards[1]["shard_file"], path])
    assert untimed(merged) == untimed(full_study)
    with pytest.raises(ValueError, match="shard 1/2 is missing"):
        mppi.merge_ablation([path])


def test_the_filter_benchmark_gives_records_and_summaries(full_filtered):
    records, summaries = full_filtered["records"], full_filtered["summaries"]
    assert [(r["seed"], r["variant"]) for r in records] == [
        (s, v) for s in (0, 1, 2) for v in ("vanilla", "vanilla+cbf")
    ]
    for r in records:
        assert (r["filter"] is not None) == r["filtered"]
    cbf = [r["filter"] for r in records if r["filtered"]]
    assert all(f["steps"] > 0 and len(f["qp_us"]) == f["steps"] for f in cbf)
    assert [(s["variant"], s["level"], s["episodes"]) for s in summaries] == [
        ("vanilla", "medium", 3), ("vanilla+cbf", "medium", 3)
    ]
    assert summaries[0]["changed_share"] is None and summaries[1]["changed_share"] > 0


def test_two_filter_shards_merged_equal_the_full_run(full_filtered):
    shards = [filtered(shard=f"{i}/2") for i in range(2)]
    assert [len(s["records"]) for s in shards] == [4, 2]
    merged = mppi.merge_safety_filter([s["shard_file"] for s in reversed(shards)])
    assert untimed(merged) == untimed(full_filtered)
    assert merged["records"][:4] == shards[0]["records"], "records come back exactly"


def test_bad_study_and_filter_options_raise_value_error(tmp_path):
    with pytest.raises(ValueError, match="unknown perception mode `cv-x`"):
        mppi.run_ablation(PRESETS, modes=["cv-x"], seeds=1)
    with pytest.raises(ValueError, match="no preset in .* has a method named `pgiff`"):
        mppi.run_ablation(PRESETS, rows=["pgiff"], seeds=1)
    with pytest.raises(ValueError, match="no \\*.toml presets"):
        mppi.run_ablation(tmp_path, seeds=1)
    with pytest.raises(ValueError, match="expected INDEX/COUNT"):
        mppi.run_ablation(PRESETS, seeds=1, shard="1-2")
    with pytest.raises(ValueError, match="^modes: unknown variant `cbf`, expected `unfiltered` or `filtered`"):
        mppi.run_safety_filter(modes=["cbf"], seeds=1)
    with pytest.raises(ValueError, match="alpha"):
        mppi.run_safety_filter(filter={"alpha": -1.0}, seeds=1)
    with pytest.raises(ValueError, match="no such method"):
        mppi.run_safety_filter(methods=["pgiff"], seeds=1)
    with pytest.raises(ValueError, match="not a shard file"):
        mppi.merge_safety_filter(["records = 3\n"])
