"""One benchmark run: one (algorithm, setting, seed), trained with per-episode metrics, then evaluated.

A run is described by a :class:`RunSpec` (plain, picklable data) and executed by :func:`execute_run`,
which returns plain data (lists of dicts of Python numbers), so that the same function runs in a local
process pool or as a Ray task and gives the same per-seed results either way.

During learning, an :class:`EpisodeRecorder` (wrapped in the SB3 callback :class:`EpisodeMetricsCallback`)
records, for every finished training episode, the paper's criteria (section 4: failures, reward,
steering [deg], units created) plus collisions, the cumulative step count and the wall-clock time.
After learning, the final policy is evaluated deterministically on separate seeds (seeds never used in
training) with ``model.predict(obs, deterministic=True)``.

A run may have several phases (the paper's re-training: learn in the room, then go on learning in the
furnished room with the same map): each phase is a (env id, steps) pair; a phase can stop early once the
robot has "learned" (see :func:`benchmarks.stats.steps_to_learned`) and a minimum number of steps is done.
"""

from __future__ import annotations

import copy
import functools
import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.stats import steps_to_learned

#: Algorithms a run may use. "reflex" is the reflex-only robot (no learning), the paper's reference;
#: "residual_sac" is SAC learning a correction of the env's reflex (:class:`sb3_cq.ResidualReflexWrapper`:
#: residual policy learning), the wrapper being part of the agent (in learning and in evaluation).
ALGORITHMS = ("caq", "dqn", "ppo", "sac", "td3", "reflex", "residual_sac")

#: What a wallfollow episode records from the env's info contract (docs/architecture.md): (column,
#: info key at the episode's last step, whether it is a count summed over the run as ``cum_<column>``).
WALLFOLLOW_COLUMNS = (
    ("failures", "failures", True),
    ("steer", "steer_total_deg", False),
    ("collisions", "collisions", True),
)

#: Learned criterion (all suites): at most this many failures per episode ...
LEARNED_MAX_FAILURES = 1
#: ... over this many consecutive episodes.
LEARNED_WINDOW = 5

HYPERPARAMS_DIR = Path(__file__).resolve().parent.parent / "sb3_cq" / "zoo" / "hyperparams"


@dataclass(frozen=True)
class Phase:
    """One learning phase of a run: learn on ``env_id`` for ``steps`` environment steps.

    :param env_id: a registered wallfollow id
    :param steps: the step budget of the phase (the cap when ``until_learned``)
    :param until_learned: stop as soon as the learned criterion holds and ``min_steps`` are done
    :param min_steps: with ``until_learned``, never stop before this many steps of the phase
    :param name: the phase's label in the results ("room", "furnished", ...)
    :param env_kwargs: keyword arguments of ``gymnasium.make(env_id, ...)`` (training and evaluation
        envs), e.g. ``(("reflex", "safe"),)``; sorted (name, value) pairs, so that the phase stays hashable
    """

    env_id: str
    steps: int
    until_learned: bool = False
    min_steps: int = 0
    name: str = "train"
    env_kwargs: tuple[tuple[str, Any], ...] = ()


@dataclass(frozen=True)
class RunSpec:
    """What one run does. Plain data: picklable, hashable by ``run_id``.

    :param algo: one of :data:`ALGORITHMS`
    :param group: the experiment this run belongs to (e.g. "caq-continuous-discounted", "fig9-retrain")
    :param seed: the run's seed (model and training env); evaluation uses separate seeds
    :param phases: the learning phases, in order; the evaluation uses the last phase's env
    :param hyperparams: constructor keyword arguments (flat), on top of the YAML settings for baselines
    :param n_envs: number of parallel training envs (baselines' YAML ``n_envs``)
    :param eval_episodes: deterministic evaluation episodes after learning (0: none)
    :param record_trajectory: keep the robot's poses during the last training episode
    :param hyperparams_source: where the settings came from (a file path, or "Table 1")
    """

    algo: str
    group: str
    seed: int
    phases: tuple[Phase, ...]
    hyperparams: tuple[tuple[str, Any], ...] = ()
    n_envs: int = 1
    eval_episodes: int = 10
    record_trajectory: bool = False
    hyperparams_source: str = ""
    budget: str = ""
    extra: tuple[tuple[str, Any], ...] = field(default=())

    def __post_init__(self) -> None:
        if self.algo not in ALGORITHMS:
            raise ValueError(f"unknown algorithm {self.algo!r}: expected one of {ALGORITHMS}")
        if not self.phases:
            raise ValueError(f"run {self.run_id} has no learning phase")
        for p in self.phases:
            if p.steps <= 0:
                raise ValueError(f"run {self.run_id}: phase {p.name!r} needs a positive step budget")

    @property
    def run_id(self) -> str:
        suffix = f"-{self.budget}" if self.budget else ""
        return f"{self.group}{suffix}-s{self.seed}"

    @property
    def total_steps(self) -> int:
        return sum(p.steps for p in self.phases)

    def kwargs(self) -> dict[str, Any]:
        return dict(self.hyperparams)


