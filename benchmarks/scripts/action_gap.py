"""How much one decision of a correction matters on Pendulum-v1: the evidence for ``sb3_cq.ActionRepeat``.

    python -m benchmarks.scripts.action_gap [--episodes 20] [--out benchmarks/results/action_gap.md]

From states along the shipped ``PendulumReflex``'s own episodes (every 10th step of ``--episodes``
episodes, seeds 0.., outside its ±30° balancing zone), the reflex's discounted return is compared with
the return of first adding the largest correction of CAQ's residual form (+1 N·m along the reflex's pump
direction: scale 0.5 of the ±2 N·m range) for ``k`` steps, then following the reflex, for k = 1 (one
decision at Pendulum's 0.05 s step) and k = 4 (one decision of ``ActionRepeat(repeat=4)``, with the
discount per decision, γ^(1/4) per step). The rollouts are deterministic (Pendulum has no noise), so
each figure is exact for its states. The table gives the mean gain of the correction, the mean |return|
(the scale of the Q-values a map must tell apart) and their ratio.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np

from benchmarks.paths import RESULTS
from sb3_cq.reflexes.gym_tasks import reflex_for

OUT = RESULTS / "action_gap.md"
HORIZON = 400  # steps of each rollout: γ^400 is below 0.02 for every γ here
GAMMAS = (0.92, 0.95, 0.98, 0.99)
CATCH_DEG = 30.0  # the reflex's balancing zone (PendulumReflex's catch_angle_deg)


def swing_states(episodes: int) -> list[tuple[np.ndarray, float]]:
    """(state, reflex torque) at every 10th step of the reflex's episodes, outside the balancing zone."""
    env, reflex = gym.make("Pendulum-v1").unwrapped, reflex_for("Pendulum-v1")
    states = []
    for seed in range(episodes):
        env.reset(seed=seed)
        obs = env._get_obs()
        for t in range(200):
            angle = np.degrees(np.arctan2(np.sin(env.state[0]), np.cos(env.state[0])))
            if t % 10 == 0 and abs(angle) >= CATCH_DEG:
                states.append((env.state.copy(), float(reflex(obs)[0])))
            obs, *_ = env.step(reflex(obs))
    return states


def discounted_return(state: np.ndarray, correction: float, steps: int, gamma_step: float) -> float:
    """The return from ``state`` of the reflex plus ``correction`` for ``steps`` steps, then the reflex."""
    env, reflex = gym.make("Pendulum-v1").unwrapped, reflex_for("Pendulum-v1")
    env.state = np.array(state, dtype=np.float64)
    obs, total = env._get_obs(), 0.0
    for t in range(HORIZON):
        action = reflex(obs) + (correction if t < steps else 0.0)
        obs, reward, *_ = env.step(np.clip(action, -2.0, 2.0))
        total += gamma_step**t * float(reward)
    return total


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args(argv)
    states = swing_states(args.episodes)
    lines = [
        "# Pendulum-v1: the gain of one decision of a correction",
        "",
        f"Written by `python -m benchmarks.scripts.action_gap --episodes {args.episodes}`: {len(states)} "
        "states of the reflex's swing-up (every 10th step outside its balancing zone); the gain of adding "
        "+1 N·m along the reflex's pump for one decision of k steps, against the reflex alone (discounted "
        "returns; γ per decision).",
        "",
        "| γ (per decision) | k (steps per decision) | mean gain | mean abs(return) | gain / abs(return) |",
        "|---|---|---|---|---|",
    ]
    for gamma in GAMMAS:
        for k in (1, 4):
            gamma_step = gamma ** (1.0 / k)
            base = np.array([discounted_return(s, 0.0, k, gamma_step) for s, _ in states])
            pumped = np.array(
                [discounted_return(s, 1.0 if a >= 0 else -1.0, k, gamma_step) for s, a in states]
            )
            gain, scale = float(np.mean(pumped - base)), float(np.mean(np.abs(base)))
            lines.append(f"| {gamma} | {k} | {gain:.2f} | {scale:.1f} | {gain / scale:.4f} |")
    args.out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
