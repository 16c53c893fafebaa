"""Choose CAQ's ``tuned`` settings for standard Gymnasium tasks on held-out seeds, from RL Zoo's studies.

    python -m benchmarks.scripts.tune_gym [--top 3] [--seeds 10] [--first-seed 2000] [--workers 2]
                                  [--forms paper,residual] [--tasks ID,...] [--report FILE]
                                  [--screen K [--screen-seeds 5] [--screen-first-seed 1002]]
                                  [--n-timesteps N] [--no-write] [--only NAMES] [--eval-episodes 10]

The studies come from the zoo's optimizer (training seed 1000, one seed per trial, the YAML's budget),
one study per task and form of the learner:

- the paper's form (``caq.yml``: units inserted from the reflex, whose action each unit copies), study
  ``caq-ENV_ID``;
- the residual form (``caq_residual.yml``: CAQ on ``sb3_cq.ResidualReflexWrapper``, every unit favouring
  the zero correction, so the map learns what to add to the reflex), study ``caq-residual-ENV_ID``;
- the residual form with a decision interval (``caq_residual_repeat.yml``, Pendulum-v1 only: the residual
  form inside ``sb3_cq.ActionRepeat``, each correction held for 4 environment steps; its ``n_timesteps``
  counts decisions), study ``caq-residual-repeat-ENV_ID``;
- the same with the reward in the paper's units (``caq_residual_scaled.yml``, Pendulum-v1 only:
  ``sb3_cq.AffineReward`` between the two wrappers, its constants set from the task's reward definition
  and the reflex's score, ``sb3_cq.wrappers.reward_scale``'s docstring),
  study ``caq-residual-scaled-ENV_ID``, run
  as two processes of 50 trials each on training seeds 1000 and 1001:

    python -m sb3_cq.zoo train --algo caq --env ENV_ID [-conf residual|residual_repeat] -optimize \\
        --n-trials 100 --n-jobs 1 --sampler tpe --pruner none --n-evaluations 1 --eval-episodes 5|30 \\
        --seed 1000 --no-optim-plots --storage sqlite:///benchmarks/results/tuning/caq_gym_tasks.db \\
        --study-name caq-[residual-|residual-repeat-]ENV_ID

The residual form was added after the paper's form, every candidate of which ended below the reflex on
held-out seeds (the measured reason, in ``sb3_cq.wrappers.residual``'s docstring: a map copies a continuous
reflex only piecewise-constantly). The residual form with a decision interval was added after the
residual form's best Pendulum candidate did not beat the reflex significantly (p 0.72, then 0.52 in the
gym-tasks suite; the measured reason in ``sb3_cq.wrappers.action_repeat``'s docstring).
On Pendulum-v1 the studies with 5 evaluation episodes per trial could not tell candidates apart: the
zoo's evaluation env starts its 5 episodes from the same states in every trial, near enough upright
that 58 of the residual form's 100 trials and 28 of the decision-interval form's 80 scored within 1 of
the best (about -50, while the reflex scores about -230 from random starts); on held-out seeds the
decision-interval form's three best ended below the reflex and the residual form's were within its noise
(``benchmarks/results/tuning/gym_tasks-pendulum-eval5.md``). Those
studies are kept as ``caq-residual-Pendulum-v1-eval5`` and ``caq-residual-repeat-Pendulum-v1-eval5``;
both forms' Pendulum studies were run again with ``--eval-episodes 30``.
With ``--screen K`` the study's K best trials are first re-measured on ``--screen-seeds`` training seeds
(1002.., disjoint from the studies' and the held-out seeds) and the ``--top`` best by their mean go on:
a trial of the zoo's optimizer is one training seed, so a study's best trials are the luckiest as much as
the best (Pendulum-v1's decision-interval choice, #11, scored p 0.042 on the held-out seeds and p 0.81 on
the gym-tasks suite's). For each task and form with a study, the shipped entry and the
``--top`` best trials are re-measured on held-out seeds (2000..): learn the YAML's ``n_timesteps`` (or
``--n-timesteps N``, for a study run with the zoo's ``-n N``: LunarLanderContinuous-v3's, whose YAML
budget of 500,000 steps costs about 400 s a run here), then ``--eval-episodes`` (10) evaluation episodes
through the stock predict loop, beside the shipped reflex alone on the same evaluation seeds. Rule, fixed
before this ran: the candidate with the highest mean evaluation return (over the forms) is written to
``sb3_cq/zoo/hyperparams/caq_tuned.yml`` (its Gymnasium part, with its form's whole entry: the residual
form keeps its ``env_wrapper``), its comment saying whether it is above
the reflex's return on the held-out seeds (with Welch's p) or only the best found; every figure goes to
``benchmarks/results/tuning/gym_tasks.md`` (or ``--report``) with Welch's p against the reflex. (Earlier
runs wrote a choice only if it was above the reflex's, which left CartPole-v1 without a ``-conf tuned``
entry, ``gym_tasks-cartpole.md``; a user asking for ``tuned`` now gets the best settings found, and is
told how good they are.) Whether the choice beats the reflex on yet other seeds is the
``gym-tasks`` suite's question.
With ``--no-write`` nothing is written but the report: Pendulum-v1's choice (#89, the study's best trial)
was confirmed that way on seeds 3000-3009, a protocol fixed before it ran (``--top 1 --forms
residual_scaled --first-seed 3000``; the claim holds if #89's mean is above the reflex's with Welch's
p < 0.05), ``benchmarks/results/tuning/gym_tasks-pendulum-confirm.md``: it did not (p 0.24), while CAQ
was above the reflex on all 10 seeds. With 10 evaluation episodes a seed's mean return carries the
spread of the starting states: the reflex's return has a standard deviation of 188.3 per episode on
Pendulum-v1 (``benchmarks/results/gym_reflexes.md``), so ±60 per seed, more than every gain measured
(24.5 to 39.9). ``--eval-episodes 100`` makes it ±19 per seed (about ±8 for the difference of 10 seeds'
means), and the two shipped entries that the issue's claim is about were confirmed that way on fresh
seeds 4000-4009, a protocol fixed before it ran (the claim holds for a task if the entry's mean is above
the reflex's with Welch's p < 0.05):

    python -m benchmarks.scripts.tune_gym --top 1 --seeds 10 --first-seed 4000 --forms residual_scaled \
        --tasks Pendulum-v1 --only '#89' --no-write --eval-episodes 100 \
        --report benchmarks/results/tuning/gym_tasks-pendulum-confirm100.md
    python -m benchmarks.scripts.tune_gym --top 1 --seeds 10 --first-seed 4000 --forms residual \
        --tasks MountainCarContinuous-v0 --only '#28' --no-write --eval-episodes 100 \
        --report benchmarks/results/tuning/gym_tasks-mountaincar-confirm100.md

Both held (Pendulum-v1: -201.88 vs -235.37, p 0.0002; MountainCarContinuous-v0: 92.73 vs 89.35, p 3.6e-7;
above the reflex on all 10 seeds each); ``benchmarks.report.readme`` puts the two verdicts in the README.
A form is measured on a task only where its file has an entry (the residual form needs a Box action:
not CartPole-v1). A run limited with ``--tasks`` rewrites only those tasks' entries of the YAML (the
others are kept as they are) and writes its own report (``--report``).
"""