# --------------------------------------------------------------------------------------------------
# Per-episode metrics
# --------------------------------------------------------------------------------------------------


class EpisodeRecorder:
    """Turns the (rewards, dones, infos) of vectorised steps into one record per finished episode.

    Reads the running totals named by ``columns`` at the last step of an episode (the wallfollow env's
    info contract, docs/architecture.md: ``failures``, ``collisions``, ``steer_total_deg``; on a
    Gymnasium task the :class:`benchmarks.safety.SafetyCounter`'s counts), and ``pose`` at every step.
    The reward is summed here from the step rewards (the paper's per-episode reward), or with
    ``monitor_reward`` taken from the ``Monitor``'s ``info["episode"]["r"]``: the env's own reward when
    the learner sees a normalised one (``VecNormalize``).
    """

    def __init__(
        self,
        n_envs: int,
        phase: str,
        keep_trajectory: bool = False,
        columns: tuple[tuple[str, str, bool], ...] = WALLFOLLOW_COLUMNS,
        monitor_reward: bool = False,
    ) -> None:
        self.phase = phase
        self.keep_trajectory = keep_trajectory
        self.columns = columns
        self.monitor_reward = monitor_reward
        self.episodes: list[dict[str, Any]] = []
        self.last_trajectory: list[tuple[float, float, float]] = []
        self._reward = np.zeros(n_envs)
        self._traj: list[list[tuple[float, float, float]]] = [[] for _ in range(n_envs)]
        self._t0 = time.perf_counter()
        self._units_at_start: list[int | None] = [None] * n_envs
        self.n_units: Callable[[], int | None] = lambda: None

    def start(self, units_before: int | None = None) -> None:
        """Called when learning starts. ``units_before``: the map's size before ``learn()`` was called
        (CAQ creates the unit of the initial situation inside ``learn()``, before the callbacks' training
        start, and that unit belongs to the first episode)."""
        self._t0 = time.perf_counter()
        units = self.n_units() if units_before is None else units_before
        self._units_at_start = [units] * len(self._units_at_start)

    @property
    def elapsed(self) -> float:
        return time.perf_counter() - self._t0

    def step(self, rewards: np.ndarray, dones: np.ndarray, infos: list[dict], phase_steps: int) -> None:
        self._reward += np.asarray(rewards, dtype=float).reshape(-1)
        for i, info in enumerate(infos):
            if self.keep_trajectory and "pose" in info:
                x, y, heading = info["pose"]
                self._traj[i].append((float(x), float(y), float(heading)))
            if not dones[i]:
                continue
            units = self.n_units()
            start_units = self._units_at_start[i]
            reward = float(info["episode"]["r"]) if self.monitor_reward else float(self._reward[i])
            self.episodes.append(
                {
                    "phase": self.phase,
                    "episode": len(self.episodes),
                    "env_index": i,
                    "steps": int(phase_steps),
                    "reward": reward,
                    **read_columns(info, self.columns),
                    "units_created": (
                        float(units - start_units)
                        if units is not None and start_units is not None
                        else np.nan
                    ),
                    "n_units": float(units) if units is not None else np.nan,
                    "wall_time": self.elapsed,
                }
            )
            self._reward[i] = 0.0
            self._units_at_start[i] = units
            if self.keep_trajectory:
                self.last_trajectory = self._traj[i]
                self._traj[i] = []

    def learned(self, min_steps: int, phase_steps: int) -> bool:
        if not any(c == "failures" for c, _, _ in self.columns):
            return False
        if phase_steps < min_steps or len(self.episodes) < LEARNED_WINDOW:
            return False
        tail = self.episodes[-LEARNED_WINDOW:]
        return all(e["failures"] <= LEARNED_MAX_FAILURES for e in tail)


def read_columns(info: dict[str, Any], columns: tuple[tuple[str, str, bool], ...]) -> dict[str, Any]:
    """The episode totals named by ``columns`` from the info of an episode's last step."""
    return {col: int(info[key]) if count else float(info[key]) for col, key, count in columns}


