"""A benchmark sweep across a Ray cluster: one remote task per shard, then the merge.

Each task runs one shard of the run (`shard="INDEX/COUNT"`: a contiguous part of the scene
seeds, or of the replay windows) and returns its shard file's text; the driver merges the
texts into the records and summaries one run over all the seeds gives (the same except the
timings) and prints the summaries. Ray is not a dependency of the package: `pip install ray`.

    python python/examples/ray_sweep.py --runner benchmark --shards 4 --seeds 8 --levels easy
    python python/examples/ray_sweep.py --address auto ...   # an existing cluster

The package must be importable on every node (`pip install ./python` there).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any, Callable

import ray

import mppi

DATA = str(Path(__file__).resolve().parents[2] / "data" / "ethucy" / "biwi_hotel.txt")

# Each runner: its run function with the sweep's options, its merge, and a summary's label.
RUNNERS: dict[str, tuple[Callable[..., dict[str, Any]], Callable[..., dict[str, Any]], str]] = {
    "benchmark": (lambda a, s: mppi.run_benchmark(seeds=a.seeds, levels=a.levels, threads=a.threads, shard=s),
                  mppi.merge_benchmark, "method"),
    "safety-filter": (lambda a, s: mppi.run_safety_filter(seeds=a.seeds, levels=a.levels, threads=a.threads,
                                                          shard=s),
                      mppi.merge_safety_filter, "variant"),
    "replay": (lambda a, s: mppi.run_replay([DATA], windows=a.seeds, threads=a.threads, shard=s),
               mppi.merge_replay, "method"),
}


@ray.remote
def run_shard(runner: str, args: argparse.Namespace, shard: str) -> tuple[str, float]:
    """One shard on a worker: its shard file's text and the task's wall time (s)."""
    started = time.perf_counter()
    out = RUNNERS[runner][0](args, shard)
    return out["shard_file"], time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runner", choices=sorted(RUNNERS), default="benchmark")
    parser.add_argument("--shards", type=int, default=4)
    parser.add_argument("--seeds", type=int, default=8, help="scene seeds (replay: windows)")
    parser.add_argument("--levels", nargs="+", default=None)
    parser.add_argument("--threads", type=int, default=1, help="threads per task")
    parser.add_argument("--address", default=None, help="Ray cluster address (default: a local instance)")
    args = parser.parse_args()
    ray.init(address=args.address)
    started = time.perf_counter()
    tasks = [run_shard.options(num_cpus=args.threads).remote(args.runner, args, f"{i}/{args.shards}")
             for i in range(args.shards)]
    results = ray.get(tasks)
    merged = RUNNERS[args.runner][1]([text for text, _ in results])
    wall = time.perf_counter() - started
    print(f"{args.runner}: {len(merged['records'])} episodes in {args.shards} shards "
          f"(tasks {', '.join(f'{s:.1f}' for _, s in results)} s), merged in {wall:.1f} s wall time")
    label = RUNNERS[args.runner][2]
    for s in merged["summaries"]:
        where = s.get("level") or f"{s['file']} {s['kind']}"
        print(f"  {s[label]:<24} {where:<28} episodes {s['episodes']:>3}  success {s['success_rate']:.2f}  "
              f"collision {s['collision_rate']:.2f}")


if __name__ == "__main__":
    main()