from __future__ import annotations

import argparse
import functools
import multiprocessing as mp
import time
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from benchmarks.paths import ROOT
from benchmarks.runner.evaluation import ENV_EPISODE
from benchmarks.scripts.tune_caq import GYM_PART, TUNED_YAML, read_part, write_part
from sb3_cq.zoo import config_file, config_for, entry

DB = ROOT / "benchmarks" / "results" / "tuning" / "caq_gym_tasks.db"
REPORT = ROOT / "benchmarks" / "results" / "tuning" / "gym_tasks.md"
TASKS = ("MountainCarContinuous-v0", "Pendulum-v1", "CartPole-v1", "LunarLanderContinuous-v3")
#: Evaluation episodes per seed (``--eval-episodes``' default) and the most a seed may have: a seed's
#: evaluation episodes are seeded ``seed * 100 + 500_000 + k``, so more than 100 would reuse the next seed's.
EVAL_EPISODES, MAX_EVAL_EPISODES = 10, 100
#: form -> (the zoo configuration it starts from, the study name's prefix)
FORMS: dict[str, tuple[str | None, str]] = {
    "paper": (None, "caq-"),
    "residual": ("residual", "caq-residual-"),
    "residual_repeat": ("residual_repeat", "caq-residual-repeat-"),
    "residual_scaled": ("residual_scaled", "caq-residual-scaled-"),
}


