"""The ETH/UCY recordings from Python: tracks as NumPy arrays, the predictor evaluation."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import mppi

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
