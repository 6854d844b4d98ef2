"""The paper benchmark from Python: records and summaries as plain data, shards and merges."""

from __future__ import annotations

import copy
from typing import Any

import pytest

import mppi


def tiny(shard: str | None = None) -> dict[str, Any]:
    """Easy scenes 5, 6 and 7 on one thread, or a shard of them."""
    return mppi.run_benchmark(levels=["easy"], seeds=3, first_seed=5, threads=1, shard=shard)


def untimed(run: dict) -> dict:
    """A run's records and summaries without the wall-clock measurements."""
    run = copy.deepcopy({"records": run["records"], "summaries": run["summaries"]})
    for r in run["records"]:
        del r["result"]["step_ms"]
    for s in run["summaries"]:
        del s["ms_per_step_mean"], s["ms_per_step_p95"]
    return run


@pytest.fixture(scope="module")
def full() -> dict:
    return tiny()


def test_records_and_summaries_are_plain_data(full):
    records, summaries = full["records"], full["summaries"]
    # Level, seed, repeat, method: the CLI's fixed order.
    assert [(r["level"], r["seed"], r["method"]) for r in records] == [
        ("easy", s, m) for s in (5, 6, 7) for m in ("vanilla", "pgif")
    ]
    for r in records:
        assert r["repeat"] == 0 and r["noise_seed"] == 1000 * r["seed"]
        result = r["result"]
        assert result["outcome"] in {"success", "collision", "timeout"}
        assert len(result["step_ms"]) == result["steps"] > 0
        assert isinstance(result["path_length"], float) and result["path_length"] > 0
    assert [(s["method"], s["level"], s["episodes"]) for s in summaries] == [
        ("vanilla", "easy", 3),
        ("pgif", "easy", 3),
    ]
    for s in summaries:
        ours = [r["result"]["outcome"] for r in records if r["method"] == s["method"]]
        assert s["success_rate"] == ours.count("success") / 3
        assert s["collision_rate"] == ours.count("collision") / 3
        lo, hi = s["success_rate_ci95"]
        assert 0.0 <= lo <= s["success_rate"] <= hi <= 1.0
    assert "shard_file" not in full


def test_scripted_pedestrians_are_the_papers_default(full):
    scripted = mppi.run_benchmark(levels=["easy"], seeds=3, first_seed=5, threads=1, pedestrians="scripted")
    assert untimed(scripted) == untimed(full)


def test_two_shards_merged_equal_the_full_run(full, tmp_path):
    shards = [tiny(shard=f"{i}/2") for i in range(2)]
    assert [len(s["records"]) for s in shards] == [4, 2], "seeds 5, 6 and then 7"
    # Texts or paths, in any order.
    path = tmp_path / "shard-1-of-2.toml"
    path.write_text(shards[1]["shard_file"])
    merged = mppi.merge_benchmark([path, shards[0]["shard_file"]])
    assert untimed(merged) == untimed(full)
    # Each shard's records come back exactly, timings included.
    assert merged["records"][:4] == shards[0]["records"]


def test_bad_options_and_shards_raise_value_error():
    with pytest.raises(ValueError, match="levels"):
        mppi.run_benchmark(levels=["easyy"], seeds=1)
    with pytest.raises(ValueError, match="--seeds and --noise-seeds must be at least 1"):
        mppi.run_benchmark(seeds=0)
    with pytest.raises(ValueError, match="pedestrians: unknown variant `calm`"):
        mppi.run_benchmark(seeds=1, pedestrians="calm")
    with pytest.raises(ValueError, match="below the count"):
        tiny(shard="2/2")
    one = mppi.run_benchmark(levels=["easy"], seeds=2, threads=1, shard="1/2")
    with pytest.raises(ValueError, match="shard 0/2 is missing"):
        mppi.merge_benchmark([one["shard_file"]])
    with pytest.raises(ValueError, match="not a shard file"):
        mppi.merge_benchmark(["records = 3\n"])