def _finished_trials(env_id: str, form: str) -> list[Any]:
    """The finished trials of the form's study on ``env_id``, best first (none without a study)."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    try:
        study = optuna.load_study(study_name=f"{FORMS[form][1]}{env_id}", storage=f"sqlite:///{DB}")
    except KeyError:
        return []
    return sorted((t for t in study.trials if t.value is not None), key=lambda t: -t.value)


def candidates(env_id: str, form: str, top: int | None) -> dict[str, dict[str, Any]]:
    """The form's shipped entry ("defaults") and its study's ``top`` best trials (None: all of them;
    constructor kwargs)."""
    from sb3_cq.zoo import convert_caq_params

    out: dict[str, dict[str, Any]] = {"defaults": {}}
    for trial in _finished_trials(env_id, form)[:top]:
        params = convert_caq_params(dict(trial.params))
        params.pop("average_reward_lr", None)
        out[f"#{trial.number}"] = {k: round(float(v), 6) for k, v in params.items()}
    return out


def trial_values(env_id: str, form: str) -> dict[str, float]:
    """The study's value of each finished trial, by candidate name ("#N"; empty without a study)."""
    return {f"#{t.number}": float(t.value) for t in _finished_trials(env_id, form)}


def episode_return(env: Any, act: Any, seed: int) -> float:
    """The env's own return of one episode (``env`` built on :func:`recorded`, under any wrapper that
    changes the learner's reward, as ``sb3_cq.AffineReward`` does)."""
    obs, _ = env.reset(seed=seed)
    done, info = False, {}
    while not done:
        obs, _, terminated, truncated, info = env.step(act(obs))
        done = terminated or truncated
    return float(info[ENV_EPISODE]["r"])


def recorded(env_id: str) -> Any:
    """``gymnasium.make(env_id)`` recording its own episode returns (``info[ENV_EPISODE]``)."""
    import gymnasium as gym

    return gym.wrappers.RecordEpisodeStatistics(gym.make(env_id), stats_key=ENV_EPISODE)


def eval_seeds(seed: int, eval_episodes: int) -> list[int]:
    """The evaluation episodes' seeds of a training seed (``MAX_EVAL_EPISODES`` apart: disjoint)."""
    return [seed * MAX_EVAL_EPISODES + 500_000 + k for k in range(eval_episodes)]


@functools.cache
def reflex_returns(env_id: str, seed: int, eval_episodes: int) -> tuple[float, ...]:
    """The shipped reflex's returns on a seed's evaluation episodes, computed once per worker process:
    the reflex does not learn, so every candidate measured on ``seed`` meets the same returns."""
    from sb3_cq import reflex_for

    plain, reflex = recorded(env_id), reflex_for(env_id)
    return tuple(episode_return(plain, reflex, s) for s in eval_seeds(seed, eval_episodes))


