"""The learner options beyond the paper on a Gymnasium task (issue 20, round 11): Pendulum-v1.

    python -m benchmarks.scripts.learner_gym screen  [--workers 2]
    python -m benchmarks.scripts.learner_gym confirm --choice NAME [--workers 2]

Each setting is one or two ContinuousActionQ arguments on top of Pendulum-v1's shipped ``-conf tuned``
entry (the residual form with a decision interval and the reward in the paper's units:
``sb3_cq/zoo/hyperparams/caq_tuned.yml``), learnt for the entry's budget (50,000 decisions of 4 steps),
then 10 evaluation episodes through the stock ``predict`` loop, beside the shipped reflex alone on the same
starting states (``benchmarks.scripts.tune_gym``'s ``run_one`` measures, with the env's own returns).

The protocol, fixed before anything was measured (this docstring's commit precedes the reports):

- **Why these options.** On Pendulum the map copies the reflex's correction: in 55 of 64 units the zero
  correction stays the best action and the symmetric blend keeps the executed correction near 0, so the
  learner rarely tries ±1 (issue 20). The options that act on that are the count bonus c (tries the actions
  the reflex's correction never chose), the smoothing ς (a correction that changes inside a field) and
  replay (each transition used more than once). ``reflex_advice`` would favour the zero correction further
  and ``failure_field`` acts at failure states, which Pendulum has none of: neither is screened.
- **Settings** (``SETTINGS``): the tuned entry; c = 0.5 and c = 1.5 (the entry's Q-values lie below k_q =
  1.33 and its other actions start in [0, f k_q] = [0, 0.07]: c = 0.5 tries an untried action where the
  correction's Q-value is within about 0.5 of it, c = 1.5 nearly everywhere at first); ς = 0.5 and ς = 1
  (round 5's grid); replay K = 10,000, n = 4 (round 4's middle setting). Listed nearest the paper first.
- **Screen**: the training seeds 1000-1004, 10 evaluation episodes each. The choice: the highest mean
  evaluation return; ties to the setting listed first. Written to
  ``benchmarks/results/learner/gym-screen.md``.
- **Confirm** (``confirm --choice NAME``): the choice and the tuned entry on the held-out seeds 2000-2009;
  the choice is confirmed if its mean evaluation return is higher at Welch's p < 0.05. The issue's target
  (at least 80 above the reflex on the same starting states within 50,000 decisions) is read from the same
  table. Written to ``gym-confirm.md``. Nothing is shipped from this round unless it is confirmed.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import sys
import time
from typing import Any

import numpy as np
from scipy import stats

from benchmarks.scripts.learner_options import OUT

ENV_ID = "Pendulum-v1"
EVAL_EPISODES = 10
SCREEN_SEEDS = range(1000, 1005)
CONFIRM_SEEDS = range(2000, 2010)
BASELINE = "tuned"

#: name -> the ContinuousActionQ arguments changed from Pendulum-v1's tuned entry (nearest the paper first)
SETTINGS: dict[str, dict[str, Any]] = {
    BASELINE: {},
    "c=0.5": {"exploration_bonus": 0.5},
    "c=1.5": {"exploration_bonus": 1.5},
    "ς=0.5": {"neighbor_smoothing": 0.5},
    "ς=1": {"neighbor_smoothing": 1.0},
    "replay K=10000 n=4": {"replay_size": 10_000, "replay_updates": 4},
}


def run_one(job: tuple[str, int]) -> dict[str, Any]:
    """One setting on one seed: learn the tuned entry's budget, then the evaluation episodes of CAQ and of the
    reflex alone from the same starting states (the env's own returns); learn()'s CPU seconds."""
    name, seed = job
    import warnings

    import gymnasium as gym

    from benchmarks.scripts.tune_gym import evaluate
    from sb3_cq import ContinuousActionQ
    from sb3_cq.zoo import entry, hyperparameters, wrap_env

    kwargs = {**hyperparameters("caq", ENV_ID, "tuned"), **SETTINGS[name]}
    budget = int(entry("caq", ENV_ID, "tuned")["n_timesteps"])
    kwargs.pop("policy", None)
    model = ContinuousActionQ(
        "ITPMPolicy", wrap_env(gym.make(ENV_ID), "caq", ENV_ID, "tuned"), seed=seed, **kwargs
    )
    start = time.process_time()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model.learn(budget)
    cpu = time.process_time() - start
    caq, reflex = evaluate(model, ENV_ID, "tuned", seed, EVAL_EPISODES)
    return {
        "setting": name,
        "seed": seed,
        "caq": caq,
        "reflex": reflex,
        "units": model.policy.itpm.n_units,
        "decisions_per_s": budget / cpu,
    }


def table(results: list[dict[str, Any]], names: list[str]) -> list[str]:
    """One row per setting: mean evaluation return ± std over seeds, its gain over the reflex on the same
    starting states, Welch's p against the tuned entry, units and learn()'s CPU decisions/s."""
    base = np.array([r["caq"] for r in results if r["setting"] == BASELINE])
    lines = [
        "| setting | eval return | gain over the reflex | p (vs tuned) | units | learn() CPU decisions/s |",
        "|---|---|---|---|---|---|",
    ]
    for name in names:
        rows = [r for r in results if r["setting"] == name]
        caq = np.array([r["caq"] for r in rows])
        gain = caq - np.array([r["reflex"] for r in rows])
        p = "" if name == BASELINE else f"{stats.ttest_ind(caq, base, equal_var=False).pvalue:.3g}"
        lines.append(
            f"| {name} | {caq.mean():.2f} ± {caq.std(ddof=1):.2f} | {gain.mean():+.2f} | {p}"
            f" | {np.mean([r['units'] for r in rows]):.0f}"
            f" | {np.mean([r['decisions_per_s'] for r in rows]):,.0f} |"
        )
    reflex = np.array([r["reflex"] for r in results if r["setting"] == BASELINE])
    return [f"The reflex alone on the same evaluation episodes: return {reflex.mean():.2f}.", "", *lines]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("phase", choices=("screen", "confirm"))
    parser.add_argument("--choice", help="confirm: the setting chosen by screen")
    parser.add_argument("--workers", type=int, default=2)
    command = sys.argv[1:] if argv is None else argv
    args = parser.parse_args(command)
    if args.phase == "confirm" and args.choice not in SETTINGS:
        parser.error(f"--choice must be one of {list(SETTINGS)}")
    names = list(SETTINGS) if args.phase == "screen" else [BASELINE, args.choice]
    seeds = SCREEN_SEEDS if args.phase == "screen" else CONFIRM_SEEDS
    t0 = time.perf_counter()
    jobs = [(name, seed) for name in names for seed in seeds]
    with mp.get_context("spawn").Pool(args.workers) as pool:
        results = pool.map(run_one, jobs)
    lines = [
        f"# Learner options on {ENV_ID}: {args.phase}",
        "",
        f"Written by `python -m benchmarks.scripts.learner_gym {' '.join(command)}`"
        f" ({time.perf_counter() - t0:.0f} s): the tuned entry's budget, seeds"
        f" {seeds.start}-{seeds.stop - 1}, {EVAL_EPISODES} evaluation episodes a seed; means over seeds. The"
        " protocol is the script's docstring.",
        "",
        *table(results, names),
    ]
    if args.phase == "screen":
        best = max(
            names, key=lambda n: (np.mean([r["caq"] for r in results if r["setting"] == n]), -names.index(n))
        )
        lines += ["", f"Choice by the protocol's rule: **{best}**."]
    else:
        caq = [r["caq"] for r in results if r["setting"] == args.choice]
        base = [r["caq"] for r in results if r["setting"] == BASELINE]
        p = stats.ttest_ind(caq, base, equal_var=False).pvalue
        verdict = "confirmed" if np.mean(caq) > np.mean(base) and p < 0.05 else "not confirmed"
        lines += [
            "",
            f"Confirmation rule: return higher at Welch's p < 0.05 (p {p:.3g})."
            f" **{args.choice}: {verdict}.**",
        ]
    path = OUT / f"gym-{args.phase}.md"
    path.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
