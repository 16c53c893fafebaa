"""Choose CAQ's ``tuned`` settings for standard Gymnasium tasks on held-out seeds, from RL Zoo's studies.

    python -m benchmarks.tune_gym [--top 3] [--seeds 10] [--first-seed 2000] [--workers 2]

The studies come from the zoo's optimizer (training seed 1000, one seed per trial, the YAML's budget):

    python -m sb3_cq.zoo train --algo caq --env ENV_ID -optimize --n-trials 30 --n-jobs 1 --sampler tpe \\
        --pruner none --n-evaluations 1 --eval-episodes 5 --seed 1000 --no-optim-plots \\
        --storage sqlite:///benchmarks/results/tuning/caq_gym_tasks.db --study-name caq-ENV_ID

For each task with a study, the shipped defaults (``caq.yml``) and the ``--top`` best trials are
re-measured on held-out seeds (2000..): learn the YAML's ``n_timesteps``, then 10 evaluation episodes
through the stock predict loop, beside the shipped reflex alone on the same evaluation seeds. Rule,
fixed before this ran: the candidate with the highest mean evaluation return; it is written to
``sb3_cq/zoo/hyperparams/caq_tuned.yml`` (its Gymnasium part) only if that return is above the reflex's,
and every figure goes to ``benchmarks/results/tuning/gym_tasks.md`` with Welch's p against the reflex.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import time
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from benchmarks.tune_caq import GYM_PART, TUNED_YAML, write_part

ROOT = Path(__file__).resolve().parent.parent
DB = ROOT / "benchmarks" / "results" / "tuning" / "caq_gym_tasks.db"
REPORT = ROOT / "benchmarks" / "results" / "tuning" / "gym_tasks.md"
TASKS = ("MountainCarContinuous-v0", "Pendulum-v1")
EVAL_EPISODES = 10


def candidates(env_id: str, top: int) -> dict[str, dict[str, Any]]:
    import optuna

    from sb3_cq.zoo import convert_caq_params

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    out: dict[str, dict[str, Any]] = {"defaults": {}}
    try:
        study = optuna.load_study(study_name=f"caq-{env_id}", storage=f"sqlite:///{DB}")
    except KeyError:
        return out
    done = [t for t in study.trials if t.value is not None]
    for trial in sorted(done, key=lambda t: -t.value)[:top]:
        params = convert_caq_params(dict(trial.params))
        params.pop("average_reward_lr", None)
        out[f"#{trial.number}"] = {k: round(float(v), 6) for k, v in params.items()}
    return out


def episode_return(env: Any, act: Any, seed: int) -> float:
    obs, _ = env.reset(seed=seed)
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, _ = env.step(act(obs))
        total += float(reward)
        done = terminated or truncated
    return total


def run_one(job: tuple[str, str, dict[str, Any], int]) -> dict[str, Any]:
    env_id, name, params, seed = job
    import warnings

    import gymnasium as gym

    from sb3_cq import ContinuousActionQ
    from sb3_cq.zoo import hyperparameters

    kwargs = {**hyperparameters("caq", env_id), **params}
    steps = _budget(env_id)
    model = ContinuousActionQ(env=gym.make(env_id), seed=seed, **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model.learn(steps)
    env = gym.make(env_id)
    seeds = [seed * 100 + 500_000 + k for k in range(EVAL_EPISODES)]
    caq = [episode_return(env, lambda o: model.predict(o, deterministic=True)[0], s) for s in seeds]
    reflex = [episode_return(env, model.reflex, s) for s in seeds]
    return {
        "env": env_id,
        "name": name,
        "seed": seed,
        "caq": float(np.mean(caq)),
        "reflex": float(np.mean(reflex)),
    }


def _budget(env_id: str) -> int:
    import yaml

    from sb3_cq.zoo import config_file

    return int(yaml.safe_load(config_file("caq").read_text())[env_id]["n_timesteps"])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--top", type=int, default=3)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=2000)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    settings = {env_id: candidates(env_id, args.top) for env_id in TASKS}
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    jobs = [(e, n, kw, s) for e, cands in settings.items() for n, kw in cands.items() for s in seeds]
    t0 = time.perf_counter()
    with mp.get_context("spawn").Pool(args.workers) as pool:
        results = pool.map(run_one, jobs, chunksize=1)
    lines = [
        "# CAQ on Gymnasium tasks: tuned settings chosen on held-out seeds",
        "",
        f"Written by `python -m benchmarks.tune_gym --top {args.top} --seeds {args.seeds} --first-seed "
        f"{args.first_seed}` ({time.perf_counter() - t0:.0f} s). Seeds {seeds.start}..{seeds.stop - 1}; per "
        f"seed the YAML's budget of learning, then {EVAL_EPISODES} evaluation episodes (stock predict "
        "loop) beside the reflex alone on the same seeds; mean over seeds; p: Welch's t-test of the per-seed "
        "means against the reflex's.",
        "",
        "| task | candidate | settings | CAQ return | reflex return | p |",
        "|---|---|---|---|---|---|",
    ]
    yaml_lines = [
        "# CAQ's tuned settings on Gymnasium tasks, written by `python -m benchmarks.tune_gym`",
        "# (benchmarks/results/tuning/gym_tasks.md); the rest of each entry is caq.yml's.",
    ]
    for env_id, cands in settings.items():
        means = {}
        for name, kw in cands.items():
            sel = [r for r in results if r["env"] == env_id and r["name"] == name]
            caq, reflex = np.array([r["caq"] for r in sel]), np.array([r["reflex"] for r in sel])
            p = stats.ttest_ind(caq, reflex, equal_var=False).pvalue
            means[name] = (caq.mean(), reflex.mean())
            lines.append(
                f"| {env_id} | {name} | {kw or 'caq.yml'} | {caq.mean():.1f} ± {caq.std(ddof=1):.1f} "
                f"| {reflex.mean():.1f} ± {reflex.std(ddof=1):.1f} | {p:.2g} |"
            )
        best = max(means, key=lambda n: means[n][0])
        if means[best][0] > means[best][1]:
            lines += [f"| {env_id} | **chosen: {best}** | | | | |"]
            import yaml

            entry = {**yaml.safe_load(_entry_text(env_id)), **cands[best]}
            yaml_lines += ["", f"{env_id}:", *(f"  {k}: {v}" for k, v in entry.items())]
        else:
            lines += [f"| {env_id} | no candidate beat the reflex: nothing written | | | | |"]
    write_part(TUNED_YAML, GYM_PART, "\n".join(yaml_lines))
    REPORT.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))
    return 0


def _entry_text(env_id: str) -> str:
    import yaml

    from sb3_cq.zoo import config_file

    return yaml.safe_dump(yaml.safe_load(config_file("caq").read_text())[env_id], sort_keys=False)


if __name__ == "__main__":
    raise SystemExit(main())