def _make_callback_class():  # SB3 imported lazily so that this module imports fast in the pool parent
    from stable_baselines3.common.callbacks import BaseCallback

    class EpisodeMetricsCallback(BaseCallback):
        """SB3 callback feeding an :class:`EpisodeRecorder` from ``self.locals`` at every step, and
        stopping learning once the robot has learned (when the phase asks for it)."""

        def __init__(
            self, recorder: EpisodeRecorder, phase: Phase, steps_before: int, units_before: int | None = None
        ) -> None:
            super().__init__(verbose=0)
            self.recorder = recorder
            self.units_before = units_before
            self.phase = phase
            self.steps_before = steps_before

        def _on_training_start(self) -> None:
            self.recorder.start(self.units_before)

        def _on_step(self) -> bool:
            phase_steps = self.num_timesteps - self.steps_before
            self.recorder.step(
                self.locals["rewards"], self.locals["dones"], self.locals["infos"], phase_steps
            )
            if self.phase.until_learned:
                return not self.recorder.learned(self.phase.min_steps, phase_steps)
            return True

    return EpisodeMetricsCallback


# --------------------------------------------------------------------------------------------------
# Settings
# --------------------------------------------------------------------------------------------------


def zoo_hyperparams(algo: str, env_id: str, conf: str | None = None) -> tuple[dict[str, Any], int, str]:
    """Read a baseline's settings for ``env_id`` from the shipped RL-Zoo YAML file
    ``sb3_cq/zoo/hyperparams/<algo>.yml`` and preprocess them as rl_zoo3 2.9 does
    (``ExperimentManager._preprocess_hyperparams``: ``lin_<x>`` schedules, ``policy_kwargs`` strings,
    list ``train_freq`` to tuple), dropping the zoo-only keys.

    Returns (the entry's constructor settings as the YAML writes them, n_envs, source file); they are
    preprocessed when the model is built, so a spec stays plain, printable data.
    """
    import yaml

    from sb3_cq.zoo import ZOO_ONLY_KEYS, config_file

    path = config_file(algo, conf)
    if not path.exists():
        raise FileNotFoundError(f"no RL-Zoo hyperparameter file for {algo!r}: {path} does not exist")
    with path.open() as fh:
        table = yaml.safe_load(fh)
    if env_id not in table:
        raise KeyError(f"{path} has no entry for {env_id!r} (entries: {sorted(table)})")
    raw = dict(table[env_id])
    n_envs = int(raw.get("n_envs", 1))
    kwargs = {k: v for k, v in raw.items() if k not in ZOO_ONLY_KEYS}
    return kwargs, n_envs, str(path.relative_to(HYPERPARAMS_DIR.parent.parent.parent))


def _preprocess_like_zoo(kwargs: dict[str, Any]) -> dict[str, Any]:
    from rl_zoo3 import exp_manager

    out = exp_manager.ExperimentManager._preprocess_schedules(dict(kwargs))
    if isinstance(out.get("train_freq"), list):
        out["train_freq"] = tuple(out["train_freq"])
    for key in ("policy_kwargs", "replay_buffer_kwargs"):
        if isinstance(out.get(key), str):
            # The zoo evaluates these strings in its own module namespace; do exactly the same.
            out[key] = eval(out[key], vars(exp_manager))
    return out


# --------------------------------------------------------------------------------------------------
# Executing a run
# --------------------------------------------------------------------------------------------------


def _import_envs() -> None:
    import wallfollow  # noqa: F401  (registers the env ids)


def is_gym_task(env_id: str) -> bool:
    """A standard Gymnasium task (one with a safety count), not one of the wallfollow envs."""
    from benchmarks.safety import SAFETY

    return env_id in SAFETY


def reflex_of(env):
    """The reflex an agent starts from: the wallfollow env's own ``reflex``, or the one sb3_cq ships
    for a Gymnasium task (``sb3_cq.reflex_for``)."""
    own = getattr(env.unwrapped, "reflex", None)
    if own is not None:
        return own
    from sb3_cq import reflex_for

    return reflex_for(env.unwrapped.spec.id)


def _residual_scale(spec: RunSpec) -> float:
    from sb3_cq.residual import DEFAULT_SCALE

    return float(dict(spec.extra).get("residual_scale", DEFAULT_SCALE))


