"""The learning check on WallFollowing-v1: CAQ (Table 1 and tuned) against the reflex-only robot.

For each seed, ContinuousActionQ (continuous, discounted) learns for ``--steps`` steps (40 episodes of
250 steps for the default 10,000) with Table 1's settings and with the ``tuned`` ones
(``sb3_cq/zoo/hyperparams/caq_tuned.yml``), through :func:`benchmarks.scripts.regime.run_one`; it prints, per
seed, the failures and reward per episode over the last 5 training episodes ("learning") and over 10
episodes of the stock deployment loop ``model.predict`` → ``env.step`` on seeds never used in training
("deployed"), beside the reflex-only robot on the same deployment seeds.

    .venv/bin/python -m benchmarks.scripts.learning_check                 # seeds 0 1 2, 10,000 steps
    .venv/bin/python -m benchmarks.scripts.learning_check --seeds 0 1 2 3 4 --steps 50000
"""

from __future__ import annotations

import argparse
from typing import Any

from benchmarks.scripts.regime import run_one

ENV_ID = "WallFollowing-v1"


def settings() -> dict[str, dict[str, Any]]:
    from sb3_cq.zoo import hyperparameters

    tuned = hyperparameters("caq", ENV_ID, conf="tuned")
    tuned.pop("policy", None)
    return {"table1": {}, "tuned": tuned}


def check(seed: int, steps: int, env_id: str = ENV_ID) -> dict[str, dict[str, Any]]:
    """Per setting: ``learn`` and ``eval`` (failures, reward, steer [deg] per episode) and ``reflex``."""
    return {name: run_one((name, kw, env_id, seed, steps)) for name, kw in settings().items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--steps", type=int, default=10_000)
    args = parser.parse_args()
    print(f"failures / reward per episode on {ENV_ID}, CAQ continuous discounted, {args.steps} steps")
    print("seed  setting  learning (last 5)  deployed (10 new)  reflex only (same 10)")
    for seed in args.seeds:
        for name, r in check(seed, args.steps).items():
            print(
                f"{seed:>4}  {name:<7}  {r['learn']['failures']:>6.2f} / {r['learn']['reward']:>6.1f}  "
                f"   {r['eval']['failures']:>6.2f} / {r['eval']['reward']:>6.1f}  "
                f"   {r['reflex']['failures']:>6.2f} / {r['reflex']['reward']:>6.1f}"
            )


if __name__ == "__main__":
    main()
