"""A benchmark sweep across a Ray cluster: one remote task per shard, then the merge.

Each task runs one shard of the run (`shard="INDEX/COUNT"`: a contiguous part of the scene
seeds, or of the replay windows) and returns its shard file's text; the driver merges the
texts into the records and summaries one run over all the seeds gives (the same except the
timings) and prints the summaries. Ray is not a dependency of the package: `pip install ray`.

    # The whole paper benchmark, 5 noise seeds, on a local cluster of a head and 2 workers,
    # checked against one single-process run of the same options:
    python python/examples/ray_sweep.py --shards 10 --seeds 100 --noise-seeds 5 \\
        --local-cluster 2 --check --out results/ray-sweep
    # An existing cluster (`ray start --head` on one machine, `ray start --address HEAD:6379`
    # on the others), from any of its machines:
    python python/examples/ray_sweep.py --address auto --shards 40 --seeds 100 --noise-seeds 5

The package must be importable on every node (`pip install ./python` there).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable, Optional

import ray

import mppi

ROOT = Path(__file__).resolve().parents[2]
DATA = str(ROOT / "data" / "ethucy" / "biwi_hotel.txt")

Run = Callable[[argparse.Namespace, Optional[str], int], dict[str, Any]]


def run_benchmark(a: argparse.Namespace, shard: str | None, threads: int) -> dict[str, Any]:
    return mppi.run_benchmark(seeds=a.seeds, levels=a.levels, noise_seeds=a.noise_seeds, threads=threads, shard=shard)


def run_safety_filter(a: argparse.Namespace, shard: str | None, threads: int) -> dict[str, Any]:
    return mppi.run_safety_filter(seeds=a.seeds, levels=a.levels, noise_seeds=a.noise_seeds, threads=threads,
                                  shard=shard)


def run_replay(a: argparse.Namespace, shard: str | None, threads: int) -> dict[str, Any]:
    return mppi.run_replay([DATA], windows=a.seeds, threads=threads, shard=shard)


# Each runner: its run function, its merge, and a summary's label.
RUNNERS: dict[str, tuple[Run, Callable[..., dict[str, Any]], str]] = {
    "benchmark": (run_benchmark, mppi.merge_benchmark, "method"),
    "safety-filter": (run_safety_filter, mppi.merge_safety_filter, "variant"),
    "replay": (run_replay, mppi.merge_replay, "method"),
}


@ray.remote
def run_shard(runner: str, args: argparse.Namespace, shard: str) -> tuple[str, float]:
    """One shard on a worker: its shard file's text and the task's wall time (s)."""
    started = time.perf_counter()
    out = RUNNERS[runner][0](args, shard, args.threads)
    return out["shard_file"], time.perf_counter() - started


def start_cluster(workers: int, cpus: int) -> Any:
    """A head without CPUs (so that it schedules no task) and `workers` worker nodes of `cpus`
    CPUs each, every node its own raylet process on this machine."""
    from ray.cluster_utils import Cluster

    cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 0})
    for _ in range(workers):
        cluster.add_node(num_cpus=cpus)
    cluster.wait_for_nodes()
    return cluster


def sweep(args: argparse.Namespace) -> tuple[dict[str, Any], float]:
    """The merged run of every shard, and its wall time (s) from submission to merge."""
    started = time.perf_counter()
    tasks = [run_shard.options(num_cpus=args.threads).remote(args.runner, args, f"{i}/{args.shards}")
             for i in range(args.shards)]
    results = ray.get(tasks)
    merged = RUNNERS[args.runner][1]([text for text, _ in results])
    wall = time.perf_counter() - started
    tasks_s = ", ".join(f"{s:.1f}" for _, s in results)
    print(f"{args.runner}: {len(merged['records'])} episodes in {args.shards} shards (tasks {tasks_s} s), "
          f"merged in {wall:.1f} s wall time")
    return merged, wall


def write_run(run: dict[str, Any], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"records": run["records"], "summaries": run["summaries"]}, indent=1))


def check_against_single_run(args: argparse.Namespace, merged: dict[str, Any], out: Path) -> int:
    """Runs the same options in this process and compares the two runs' records and summaries
    with scripts/compare-results.py (timings skipped); returns its exit code."""
    threads = os.cpu_count() or 1
    started = time.perf_counter()
    single = RUNNERS[args.runner][0](args, None, threads)
    print(f"single process: {len(single['records'])} episodes on {threads} threads in "
          f"{time.perf_counter() - started:.1f} s wall time")
    name = f"{args.runner}.json"
    write_run(merged, out / "merged" / name)
    write_run(single, out / "single" / name)
    compare = [sys.executable, str(ROOT / "scripts" / "compare-results.py"), str(out / "single"), str(out / "merged")]
    return subprocess.run(compare).returncode


def print_summaries(args: argparse.Namespace, merged: dict[str, Any]) -> None:
    label = RUNNERS[args.runner][2]
    for s in merged["summaries"]:
        where = s.get("level") or f"{s['file']} {s['kind']}"
        print(f"  {s[label]:<24} {where:<28} episodes {s['episodes']:>4}  success {s['success_rate']:.3f}  "
              f"collision {s['collision_rate']:.3f}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runner", choices=sorted(RUNNERS), default="benchmark")
    parser.add_argument("--shards", type=int, default=4)
    parser.add_argument("--seeds", type=int, default=8, help="scene seeds (replay: windows)")
    parser.add_argument("--noise-seeds", type=int, default=1, help="noise seeds per scene (not the replay)")
    parser.add_argument("--levels", nargs="+", default=None)
    parser.add_argument("--threads", type=int, default=1, help="threads per task (CPUs per worker node)")
    cluster_group = parser.add_mutually_exclusive_group()
    cluster_group.add_argument("--address", default=None, help="an existing Ray cluster's address ('auto': this machine's)")
    cluster_group.add_argument("--local-cluster", type=int, metavar="WORKERS", default=None,
                               help="start a cluster of a head and WORKERS worker nodes on this machine")
    parser.add_argument("--check", action="store_true",
                        help="also run the options in one process and compare (needs --out)")
    parser.add_argument("--out", type=Path, default=None, help="write the merged (and single) runs' JSON here")
    args = parser.parse_args()
    if args.check and args.out is None:
        parser.error("--check needs --out")
    if args.shards < 1 or args.seeds < 1 or args.noise_seeds < 1 or args.threads < 1:
        parser.error("--shards, --seeds, --noise-seeds and --threads must be at least 1")
    cluster = start_cluster(args.local_cluster, args.threads) if args.local_cluster else None
    ray.init(address=cluster.address if cluster else args.address)
    try:
        print(f"Ray cluster: {len(ray.nodes())} nodes, {ray.cluster_resources().get('CPU', 0):.0f} CPUs")
        merged, _ = sweep(args)
    finally:
        ray.shutdown()
        if cluster:
            cluster.shutdown()
    print_summaries(args, merged)
    if args.out is not None and not args.check:
        write_run(merged, args.out / "merged" / f"{args.runner}.json")
    return check_against_single_run(args, merged, args.out) if args.check else 0


if __name__ == "__main__":
    sys.exit(main())