def _wrap_residual(env, scale: float):
    """Residual SAC's env: SAC's action is a correction of the reflex (residual learning)."""
    from sb3_cq.residual import ResidualReflexWrapper

    return ResidualReflexWrapper(env, reflex_of(env), scale=scale)


def _wrapper_of(spec: RunSpec):
    """The gymnasium wrapper that is part of the agent (training and evaluation envs), or None."""
    if spec.algo != "residual_sac":
        return None
    return functools.partial(_wrap_residual, scale=_residual_scale(spec))


def _make_vec_env(env_id: str, n_envs: int, seed: int, env_kwargs=(), wrapper=None):
    from stable_baselines3.common.env_util import make_vec_env

    _import_envs()
    return make_vec_env(env_id, n_envs=n_envs, seed=seed, env_kwargs=dict(env_kwargs), wrapper_class=wrapper)


def _build_model(spec: RunSpec, env):
    kwargs = spec.kwargs()
    if spec.algo == "caq":
        from sb3_cq import ContinuousActionQ

        policy = kwargs.pop("policy", "ITPMPolicy")  # the zoo's tuned settings name it
        return ContinuousActionQ(policy, env, seed=spec.seed, verbose=0, **kwargs)
    from stable_baselines3 import DQN, PPO, SAC

    cls = {"dqn": DQN, "ppo": PPO, "sac": SAC, "residual_sac": SAC}[spec.algo]
    policy = kwargs.pop("policy", "MlpPolicy")
    return cls(policy, env, seed=spec.seed, verbose=0, device="cpu", **_preprocess_like_zoo(kwargs))


class _ReflexModel:
    """The reflex-only agent behind the ``predict`` interface (:func:`reflex_of` its env)."""

    def __init__(self, env) -> None:
        self.env = env
        self.reflex = reflex_of(env.envs[0])
        self.num_timesteps = 0

    def predict(self, obs, deterministic: bool = True):
        action = self.reflex(obs)
        return np.asarray(action), None

    def set_env(self, env) -> None:
        self.env = env
        self.reflex = reflex_of(env.envs[0])

    def learn(self, total_timesteps: int, callback, reset_num_timesteps: bool = True):
        """No learning: drive the env with the reflex and feed the same callback."""
        env = self.env
        obs = env.reset()
        callback.init_callback(self)  # type: ignore[arg-type]
        callback.on_training_start(locals(), globals())
        for _ in range(total_timesteps):
            actions, _ = self.predict(obs)
            if env.action_space.shape == ():
                actions = np.asarray(actions).reshape(env.num_envs)
            else:
                actions = np.asarray(actions).reshape(env.num_envs, *env.action_space.shape)
            new_obs, rewards, dones, infos = env.step(actions)
            self.num_timesteps += env.num_envs
            callback.update_locals({"rewards": rewards, "dones": dones, "infos": infos})
            if not callback.on_step():
                break
            obs = new_obs
        callback.on_training_end()
        return self

    # SB3's BaseCallback.init_callback reads these
    def get_env(self):
        return self.env

    logger = None


@dataclass
class Agent:
    """What :func:`execute_run` learns and evaluates: the model, its training env, and how to read it.

    :param model: an SB3-style model (``learn``, ``predict``, ``set_env``, ``num_timesteps``)
    :param env: the training VecEnv of the first phase
    :param make_env: the training VecEnv of a later phase (phase, its index)
    :param wrapper: the gymnasium wrapper of every env of the run, the evaluation env's included (the
        agent's own part, e.g. a residual correction, and a task's safety counter), or None
    :param columns: what each episode records (:data:`WALLFOLLOW_COLUMNS`, or a task's safety counts)
    :param monitor_reward: episode returns from the ``Monitor`` (the env's reward, not a normalised one)
    """

    model: Any
    env: Any
    make_env: Callable[[Phase, int], Any]
    wrapper: Callable | None = None
    columns: tuple[tuple[str, str, bool], ...] = WALLFOLLOW_COLUMNS
    monitor_reward: bool = False


def _wallfollow_agent(spec: RunSpec) -> Agent:
    wrapper = _wrapper_of(spec)

    def make_env(phase: Phase, index: int):
        return _make_vec_env(phase.env_id, spec.n_envs, spec.seed + 100 * index, phase.env_kwargs, wrapper)

    env = make_env(spec.phases[0], 0)
    model = _ReflexModel(env) if spec.algo == "reflex" else _build_model(spec, env)
    return Agent(model, env, make_env, wrapper)


