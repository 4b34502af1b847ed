"""Episode wall time of two checkouts of this project, run in alternation.

Run: python benchmarks/compare_trees.py TREE_A TREE_B [--rounds 8] [--episodes 60]

On a shared or virtual machine the time of one benchmark run drifts by several percent from
one minute to the next, more than a small change of the code is worth. Here each round runs
``--episodes`` episodes of bench_simulator's scenario (bus-4 fault, environment path) in a
fresh process per tree, A then B, pinned to one core where ``taskset`` exists, and prints the
minimum of each and their ratio; the median ratio over the rounds is the comparison. Each
tree is imported from its own ``src`` with its own ``config/config.yaml`` (the scenario is
this checkout's ``bench_simulator.Scenario``), so build each tree's compiled cache first (one
run of either benchmark in it).
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
from pathlib import Path

# Run in the tree under test, with bench_simulator (this checkout's) importing that tree's
# safeshed: the scenario is the one bench_simulator times, through the Simulator's interface.
EPISODES = """
import sys, time
sys.path.insert(0, sys.argv[2])
from bench_simulator import Scenario
scenario = Scenario.from_project_config()
scenario.episode()
times = []
for _ in range(int(sys.argv[1])):
    start = time.perf_counter()
    scenario.episode()
    times.append(time.perf_counter() - start)
print(min(times))
"""


def minimum_episode_s(tree: Path, episodes: int) -> float:
    """The shortest of ``episodes`` episodes, in a new process importing ``tree``."""
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    command = [sys.executable, "-c", EPISODES, str(episodes), str(Path(__file__).parent)]
    if shutil.which("taskset"):
        command = ["taskset", "-c", str(os.cpu_count() - 1)] + command
    done = subprocess.run(command, cwd=tree, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"{tree}: the episode run failed:\n{done.stderr}")
    return float(done.stdout.split()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("tree_a", type=Path)
    parser.add_argument("tree_b", type=Path)
    parser.add_argument("--rounds", type=int, default=8)
    parser.add_argument("--episodes", type=int, default=60)
    args = parser.parse_args()
    for tree in (args.tree_a, args.tree_b):
        if not (tree / "src" / "safeshed").is_dir():
            raise SystemExit(f"{tree}: not a checkout of this project (no src/safeshed)")
    ratios = []
    for k in range(args.rounds):
        a = minimum_episode_s(args.tree_a.resolve(), args.episodes)
        b = minimum_episode_s(args.tree_b.resolve(), args.episodes)
        ratios.append(b / a)
        print(f"round {k + 1}: A {a * 1e3:.2f} ms, B {b * 1e3:.2f} ms, B/A {b / a:.3f}",
              flush=True)
    print(f"median B/A over {args.rounds} rounds: {statistics.median(ratios):.3f} "
          f"(range {min(ratios):.3f} to {max(ratios):.3f})")


if __name__ == "__main__":
    main()
