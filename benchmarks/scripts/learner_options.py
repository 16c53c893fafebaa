"""The learner options beyond the paper, ablated on the wall-following robot (issue 20).

    python -m benchmarks.scripts.learner_options screen  [--workers 2]
    python -m benchmarks.scripts.learner_options confirm --choice NAME [--workers 2]
    python -m benchmarks.scripts.learner_options diagnose [--workers 2]
    python -m benchmarks.scripts.learner_options {screen,confirm,diagnose} --round 3 [--choice NAME]
    python -m benchmarks.scripts.learner_options {confirm,gym} --round 3 --choice NAME --env ID

Each option is one ContinuousActionQ argument on top of the shipped ``-conf tuned`` entry of
WallFollowing-v1 (``sb3_cq.zoo.hyperparameters``), run for 10,000 learning steps in the room (the paper's
budget) through ``benchmarks.scripts.regime.run_one``: failures and collisions over all of learning, and
10 evaluation episodes of the stock deployment loop ``model.predict(obs, deterministic=True)`` on seeds
never used in training (``seed * 100 + 500000 + k``), with the reflex alone on the same episodes; learn()'s
CPU steps/s of each run is its cost.

The protocol, fixed before anything was measured (this docstring's commit precedes the reports):

- ``screen``: every setting of ``SETTINGS`` on the training seeds 1000-1004 (the tuning seeds; the suites
  use 0-14 and the confirmations 2000+). The choice is the setting with the highest mean evaluation reward
  among those whose mean failures while learning are at most the tuned entry's on the same seeds and that
  collide nowhere (learning and evaluation); ties go to the setting nearer the paper (larger κ). Written to
  ``benchmarks/results/learner/screen.md``.
- ``confirm --choice NAME``: the choice and the tuned entry on the held-out seeds 2000-2009; the choice
  replaces the shipped setting only if its evaluation reward is higher at Welch's p < 0.05, its failures
  while learning are not higher and it collides nowhere. Written to ``benchmarks/results/learner/confirm.md``.

``diagnose`` (a measurement, no choice): for the tuned entry and κ = 0 on the training seeds, where the
deployed robot's steering comes from: the share of evaluation steps whose action is straight (|a| <= 5°, the
only ones that earn the lane reward), the share whose discrete action l is the one the reflex would take
in the same situation, the reflex's own straight share in those situations, and the share of units whose
greedy action is still the reflex's choice at the unit's centre. Written to
``benchmarks/results/learner/diagnose.md``.

Round 2 (``--round 2``), fixed before it ran, after round 1's confirmation failed and ``diagnose`` pointed at
resolution: ``SETTINGS_2``, ``reflex_refinement`` τ in {0.25, 0.5, 0.75} on top of the tuned entry, with the
same seeds, the same rule of choice and the same confirmation rule; written to ``screen-2.md`` and
``confirm-2.md``.

Round 3 (``--round 3``), fixed before it ran (this paragraph's commit precedes its reports), after round 2's
τ made units where the reflex's choice changes but failed more while learning: ``SETTINGS_3``,
``neighbor_smoothing`` ς in {0.25, 0.5, 1} on top of the tuned entry (Q read as a normalised Gaussian blend
over the nearest unit and its ITPM neighbours, σ = ς times the unit's distance to its nearest neighbour: at
the unit's centre a neighbour at that distance weighs exp(−1 / (2ς²)) of the unit, 0.0003, 0.14 and 0.61 for
the three values; halfway between them both weigh the same whatever ς). The same seeds (screen 1000-1004,
confirm 2000-2009), budgets (10,000 steps, 10 evaluation episodes a seed), the same rule of choice (ties to
the smaller ς, the one nearer the paper) and the same confirmation rule; written to ``screen-3.md`` and
``confirm-3.md``. ``diagnose --round 3 --choice NAME`` measures the same shares as ``diagnose`` for the
tuned entry and the choice on the training seeds (``diagnose-3.md``). If and only if the confirmation
passes, the choice and the tuned entry are also run, as a check and not a choice, on
WallFollowingFurnished-v1 (its own tuned entry, the same held-out seeds, ``confirm --round 3 --env
WallFollowingFurnished-v1``) and on Pendulum-v1 (``gym --round 3 --choice NAME --env Pendulum-v1``: the
shipped tuned entry, its wrappers and its 50,000 decisions, with and without the choice, on the held-out
seeds 2000-2009, 100 evaluation episodes a seed through ``tune_gym``'s helpers, beside the reflex on the
same starting states; Welch's p against the tuned entry and against the reflex).

``SETTINGS``: κ (``blend_scale``) constant at 1 (the tuned entry today, the paper's blend), 0.5, 0.25 and 0,
and decayed linearly from 1 to 0 over learning (SB3's ``LinearSchedule``).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from benchmarks.paths import ROOT
from benchmarks.scripts.regime import run_one

ENV_ID = "WallFollowing-v1"
STEPS = 10_000
SCREEN_SEEDS = range(1000, 1005)
CONFIRM_SEEDS = range(2000, 2010)
OUT = ROOT / "benchmarks" / "results" / "learner"
BASELINE = "tuned (κ=1)"


def _linear_decay() -> Any:
    from stable_baselines3.common.utils import LinearSchedule

    return LinearSchedule(1.0, 0.0, 1.0)  # κ from 1 at the start to 0 at the end of learning


#: name -> the ContinuousActionQ arguments changed from the tuned entry
SETTINGS: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "κ=0.5": {"blend_scale": 0.5},
    "κ=0.25": {"blend_scale": 0.25},
    "κ=0": {"blend_scale": 0.0},
    "κ 1→0": {"blend_scale": "linear"},
}


#: round 2: name -> the ContinuousActionQ arguments changed from the tuned entry
SETTINGS_2: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "τ=0.25": {"reflex_refinement": 0.25},
    "τ=0.5": {"reflex_refinement": 0.5},
    "τ=0.75": {"reflex_refinement": 0.75},
}

#: round 3: name -> the ContinuousActionQ arguments changed from the tuned entry (ς in increasing order: a tie
#: keeps the one nearer the paper)
SETTINGS_3: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "ς=0.25": {"neighbor_smoothing": 0.25},
    "ς=0.5": {"neighbor_smoothing": 0.5},
    "ς=1": {"neighbor_smoothing": 1.0},
}
ROUNDS = {1: SETTINGS, 2: SETTINGS_2, 3: SETTINGS_3}


def _kwargs(name: str, env_id: str = ENV_ID) -> dict[str, Any]:
    from sb3_cq.zoo import hyperparameters

    kwargs = hyperparameters("caq", env_id, conf="tuned")
    kwargs.pop("policy", None)
    for key, value in {**SETTINGS, **SETTINGS_2, **SETTINGS_3}[name].items():
        kwargs[key] = _linear_decay() if value == "linear" else value
    return kwargs


def _job(job: tuple[str, int] | tuple[str, int, str]) -> dict[str, Any]:
    name, seed, *env = job
    env_id = env[0] if env else ENV_ID
    return run_one((name, _kwargs(name, env_id), env_id, seed, STEPS))


def _diagnosis(job: tuple[str, int]) -> dict[str, Any]:
    # one run learnt as run_one learns it, then its evaluation episodes stepped with the reflex consulted
    name, seed = job[:2]
    import gymnasium as gym
    import wallfollow  # noqa: F401

    from benchmarks.scripts.regime import EVAL_SEED_OFFSET, EVAL_SEEDS
    from sb3_cq import ContinuousActionQ

    model = ContinuousActionQ("ITPMPolicy", gym.make(ENV_ID), seed=seed, **_kwargs(name)).learn(STEPS)
    learner = model.policy.learner
    env = gym.make(ENV_ID)
    reflex = env.unwrapped.reflex
    actions = np.asarray(learner.actions)
    steps = straight = agree = reflex_straight = 0
    for k in range(EVAL_SEEDS):
        obs, _ = env.reset(seed=seed * 100 + EVAL_SEED_OFFSET + k)
        done = False
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            _, best, inside = learner.greedy_actions(obs[None].astype(np.float64))
            chosen = int(best[0]) if inside[0] else int(np.argmin(np.abs(actions - float(action[0]))))
            by_reflex = int(np.argmin(np.abs(actions - float(np.asarray(reflex(obs)).reshape(-1)[0]))))
            steps += 1
            straight += abs(float(action[0])) <= 5.0 / 30.0
            agree += chosen == by_reflex
            reflex_straight += abs(float(actions[by_reflex])) <= 5.0 / 30.0
            obs, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
    centres = learner.itpm.positions.astype(np.float32)
    greedy = learner.itpm.q_values.argmax(axis=1)
    at_centre = [
        int(np.argmin(np.abs(actions - float(np.asarray(reflex(c)).reshape(-1)[0])))) for c in centres
    ]
    return {
        "setting": name,
        "seed": seed,
        "straight": straight / steps,
        "agree": agree / steps,
        "reflex_straight": reflex_straight / steps,
        "units_reflex": float(np.mean(greedy == np.array(at_centre))),
        "units": len(centres),
    }


#: Evaluation episodes a seed of the ``gym`` phase: Pendulum-v1's reflex return has a standard deviation of
#: 188 per episode over the starting states, so 100 make a seed's mean about ±19 (``tune_gym``'s docstring).
GYM_EVAL_EPISODES = 100


def _gym_job(job: tuple[str, int, str]) -> dict[str, Any]:
    # the shipped tuned entry of a Gymnasium task (its wrappers, its budget) with the setting's arguments, its
    # evaluation episodes beside the reflex's from the same starting states (tune_gym's helpers)
    name, seed, env_id = job
    import warnings

    import gymnasium as gym

    from benchmarks.scripts.tune_gym import episode_return, eval_seeds, recorded, reflex_returns
    from sb3_cq import ContinuousActionQ
    from sb3_cq.zoo import entry, wrap_env

    budget = int(entry("caq", env_id, "tuned")["n_timesteps"])
    env = wrap_env(gym.make(env_id), "caq", env_id, "tuned")
    model = ContinuousActionQ("ITPMPolicy", env, seed=seed, **_kwargs(name, env_id))
    cpu = time.process_time()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model.learn(budget)
    cpu = time.process_time() - cpu
    evaluation = wrap_env(recorded(env_id), "caq", env_id, "tuned")
    act = lambda o: model.predict(o, deterministic=True)[0]  # noqa: E731
    returns = [episode_return(evaluation, act, s) for s in eval_seeds(seed, GYM_EVAL_EPISODES)]
    return {
        "setting": name,
        "seed": seed,
        "return": float(np.mean(returns)),
        "reflex": float(np.mean(reflex_returns(env_id, seed, GYM_EVAL_EPISODES))),
        "speed": budget / cpu,
    }


def gym_table(results: list[dict[str, Any]], names: list[str]) -> list[str]:
    """One row per setting: the mean evaluation return ± std over seeds, Welch's p against the tuned entry
    and against the reflex on the same episodes, and learn()'s CPU decisions/s."""
    lines = [
        "",
        "| setting | eval return | p vs tuned | p vs reflex | learn() CPU decisions/s |",
        "|---|---|---|---|---|",
    ]
    base = _column([r for r in results if r["setting"] == BASELINE], "return")
    for name in names:
        rows = [r for r in results if r["setting"] == name]
        v, reflex = _column(rows, "return"), _column(rows, "reflex")
        p_base = "" if name == BASELINE else f"{stats.ttest_ind(v, base, equal_var=False).pvalue:.3g}"
        p_reflex = stats.ttest_ind(v, reflex, equal_var=False).pvalue
        lines.append(
            f"| {name} | {v.mean():.2f} ± {v.std(ddof=1):.2f} | {p_base} | {p_reflex:.3g}"
            f" | {np.mean([r['speed'] for r in rows]):,.0f} |"
        )
    reflex = _column(results, "reflex")
    lines.insert(0, f"The reflex alone on the same episodes: return {reflex.mean():.2f}.")
    return lines