def build_agent(spec: RunSpec) -> Agent:
    if is_gym_task(spec.phases[0].env_id):
        from benchmarks.gym_agents import gym_agent

        return gym_agent(spec)
    return _wallfollow_agent(spec)


def _itpm_of(model):
    policy = getattr(model, "policy", None)
    return getattr(policy, "itpm", None)


def _mean_degree(itpm) -> float:
    if itpm is None or itpm.n_units == 0:
        return float("nan")
    return 2.0 * len(itpm.edges) / itpm.n_units


def observation_filter(model) -> Callable[[np.ndarray], np.ndarray] | None:
    """The training env's ``VecNormalize`` observation normalisation, frozen (its statistics no longer
    updated), for evaluating a model that learned on normalised observations; None without one."""
    from stable_baselines3.common.vec_env import VecNormalize, unwrap_vec_normalize

    env = model.get_env()
    norm = unwrap_vec_normalize(env) if env is not None else None
    if not isinstance(norm, VecNormalize):
        return None
    norm.training = False
    return norm.normalize_obs


#: The ``info`` key of the env's own episode statistics in :func:`evaluate` (gymnasium's
#: ``RecordEpisodeStatistics`` under the agent's wrappers).
ENV_EPISODE = "env_episode"


def evaluate(
    model,
    env_id: str,
    seeds: list[int],
    env_kwargs=(),
    wrapper=None,
    columns: tuple[tuple[str, str, bool], ...] = WALLFOLLOW_COLUMNS,
) -> list[dict[str, Any]]:
    """Deterministic evaluation: one episode per seed, actions from ``model.predict(deterministic=True)``
    on ``gymnasium.make(env_id, **env_kwargs)`` (wrapped by ``wrapper`` when the agent includes one, as
    residual SAC's correction of the reflex does; the observations normalised with the training env's
    frozen ``VecNormalize`` statistics when it had one). The return is the env's own reward summed over
    its steps, recorded under the agent's wrappers (one of which may change the learner's reward, as
    ``sb3_cq.AffineReward`` does). Never changes the model (the algorithm contract: predict() learns
    nothing)."""
    import gymnasium as gym

    _import_envs()
    out = []
    env = gym.wrappers.RecordEpisodeStatistics(gym.make(env_id, **dict(env_kwargs)), stats_key=ENV_EPISODE)
    if wrapper is not None:
        env = wrapper(env)
    normalize = observation_filter(model)
    for k, seed in enumerate(seeds):
        obs, _ = env.reset(seed=seed)
        done, info = False, {}
        while not done:
            action, _ = model.predict(normalize(obs) if normalize else obs, deterministic=True)
            if isinstance(env.action_space, gym.spaces.Discrete):
                action = int(np.asarray(action).reshape(()))
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        reward = float(info[ENV_EPISODE]["r"])
        row = {"eval_episode": k, "eval_seed": int(seed), "reward": reward, **read_columns(info, columns)}
        out.append(row)
    env.close()
    return out


def eval_seeds(spec: RunSpec) -> list[int]:
    """Evaluation seeds, disjoint from every training seed (training uses seed .. seed + n_envs - 1)."""
    return [1_000_003 + 1_000 * spec.seed + k for k in range(spec.eval_episodes)]


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """A short hash of the environment's and the algorithm's source and data files, so that a report
    can tell whether all of its runs used the same code (runs may be collected over several sessions)."""
    import hashlib

    import wallfollow

    import sb3_cq

    h = hashlib.sha256()
    for pkg in (wallfollow, sb3_cq):
        root = Path(pkg.__file__).resolve().parent
        for f in sorted(root.rglob("*")):
            if f.suffix in (".py", ".json", ".yml") and "__pycache__" not in f.parts:
                h.update(str(f.relative_to(root)).encode())
                h.update(f.read_bytes())
    return h.hexdigest()[:12]


def _phase_row(recorder: EpisodeRecorder, steps_done: int, seconds: float) -> dict[str, Any]:
    """A phase's summary: its steps and time, steps to "learned" (wallfollow), and each count's total."""
    learned_at, learned_wall = float("nan"), float("nan")
    if any(c == "failures" for c, _, _ in recorder.columns):
        failures = [e["failures"] for e in recorder.episodes]
        ends = [e["steps"] for e in recorder.episodes]
        learned_at = steps_to_learned(failures, ends, LEARNED_MAX_FAILURES, LEARNED_WINDOW)
        if np.isfinite(learned_at):
            learned_wall = next(e["wall_time"] for e in recorder.episodes if e["steps"] == learned_at)
    row = {
        "steps": steps_done,
        "learn_seconds": seconds,
        "steps_per_second": steps_done / seconds if seconds > 0 else float("nan"),
        "steps_to_learned": learned_at,
        "wall_to_learned": learned_wall,
    }
    for col, _, count in recorder.columns:
        if count:
            row[f"cum_{col}"] = int(sum(e[col] for e in recorder.episodes))
    if recorder.monitor_reward:  # a Gymnasium task: its return while learning, over its episodes
        rewards = [e["reward"] for e in recorder.episodes]
        row["mean_return"] = float(np.mean(rewards)) if rewards else float("nan")
        row["episodes"] = len(rewards)
    return row


