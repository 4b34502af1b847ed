"""Augmented Random Search (Mania et al. 2018, V2-t) and the paper's safe ARS, in one file.

Algorithm 1 of the paper, top to bottom in ``train``: each iteration draws N directions,
evaluates the policy at theta + nu*delta and theta - nu*delta on every task (rollouts in
parallel with joblib), keeps the b best directions by max(R+, R-), and steps theta by
alpha / (b * sigma_b) * sum (R+ - R-) delta, with sigma_b the standard deviation of the 2b
returns used. Observations are normalised by the running mean and standard deviation of
everything seen in training (frozen during an iteration). alpha and nu decay each
iteration. Safe ARS adds lambda * f to every reward (f: the safety function, summed over a
step's samples) and updates lambda after each iteration: ``heuristic`` doubles it when any
rollout violated safety and halves it otherwise (the paper's default), ``dual_gradient``
steps it against the mean safety value; both stay within [lambda_min, lambda_max].

Determinism: direction i of iteration t comes from a generator seeded with (seed, t, i),
rollouts are pure functions of (theta, normaliser, task), and every reduction runs in
direction order, so results do not depend on the number of workers or the joblib backend
(set it with ``joblib.parallel_config``; nothing here names one).
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from joblib import Parallel, delayed, effective_n_jobs
from numba import njit

from safeshed.errors import InputError
from safeshed.npzfile import load_npz, save_npz
from safeshed.rl.policy import layer_shapes, n_parameters
from safeshed.settings.ars import ARSArgs

CHECKPOINT_FORMAT = "safeshed-ars-checkpoint"
MIN_CHUNK = 8  # candidates per job at least, so that they still share their common steps


@dataclass(frozen=True)
class Rollout:
    reward: float  # sum of the task's rewards
    safety: float  # sum of the safety function over the episode's counted samples
    violated: bool
    obs_count: int  # observations seen, with their sum and sum of squares (normaliser)
    obs_sum: np.ndarray
    obs_sumsq: np.ndarray


class Problem(Protocol):
    """What ARS needs of a task: sizes, the tasks, and one rollout of a policy on a task."""

    obs_dim: int
    act_dim: int
    squash: bool  # tanh on the output layer (bounded actions)

    def tasks(self) -> list[Any]: ...

    def rollout(self, policy: Callable[[np.ndarray], np.ndarray], task: Any) -> Rollout: ...

    # Optionally also fast_rollouts(thetas, shapes, mean, std, normalize, task) -> list of
    # Rollout: the same rollouts of the policies act(thetas[c], shapes, ...), which ARS then
    # uses; and episode_key(task) -> hashable: tasks with equal keys have the same episode for
    # any policy, so ARS runs it once and counts it for each of them.


@dataclass
class Normaliser:
    """Running mean and standard deviation of observations (sum and sum of squares)."""

    count: int
    total: np.ndarray
    total_sq: np.ndarray

    @classmethod
    def empty(cls, dim: int) -> Normaliser:
        return cls(0, np.zeros(dim), np.zeros(dim))

    def add(self, rollout: Rollout) -> None:
        self.count += rollout.obs_count
        self.total += rollout.obs_sum
        self.total_sq += rollout.obs_sumsq

    def mean_std(self) -> tuple[np.ndarray, np.ndarray]:
        if self.count < 2:
            return np.zeros_like(self.total), np.ones_like(self.total)
        mean = self.total / self.count
        var = np.maximum(self.total_sq / self.count - mean * mean, 0.0)  # exact operations only
        std = np.sqrt(var)
        return mean, np.where(std > 1e-8, std, 1.0)


@dataclass
class State:
    """Everything a checkpoint holds: the run resumes from it exactly."""

    iteration: int
    theta: np.ndarray
    normaliser: Normaliser
    lam: float
    alpha: float
    nu: float
    log: list[dict] = field(default_factory=list)


def direction(args: ARSArgs, iteration: int, index: int, size: int) -> np.ndarray:
    return np.random.default_rng([args.seed, iteration, index]).standard_normal(size)


def _evaluate(problem: Problem, shapes, theta: np.ndarray, mean: np.ndarray, std: np.ndarray,
              normalize: bool, tasks: list) -> list[Rollout]:
    """The rollouts of one candidate on every task, through ``problem.rollout``; tasks of one
    ``episode_key`` run once."""
    from safeshed.rl.policy import policy_function

    weights = policy_function(theta, shapes, problem.squash)

    def policy(obs: np.ndarray) -> np.ndarray:
        return weights((obs - mean) / std if normalize else obs)

    done: dict[Any, Rollout] = {}
    rollouts = []
    for key, task in zip(_episode_keys(problem, tasks), tasks, strict=True):
        if key not in done:
            done[key] = problem.rollout(policy, task)
        rollouts.append(done[key])
    return rollouts


def _episode_keys(problem: Problem, tasks: list) -> list:
    """Each task's ``problem.episode_key`` (its index when the problem has none)."""
    episode_key = getattr(problem, "episode_key", None)
    return list(range(len(tasks))) if episode_key is None else [episode_key(t) for t in tasks]


