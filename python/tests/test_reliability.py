"""Bad inputs and interrupts: non-finite and out-of-range numbers named by field, the merges'
checks of every record, the shard path-or-text rule, and Ctrl-C during the long runners."""

from __future__ import annotations

import os
import pathlib
import re
import signal
import threading
import time
from typing import Any, Callable

import pytest

import mppi
from conftest import settings

ROOT = pathlib.Path(__file__).resolve().parents[2]
PRESETS = ROOT / "examples" / "social-nav" / "configs" / "ablation"
HOTEL = ROOT / "data" / "ethucy" / "biwi_hotel.txt"


# Non-finite floats and large integers in dicts, large integer arguments.


@pytest.mark.parametrize("value", [float("nan"), float("inf"), float("-inf")])
def test_a_non_finite_float_in_a_dict_is_an_error_naming_its_field(value):
    with pytest.raises(ValueError, match=r"^mppi\.temperature = (nan|inf|-inf): must be finite$"):
        mppi.Controller(settings(temperature=value), {"kind": "unicycle"})
    # An optional field: not silently "none".
    with pytest.raises(ValueError, match=r"^mppi\.time_budget_ms = (nan|inf|-inf): must be finite$"):
        mppi.Controller(settings(time_budget_ms=value), {"kind": "unicycle"})
    with pytest.raises(ValueError, match=r"^mppi\.noise_sigma\[1\] = (nan|inf|-inf): must be finite$"):
        mppi.Controller(settings(noise_sigma=[0.4, value]), {"kind": "unicycle"})
    with pytest.raises(ValueError, match=r"^costs\[0\]\.weight = (nan|inf|-inf): must be finite$"):
        mppi.Controller(settings(), {"kind": "unicycle"}, [{"kind": "terminal_goal", "goal": [1.0, 0.0], "weight": value}])
    with pytest.raises(ValueError, match=r"^filter\.alpha = (nan|inf|-inf): must be finite$"):
        mppi.run_safety_filter(filter={"alpha": value}, seeds=1)


def test_every_64_bit_seed_is_accepted_and_a_larger_one_is_named_with_its_range():
    for seed in (2**63, 2**64 - 1):
        assert mppi.Controller(settings(seed=seed), {"kind": "unicycle"}).seed == seed
        ctrl = mppi.Controller(settings(), {"kind": "unicycle"})
        ctrl.reseed(seed)
        assert ctrl.seed == seed
    with pytest.raises(OverflowError, match=r"^mppi\.seed = 18446744073709551616: out of range, .*0\.\.=18446744073709551615"):
        mppi.Controller(settings(seed=2**64), {"kind": "unicycle"})
    with pytest.raises(OverflowError, match=r"^mppi\.seed = -?\d{40,}: out of range"):
        mppi.Controller(settings(seed=-(10**40)), {"kind": "unicycle"})
    with pytest.raises(OverflowError, match=r"^seed = 18446744073709551616: out of range, must be in 0\.\.=18446744073709551615\b"):
        mppi.Controller(settings(), {"kind": "unicycle"}).reseed(2**64)
    with pytest.raises(OverflowError, match=r"^first_seed = 9223372036854775808: out of range, must be in 0\.\.=4294967295\b"):
        mppi.run_benchmark(seeds=1, first_seed=2**63)
    with pytest.raises(OverflowError, match=r"^seeds = -1: out of range, must be in 0\.\.=4294967295\b"):
        mppi.run_safety_filter(seeds=-1)
    with pytest.raises(OverflowError, match=r"^windows = 1267650600228229401496703205376: out of range"):
        mppi.run_replay([HOTEL], windows=2**100)
    with pytest.raises(TypeError, match=r"^threads: expected an integer, got 1\.5\b"):
        mppi.run_ablation(PRESETS, seeds=1, threads=1.5)  # type: ignore[arg-type]


# The merges: every record checked, errors naming the shard and the record.


def episodes(run: dict[str, Any]) -> int:
    """How many episodes a run's result holds (a study's by mode)."""
    if "records" in run:
        return len(run["records"])
    return sum(len(e) for e in run["episodes"].values())


def one_shard(run: Callable[..., dict[str, Any]]) -> str:
    """The shard file of a whole small run (shard 0/1)."""
    return run(shard="0/1")["shard_file"]


