"""The ETH/UCY recordings from Python: tracks as NumPy arrays, the predictor evaluation."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import mppi
from conftest import untimed

ETH = pathlib.Path(__file__).resolve().parents[2] / "data" / "ethucy" / "biwi_eth.txt"


@pytest.fixture(scope="module")
def eth() -> dict:
    return mppi.load_ethucy(ETH)


def test_tracks_hold_every_row_of_the_file(eth):
    rows = np.loadtxt(ETH)
    frames = np.unique(rows[:, 0])
    assert eth["source"] == str(ETH) and eth["rows"] == len(rows) and eth["frame_step"] == 0.4
    assert eth["frame_interval"] == 10.0, "frame ids 780, 790, ..."
    np.testing.assert_array_equal(eth["frames"], frames)
    np.testing.assert_allclose(eth["frame_times"], (frames - frames[0]) / 10.0 * 0.4)
    peds = eth["pedestrians"]
    assert [p["id"] for p in peds] == list(dict.fromkeys(rows[:, 1]))
    assert sum(len(p["frames"]) for p in peds) == len(rows)
    for p in peds:
        mine = rows[rows[:, 1] == p["id"]]
        mine = mine[np.argsort(mine[:, 0])]
        assert p["frames"].dtype == np.int64 and p["positions"].dtype == np.float32
        assert p["positions"].shape == (len(mine), 2) and p["times"].shape == (len(mine),)
        np.testing.assert_array_equal(eth["frames"][p["frames"]], mine[:, 0])
        np.testing.assert_array_equal(p["positions"], mine[:, 2:].astype(np.float32))
        np.testing.assert_array_equal(p["times"], eth["frame_times"][p["frames"]].astype(np.float32))


def test_frame_step_scales_the_times():
    slow = mppi.load_ethucy(str(ETH), frame_step=0.8)
    assert slow["frame_step"] == 0.8
    np.testing.assert_allclose(slow["frame_times"], 2 * mppi.load_ethucy(ETH)["frame_times"])


def cv_last_by_hand(data: dict, observed: int = 8, predicted: int = 12) -> tuple[int, int, float, float]:
    """The standard protocol with last-step constant velocity, written from the docs."""
    n = observed + predicted
    windows, errors = 0, []
    for start in range(len(data["frames"]) - n + 1):
        inside = []
        for p in data["pedestrians"]:
            at = np.flatnonzero(p["frames"] == start)
            if len(at) and at[0] + n <= len(p["frames"]) and p["frames"][at[0] + n - 1] == start + n - 1:
                inside.append((p, at[0]))
        if len(inside) < 2:
            continue
        windows += 1
        for p, j in inside:
            t, x = p["times"][j : j + n], p["positions"][j : j + n]
            v = (x[observed - 1] - x[observed - 2]) / (t[observed - 1] - t[observed - 2])
            guess = x[observed - 1] + v * (t[observed:, None] - t[observed - 1])
            errors.append(np.linalg.norm(guess - x[observed:], axis=1))
    e = np.array(errors, dtype=np.float64)
    return windows, len(e), float(e.mean()), float(e[:, -1].mean())


def test_evaluation_rows_match_the_protocol_by_hand(eth):
    result = mppi.evaluate_predictors([ETH])
    assert result["frame_step"] == 0.4 and result["protocol"] == {"observed": 8, "predicted": 12}
    rows = result["rows"]
    assert [r["predictor"].split()[0] for r in rows] == [
        "cv_last",
        "cv_mean",
        "constant_turn_rate",
        "circular_orbit",
    ]
    windows, pairs, ade, fde = cv_last_by_hand(eth)
    assert {(r["file"], r["windows"], r["pairs"]) for r in rows} == {("biwi_eth.txt", windows, pairs)}
    assert (windows, pairs) == (70, 181), "docs/ethucy.md's table"
    assert rows[0]["ade"] == pytest.approx(ade, rel=1e-4)
    assert rows[0]["fde"] == pytest.approx(fde, rel=1e-4)
    # Averaging the velocity over the observation helps on ETH (docs/ethucy.md).
    assert rows[1]["ade"] < rows[0]["ade"] < rows[2]["ade"] < rows[3]["ade"]


def test_a_file_without_complete_windows_scores_none(tmp_path):
    short = tmp_path / "short.txt"
    short.write_text("0 1 0.0 0.0\n0 2 0.0 1.0\n10 1 0.4 0.0\n10 2 0.4 1.0\n")
    rows = mppi.evaluate_predictors([short, ETH])["rows"]
    assert [r["file"] for r in rows] == ["short.txt"] * 4 + ["biwi_eth.txt"] * 4
    assert all((r["windows"], r["pairs"], r["ade"], r["fde"]) == (0, 0, None, None) for r in rows[:4])


def test_bad_files_and_options_raise(tmp_path):
    with pytest.raises(OSError, match="missing.txt"):
        mppi.load_ethucy(tmp_path / "missing.txt")
    bad = tmp_path / "bad.txt"
    bad.write_text("0 1 0.0 0.0\n10 1 0.4\n")
    with pytest.raises(ValueError, match=r"bad.txt:2: expected 4 columns"):
        mppi.load_ethucy(bad)
    with pytest.raises(ValueError, match=r"bad.txt:2: expected 4 columns"):
        mppi.evaluate_predictors([ETH, bad])
    with pytest.raises(ValueError, match="frame step must be finite and > 0"):
        mppi.load_ethucy(ETH, frame_step=0.0)


HOTEL = ETH.parent / "biwi_hotel.txt"


def replay(shard: str | None = None) -> dict:
    """Vanilla MPPI on three crossing windows of biwi_hotel, or a shard of them."""
    return mppi.run_replay([HOTEL], windows=3, kinds=["crossing"], methods=["vanilla@paper"], threads=1, shard=shard)


@pytest.fixture(scope="module")
def full_replay() -> dict:
    return replay()


def test_a_replay_run_gives_its_records_summaries_and_options(full_replay):
    records, summaries, run = full_replay["records"], full_replay["summaries"], full_replay["run"]
    assert [(r["file"], r["method"], r["scenario"]["kind"], r["scenario"]["window"]) for r in records] == [
        ("biwi_hotel.txt", "vanilla@paper", "crossing", w) for w in range(3)
    ]
    for r in records:
        assert r["result"]["outcome"] in {"success", "collision", "timeout"}
        assert r["noise_seed"] == 1000 * r["scenario"]["window"]
    [s] = summaries
    assert (s["file"], s["kind"], s["method"], s["episodes"]) == ("biwi_hotel.txt", "crossing", "vanilla@paper", 3)
    assert run["methods"] == ["vanilla@paper"] and run["plan"]["windows"] == 3 and run["history"] == 8
    assert run["scenes"][0]["scenario_sets"][0]["scenarios"] == 3


def test_two_replay_shards_merged_equal_the_full_run(full_replay, tmp_path):
    shards = [replay(shard=f"{i}/2") for i in range(2)]
    assert [[r["scenario"]["window"] for r in s["records"]] for s in shards] == [[0, 1], [2]]
    path = tmp_path / "shard-1-of-2.toml"
    path.write_text(shards[1]["shard_file"])
    merged = mppi.merge_replay([path, shards[0]["shard_file"]])
    assert untimed(merged) == untimed(full_replay)
    with pytest.raises(ValueError, match="shard 0/2 is missing"):
        mppi.merge_replay([path])


def test_bad_replay_options_raise():
    with pytest.raises(ValueError, match="^kinds: unknown variant `diagonal`, expected `crossing` or `along`"):
        mppi.run_replay([HOTEL], kinds=["diagonal"])
    with pytest.raises(ValueError, match="unknown method; known: vanilla@paper"):
        mppi.run_replay([HOTEL], methods=["pgif@nowhere"])
    with pytest.raises(ValueError, match="windows"):
        mppi.run_replay([HOTEL], windows=0)
    with pytest.raises(ValueError, match="split: unknown variant `middle`"):
        mppi.run_replay([HOTEL], split="middle")
    with pytest.raises(OSError, match="no/such/file.txt"):
        mppi.run_replay(["no/such/file.txt"])
