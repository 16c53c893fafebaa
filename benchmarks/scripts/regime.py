"""CAQ against its reflex in the paper's regime (the v1 world): settings side by side, learned and deployed.

    python -m benchmarks.scripts.regime [--seeds 10] [--first-seed 1000] [--steps 10000]
                                        [--env WallFollowing-v1] [--settings paper,...] [--out FILE]

For each named setting (``SETTINGS``: the paper's Table 1, and single changes of it, the ablation), runs
``--seeds`` seeds of ContinuousActionQ for ``--steps`` steps on ``--env``, and reports, against the
reflex-only robot on the same seeds:

- learning: failures, reward and steering [deg] per episode over the last 5 training episodes, and the
  collisions over all of learning;
- evaluation: 10 episodes (seeds never used in training) driven by the stock loop
  ``action, _ = model.predict(obs, deterministic=True); env.step(action)`` (the env's recovery gives the
  reflexes the step after a failure, as in learning);
- Welch's t-test of each criterion against the reflex (per-seed means).

The default seeds (1000..) are the tuning seeds, apart from the seeds 0..14 of the benchmark suites.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import time
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

#: Named settings: ContinuousActionQ keyword arguments on top of Table 1 (the defaults).
SETTINGS: dict[str, dict[str, Any]] = {
    "paper": {},
    "k_r=0.1": {"receptive_field": 0.1},
    "k_r=0.05": {"receptive_field": 0.05},
    "k_r=0.15": {"receptive_field": 0.15},
    "frozen": {"nearest_lr": 0.0, "neighbor_lr": 0.0},
    "discrete": {"action_mode": "discrete"},
    "alpha=0.3": {"learning_rate": 0.3},
    "lambda=0.9": {"trace_decay": 0.9},
    "k_q=1.5": {"initial_q": 1.5},
    "f=0.1": {"other_q_fraction": 0.1},
    "f=0": {"other_q_fraction": 0.0},
    "f=0.1+lambda=0.9": {"other_q_fraction": 0.1, "trace_decay": 0.9},
    "f=0.1+frozen": {"other_q_fraction": 0.1, "nearest_lr": 0.0, "neighbor_lr": 0.0},
}
CRITERIA = ("failures", "reward", "steer", "collisions")
EVAL_SEEDS = 10
EVAL_SEED_OFFSET = 500_000  # evaluation seeds: seed * 100 + offset + k, never a training seed


def episode_row(info: dict[str, Any], reward: float) -> dict[str, float]:
    return {
        "failures": float(info["failures"]),
        "reward": float(reward),
        "steer": float(info["steer_total_deg"]),
        "collisions": float(info["collisions"]),
    }


def evaluate(predict, env_id: str, seeds: list[int]) -> list[dict[str, float]]:
    """The stock deployment loop, one episode per seed (``predict=None``: the env's reflex alone)."""
    import gymnasium as gym
    from wallfollow import run_reflex_episode  # also registers the env ids

    env = gym.make(env_id)
    rows = []
    for seed in seeds:
        row = run_reflex_episode(env, seed, reflex=predict)
        rows.append(
            {
                "failures": float(row["failures"]),
                "reward": float(row["reward"]),
                "steer": float(row["steer_deg"]),
                "collisions": float(row["collisions"]),
            }
        )
    env.close()
    return rows


def run_one(job: tuple[str, dict[str, Any], str, int, int]) -> dict[str, Any]:
    name, kwargs, env_id, seed, steps = job
    import gymnasium as gym
    import wallfollow  # noqa: F401
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.monitor import Monitor

    from sb3_cq import ContinuousActionQ

    episodes: list[dict[str, float]] = []

    class Record(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.reward = 0.0

        def _on_step(self) -> bool:
            self.reward += float(self.locals["rewards"][0])
            if self.locals["dones"][0]:
                episodes.append(episode_row(self.locals["infos"][0], self.reward))
                self.reward = 0.0
            return True

    env = Monitor(gym.make(env_id))
    model = ContinuousActionQ("ITPMPolicy", env, seed=seed, **kwargs)
    t0, cpu0 = time.perf_counter(), time.process_time()
    model.learn(steps, callback=Record())
    learn_s, learn_cpu_s = time.perf_counter() - t0, time.process_time() - cpu0
    eval_seeds = [seed * 100 + EVAL_SEED_OFFSET + k for k in range(EVAL_SEEDS)]
    caq_eval = evaluate(lambda o: model.predict(o, deterministic=True)[0], env_id, eval_seeds)
    reflex_eval = evaluate(None, env_id, eval_seeds)
    tail = episodes[-5:]
    return {
        "setting": name,
        "seed": seed,
        "learn": {k: float(np.mean([e[k] for e in tail])) for k in ("failures", "reward", "steer")},
        "learn_collisions": float(sum(e["collisions"] for e in episodes)),
        "learn_failures_total": float(sum(e["failures"] for e in episodes)),
        "eval": {k: float(np.mean([e[k] for e in caq_eval])) for k in CRITERIA},
        "reflex": {k: float(np.mean([e[k] for e in reflex_eval])) for k in CRITERIA},
        "units": int(model.policy.itpm.n_units),
        "learn_seconds": learn_s,
        "learn_cpu_seconds": learn_cpu_s,
    }


def summarize(results: list[dict[str, Any]], names: list[str]) -> str:
    lines = [
        "| setting | learn failures | learn reward | learn steer | learn collisions | eval failures "
        "| eval reward | eval steer | eval collisions | units | p fail (eval vs reflex) | p reward |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    reflex = [r["reflex"] for r in results if r["setting"] == names[0]]
    for name in ["reflex", *names]:
        if name == "reflex":
            rows, learn = reflex, None
        else:
            sel = [r for r in results if r["setting"] == name]
            rows, learn = [r["eval"] for r in sel], sel
        ev = {k: np.array([r[k] for r in rows]) for k in ("failures", "reward", "steer", "collisions")}
        if learn is None:
            lines.append(
                f"| reflex | | | | | {ev['failures'].mean():.2f} | {ev['reward'].mean():.2f} "
                f"| {ev['steer'].mean():.0f} | {ev['collisions'].sum():.0f} | | | |"
            )
            continue
        lf = np.array([r["learn"]["failures"] for r in learn])
        lr = np.array([r["learn"]["reward"] for r in learn])
        ls = np.array([r["learn"]["steer"] for r in learn])
        lc = sum(r["learn_collisions"] for r in learn)
        rf = np.array([r["failures"] for r in reflex])
        rr = np.array([r["reward"] for r in reflex])
        p_f = stats.ttest_ind(ev["failures"], rf, equal_var=False).pvalue
        p_r = stats.ttest_ind(ev["reward"], rr, equal_var=False).pvalue
        units = np.mean([r["units"] for r in learn])
        lines.append(
            f"| {name} | {lf.mean():.2f} | {lr.mean():.2f} | {ls.mean():.0f} | {lc:.0f} "
            f"| {ev['failures'].mean():.2f} | {ev['reward'].mean():.2f} | {ev['steer'].mean():.0f} "
            f"| {ev['collisions'].sum():.0f} | {units:.0f} "
            f"| {p_f:.2g} | {p_r:.2g} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=1000)
    parser.add_argument("--steps", type=int, default=10_000)
    parser.add_argument("--env", default="WallFollowing-v1")
    parser.add_argument("--settings", default=",".join(SETTINGS))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    names = args.settings.split(",")
    unknown = [n for n in names if n not in SETTINGS]
    if unknown:
        parser.error(f"unknown settings {unknown}; known: {sorted(SETTINGS)}")
    jobs = [
        (n, SETTINGS[n], args.env, s, args.steps)
        for n in names
        for s in range(args.first_seed, args.first_seed + args.seeds)
    ]
    t0 = time.perf_counter()
    with mp.get_context("spawn").Pool(args.workers) as pool:
        results = pool.map(run_one, jobs, chunksize=1)
    header = (
        f"`python -m benchmarks.scripts.regime --env {args.env} --seeds {args.seeds} "
        f"--first-seed {args.first_seed} --steps {args.steps} --settings {args.settings}` "
        f"({time.perf_counter() - t0:.0f} s). Learning: "
        "mean of the last 5 training episodes per seed, then over seeds; evaluation: 10 episodes per seed "
        "through the stock predict loop; p: Welch's t-test of per-seed evaluation means against the reflex "
        "on the same evaluation seeds."
    )
    text = header + "\n\n" + summarize(results, names) + "\n"
    print(text)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
