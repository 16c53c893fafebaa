"""The main job (``make demo``): continuous-action discounted Q-learning learns to follow walls.

``python -m sb3_cq.tools.demo [--steps 10000] [--seed 0] [--conf tuned|paper] [--output demo_output]
[--tensorboard-log runs]``

Trains :class:`sb3_cq.ContinuousActionQ` (continuous actions, discounted reward: section 3.2 of
Millán, Posenato & Dedieu 2002) on ``WallFollowing-v1`` (the paper's regime: the calibrated "paper"
reflex, the reflexes acting after a failure) with a progress bar, with the ``tuned`` settings
(``sb3_cq/zoo/hyperparams/caq_tuned.yml``) or, with ``--conf paper``, Table 1's.
Every 5 episodes (of 250 steps) it prints the means of the paper's per-episode measures (section 4:
failures, reward, steering, units created, plus collisions) beside those of the reflex-only robot on
the same episode seeds: episode k of both starts from the same seed, so both robots start from the same
pose with the same sensor-noise stream. Then it saves the model, the TensorBoard logs (per-episode
scalars, hyperparameters, pictures: :mod:`sb3_cq.tools.callbacks`) and PNGs of the last drawn trajectory and
of the map's units along it, and prints where each one is and the command to open TensorBoard.
Last, it deploys the learned policy through the stock loop (``model.predict`` then ``env.step``) for a
few episodes on fresh seeds beside the reflex-only robot on the same seeds, and says which is better on
each of the paper's criteria.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.monitor import Monitor

from sb3_cq.tools.callbacks import EpisodeMetricsCallback, TrajectoryImageCallback
from sb3_cq.tools.cli import require_positive, tool_parser

__all__ = ["EpisodeSeeds", "main", "run_reflex"]

ENV_ID = "WallFollowing-v1"
EVAL_EPISODES = 5  # deployed episodes after learning, on seeds never used in training
EVAL_SEED_OFFSET = 100_000
CONFS = ("tuned", "paper")
INFO_KEYWORDS = ("failures", "collisions", "steer_total_deg")
TABLE_EVERY = 5  # [episodes] between two table rows

# (column title, key in the episode rows, format); reward/failures/steer are the paper's section 4 measures
_COLUMNS = (
    ("failures", "failures", "{:8.1f}"),
    ("reward", "reward", "{:8.1f}"),
    ("steer[deg]", "steer_deg", "{:10.0f}"),
    ("collisions", "collisions", "{:10.1f}"),
)
# the keys of run_reflex's and deploy's rows, from wallfollow.run_reflex_episode's
_REFLEX_KEYS = ("reward", "length", "failures", "collisions", "steer_deg")
_DEPLOY_KEYS = ("failures", "reward", "steer_deg", "collisions")


class EpisodeSeeds(gym.Wrapper):
    """Seeds every episode: the k-th ``reset()`` after ``reset(seed=s)`` uses seed ``s + k``.

    So two runs through this wrapper (a learner and the reflex-only robot, say) meet the same start
    poses and the same sensor noise in their k-th episodes, whatever they did in the ones before.

    :param env: the env to wrap
    :param seed: the seed of the first episode if the first ``reset()`` gets none
    """

    def __init__(self, env: gym.Env, seed: int = 0) -> None:
        super().__init__(env)
        self.base_seed = int(seed)
        self.episode = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> Any:
        if seed is not None:
            self.base_seed, self.episode = int(seed), 0
        episode_seed = self.base_seed + self.episode
        self.episode += 1
        return self.env.reset(seed=episode_seed, options=options)


def run_reflex(n_episodes: int, seed: int, env_id: str = ENV_ID) -> list[dict[str, float]]:
    """The reflex-only robot: ``n_episodes`` episodes driven by ``env.unwrapped.reflex`` alone.

    :param n_episodes: number of full episodes
    :param seed: episode k uses seed ``seed + k`` (as :class:`EpisodeSeeds`)
    :param env_id: a wallfollow env id
    :return: one dict per episode: reward, length, failures, collisions, steer_deg
    """
    from wallfollow import run_reflex_episode  # also registers the env ids

    env = gym.make(env_id)
    rows = [_row(run_reflex_episode(env, seed + episode), _REFLEX_KEYS) for episode in range(n_episodes)]
    env.close()
    return rows


def _row(episode: dict[str, Any], keys: Sequence[str]) -> dict[str, Any]:
    return {key: episode[key] for key in keys}


def _mean(rows: Sequence[dict[str, Any]], key: str) -> float:
    return float(np.mean([row[key] for row in rows]))


class _TableCallback(BaseCallback):
    """Prints a row every ``TABLE_EVERY`` episodes: the learner's means beside the reflex robot's."""

    def __init__(self, metrics: EpisodeMetricsCallback, reflex_rows: list[dict[str, float]]) -> None:
        super().__init__(verbose=0)
        self.metrics = metrics
        self.reflex_rows = reflex_rows
        self._printed = 0

    def _on_training_start(self) -> None:
        learner = " ".join(f"{title:>{len(fmt.format(0))}}" for title, _, fmt in _COLUMNS)
        reflex = " ".join(f"{title:>{len(fmt.format(0))}}" for title, _, fmt in _COLUMNS)
        width = len(learner)
        print(f"\nmeans per episode over blocks of {TABLE_EVERY} episodes ({ENV_ID}, same seeds for both;")
        print("fewer failures, more reward and less steering are better; steer is degrees per episode)")
        print(f"{'':>9} {'':>6} | {'CAQ (learning)':^{width + 12}} | {'reflex only':^{width}}")
        print(f"{'episodes':>9} {'steps':>6} | {learner} {'units new':>6} {'map':>4} | {reflex}")

    def _on_step(self) -> bool:
        episodes = self.metrics.episodes
        while len(episodes) - self._printed >= TABLE_EVERY:
            block = episodes[self._printed : self._printed + TABLE_EVERY]
            reflex = self.reflex_rows[self._printed : self._printed + TABLE_EVERY]
            first, last = self._printed + 1, self._printed + TABLE_EVERY
            learner = " ".join(fmt.format(_mean(block, key)) for _, key, fmt in _COLUMNS)
            units = sum(row["units_created"] for row in block)
            steps, map_units = block[-1]["timesteps"], block[-1]["map_units"]
            line = f"{first:>4}-{last:<4} {steps:>6} | {learner} {units:>9} {map_units:>4}"
            if len(reflex) == TABLE_EVERY:
                line += " | " + " ".join(fmt.format(_mean(reflex, key)) for _, key, fmt in _COLUMNS)
            print(line)
            self._printed = last
        return True


def _parse(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = tool_parser(
        "demo",
        "Train continuous-action discounted CAQ on WallFollowing-v1 and compare it with the reflex-only "
        "robot on the same seeds.",
    )
    parser.add_argument("--steps", type=int, default=10_000, help="training steps (default: 10000)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the model and of the first episode")
    parser.add_argument(
        "--conf", choices=CONFS, default="tuned",
        help="CAQ's settings: 'tuned' (the zoo's optimizer, default) or 'paper' (Table 1)",
    )  # fmt: skip
    parser.add_argument("--output", type=Path, default=Path("demo_output"), help="model and PNG folder")
    parser.add_argument("--tensorboard-log", type=Path, default=Path("runs"), help="TensorBoard log folder")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    require_positive(parser, args, steps="a positive number of steps")
    return args


def main(argv: Sequence[str] | None = None) -> dict[str, Path]:
    """Run the demo.

    :param argv: command-line arguments (default: ``sys.argv[1:]``)
    :return: the files written: ``model``, ``trajectory``, ``map_units`` (when drawn), ``tensorboard``
    """
    args = _parse(argv)
    try:
        import imageio.v3 as iio
    except ImportError as error:
        raise SystemExit("the demo writes PNG files: install the 'render' extra (make demo does)") from error
    import wallfollow  # noqa: F401  (registers the env ids; only the top glue imports it)

    from sb3_cq import ContinuousActionQ

    started = time.perf_counter()
    env = Monitor(EpisodeSeeds(gym.make(ENV_ID), seed=args.seed), info_keywords=INFO_KEYWORDS)
    episode_steps = env.spec.max_episode_steps if env.spec and env.spec.max_episode_steps else 250
    reflex_rows = run_reflex(args.steps // episode_steps, seed=args.seed)

    from sb3_cq.zoo import hyperparameters

    settings = hyperparameters("caq", ENV_ID, conf="tuned") if args.conf == "tuned" else {}
    settings.update(action_mode="continuous", reward_mode="discounted")
    settings.pop("policy", None)
    print(f"CAQ settings: {args.conf} ({settings if args.conf == 'tuned' else 'Table 1'})")
    model = ContinuousActionQ(
        "ITPMPolicy",
        env,
        seed=args.seed,
        tensorboard_log=str(args.tensorboard_log),
        verbose=0,
        **settings,
    )
    metrics = EpisodeMetricsCallback()
    pictures = TrajectoryImageCallback(picture_freq=TABLE_EVERY)
    model.learn(
        args.steps,
        callback=[metrics, pictures, _TableCallback(metrics, reflex_rows)],
        progress_bar=not args.no_progress,
        tb_log_name="CAQ_demo",
    )

    args.output.mkdir(parents=True, exist_ok=True)
    files = {"model": args.output / "caq_wallfollowing.zip"}
    model.save(files["model"])
    for name, image in pictures.last_images.items():  # titled by the callback (env, episode, timestep)
        files[name] = args.output / f"last_{name}.png"
        iio.imwrite(files[name], image)
    files["tensorboard"] = Path(model.logger.get_dir() or args.tensorboard_log)
    env.close()
    seconds = time.perf_counter() - started

    eval_seeds = [args.seed + EVAL_SEED_OFFSET + k for k in range(EVAL_EPISODES)]
    deployed = deploy(lambda obs: model.predict(obs, deterministic=True)[0], eval_seeds)
    reflex_deployed = deploy(None, eval_seeds)
    _summary(metrics.episodes, reflex_rows, pictures, files, seconds, args)
    print(verdict(deployed, reflex_deployed, f"deployed, {EVAL_EPISODES} new episodes"))
    return files


def deploy(predict: Any, seeds: Sequence[int], env_id: str = ENV_ID) -> list[dict[str, float]]:
    """The stock deployment loop (``action = predict(obs)``; ``env.step(action)``), one episode per seed
    (``wallfollow.run_reflex_episode`` with ``predict`` as the controller); ``predict=None`` drives the
    env's reflex alone. The env's recovery gives the reflexes the step after
    a failure, as in learning."""
    from wallfollow import run_reflex_episode  # also registers the env ids

    env = gym.make(env_id)
    rows = [_row(run_reflex_episode(env, seed, reflex=predict), _DEPLOY_KEYS) for seed in seeds]
    env.close()
    return rows


def verdict(caq: Sequence[dict[str, Any]], reflex: Sequence[dict[str, Any]], what: str) -> str:
    """One plain line per criterion: which of CAQ and the reflex-only robot did better, with the means."""
    lines = [f"which is better ({what}; means per episode, CAQ vs reflex only):"]
    for key, name, higher_is_better in (
        ("failures", "failures", False),
        ("reward", "reward", True),
        ("steer_deg", "steering [deg]", False),
        ("collisions", "collisions", False),
    ):
        a, b = _mean(caq, key), _mean(reflex, key)
        if a == b:
            winner = "a tie"
        else:
            winner = "CAQ" if (a > b) == higher_is_better else "the reflex"
        lines.append(f"  {name:<15} {winner:<10} ({a:.1f} vs {b:.1f})")
    return "\n".join(lines)


def _summary(
    episodes: list[dict[str, Any]],
    reflex_rows: list[dict[str, float]],
    pictures: TrajectoryImageCallback,
    files: dict[str, Path],
    seconds: float,
    args: argparse.Namespace,
) -> None:
    print()
    if len(episodes) >= TABLE_EVERY and len(reflex_rows) >= len(episodes):
        last, reflex = episodes[-TABLE_EVERY:], reflex_rows[len(episodes) - TABLE_EVERY : len(episodes)]
        print(
            f"last {TABLE_EVERY} episodes: CAQ {_mean(last, 'failures'):.1f} failures, "
            f"{_mean(last, 'reward'):.1f} reward, {_mean(last, 'steer_deg'):.0f} deg steering per episode; "
            f"reflex only {_mean(reflex, 'failures'):.1f}, {_mean(reflex, 'reward'):.1f}, "
            f"{_mean(reflex, 'steer_deg'):.0f} (paper's reflex robot: 7, -11.5, 1220)"
        )
        print(verdict(last, reflex, f"learning, last {TABLE_EVERY} episodes"))
    print(f"{args.steps} steps, {len(episodes)} episodes in {seconds:.1f} s")
    print(f"model:       {files['model']}")
    if "trajectory" in files:
        print(f"trajectory:  {files['trajectory']}  (episode {pictures.last_episode_drawn})")
    if "map_units" in files:
        print(f"map units:   {files['map_units']}  (the path coloured by the unit active there, fig. 1)")
    print(f"TensorBoard: {files['tensorboard']}")
    print(f"open it with: .venv/bin/tensorboard --logdir {args.tensorboard_log}")


if __name__ == "__main__":
    main()