MERGES: dict[str, tuple[Callable[..., dict[str, Any]], Callable[[list[Any]], dict[str, Any]], str]] = {
    "benchmark": (
        lambda **kw: mppi.run_benchmark(levels=["easy"], seeds=1, threads=1, **kw),
        mppi.merge_benchmark,
        "vanilla easy:0:0",
    ),
    "ablation": (
        lambda **kw: mppi.run_ablation(PRESETS, rows=["pgif"], modes=["oracle"], levels=["easy"], seeds=1, threads=1, **kw),
        mppi.merge_ablation,
        "pgif easy:0:0",
    ),
    "safety_filter": (
        lambda **kw: mppi.run_safety_filter(methods=["vanilla"], modes=["filtered"], levels=["easy"], seeds=1, threads=1, **kw),
        mppi.merge_safety_filter,
        "vanilla+cbf easy:0:0",
    ),
    "replay": (
        lambda **kw: mppi.run_replay([HOTEL], windows=1, kinds=["crossing"], methods=["vanilla@paper"], threads=1, **kw),
        mppi.merge_replay,
        "vanilla@paper biwi_hotel.txt crossing:0",
    ),
}


@pytest.mark.parametrize("runner", MERGES)
def test_each_merge_refuses_a_non_finite_record_value_naming_the_shard_and_the_record(runner, tmp_path):
    run, merge, episode = MERGES[runner]
    text = one_shard(run)
    assert episodes(merge([text])) >= 1, "the shard merges as it is"
    for value, shown in (("nan", "NaN"), ("inf", "inf"), ("-inf", "-inf")):
        bad, n = re.subn(r"^path_length = .*$", f"path_length = {value}", text, count=1, flags=re.M)
        assert n == 1
        source = {"ablation": r"shards\[0\]: part oracle \S*04-pgif\.toml"}.get(runner, r"shards\[0\]")
        pattern = rf"^merge: {source} \(shard 0/1\): episode {re.escape(episode)}: result\.path_length = {shown}: must be finite$"
        with pytest.raises(ValueError, match=pattern):
            merge([bad])
        path = tmp_path / f"{runner}-{value}.toml"
        path.write_text(bad)
        with pytest.raises(ValueError, match=re.escape(f"merge: {path}")):
            merge([path])


def test_a_shard_is_a_path_unless_it_is_a_str_with_a_line_break(tmp_path):
    run, merge, _ = MERGES["benchmark"]
    text = one_shard(run)
    path = tmp_path / "shard-0-of-1.toml"
    path.write_text(text)
    merged = merge([text])
    # A str naming the file, as everywhere else in the package, or an os.PathLike.
    assert merge([str(path)]) == merge([path]) == merged
    with pytest.raises(ValueError, match="^no/such/shard.toml: "):
        merge(["no/such/shard.toml"])
    with pytest.raises(ValueError, match=r"^shards\[0\]: not a shard file"):
        merge(["records = 3\n"])


# Ctrl-C during a long run.

RUNNERS: dict[str, Callable[[int], dict[str, Any]]] = {
    # n scenes, episodes per scene: 2, 1, 1 and 1.
    "run_benchmark": lambda n: mppi.run_benchmark(levels=["easy"], seeds=n, threads=1),
    "run_ablation": lambda n: mppi.run_ablation(PRESETS, rows=["vanilla"], modes=["oracle"], levels=["easy"], seeds=n, threads=1),
    "run_safety_filter": lambda n: mppi.run_safety_filter(methods=["vanilla"], modes=["filtered"], levels=["easy"], seeds=n, threads=1),
    "run_replay": lambda n: mppi.run_replay([HOTEL], windows=n, kinds=["crossing"], methods=["vanilla@paper"], threads=1),
}


@pytest.mark.parametrize("name", RUNNERS)
def test_ctrl_c_stops_a_long_run_between_episodes_and_discards_it(name):
    run = RUNNERS[name]
    # The size of the work, not a bound: a scene of the runner, timed now on this machine.
    start = time.perf_counter()
    run(1)
    scene = time.perf_counter() - start
    requested = episodes(run(40))
    assert requested >= 40
    # SIGINT about two scenes in: the run must stop before its last episode, whatever the speed.
    timer = threading.Timer(2 * scene, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt, match=rf"^{name}: stopped by a signal after \d+ finished episodes, whose results are discarded$") as e:
            run(40)
    finally:
        timer.join()
    finished = int(re.findall(r"\d+", str(e.value))[0])
    assert finished < requested, (finished, requested)
