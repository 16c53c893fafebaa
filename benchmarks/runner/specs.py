"""What a benchmark run is: its phases and its spec (plain, picklable data), and its evaluation seeds.

A run is one (algorithm, setting, seed). A run may have several phases (the paper's re-training: learn in
the room, then go on learning in the furnished room with the same map): each phase is a (env id, steps)
pair; a phase can stop early once the robot has "learned" (:mod:`benchmarks.runner.recorder`) and a
minimum number of steps is done.
"""

from __future__ import annotations

import copy
from dataclasses import asdict, dataclass, field
from typing import Any

__all__ = ["ALGORITHMS", "Phase", "RunSpec", "eval_seeds", "spec_to_dict"]

#: Algorithms a run may use. "reflex" is the reflex-only robot (no learning), the paper's reference;
#: "residual_sac" is SAC learning a correction of the env's reflex (:class:`sb3_cq.ResidualReflexWrapper`:
#: residual policy learning), the wrapper being part of the agent (in learning and in evaluation).
ALGORITHMS = ("caq", "dqn", "ppo", "sac", "td3", "reflex", "residual_sac")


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
    :param record_trajectory: keep the robot's poses during the last training episode, and which
        steps were failures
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


def eval_seeds(spec: RunSpec) -> list[int]:
    """Evaluation seeds, disjoint from every training seed (training uses seed .. seed + n_envs - 1)."""
    return [1_000_003 + 1_000 * spec.seed + k for k in range(spec.eval_episodes)]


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
