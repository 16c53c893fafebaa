"""Choose CAQ's ``tuned`` settings for standard Gymnasium tasks on held-out seeds, from RL Zoo's studies.

    python -m benchmarks.tune_gym [--top 3] [--seeds 10] [--first-seed 2000] [--workers 2]
                                  [--forms paper,residual] [--tasks ID,...] [--report FILE]

The studies come from the zoo's optimizer (training seed 1000, one seed per trial, the YAML's budget),
one study per task and form of the learner:

- the paper's form (``caq.yml``: units inserted from the reflex, whose action each unit copies), study
  ``caq-ENV_ID``;
- the residual form (``caq_residual.yml``: CAQ on ``sb3_cq.ResidualReflexWrapper``, every unit favouring
  the zero correction, so the map learns what to add to the reflex), study ``caq-residual-ENV_ID``;
- the residual form with a decision interval (``caq_residual_repeat.yml``, Pendulum-v1 only: the residual
  form inside ``sb3_cq.ActionRepeat``, each correction held for 4 environment steps; its ``n_timesteps``
  counts decisions), study ``caq-residual-repeat-ENV_ID``:

    python -m sb3_cq.zoo train --algo caq --env ENV_ID [-conf residual|residual_repeat] -optimize \\
        --n-trials 100 --n-jobs 1 --sampler tpe --pruner none --n-evaluations 1 --eval-episodes 5|30 \\
        --seed 1000 --no-optim-plots --storage sqlite:///benchmarks/results/tuning/caq_gym_tasks.db \\
        --study-name caq-[residual-|residual-repeat-]ENV_ID

The residual form was added after the paper's form, every candidate of which ended below the reflex on
held-out seeds (the measured reason, in ``sb3_cq.residual``'s docstring: a map copies a continuous
reflex only piecewise-constantly). The residual form with a decision interval was added after the
residual form's best Pendulum candidate did not beat the reflex significantly (p 0.72, then 0.52 in the
gym-tasks suite; the measured reason in ``sb3_cq.action_repeat``'s docstring).
On Pendulum-v1 the studies with 5 evaluation episodes per trial could not tell candidates apart: the
zoo's evaluation env starts its 5 episodes from the same states in every trial, near enough upright
that 58 of the residual form's 100 trials and 28 of the decision-interval form's 80 scored within 1 of
the best (about -50, while the reflex scores about -230 from random starts); on held-out seeds the
decision-interval form's three best ended below the reflex and the residual form's were within its noise
(``benchmarks/results/tuning/gym_tasks-pendulum-eval5.md``). Those
studies are kept as ``caq-residual-Pendulum-v1-eval5`` and ``caq-residual-repeat-Pendulum-v1-eval5``;
both forms' Pendulum studies were run again with ``--eval-episodes 30``.
For each task and form with a study, the shipped entry and the
``--top`` best trials are re-measured on held-out seeds (2000..): learn the YAML's ``n_timesteps``,
then 10 evaluation episodes through the stock predict loop, beside the shipped reflex alone on the same
evaluation seeds. Rule, fixed before this ran: the candidate with the highest mean evaluation return
(over the forms); it is written to ``sb3_cq/zoo/hyperparams/caq_tuned.yml`` (its Gymnasium part,
with its form's whole entry: the residual form keeps its ``env_wrapper``) only if that return is above
the reflex's, and every figure goes to ``benchmarks/results/tuning/gym_tasks.md`` (or ``--report``) with
Welch's p against the reflex. Whether the choice beats the reflex on yet other seeds is the
``gym-tasks`` suite's question.
A form is measured on a task only where its file has an entry (the residual form needs a Box action:
not CartPole-v1). A run limited with ``--tasks`` rewrites only those tasks' entries of the YAML (the
others are kept as they are) and writes its own report (``--report``).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import time
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from benchmarks.tune_caq import GYM_PART, TUNED_YAML, read_part, write_part
from sb3_cq.zoo import config_file, config_for, entry

ROOT = Path(__file__).resolve().parent.parent
DB = ROOT / "benchmarks" / "results" / "tuning" / "caq_gym_tasks.db"
REPORT = ROOT / "benchmarks" / "results" / "tuning" / "gym_tasks.md"
TASKS = ("MountainCarContinuous-v0", "Pendulum-v1", "CartPole-v1")
EVAL_EPISODES = 10
#: form -> (the zoo configuration it starts from, the study name's prefix)
FORMS: dict[str, tuple[str | None, str]] = {
    "paper": (None, "caq-"),
    "residual": ("residual", "caq-residual-"),
    "residual_repeat": ("residual_repeat", "caq-residual-repeat-"),
}


def candidates(env_id: str, form: str, top: int) -> dict[str, dict[str, Any]]:
    """The form's shipped entry ("defaults") and its study's ``top`` best trials (constructor kwargs)."""
    import optuna

    from sb3_cq.zoo import convert_caq_params

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    out: dict[str, dict[str, Any]] = {"defaults": {}}
    try:
        study = optuna.load_study(study_name=f"{FORMS[form][1]}{env_id}", storage=f"sqlite:///{DB}")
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


def run_one(job: tuple[str, str, str, dict[str, Any], int]) -> dict[str, Any]:
    env_id, form, name, params, seed = job
    import warnings

    import gymnasium as gym

    from sb3_cq import ContinuousActionQ, reflex_for
    from sb3_cq.zoo import hyperparameters, wrap_env

    conf = FORMS[form][0]
    kwargs = {**hyperparameters("caq", env_id, conf), **params}
    model = ContinuousActionQ(env=wrap_env(gym.make(env_id), "caq", env_id, conf), seed=seed, **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model.learn(int(entry("caq", env_id, conf)["n_timesteps"]))
    env = wrap_env(gym.make(env_id), "caq", env_id, conf)  # the agent's env: the wrapper is part of it
    seeds = [seed * 100 + 500_000 + k for k in range(EVAL_EPISODES)]
    caq = [episode_return(env, lambda o: model.predict(o, deterministic=True)[0], s) for s in seeds]
    plain = gym.make(env_id)
    reflex = [episode_return(plain, reflex_for(env_id), s) for s in seeds]
    return {
        "env": env_id,
        "form": form,
        "name": name,
        "seed": seed,
        "caq": float(np.mean(caq)),
        "reflex": float(np.mean(reflex)),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--top", type=int, default=3)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=2000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--forms", default=",".join(FORMS), help="the forms to measure (comma-separated)")
    parser.add_argument("--tasks", default=",".join(TASKS), help="the env ids to measure (comma-separated)")
    parser.add_argument("--report", type=Path, default=REPORT, help=f"the report to write (default {REPORT})")
    args = parser.parse_args(argv)
    forms, tasks = args.forms.split(","), args.tasks.split(",")
    if unknown := set(forms) - set(FORMS):
        parser.error(f"unknown forms {sorted(unknown)}: expected some of {sorted(FORMS)}")
    if unknown := set(tasks) - set(TASKS):
        parser.error(f"unknown tasks {sorted(unknown)}: expected some of {list(TASKS)}")
    settings = {
        (e, form): candidates(e, form, args.top)
        for e in tasks
        for form in forms
        if config_for("caq", e, FORMS[form][0]) is not None
    }
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    jobs = [(e, f, n, kw, s) for (e, f), cands in settings.items() for n, kw in cands.items() for s in seeds]
    t0 = time.perf_counter()
    with mp.get_context("spawn").Pool(args.workers) as pool:
        results = pool.map(run_one, jobs, chunksize=1)
    lines = [
        "# CAQ on Gymnasium tasks: tuned settings chosen on held-out seeds",
        "",
        f"Written by `python -m benchmarks.tune_gym --top {args.top} --seeds {args.seeds} --first-seed "
        f"{args.first_seed} --forms {args.forms} --tasks {args.tasks}` ({time.perf_counter() - t0:.0f} s). "
        f"Seeds {seeds.start}..{seeds.stop - 1}; per "
        f"seed the YAML's budget of learning, then {EVAL_EPISODES} evaluation episodes (stock predict "
        "loop) beside the reflex alone on the same seeds; mean over seeds; p: Welch's t-test of the per-seed "
        "means against the reflex's. Form: `paper` (caq.yml, units copy the reflex's action) or `residual` "
        "(caq_residual.yml, CAQ learns corrections of the reflex on `ResidualReflexWrapper`) or "
        "`residual_repeat` (caq_residual_repeat.yml: the residual form with each correction held for 4 "
        "environment steps by `ActionRepeat`; its budget counts decisions).",
        "",
        *(
            []
            if "paper" in forms
            else [
                "The paper form was measured on the same seeds by an earlier run, "
                "[gym_tasks-paper.md](gym_tasks-paper.md); none of its candidates beat the reflex.",
                "",
            ]
        ),
        "| task | form | candidate | settings | CAQ return | reflex return | p |",
        "|---|---|---|---|---|---|---|",
    ]
    yaml_lines = [
        "# CAQ's tuned settings on Gymnasium tasks, written by `python -m benchmarks.tune_gym`",
        "# (each entry names the report of its choice); the rest of each entry is its form's shipped entry",
        "# (caq.yml, or caq_<form>.yml for the residual forms).",
    ]
    kept = [b for b in _entry_blocks(read_part(TUNED_YAML, GYM_PART)) if b[0] not in tasks]
    yaml_lines += [line for _, block in kept for line in ["", *block]]
    for env_id in tasks:
        means = {}
        for form in forms:
            for name, kw in settings.get((env_id, form), {}).items():
                sel = [r for r in results if (r["env"], r["form"], r["name"]) == (env_id, form, name)]
                caq, reflex = np.array([r["caq"] for r in sel]), np.array([r["reflex"] for r in sel])
                p = stats.ttest_ind(caq, reflex, equal_var=False).pvalue
                means[(form, name)] = (caq.mean(), reflex.mean())
                source = config_file("caq", FORMS[form][0]).name
                lines.append(
                    f"| {env_id} | {form} | {name} | {kw or source} "
                    f"| {caq.mean():.2f} ± {caq.std(ddof=1):.2f} "
                    f"| {reflex.mean():.2f} ± {reflex.std(ddof=1):.2f} | {p:.2g} |"
                )
        form, best = max(means, key=lambda key: means[key][0])
        if means[(form, best)][0] > means[(form, best)][1]:
            lines += [f"| {env_id} | **chosen: {form} {best}** | | | | | |"]
            chosen = {**entry("caq", env_id, FORMS[form][0]), **settings[(env_id, form)][best]}
            report = args.report.resolve()
            where = report.relative_to(ROOT) if report.is_relative_to(ROOT) else report
            yaml_lines += ["", f"# {form} form, candidate {best} ({where})", *_yaml_entry(env_id, chosen)]
        else:
            lines += [f"| {env_id} | no candidate beat the reflex: nothing written | | | | | |"]
    write_part(TUNED_YAML, GYM_PART, "\n".join(yaml_lines))
    args.report.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))
    return 0


def _entry_blocks(part: str) -> list[tuple[str, list[str]]]:
    """The entries of a Gymnasium part written by this script, as (env id, lines with their comment)."""
    blocks = []
    for chunk in part.strip("\n").split("\n\n"):
        lines = chunk.splitlines()
        ids = [line[:-1] for line in lines if line.endswith(":") and not line.startswith((" ", "#", "-"))]
        if ids:
            blocks.append((ids[0], lines))
    return blocks


def _yaml_entry(env_id: str, values: dict[str, Any]) -> list[str]:
    import yaml

    text = yaml.safe_dump({env_id: values}, sort_keys=False, default_flow_style=False)
    return text.rstrip("\n").splitlines()


if __name__ == "__main__":
    raise SystemExit(main())