def measure(
    names: list[str], seeds: range, workers: int, job: Any = _job, env_id: str = ENV_ID
) -> list[dict[str, Any]]:
    jobs = [(name, seed) if env_id == ENV_ID else (name, seed, env_id) for name in names for seed in seeds]
    if workers <= 1:
        return [job(one) for one in jobs]
    with mp.get_context("spawn").Pool(workers) as pool:
        return pool.map(job, jobs)


def diagnosis_table(results: list[dict[str, Any]], names: list[str]) -> list[str]:
    lines = [
        "",
        "| setting | straight steps (a within ±5°) | steps where l is the reflex's action"
        " | the reflex's straight share in the same situations"
        " | units whose greedy action is the reflex's at their centre | units |",
        "|---|---|---|---|---|---|",
    ]
    for name in names:
        rows = [r for r in results if r["setting"] == name]
        mean = {key: np.mean([r[key] for r in rows]) for key in rows[0] if key not in ("setting", "seed")}
        lines.append(
            f"| {name} | {100 * mean['straight']:.1f}% | {100 * mean['agree']:.1f}% "
            f"| {100 * mean['reflex_straight']:.1f}% | {100 * mean['units_reflex']:.1f}%"
            f" | {mean['units']:.0f} |"
        )
    return lines


def _column(rows: list[dict[str, Any]], key: str) -> np.ndarray:
    part, _, field = key.partition(".")
    return np.array([r[part][field] if field else r[part] for r in rows], dtype=float)


