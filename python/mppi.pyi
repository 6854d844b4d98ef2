"""MPPI control with a Rust core: built-in parts given as dicts (the schema of the TOML
configs), dynamics and costs of one's own as compiled functions (numba, SciPy, ctypes) or as
batched Python callables; NumPy arrays in and out."""

import _ctypes
import ctypes
import os
from typing import Any, Callable, Mapping, Optional, Protocol, Sequence, Union

import numpy as np
import numpy.typing as npt
from typing_extensions import Self, final

__all__ = [
    "Controller",
    "Cost",
    "Dynamics",
    "SolveError",
    "SolveReport",
    "defaults",
    "evaluate_predictors",
    "load_ethucy",
    "merge_ablation",
    "merge_benchmark",
    "merge_replay",
    "merge_safety_filter",
    "run_ablation",
    "run_benchmark",
    "run_replay",
    "run_safety_filter",
    "step_model",
]

_F32 = npt.NDArray[np.float32]
_ArrayLike = npt.ArrayLike
_Spec = Mapping[str, Any]

class _LowLevelCallable(Protocol):
    """`scipy.LowLevelCallable`: a capsule and its C signature string."""

    @property
    def function(self) -> object: ...
    @property
    def signature(self) -> str: ...

class _CFunc(Protocol):
    """A `numba.cfunc` result: its address and its ctypes prototype."""

    @property
    def address(self) -> Optional[int]: ...
    @property
    def ctypes(self) -> object: ...

# A compiled function: a signature it declares is checked; a bare `c_void_p` is trusted.
_Compiled = Union[_LowLevelCallable, _CFunc, _ctypes.CFuncPtr, ctypes.c_void_p]

class SolveError(RuntimeError):
    """A solve could not produce an update; the nominal is kept."""

