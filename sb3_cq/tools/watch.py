"""Watch a trained robot: ``python -m sb3_cq.tools.watch MODEL.zip [options]``.

With a display it shows one episode in a window (``--render human``). On a headless machine (or with
``--output``) it writes the episode to a file instead, chosen by the extension: an animated ``.gif``,
an ``.mp4`` video (needs ``imageio-ffmpeg``) or a ``.png`` strip of frames. ``--units`` draws the map's
units along the path in the file's frames: each point of the path coloured by the unit active there
(the nearest one, section 2 of Millán, Posenato & Dedieu 2002), like the paper's figure 1.

The model may be ContinuousActionQ or any algorithm of RL Zoo's table (``rl_zoo3.ALGOS``: SB3's and
sb3-contrib's, with ``caq`` put in by :func:`sb3_cq.zoo.register`, as ``python -m sb3_cq.zoo`` does; so
watch needs the ``zoo`` extra): the algorithm is read from the model file (its policy's module) unless
``--algo`` is given, and the env from its action space (Box -> ``WallFollowing-v1``, Discrete ->
``WallFollowingDiscrete-v1``) unless ``--env`` is given.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sb3_cq.tools.callbacks import units_points
from sb3_cq.tools.cli import require_positive, tool_parser

__all__ = ["algorithm_of", "algorithms", "main", "record_episode"]

VIDEO_SUFFIXES = (".gif", ".mp4", ".png")


def algorithms() -> dict[str, Any]:
    """RL Zoo's table of algorithms, ``--algo`` name -> class, with ``caq`` registered.

    :return: ``rl_zoo3.ALGOS`` after :func:`sb3_cq.zoo.register`
    :raises ImportError: naming the ``zoo`` extra when rl_zoo3 is not installed
    """
    try:
        import rl_zoo3

        from sb3_cq.zoo import register
    except ImportError as error:
        raise ImportError(
            "python -m sb3_cq.tools.watch takes its algorithms from RL Zoo's table (rl_zoo3.ALGOS):"
            " install the "
            "'zoo' extra, e.g. pip install 'sb3-cq[zoo]'"
        ) from error
    register()
    return rl_zoo3.ALGOS


def algorithm_of(model_path: Path) -> str | None:
    """The ``--algo`` name of a saved SB3 model, from its policy class's module, or None if unknown.

    A policy defined in an algorithm's package (``stable_baselines3.dqn.policies``,
    ``sb3_contrib.tqc.policies``, ``sb3_cq.caq.policies``) names that algorithm's entry of
    :func:`algorithms`. DDPG's policies are TD3's (SB3 defines them once), so a DDPG file reads as
    ``td3``: pass ``--algo ddpg`` for it.

    :param model_path: an SB3 ``.zip`` model file
    :return: a key of :func:`algorithms`, or None
    """
    try:
        with zipfile.ZipFile(model_path) as archive:
            if "sb3_cq_format.json" in archive.namelist():  # sb3_cq.serialization's safe format
                return "caq"
            data = json.loads(archive.read("data"))
    except (OSError, KeyError, zipfile.BadZipFile, json.JSONDecodeError):
        return None
    policy = data.get("policy_class")
    module = policy.get("__module__", "") if isinstance(policy, dict) else ""
    # An algorithm's package: its class's module without the last part (stable_baselines3.dqn.dqn).
    packages = {cls.__module__.rsplit(".", 1)[0]: name for name, cls in algorithms().items()}
    return next((name for package, name in packages.items() if module.startswith(package + ".")), None)


def _load(model_path: Path, algo: str) -> Any:
    return algorithms()[algo].load(model_path, device="cpu")


def _default_env_id(model: Any) -> str:
    from gymnasium import spaces

    discrete = isinstance(model.action_space, spaces.Discrete)
    return "WallFollowingDiscrete-v1" if discrete else "WallFollowing-v1"


def record_episode(
    model: Any,
    env: Any,
    seed: int,
    steps: int | None,
    units: bool,
    collect_frames: bool,
    on_frame: Any = None,
) -> tuple[list[np.ndarray], dict[str, Any]]:
    """Run one episode with ``model.predict(deterministic=True)`` and collect its frames (or hand each to
    ``on_frame`` as it is drawn, keeping none: a 250-frame GIF then streams instead of holding every
    frame in memory).

    :param model: an SB3 model
    :param env: a wallfollow env made with ``render_mode="rgb_array"`` or ``"human"``
    :param seed: the episode's seed
    :param steps: stop after this many steps (default: the end of the episode)
    :param units: draw the frames with the map's units along the path (needs ``model.policy.itpm``)
    :param collect_frames: draw (H, W, 3) frames (False with a window)
    :param on_frame: called with each frame instead of collecting it
    :return: the collected frames (none with ``on_frame``) and the episode's last info (with its totals);
        each frame is titled with the algorithm, the seed, the step number and the failures so far
        above the env's picture (its ``draw(title=...)``) with the failure points so far as rings, its
        legend and scale bar
    """
    itpm = getattr(getattr(model, "policy", None), "itpm", None)
    if units and itpm is None:
        raise ValueError(
            f"--units needs a model with a map (ContinuousActionQ); {type(model).__name__} has none"
        )
    obs, info = env.reset(seed=seed)
    path: list[tuple[float, float]] = []
    failures: list[tuple[float, float]] = []
    observations: list[np.ndarray] = []
    frames: list[np.ndarray] = []
    total, step, done = 0.0, 0, False
    while not done and (steps is None or step < steps):
        action, _ = model.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        step += 1
        done = terminated or truncated
        path.append((float(info["pose"][0]), float(info["pose"][1])))
        if info.get("failure"):  # where the robot backed off to
            failures.append(path[-1])
        observations.append(np.asarray(obs, dtype=np.float64))
        if env.render_mode == "human":
            env.render()  # the env draws its window on render() (gymnasium's human mode)
        if not collect_frames:
            continue
        # The top view with the path so far (the env's draw: what render() shows, plus the trail).
        xy = np.asarray(path)
        points = None
        if units and itpm is not None:  # units: the model has a map (checked above)
            points = units_points(xy, np.stack(observations), np.asarray(itpm.positions))
        title = f"{type(model).__name__}, seed {seed}: step {step}, {info.get('failures', 0)} failures"
        failed = np.asarray(failures, dtype=np.float64).reshape(-1, 2)
        frame = np.asarray(
            env.unwrapped.draw(paths=[xy], points=points, failures=failed, title=title), dtype=np.uint8
        )
        if on_frame is not None:
            on_frame(frame)
        else:
            frames.append(frame)
    info = dict(info, reward=total, steps=step)
    return frames, info


def _strip(frames: list[np.ndarray], n: int = 8) -> np.ndarray:
    """``n`` frames evenly spaced over the episode, side by side in two rows."""
    picked = [frames[i] for i in np.linspace(0, len(frames) - 1, min(n, len(frames))).round().astype(int)]
    while len(picked) % 2:
        picked.append(np.full_like(picked[0], 255))
    half = len(picked) // 2
    return np.concatenate([np.concatenate(picked[:half], axis=1), np.concatenate(picked[half:], axis=1)])


def write_frames(frames: list[np.ndarray], output: Path, fps: int) -> None:
    """Write frames as an animated GIF, an MP4 video or a PNG strip, by ``output``'s extension.

    :param frames: (H, W, 3) uint8 frames
    :param output: ``.gif``, ``.mp4`` or ``.png`` file
    :param fps: frames per second of the animation [1/s]
    """
    stream = FrameStream(output, fps)
    for frame in frames:
        stream(frame)
    stream.close()


class FrameStream:
    """Frames written as they come: an animated GIF or an MP4 through imageio's streaming writers (one
    frame in memory at a time); a PNG strip keeps the frames it needs at the end (all of one episode).

    :param output: ``.gif``, ``.mp4`` or ``.png`` file
    :param fps: frames per second of the animation [1/s]
    """

    def __init__(self, output: Path, fps: int) -> None:
        import imageio.v2 as imageio

        self.output, self.fps = output, fps
        self.frames: list[np.ndarray] = []
        suffix = output.suffix.lower()
        if suffix not in VIDEO_SUFFIXES:
            expected = ", ".join(VIDEO_SUFFIXES)
            raise ValueError(f"unknown output type {output.suffix!r}: expected one of {expected}")
        output.parent.mkdir(parents=True, exist_ok=True)
        self._writer = None
        if suffix == ".gif":
            self._writer = imageio.get_writer(output, mode="I", duration=1000.0 / fps, loop=0)
        elif suffix == ".mp4":
            try:
                import imageio_ffmpeg  # noqa: F401
            except ImportError as error:
                raise ImportError(
                    "writing .mp4 needs imageio-ffmpeg: pip install imageio-ffmpeg (or write a .gif)"
                ) from error
            self._writer = imageio.get_writer(output, fps=fps, macro_block_size=1)

    def __call__(self, frame: np.ndarray) -> None:
        if self._writer is None:
            self.frames.append(frame)
        else:
            self._writer.append_data(frame)

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
        elif self.frames:
            import imageio.v3 as iio

            iio.imwrite(self.output, _strip(self.frames))


def _has_display() -> bool:
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


def _parse(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = tool_parser(
        "watch",
        "Show one episode of a trained wall-following robot in a window, or write it to a GIF/MP4/PNG file "
        "on a headless machine.",
    )
    parser.add_argument("model", type=Path, help="a saved model (.zip)")
    parser.add_argument(
        "--algo", choices=sorted(algorithms()), help="an algorithm of RL Zoo's table (default: the model's)"
    )
    parser.add_argument("--env", help="env id (default: WallFollowing-v1, or its Discrete twin)")
    parser.add_argument(
        "--render",
        choices=("human", "rgb_array"),
        help="human: a window; rgb_array: a file (default: human if a display is available)",
    )
    parser.add_argument("--output", type=Path, help="file to write: .gif, .mp4 or .png strip")
    parser.add_argument("--units", action="store_true", help="draw the map's units (files only)")
    parser.add_argument("--seed", type=int, default=0, help="the episode's seed")
    parser.add_argument("--steps", type=int, default=None, help="stop after this many steps")
    parser.add_argument("--fps", type=int, default=10, help="frames per second of a GIF/MP4 (default: 10)")
    args = parser.parse_args(argv)
    if not args.model.is_file():
        parser.error(f"model file not found: {args.model}")
    if args.output is not None and args.output.suffix.lower() not in VIDEO_SUFFIXES:
        parser.error(f"--output must end in {', '.join(VIDEO_SUFFIXES)}, got {args.output.name!r}")
    require_positive(parser, args, steps="positive", fps="positive")
    if args.render is None:
        args.render = "rgb_array" if args.output is not None or not _has_display() else "human"
    if args.render == "human" and args.output is not None:
        parser.error("--output writes a file: use it with --render rgb_array (or leave --render out)")
    if args.render == "rgb_array" and args.output is None:
        args.output = Path("watch_output") / f"{args.model.stem}.gif"
    return args


def main(argv: Sequence[str] | None = None) -> Path | None:
    """Run ``python -m sb3_cq.tools.watch``.

    :param argv: command-line arguments (default: ``sys.argv[1:]``)
    :return: the file written, or None when shown in a window
    """
    args = _parse(argv)
    import gymnasium as gym
    import wallfollow  # noqa: F401  (registers the env ids; only the top glue imports it)

    algo = args.algo or algorithm_of(args.model)
    if algo is None:
        names = ", ".join(sorted(algorithms()))
        raise SystemExit(f"cannot tell the algorithm of {args.model}: pass --algo ({names})")
    model = _load(args.model, algo)
    env_id = args.env or _default_env_id(model)
    env = gym.make(env_id, render_mode=args.render)
    to_file = args.render == "rgb_array"
    stream = FrameStream(args.output, args.fps) if to_file else None
    try:
        _, info = record_episode(
            model, env, args.seed, args.steps, units=args.units, collect_frames=to_file, on_frame=stream
        )
    finally:
        if stream is not None:
            stream.close()
    env.close()
    print(
        f"{algo} on {env_id}, seed {args.seed}: {info['steps']} steps, {info['failures']} failures, "
        f"{info['reward']:.1f} reward, {info['steer_total_deg']:.0f} deg steering, "
        f"{info['collisions']} collisions"
    )
    if args.render == "human":
        return None
    print(f"wrote {args.output}")
    return args.output


if __name__ == "__main__":
    main()