def table(results: list[dict[str, Any]], names: list[str]) -> list[str]:
    """One row per setting: per-seed means ± std, Welch's p against the baseline, and the cost."""
    lines = [
        "| setting | eval reward | p reward | eval failures | eval steer [deg] | failures while learning "
        "| p failures | collisions (learn + eval) | units | learn() CPU steps/s |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    base = [r for r in results if r["setting"] == BASELINE]

    def p(key: str, rows: list[dict[str, Any]]) -> str:
        if rows[0]["setting"] == BASELINE or len(rows) < 2:
            return ""
        return f"{stats.ttest_ind(_column(rows, key), _column(base, key), equal_var=False).pvalue:.3g}"

    reflex = _column(base, "reflex.reward")
    lines.insert(0, "")
    for name in names:
        rows = [r for r in results if r["setting"] == name]
        if not rows:
            continue

        def cell(key: str, rows: list[dict[str, Any]] = rows) -> str:
            v = _column(rows, key)
            return f"{v.mean():.2f} ± {v.std(ddof=1) if len(v) > 1 else 0.0:.2f}"

        collisions = sum(r["learn_collisions"] + r["eval"]["collisions"] for r in rows)
        speed = np.mean([STEPS / r["learn_cpu_seconds"] for r in rows])
        lines.append(
            f"| {name} | {cell('eval.reward')} | {p('eval.reward', rows)} | {cell('eval.failures')} "
            f"| {cell('eval.steer')} | {cell('learn_failures_total')} | {p('learn_failures_total', rows)} "
            f"| {collisions:.0f} | {np.mean([r['units'] for r in rows]):.0f} | {speed:,.0f} |"
        )
    lines.insert(
        0,
        f"The reflex alone on the same evaluation episodes: reward {reflex.mean():.2f} ± "
        f"{reflex.std(ddof=1):.2f}, failures {_column(base, 'reflex.failures').mean():.2f}, steering "
        f"{_column(base, 'reflex.steer').mean():.0f} deg per episode.",
    )
    return lines


def choose(results: list[dict[str, Any]], names: list[str]) -> str:
    """The protocol's rule of choice (the module docstring)."""
    base = [r for r in results if r["setting"] == BASELINE]
    limit = _column(base, "learn_failures_total").mean()
    best, best_reward = BASELINE, -np.inf
    for name in names:  # in SETTINGS order: the paper's κ first, so a tie keeps the larger κ
        rows = [r for r in results if r["setting"] == name]
        collisions = sum(r["learn_collisions"] + r["eval"]["collisions"] for r in rows)
        reward = _column(rows, "eval.reward").mean()
        if collisions == 0 and _column(rows, "learn_failures_total").mean() <= limit and reward > best_reward:
            best, best_reward = name, reward
    return best


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("phase", choices=("screen", "confirm", "diagnose", "gym"))
    parser.add_argument("--choice", help="confirm: the setting chosen by screen")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--round", type=int, choices=sorted(ROUNDS), default=1, help="the settings' round")
    parser.add_argument("--env", default=ENV_ID, help="confirm: the room; gym: the task (its tuned entry)")
    command = sys.argv[1:] if argv is None else argv
    args = parser.parse_args(command)
    t0 = time.perf_counter()
    if args.phase == "diagnose":
        names, seeds = [BASELINE, "κ=0"], SCREEN_SEEDS
        if args.round == 3:
            if args.choice not in ROUNDS[3]:
                parser.error(f"--choice must be one of {list(ROUNDS[3])}")
            names = [BASELINE, args.choice]
    elif args.phase == "screen":
        names, seeds = list(ROUNDS[args.round]), SCREEN_SEEDS
    else:
        if args.choice not in ROUNDS[args.round]:
            parser.error(f"--choice must be one of {list(ROUNDS[args.round])}")
        names, seeds = [BASELINE, args.choice], CONFIRM_SEEDS
    job = {"diagnose": _diagnosis, "gym": _gym_job}.get(args.phase, _job)
    if args.env != ENV_ID and args.phase not in ("confirm", "gym"):
        parser.error("--env is for confirm and gym only")
    results = measure(names, seeds, args.workers, job, args.env)
    budget, episodes = f"{STEPS:,} learning steps", 10
    if args.phase == "gym":
        from sb3_cq.zoo import entry

        budget = f"{int(entry('caq', args.env, 'tuned')['n_timesteps']):,} decisions (the tuned entry's)"
        episodes = GYM_EVAL_EPISODES
    lines = [
        f"# Learner options on {args.env}: {args.phase}",
        "",
        f"Written by `python -m benchmarks.scripts.learner_options {' '.join(command)}`"
        f" ({time.perf_counter() - t0:.0f} s): {budget}, seeds {seeds.start}-{seeds.stop - 1},"
        f" {episodes} evaluation episodes a seed; means ± std over seeds; p: Welch's t-test against the tuned"
        " entry; failures while learning: the total of a run. The protocol is the script's docstring.",
        *{"diagnose": diagnosis_table, "gym": gym_table}.get(args.phase, table)(results, names),
    ]
    if args.phase == "screen":
        lines += ["", f"Choice by the protocol's rule: **{choose(results, names)}**."]
    OUT.mkdir(parents=True, exist_ok=True)
    stem = args.phase if args.round == 1 else f"{args.phase}-{args.round}"
    stem += "" if args.env == ENV_ID else f"-{args.env.split('-')[0].lower()}"
    path = Path(OUT / f"{stem}.md")
    path.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