def _rollouts(parallel: Parallel, problem: Problem, shapes, candidates: list[np.ndarray],
              mean: np.ndarray, std: np.ndarray, normalize: bool, tasks: list, n_jobs: int
              ) -> list[list[Rollout]]:
    """results[c][k]: the rollout of candidate c on task k.

    With ``problem.fast_rollouts``, the candidates of each episode run together (their common
    steps are simulated once; tasks of one ``episode_key`` share them), cut into as many
    chunks as there are workers, of at least ``MIN_CHUNK`` candidates: a few episodes' jobs
    alone leave a worker idle at the end of an iteration. Otherwise one job per candidate.
    No result depends on the chunks (each candidate's results are those of running it alone).
    """
    fast = getattr(problem, "fast_rollouts", None)
    if fast is None:
        return parallel(delayed(_evaluate)(problem, shapes, c, mean, std, normalize, tasks)
                        for c in candidates)
    keys = _episode_keys(problem, tasks)
    distinct = list(dict.fromkeys(keys))
    first_task = [tasks[keys.index(key)] for key in distinct]
    n_chunks = max(1, min(effective_n_jobs(n_jobs), len(candidates) // MIN_CHUNK))
    chunks = np.array_split(np.arange(len(candidates)), n_chunks)
    thetas = np.array(candidates)
    done = parallel(delayed(fast)(thetas[chunk], shapes, mean, std, normalize, task)
                    for task in first_task for chunk in chunks)
    per_task = [[r for j in range(n_chunks) for r in done[i * n_chunks + j]]
                for i in range(len(first_task))]
    job = [distinct.index(key) for key in keys]
    return [[per_task[job[k]][c] for k in range(len(tasks))] for c in range(len(candidates))]


def _mean(values) -> float:
    """Their mean, summed in order (no pairwise or compensated sum: the same bits on every
    processor and Python version)."""
    total = 0.0
    for value in values:
        total += float(value)
    return total / len(values)


@njit(cache=True)
def update(theta, deltas, plus, minus, top, alpha):
    """theta + alpha / (b sigma_b) sum over the b top directions of (R+ - R-) delta, with
    sigma_b the (population) standard deviation of their 2b returns; theta unchanged when
    sigma_b is 0. Compiled, sums in direction order."""
    b = top.shape[0]
    total = 0.0
    for i in top:
        total += plus[i]
    for i in top:
        total += minus[i]
    mean = total / (2 * b)
    square = 0.0
    for i in top:
        square += (plus[i] - mean) * (plus[i] - mean)
    for i in top:
        square += (minus[i] - mean) * (minus[i] - mean)
    sigma = math.sqrt(square / (2 * b))
    if not sigma > 0.0:
        return theta.copy()
    step = np.zeros(theta.shape[0])
    for i in top:
        diff = plus[i] - minus[i]
        for k in range(theta.shape[0]):
            step[k] += diff * deltas[i, k]
    scale = alpha / (b * sigma)
    out = np.empty(theta.shape[0])
    for k in range(theta.shape[0]):
        out[k] = theta[k] + scale * step[k]
    return out


def initial_state(args: ARSArgs, problem: Problem) -> State:
    shapes = layer_shapes(problem.obs_dim, problem.act_dim, args.hidden)
    rng = np.random.default_rng([args.seed, 2**31 - 1])
    theta = args.init_scale * rng.standard_normal(n_parameters(shapes))
    return State(0, theta, Normaliser.empty(problem.obs_dim), args.lambda_init if args.safe
                 else 0.0, args.step_size, args.noise)


def train(args: ARSArgs, problem: Problem, *, n_jobs: int = 1, checkpoint: Path | None = None,
          problem_key: str | None = None, progress: bool = False,
          on_iteration: Callable[[dict], None] | None = None) -> State:
    """Run ARS (or safe ARS) to ``args.iterations``, resuming from ``checkpoint`` if it exists.

    ``problem_key`` must name everything besides ``args`` that the result depends on (the
    tasks, the environment, the code: safeshed.rl.training builds it); a checkpoint is resumed
    only when it was written with the same key (see ``checkpoint_key``).
    """
    args.check()
    shapes = layer_shapes(problem.obs_dim, problem.act_dim, args.hidden)
    tasks = problem.tasks()
    state = initial_state(args, problem)
    key = None
    if checkpoint is not None:
        if problem_key is None:
            raise ValueError("a checkpoint needs a problem_key: what else the result depends on")
        checkpoint = Path(checkpoint)
        key = checkpoint_key(args, problem_key)
        resumed = resume(checkpoint, key, args.iterations, state.theta.size)
        if resumed is not None:
            state = resumed
    iterations = range(state.iteration, args.iterations)
    if progress:
        from tqdm import tqdm

        iterations = tqdm(iterations, initial=state.iteration, total=args.iterations,
                          desc="safe ARS" if args.safe else "ARS")
    # One job per dispatch: a job takes hundreds of milliseconds, far above the cost of a
    # dispatch, and joblib's automatic batches left a worker idle at the end of an iteration.
    with Parallel(n_jobs=n_jobs, batch_size=1) as parallel:
        for t in iterations:
            started = time.perf_counter()
            mean, std = state.normaliser.mean_std()
            deltas = [direction(args, t, i, state.theta.size) for i in range(args.directions)]
            candidates = [state.theta + sign * state.nu * d for d in deltas for sign in (1, -1)]
            results = _rollouts(parallel, problem, shapes, candidates, mean, std,
                                args.normalize_observations, tasks, n_jobs)
            # per candidate: mean over tasks of the episode return (with lambda * f if safe)
            returns = np.array([_mean([r.reward + state.lam * r.safety for r in rollouts])
                                for rollouts in results])
            plus, minus = returns[0::2], returns[1::2]
            top = np.argsort(-np.maximum(plus, minus), kind="stable")[:args.top_directions]
            state.theta = update(state.theta, np.array(deltas), plus, minus, top, state.alpha)
            for rollouts in results:
                for r in rollouts:
                    state.normaliser.add(r)
            all_rollouts = [r for rollouts in results for r in rollouts]
            violated = _mean([float(r.violated) for r in all_rollouts])
            mean_safety = _mean([r.safety for r in all_rollouts])
            row = {
                "iteration": t + 1,
                "return_mean": _mean(returns),
                "reward_mean": _mean([r.reward for r in all_rollouts]),
                "return_top": _mean(np.maximum(plus, minus)[top]),
                "per_task_reward": [_mean([results[c][k].reward for c in range(len(results))])
                                    for k in range(len(tasks))],
                "lambda": state.lam,
                "violation_fraction": float(violated),
                "safety_mean": mean_safety,
                "alpha": state.alpha,
                "nu": state.nu,
                "rollouts_per_s": len(all_rollouts) / (time.perf_counter() - started),
            }
            if args.safe:
                if args.lambda_rule == "heuristic":
                    state.lam *= 2.0 if violated > 0 else 0.5
                else:
                    state.lam -= args.lambda_step * mean_safety
                state.lam = float(min(max(state.lam, args.lambda_min), args.lambda_max))
            state.alpha *= args.decay
            state.nu *= args.decay
            state.iteration = t + 1
            state.log.append(row)
            if on_iteration is not None:
                on_iteration(row)
            if checkpoint is not None and (state.iteration % args.checkpoint_every == 0
                                           or state.iteration == args.iterations):
                save_checkpoint(checkpoint, key, state)
    return state


def checkpoint_key(args: ARSArgs, problem_key: str) -> str:
    """SHA-256 of everything that determines a training's result except how long it runs:
    every ARS setting but ``iterations`` and ``checkpoint_every`` (so that a longer run
    resumes a shorter one), and ``problem_key`` for the rest."""
    fixed = {k: v for k, v in asdict(args).items() if k not in ("iterations", "checkpoint_every")}
    text = json.dumps({"ars": fixed, "problem": problem_key}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def save_checkpoint(path: Path, key: str, state: State) -> None:
    # the JSON document's keys are sorted: the log's column order is kept beside it, so that
    # a resumed run writes the log of an uninterrupted one
    meta = {"format": CHECKPOINT_FORMAT, "version": 2, "key": key,
            "iteration": state.iteration, "lam": state.lam, "alpha": state.alpha,
            "nu": state.nu, "obs_count": state.normaliser.count, "log": state.log,
            "log_columns": list(state.log[0]) if state.log else []}
    save_npz(path, {"theta": state.theta, "obs_sum": state.normaliser.total,
                    "obs_sumsq": state.normaliser.total_sq}, meta)


def load_checkpoint(path: Path) -> tuple[str | None, State]:
    """(key, state) of a checkpoint file; a damaged one is an InputError that says what to do."""
    arrays, meta = load_npz(path, "ARS checkpoint", CHECKPOINT_FORMAT,
                            ("theta", "obs_sum", "obs_sumsq"),
                            fix="delete it to start the training over")
    theta, total, total_sq = arrays["theta"], arrays["obs_sum"], arrays["obs_sumsq"]
    try:
        state = State(int(meta["iteration"]), theta,
                      Normaliser(int(meta["obs_count"]), total, total_sq),
                      float(meta["lam"]), float(meta["alpha"]), float(meta["nu"]),
                      [{k: row[k] for k in meta["log_columns"]} for row in meta["log"]])
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"not a complete ARS checkpoint ({exc!r}); delete it to start the "
                         "training over", file=path) from None
    return meta.get("key"), state


def resume(path: Path, key: str, iterations: int, n_theta: int) -> State | None:
    """The state saved in ``path`` if it exists and was written with ``key``, else None.

    A checkpoint of other settings (another key, or one from before checkpoints had keys) is
    never used: it is moved aside to ``<name>.stale-<its key>.npz``, logged, and the run starts
    over. One that is ahead of ``iterations`` is refused: its log and policy would not be
    the run asked for.
    """
    if not path.exists():
        return None
    found, state = load_checkpoint(path)
    if found != key:
        stale = path.with_name(f"{path.stem}.stale-{(found or 'unkeyed')[:12]}{path.suffix}")
        os.replace(path, stale)
        logging.getLogger(__name__).warning(
            "%s: written by a run of other settings (key %s, this run %s); moved to %s, "
            "starting over", path, (found or "none")[:12], key[:12], stale.name)
        return None
    if state.iteration > iterations:
        raise InputError(f"holds {state.iteration} iterations, more than ars.iterations = "
                         f"{iterations}: set ars.iterations >= {state.iteration} to use it, "
                         "or delete the file to train from the start", file=path,
                         field="iteration", value=state.iteration)
    if state.theta.size != n_theta or len(state.log) != state.iteration:
        raise InputError(f"has {state.theta.size} parameters and {len(state.log)} log rows "
                         f"for {state.iteration} iterations, not {n_theta} parameters; delete "
                         "it to start the training over", file=path, field="theta")
    return state


def rollout_stats(observations: np.ndarray) -> tuple[int, np.ndarray, np.ndarray]:
    """(count, sum, sum of squares) of a rollout's observations, for the normaliser."""
    observations = np.asarray(observations, dtype=float)
    return len(observations), observations.sum(axis=0), (observations * observations).sum(axis=0)