def execute_run(spec: RunSpec) -> dict[str, Any]:
    """Run one spec end to end and return plain data:

    ``summary`` (one dict), ``episodes`` (one dict per training episode, all phases), ``evaluation``
    (one dict per evaluation episode), ``trajectory`` (list of (x, y, heading) of the last training
    episode, when asked).
    """
    import torch

    torch.set_num_threads(1)
    version = code_version()  # of the code this process imported (hashed once, at its first run)
    callback_cls = _make_callback_class()
    run_t0 = time.perf_counter()
    agent = build_agent(spec)
    model, env = agent.model, agent.env
    episodes: list[dict[str, Any]] = []
    phase_rows: dict[str, Any] = {}
    trajectory: list[tuple[float, float, float]] = []
    steps_before = 0
    learn_seconds_total = 0.0
    for index, phase in enumerate(spec.phases):
        if index > 0:
            previous, env = env, agent.make_env(phase, index)
            model.set_env(env)
            previous.close()
        recorder = EpisodeRecorder(
            spec.n_envs, phase.name, spec.record_trajectory, agent.columns, agent.monitor_reward
        )
        itpm_ref = model
        recorder.n_units = lambda m=itpm_ref: _itpm_of(m).n_units if _itpm_of(m) is not None else None
        steps_before = int(model.num_timesteps)
        callback = callback_cls(recorder, phase, steps_before, recorder.n_units())
        t0 = time.perf_counter()
        model.learn(phase.steps, callback=callback, reset_num_timesteps=False)
        seconds = time.perf_counter() - t0
        learn_seconds_total += seconds
        phase_rows[phase.name] = _phase_row(recorder, int(model.num_timesteps) - steps_before, seconds)
        episodes.extend(recorder.episodes)
        if spec.record_trajectory:
            trajectory = recorder.last_trajectory
    last = spec.phases[-1]
    evaluation = (
        evaluate(model, last.env_id, eval_seeds(spec), last.env_kwargs, agent.wrapper, agent.columns)
        if spec.eval_episodes
        else []
    )
    env.close()
    itpm = _itpm_of(model)
    summary: dict[str, Any] = {
        "run_id": spec.run_id,
        "algo": spec.algo,
        "group": spec.group,
        "budget": spec.budget,
        "seed": spec.seed,
        "env_id": spec.phases[-1].env_id,
        "n_envs": spec.n_envs,
        "learn_seconds": learn_seconds_total,
        "run_seconds": time.perf_counter() - run_t0,
        "n_units": float(itpm.n_units) if itpm is not None else float("nan"),
        "mean_degree": _mean_degree(itpm),
        "pid": os.getpid(),
        "code_version": version,
    }
    for name, row in phase_rows.items():
        for key, value in row.items():
            summary[f"{name}/{key}"] = value
    if evaluation:
        for key in ("reward", *(c for c, _, _ in agent.columns)):
            summary[f"eval/{key}"] = float(np.mean([e[key] for e in evaluation]))
    return {
        "summary": summary,
        "episodes": [{"run_id": spec.run_id, **e} for e in episodes],
        "evaluation": [{"run_id": spec.run_id, **e} for e in evaluation],
        "trajectory": [
            {"run_id": spec.run_id, "t": t, "x": p[0], "y": p[1], "heading": p[2]}
            for t, p in enumerate(trajectory)
        ],
        "spec": spec_to_dict(spec),
    }


def spec_to_dict(spec: RunSpec) -> dict[str, Any]:
    d = asdict(spec)
    d["run_id"] = spec.run_id
    d["hyperparams"] = {k: _plain(v) for k, v in spec.hyperparams}
    d["extra"] = {k: _plain(v) for k, v in spec.extra}
    return d


def _plain(value: Any) -> Any:
    if isinstance(value, (int, float, str, bool)) or value is None:
        return value
    return repr(copy.copy(value))
