"""Every runner's keyword arguments are its command line's options: the same names, the same
defaults (`mppi.defaults` serialises the options struct the command line parses into; each
binary's own test checks that struct's defaults against its parser), and a bad one named."""

from __future__ import annotations

import inspect
from pathlib import Path

import pytest

import mppi

HOTEL = Path(__file__).resolve().parents[2] / "data" / "ethucy" / "biwi_hotel.txt"

# Each runner and its positional arguments (no default).
RUNNERS = {
    "run_benchmark": [],
    "run_ablation": ["presets"],
    "run_safety_filter": [],
    "run_replay": ["data"],
    "evaluate_predictors": ["data"],
}


@pytest.mark.parametrize("name", RUNNERS)
def test_every_keyword_default_is_the_command_lines(name: str) -> None:
    parameters = inspect.signature(getattr(mppi, name)).parameters.values()
    positional = [p.name for p in parameters if p.kind is p.POSITIONAL_OR_KEYWORD]
    keywords = {p.name: p.default for p in parameters if p.kind is p.KEYWORD_ONLY}
    assert positional == RUNNERS[name]
    assert keywords == mppi.defaults(name)


def test_the_defaults_are_the_command_lines_values() -> None:
    # Spot checks against `social-nav --help` and `ethucy --help`, as a reader would.
    benchmark = mppi.defaults("run_benchmark")
    assert (benchmark["seeds"], benchmark["levels"], benchmark["backend"]) == (100, ["easy", "medium", "hard"], "cpu")
    assert mppi.defaults("run_replay")["steps_per_metre"] == 200 / 14
    with pytest.raises(ValueError, match=r"^defaults: `run_everything` is not a runner"):
        mppi.defaults("run_everything")


def test_an_unknown_or_repeated_argument_is_a_type_error() -> None:
    with pytest.raises(TypeError, match=r"^run_benchmark\(\) got an unexpected keyword argument 'seed'$"):
        mppi.run_benchmark(seed=3)  # type: ignore[call-arg]
    with pytest.raises(TypeError, match=r"^run_replay\(\) got multiple values for argument 'data'$"):
        mppi.run_replay([HOTEL], data=[HOTEL])  # type: ignore[misc]
    with pytest.raises(TypeError):
        mppi.run_benchmark(3)  # type: ignore[arg-type, misc]


def test_a_bad_value_names_its_argument() -> None:
    with pytest.raises(ValueError, match=r"^levels: unknown variant `nowhere`"):
        mppi.run_benchmark(levels=["nowhere"])
    with pytest.raises(ValueError, match=r"^shard: --shard 2/2: the index must be below the count"):
        mppi.run_benchmark(shard="2/2")
    with pytest.raises(ValueError, match=r"^backend: unknown variant `cuda`"):
        mppi.run_benchmark(backend="cuda")
    with pytest.raises(ValueError, match=r"wgpu"):
        mppi.run_benchmark(backend="wgpu", seeds=1)
    with pytest.raises(ValueError, match=r"^modes: unknown perception mode `cv-x`"):
        mppi.run_ablation("presets", modes=["cv-x"])
    with pytest.raises(ValueError, match=r"^filter: "):
        mppi.run_safety_filter(filter=[1, 2])  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"^seeds: expected an integer, got None$"):
        mppi.run_benchmark(seeds=None)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r'^hypotheses: invalid type: string "yes", expected a boolean'):
        mppi.run_replay([HOTEL], hypotheses="yes")  # type: ignore[arg-type]