@final
class Dynamics:
    """Dynamics of one's own. A compiled `step` (`scipy.LowLevelCallable`, `numba.cfunc`
    result, ctypes function pointer) of C signature `void step(const float *x, const float
    *u, float *x_next, int64_t n, float dt, const float *params)` over a chunk of `n`
    component-major rollouts runs on any CPU backend without the GIL; `params` (float32) is
    passed to it and can be changed between solves. A Python `step(x, u, dt)` gets a chunk's
    states `(K, state_dim)` and controls `(K, control_dim)` and returns the next states
    `(K, state_dim)`; its arguments are read-only float32 views of the controller's rollout
    workspace, not copies: one kept after the call shows the values of later steps."""

    def __new__(
        cls,
        step: Union[Callable[[_F32, _F32, float], _ArrayLike], _Compiled],
        *,
        state_dim: int,
        control_dim: int,
        params: Optional[_ArrayLike] = None,
        name: str = "python dynamics",
    ) -> Self: ...
    @property
    def state_dim(self) -> int: ...
    @property
    def control_dim(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def compiled(self) -> Optional[str]: ...
    @property
    def params(self) -> _F32: ...
    @params.setter
    def params(self, values: _ArrayLike) -> None: ...

@final
class Cost:
    """A cost term of one's own: compiled `running` and `terminal` (C signatures `void
    running(int64_t point, const float *x, const float *u, float *acc, int64_t n, const float
    *params)` and `void terminal(const float *x, float *acc, int64_t n, const float
    *params)`, each adding its weighted costs to `acc`), or Python callables `running(x, u,
    point)` and `terminal(x)` returning each rollout's cost `(K,)`; the term is the sum of
    both."""

    def __new__(
        cls,
        running: Optional[Union[Callable[[_F32, _F32, int], _ArrayLike], _Compiled]] = None,
        terminal: Optional[Union[Callable[[_F32], _ArrayLike], _Compiled]] = None,
        *,
        params: Optional[_ArrayLike] = None,
        name: str = "python cost",
    ) -> Self: ...
    @property
    def name(self) -> str: ...
    @property
    def compiled(self) -> Optional[str]: ...
    @property
    def params(self) -> _F32: ...
    @params.setter
    def params(self, values: _ArrayLike) -> None: ...

@final
class SolveReport:
    """What one solve reports, as NumPy arrays (copies) and numbers."""

    @property
    def command(self) -> _F32: ...
    @property
    def optimal(self) -> _F32: ...
    @property
    def trajectory(self) -> _F32: ...
    @property
    def rollout_costs(self) -> _F32: ...
    @property
    def weights(self) -> _F32: ...
    @property
    def best_terms(self) -> _F32: ...
    @property
    def cost_names(self) -> list[str]: ...
    @property
    def effective_sample_size(self) -> float: ...
    @property
    def degenerate(self) -> bool: ...
    @property
    def min_cost(self) -> float: ...
    @property
    def mean_cost(self) -> float: ...
    @property
    def nominal_cost(self) -> float: ...
    @property
    def control_cost(self) -> float: ...
    @property
    def temperature(self) -> float: ...
    @property
    def non_finite(self) -> int: ...
    @property
    def best_rollout(self) -> int: ...
    @property
    def iterations(self) -> int: ...
    @property
    def deadline_hit(self) -> bool: ...
    @property
    def solve_index(self) -> int: ...

@final
class Controller:
    """An MPPI controller over built-in parts (dicts), compiled parts and/or Python parts."""

    def __new__(
        cls,
        mppi: _Spec,
        dynamics: Union[_Spec, Dynamics],
        costs: Optional[Sequence[Union[_Spec, Cost]]] = None,
        *,
        backend: Optional[_Spec] = None,
    ) -> Self: ...
    @staticmethod
    def from_toml(path: Union[str, os.PathLike[str]], *, backend: Optional[_Spec] = None) -> Controller: ...
    def command(self, state: _ArrayLike) -> _F32: ...
    def solve(
        self,
        state: _ArrayLike,
        *,
        time: float = 0.0,
        agents: Optional[_ArrayLike] = None,
        predictions: Optional[_ArrayLike] = None,
    ) -> SolveReport: ...
    def reset(self) -> None: ...
    def reseed(self, seed: int) -> None: ...
    @property
    def seed(self) -> int: ...
    @property
    def nominal(self) -> _F32: ...
    def set_nominal(self, nominal: _ArrayLike) -> None: ...
    def set_applied_command(self, command: _ArrayLike) -> None: ...
    def set_cost(self, which: Union[int, str], spec: Union[_Spec, Cost]) -> None: ...
    def set_dynamics(self, spec: Union[_Spec, Dynamics]) -> None: ...
    @property
    def cost_names(self) -> list[str]: ...
    def prediction_times(self, time: float) -> _F32: ...
    @property
    def state_dim(self) -> int: ...
    @property
    def control_dim(self) -> int: ...
    @property
    def horizon(self) -> int: ...
    @property
    def samples(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def backend(self) -> str: ...

def run_benchmark(
    *,
    config: Optional[Union[str, os.PathLike[str]]] = None,
    seeds: int = 100,
    first_seed: int = 0,
    levels: Sequence[str] = ['easy', 'medium', 'hard'],
    noise_seeds: int = 1,
    threads: int = 0,
    pedestrians: Optional[str] = None,
    backend: str = 'cpu',
    shard: Optional[str] = None,
) -> dict[str, Any]:
    """Runs the paper benchmark (Table 1) with the options of `social-nav` (their defaults
    the command line's: `defaults("run_benchmark")`; a `backend` other than `"cpu"` raises
    `ValueError`, the package has no GPU backend); returns
    `{"records": [...], "summaries": [...]}` as plain dicts, and with `shard="INDEX/COUNT"`
    only that part of the seeds, plus `"shard_file"`, the text of its shard file. Ctrl-C
    stops it before its next episode with `KeyboardInterrupt`; the finished episodes are
    discarded (as in every `run_*`)."""

def merge_benchmark(shards: Sequence[Union[str, os.PathLike[str]]]) -> dict[str, Any]:
    """Merges every shard of one run into the records and summaries of one run over all its
    seeds, the same except the timings. Each shard is a path (an `os.PathLike`, or a `str`
    without a line break) or a shard file's text (a `str` with one), in any order (as in every
    `merge_*`). Every record is checked: a shard of another run, missing or given twice, or a
    record not finite where its type says so, outside its shard's part or repeated, raises
    `ValueError` naming the shard (`shards[i]` for a text) and the record."""

def run_ablation(
    presets: Union[str, os.PathLike[str]],
    *,
    config: Optional[Union[str, os.PathLike[str]]] = None,
    seeds: int = 100,
    first_seed: int = 0,
    levels: Sequence[str] = ['easy', 'medium', 'hard'],
    noise_seeds: int = 1,
    threads: int = 0,
    pedestrians: Optional[str] = None,
    backend: str = 'cpu',
    shard: Optional[str] = None,
    modes: Sequence[str] = ['oracle', 'cv-0.05', 'cv-0.1'],
    rows: Sequence[str] = [],
) -> dict[str, Any]:
    """Runs the conservatism study as `ablation` does, with its options (each preset of the
    folder under each perception mode, `"oracle"` or `"cv-SIGMA"`; `config` is refused, as
    the command line's `--config`): `{"rows": [...], "episodes": {mode:
    [...]}}` as `ablation.json` and `episodes_<mode>.csv`, and with `shard` `"shard_file"`."""

def merge_ablation(shards: Sequence[Union[str, os.PathLike[str]]]) -> dict[str, Any]:
    """Merges every shard of one study into its rows and episodes, the same except the timings."""

def run_safety_filter(
    *,
    config: Optional[Union[str, os.PathLike[str]]] = None,
    seeds: int = 100,
    first_seed: int = 0,
    levels: Sequence[str] = ['easy', 'medium', 'hard'],
    noise_seeds: int = 1,
    threads: int = 0,
    pedestrians: Optional[str] = None,
    backend: str = 'cpu',
    shard: Optional[str] = None,
    filter_config: Optional[Union[str, os.PathLike[str]]] = None,
    filter: dict[str, Any] = {},
    methods: Sequence[str] = ['vanilla', 'pgif'],
    modes: Sequence[str] = ['unfiltered', 'filtered'],
) -> dict[str, Any]:
    """Runs the safety-filter benchmark as `safety-filter` does, with its options (each
    method `"unfiltered"` and `"filtered"`, the filter of `filter_config` or the built-in one
    with the fields of `filter`, the command line's `--set`): `{"records": [...],
    "summaries": [...]}`, and with `shard` `"shard_file"`."""

def step_model(dynamics: _Spec, state: _ArrayLike, control: _ArrayLike, dt: float) -> _F32:
    """The state after `dt` seconds under `control` by the built-in model of the `dynamics`
    dict (the controller's own equations): one state `(nx,)` under one control `(nu,)`, or
    `(K, nx)` states under `(K, nu)` controls, row by row; raises `ValueError` for a bad spec,
    shape or `dt`."""

def merge_safety_filter(shards: Sequence[Union[str, os.PathLike[str]]]) -> dict[str, Any]:
    """Merges every shard of one safety-filter run into its records and summaries, the same
    except the timings."""

def load_ethucy(path: Union[str, os.PathLike[str]], *, frame_step: float = 0.4) -> dict[str, Any]:
    """Loads an ETH/UCY file (`frame id x y` rows): `{"source", "frame_step",
    "frame_interval", "rows", "frames", "frame_times", "pedestrians"}`, each pedestrian
    `{"id", "frames" (int64), "times" (float32), "positions" (float32, (n, 2))}`; raises
    `OSError` for an unreadable file, `ValueError` for malformed contents."""

def evaluate_predictors(
    data: Sequence[Union[str, os.PathLike[str]]], *, frame_step: float = 0.4
) -> dict[str, Any]:
    """Scores the `ethucy` CLI's predictors on each file with the standard protocol (8
    observed, 12 predicted frames): `{"frame_step", "protocol", "rows"}` as `results.json`,
    one row `{"file", "predictor", "windows", "pairs", "ade", "fde"}` per (file, predictor)."""

def run_replay(
    data: Sequence[Union[str, os.PathLike[str]]],
    *,
    frame_step: float = 0.4,
    windows: int = 100,
    kinds: Sequence[str] = ['crossing', 'along'],
    methods: Sequence[str] = ['vanilla@paper', 'pgif@paper', 'pgif@library-default'],
    configs: Sequence[Union[str, os.PathLike[str]]] = [],
    steps_per_metre: float = 14.285714285714286,
    cv_window: int = 1,
    hypotheses: bool = False,
    history: int = 8,
    threads: int = 0,
    pedestrians: Optional[str] = None,
    filter: bool = False,
    filter_config: Optional[Union[str, os.PathLike[str]]] = None,
    split: Optional[str] = None,
    shard: Optional[str] = None,
) -> dict[str, Any]:
    """Runs the `ethucy --replay` benchmark with its options (`configs` is its `--config`): `{"run", "records", "summaries"}` as
    `replay_summary.json` and `replay_episodes.json`, and with `shard` (of the windows)
    `"shard_file"`."""

def merge_replay(shards: Sequence[Union[str, os.PathLike[str]]]) -> dict[str, Any]:
    """Merges every shard of one replay run into its run, records and summaries, the same
    except the timings."""

def defaults(function: str) -> dict[str, Any]:
    """The defaults of a runner's keyword arguments (`run_benchmark`, `run_ablation`,
    `run_safety_filter`, `run_replay`, `evaluate_predictors`), the command line's: the
    runners read their keyword arguments into the command line's own options, so an argument
    not given takes this value; raises `ValueError` for another name."""