def run_one(job: tuple[str, str, str, dict[str, Any], int, int]) -> dict[str, Any]:
    """One candidate on one seed: learn, then ``eval_episodes`` evaluation episodes of CAQ and of the reflex
    alone from the same starting states; their mean returns (the env's own, ``recorded``)."""
    env_id, form, name, params, seed, eval_episodes = job
    import warnings

    import gymnasium as gym

    from sb3_cq import ContinuousActionQ
    from sb3_cq.zoo import hyperparameters, wrap_env

    conf = FORMS[form][0]
    params = dict(params)
    budget = int(params.pop("n_timesteps", entry("caq", env_id, conf)["n_timesteps"]))
    kwargs = {**hyperparameters("caq", env_id, conf), **params}
    model = ContinuousActionQ(env=wrap_env(gym.make(env_id), "caq", env_id, conf), seed=seed, **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model.learn(budget)
    caq, reflex = evaluate(model, env_id, conf, seed, eval_episodes)
    return {"env": env_id, "form": form, "name": name, "seed": seed, "caq": caq, "reflex": reflex}


def evaluate(model: Any, env_id: str, conf: str | None, seed: int, eval_episodes: int) -> tuple[float, float]:
    """The mean returns (the env's own, ``recorded``) of ``model`` through the stock predict loop and of the
    shipped reflex alone, on the same ``eval_episodes`` starting states of ``seed``."""
    from sb3_cq.zoo import wrap_env

    env = wrap_env(recorded(env_id), "caq", env_id, conf)  # the agent's env: the wrapper is part of it
    seeds = eval_seeds(seed, eval_episodes)
    caq = [episode_return(env, lambda o: model.predict(o, deterministic=True)[0], s) for s in seeds]
    return float(np.mean(caq)), float(np.mean(reflex_returns(env_id, seed, eval_episodes)))


def screen(
    pool: Any,
    settings: dict[tuple[str, str], dict[str, dict[str, Any]]],
    seeds: range,
    top: int,
    eval_episodes: int = EVAL_EPISODES,
) -> tuple[dict[tuple[str, str], dict[str, dict[str, Any]]], list[str]]:
    """Each study's trials re-measured on the training seeds ``seeds`` (one trial of the zoo's optimizer is
    one training seed: its best trials are the luckiest as much as the best); the ``top`` best by their
    mean return stay, with the defaults. Returns the kept settings and the screening's report lines."""
    jobs = [
        (e, f, n, kw, s, eval_episodes)
        for (e, f), cands in settings.items() for n, kw in cands.items() if n != "defaults"
        for s in seeds
    ]  # fmt: skip
    results = pool.map(run_one, jobs, chunksize=1)
    lines = [
        f"## Screening on training seeds {seeds.start}..{seeds.stop - 1}",
        "",
        f"Each study's best trials re-measured on {len(seeds)} training seeds (the same budget and "
        f"evaluation as below); the {top} with the highest mean go on to the held-out seeds.",
        "",
        "| task | form | candidate | study value | CAQ return (mean ± std over seeds) | kept |",
        "|---|---|---|---|---|---|",
    ]
    kept = {}
    for (env_id, form), cands in settings.items():
        values = trial_values(env_id, form)
        runs = {
            name: [r["caq"] for r in results if (r["env"], r["form"], r["name"]) == (env_id, form, name)]
            for name in cands
            if name != "defaults"
        }
        ranked = sorted(runs, key=lambda n: -np.mean(runs[n]))
        kept[(env_id, form)] = {n: kw for n, kw in cands.items() if n == "defaults" or n in ranked[:top]}
        for name in ranked:
            spread = np.std(runs[name], ddof=1) if len(runs[name]) > 1 else 0.0
            lines.append(
                f"| {env_id} | {form} | {name} | {values[name]:.2f} "
                f"| {np.mean(runs[name]):.2f} ± {spread:.2f} | {'yes' if name in ranked[:top] else ''} |"
            )
    return kept, [*lines, ""]


def _arguments(argv: list[str] | None) -> tuple[argparse.ArgumentParser, argparse.Namespace]:
    """The parser and the command line, checked (argparse's errors name the bad option)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--top", type=int, default=3)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=2000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--forms", default=",".join(FORMS), help="the forms to measure (comma-separated)")
    parser.add_argument("--tasks", default=",".join(TASKS), help="the env ids to measure (comma-separated)")
    parser.add_argument("--report", type=Path, default=REPORT, help=f"the report to write (default {REPORT})")
    parser.add_argument(
        "--screen",
        type=int,
        default=0,
        help="re-measure the study's SCREEN best trials on training seeds "
        "first and keep the --top best of them by their mean (0: no screening, the study's --top best)",
    )
    parser.add_argument("--screen-seeds", type=int, default=5, help="training seeds of the screening")
    parser.add_argument("--screen-first-seed", type=int, default=1002, help="the first of them")
    parser.add_argument(
        "--n-timesteps",
        type=int,
        default=None,
        help="every candidate's budget (the defaults' too), "
        "written into the chosen entry; the study must have run with the zoo's -n N (default: the YAML's)",
    )
    parser.add_argument(
        "--no-write",
        action="store_true",
        help="measure and report only: caq_tuned.yml is left as it is "
        "(a confirmation of a choice on yet other seeds)",
    )
    parser.add_argument(
        "--only",
        default="",
        help="measure only these candidates (comma-separated: defaults, #N), "
        "not the study's best (a confirmation of a choice)",
    )
    parser.add_argument(
        "--eval-episodes",
        type=int,
        default=EVAL_EPISODES,
        help="evaluation episodes per seed, CAQ's and "
        f"the reflex's from the same starting states (default {EVAL_EPISODES}, at most {MAX_EVAL_EPISODES})",
    )
    args = parser.parse_args(argv)
    if not 1 <= args.eval_episodes <= MAX_EVAL_EPISODES:
        parser.error(
            f"--eval-episodes must be in 1..{MAX_EVAL_EPISODES} (a seed's evaluation episodes are seeded "
            f"seed * 100 + 500000 + k: more would be the next seed's), got {args.eval_episodes}"
        )
    if args.only and args.screen:
        parser.error("--only names the candidates: it does not go with --screen")
    if args.top < 1 or args.seeds < 2 or args.screen < 0 or args.screen_seeds < 1:
        parser.error("--top must be >= 1, --seeds >= 2, --screen >= 0 and --screen-seeds >= 1")
    if args.n_timesteps is not None and args.n_timesteps < 1:
        parser.error(f"--n-timesteps must be >= 1, got {args.n_timesteps}")
    if args.screen and args.screen < args.top:
        parser.error(f"--screen ({args.screen}) must be 0 or at least --top ({args.top})")
    held_out = range(args.first_seed, args.first_seed + args.seeds)
    screen_seeds = range(args.screen_first_seed, args.screen_first_seed + args.screen_seeds)
    if args.screen and set(held_out) & set(screen_seeds):
        parser.error(f"the screening seeds {list(screen_seeds)} overlap the held-out seeds {list(held_out)}")
    forms, tasks = args.forms.split(","), args.tasks.split(",")
    if unknown := set(forms) - set(FORMS):
        parser.error(f"unknown forms {sorted(unknown)}: expected some of {sorted(FORMS)}")
    if unknown := set(tasks) - set(TASKS):
        parser.error(f"unknown tasks {sorted(unknown)}: expected some of {list(TASKS)}")
    args.held_out, args.screen_range, args.form_list, args.task_list = held_out, screen_seeds, forms, tasks
    return parser, args


def _settings(
    parser: argparse.ArgumentParser, args: argparse.Namespace
) -> dict[tuple[str, str], dict[str, dict[str, Any]]]:
    """The candidates of every (task, form) measured: the defaults and the study's best (or --only's),
    each with --n-timesteps' budget when given (an unknown --only name is the parser's error)."""
    forms, tasks = args.form_list, args.task_list
    settings = {
        (e, form): candidates(e, form, None if args.only else args.screen or args.top)
        for e in tasks
        for form in forms
        if config_for("caq", e, FORMS[form][0]) is not None
    }
    if args.only:
        only = args.only.split(",")
        for key, cands in settings.items():
            if unknown := set(only) - set(cands):
                parser.error(f"--only: no candidates {sorted(unknown)} for {key}: known: defaults and #N")
        settings = {key: {n: kw for n, kw in cands.items() if n in only} for key, cands in settings.items()}
    if args.n_timesteps is not None:
        budget = {"n_timesteps": args.n_timesteps}
        settings = {key: {n: {**kw, **budget} for n, kw in c.items()} for key, c in settings.items()}
    return settings


def main(argv: list[str] | None = None) -> int:
    parser, args = _arguments(argv)
    held_out, screen_seeds, forms, tasks = args.held_out, args.screen_range, args.form_list, args.task_list
    settings = _settings(parser, args)
    t0 = time.perf_counter()
    screened: list[str] = []
    with mp.get_context("spawn").Pool(args.workers) as pool:
        if args.screen:
            settings, screened = screen(pool, settings, screen_seeds, args.top, args.eval_episodes)
        seeds = held_out
        jobs = [
            (e, f, n, kw, s, args.eval_episodes)
            for (e, f), c in settings.items() for n, kw in c.items() for s in seeds
        ]  # fmt: skip
        results = pool.map(run_one, jobs, chunksize=1)
    lines = [
        "# CAQ on Gymnasium tasks: tuned settings chosen on held-out seeds",
        "",
        f"Written by `python -m benchmarks.scripts.tune_gym --top {args.top} --seeds {args.seeds} "
        f"--first-seed {args.first_seed} --forms {args.forms} --tasks {args.tasks}"
        + (
            f" --screen {args.screen} --screen-seeds {args.screen_seeds} --screen-first-seed "
            f"{args.screen_first_seed}"
            if args.screen
            else ""
        )
        + (f" --n-timesteps {args.n_timesteps}" if args.n_timesteps is not None else "")
        + (" --no-write" if args.no_write else "")
        + (f" --only {args.only}" if args.only else "")
        + (f" --eval-episodes {args.eval_episodes}" if args.eval_episodes != EVAL_EPISODES else "")
        + f"` ({time.perf_counter() - t0:.0f} s). "
        f"Seeds {seeds.start}..{seeds.stop - 1}; per "
        f"seed the YAML's budget of learning, then {args.eval_episodes} evaluation episodes (stock predict "
        "loop) beside the reflex alone on the same seeds; mean over seeds; p: Welch's t-test of the per-seed "
        "means against the reflex's. Form: `paper` (caq.yml, units copy the reflex's action) or `residual` "
        "(caq_residual.yml, CAQ learns corrections of the reflex on `ResidualReflexWrapper`) or "
        "`residual_repeat` (caq_residual_repeat.yml: the residual form with each correction held for 4 "
        "environment steps by `ActionRepeat`; its budget counts decisions) or `residual_scaled` "
        "(caq_residual_scaled.yml: the same with the learner's reward in the paper's units, `AffineReward`).",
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
        *screened,
        "## Held-out seeds",
        "",
        "Seeds above: on how many seeds CAQ's return is above the reflex's on the same evaluation episodes "
        "(information; the choice and p use the means).",
        "",
        "| task | form | candidate | settings | CAQ return | reflex return | p | seeds above |",
        "|---|---|---|---|---|---|---|---|",
    ]
    yaml_lines = [
        "# CAQ's tuned settings on Gymnasium tasks, written by `python -m benchmarks.scripts.tune_gym`",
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
                means[(form, name)] = (caq.mean(), reflex.mean(), p)
                source = config_file("caq", FORMS[form][0]).name
                lines.append(
                    f"| {env_id} | {form} | {name} | {source if name == 'defaults' else ''} {kw} "
                    f"| {caq.mean():.2f} ± {caq.std(ddof=1):.2f} "
                    f"| {reflex.mean():.2f} ± {reflex.std(ddof=1):.2f} | {p:.2g} "
                    f"| {int((caq > reflex).sum())} of {caq.size} |"
                )
        form, best = max(means, key=lambda key: means[key][0])
        caq_mean, reflex_mean, p = means[(form, best)]
        versus = f"{caq_mean:.2f} vs {reflex_mean:.2f}, Welch p {p:.2g}"
        if caq_mean > reflex_mean and p < 0.05:
            verdict = f"beats the reflex on the held-out seeds ({versus})"
        elif caq_mean > reflex_mean:
            verdict = f"level with the reflex on the held-out seeds, the mean above it ({versus})"
        else:
            verdict = f"the best found, below the reflex on the held-out seeds ({versus})"
        lines += [f"| {env_id} | **chosen: {form} {best}** ({verdict}) | | | | | | |"]
        chosen = {**entry("caq", env_id, FORMS[form][0]), **settings[(env_id, form)][best]}
        report = args.report.resolve()
        where = report.relative_to(ROOT) if report.is_relative_to(ROOT) else report
        comment = f"# {form} form, candidate {best}: {verdict} ({where})"
        yaml_lines += ["", comment, *_yaml_entry(env_id, chosen)]
    if not args.no_write:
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
