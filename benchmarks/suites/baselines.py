"""The ``baselines`` suite: CAQ (continuous, discounted; Table 1 and tuned) against SB3's DQN, PPO, SAC and
residual SAC with the shipped RL-Zoo settings, in the room, at two budgets.

DQN runs on WallFollowingDiscrete-v1, PPO and SAC on the Box one; residual SAC is SAC learning a
correction of the reflex (``sb3_cq.ResidualReflexWrapper``); the reflex alone is the reference line.
The groups are :func:`baseline_groups`' list, in the order they were added: a new group is one more
:class:`Group` at its end, so that the groups before it keep their run ids and a ``--resume`` adds it
without touching them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from benchmarks.runner.specs import Phase, RunSpec
from benchmarks.runner.zoo import search_trial, zoo_hyperparams
from benchmarks.runner.zoo import tune_caq_choice as tuned_choice
from benchmarks.suites.paper import ROOM

__all__ = [
    "BASELINE_ENVS",
    "RESIDUAL_SCALE",
    "TUNED_GROUP",
    "BaselineSizes",
    "Group",
    "baseline_groups",
    "baseline_specs",
    "tune_caq_choice",
]

ROOM_DISCRETE = "WallFollowingDiscrete-v1"

#: Baselines: algorithm -> env id (the issue: DQN on the discrete-action room, PPO and SAC on the Box one).
BASELINE_ENVS = {"dqn": ROOM_DISCRETE, "ppo": ROOM, "sac": ROOM}

#: Residual SAC's correction range (a fraction of the action range: sb3_cq.wrappers.residual's default).
RESIDUAL_SCALE = 0.5


@dataclass(frozen=True)
class BaselineSizes:
    caq_seeds: int
    baseline_seeds: int
    budgets: tuple[tuple[str, int], ...]
    eval_episodes: int


@dataclass(frozen=True)
class Group:
    """One group of the suite: the same runs at every budget, seeds 0 .. ``seeds`` - 1.

    :param algo: the algorithm (:data:`benchmarks.runner.specs.ALGORITHMS`)
    :param name: the group's name (its runs' ids start with it)
    :param seeds: how many seeds
    :param env_id: the env it learns on (the room)
    :param hyperparams: its settings, sorted (name, value) pairs
    :param n_envs: its training envs
    :param source: where the settings come from (the report's settings table)
    :param extra: what else the run needs, sorted (name, value) pairs
    """

    algo: str
    name: str
    seeds: int
    env_id: str = ROOM
    hyperparams: tuple[tuple[str, Any], ...] = ()
    n_envs: int = 1
    source: str = ""
    extra: tuple[tuple[str, Any], ...] = ()


#: The group of the shipped ``-conf tuned`` entry since issue 20's round 34 (search #70 with κ = 0);
#: ``caq-tuned-26`` keeps the runs of search #70 as round 26 shipped it, ``caq-tuned`` those of the entry
#: before it (tune_caq's trial caq-furnished-v1-f#57).
TUNED_GROUP = "caq-tuned-34"
#: The group of search #70 as round 26 shipped it (the shipped entry until round 34)
SEARCH_70_GROUP = "caq-tuned-26"


def search_70_settings() -> tuple[dict[str, Any], str]:
    """The settings the ``caq-tuned-26`` group ran with: search #70 as round 26 shipped it, read from its
    search's record (``benchmarks.runner.zoo.search_trial``), in the entry's continuous mode; and their
    source, as the group's runs name it."""
    settings = {"policy": "ITPMPolicy", "action_mode": "continuous", "reward_mode": "discounted"}
    return {**settings, **search_trial(22, 70)}, zoo_hyperparams("caq", ROOM, conf="tuned")[2]


def tune_caq_choice() -> tuple[dict[str, Any], str]:
    """The settings the ``caq-tuned`` group ran with: tune_caq's choice as its report records it
    (``benchmarks.runner.zoo.tune_caq_choice``; caq_tuned.yml's wall-following entries held it until round
    26, its discrete ones until round 32), in continuous mode, in the order the YAML entry gave them; and
    their source, as the group's runs name it."""
    _, params = tuned_choice()
    settings = {"policy": "ITPMPolicy", "action_mode": "continuous", "reward_mode": "discounted"}
    source = f"{zoo_hyperparams('caq', ROOM, conf='tuned')[2]} (tune_caq's choice, before round 26)"
    return {**settings, **dict(sorted(params.items()))}, source


def baseline_groups(sizes: BaselineSizes) -> list[Group]:
    """The suite's groups, in the order they were added (module docstring)."""
    before, before_source = tune_caq_choice()
    search_70, search_70_source = search_70_settings()
    tuned, _, tuned_source = zoo_hyperparams("caq", ROOM, conf="tuned")
    sac, sac_envs, sac_source = zoo_hyperparams("sac", ROOM)
    table1 = (("action_mode", "continuous"), ("reward_mode", "discounted"))
    groups = [
        Group("caq", "caq", sizes.caq_seeds, hyperparams=table1, source="Table 1 (constructor defaults)"),
        # the reflex-only robot CAQ starts from, as a reference line (it does not learn)
        Group("reflex", "reflex", sizes.baseline_seeds, source="the env's reflex"),
    ]
    for algo, env_id in BASELINE_ENVS.items():
        kwargs, n_envs, source = baseline_settings(algo, env_id)
        settings = tuple(sorted(kwargs.items()))
        groups.append(Group(algo, algo, sizes.baseline_seeds, env_id, settings, n_envs, source))
    # Added after the first baselines runs: new groups only (module docstring).
    groups += [
        Group(
            "caq",
            "caq-tuned",
            sizes.caq_seeds,
            hyperparams=tuple(sorted(before.items())),
            source=before_source,
        ),
        Group(
            "residual_sac",
            "residual-sac",
            sizes.baseline_seeds,
            hyperparams=tuple(sorted(sac.items())),
            n_envs=sac_envs,
            source=f"{sac_source} (SAC's), on ResidualReflexWrapper(scale={RESIDUAL_SCALE})",
            extra=(("residual_scale", RESIDUAL_SCALE),),
        ),
        # added with issue 20's round 26: search #70, the shipped entry until round 34
        Group(
            "caq",
            SEARCH_70_GROUP,
            sizes.caq_seeds,
            hyperparams=tuple(sorted(search_70.items())),
            source=search_70_source,
        ),
        # added with issue 20's round 34: the shipped tuned entry (search #70 with κ = 0)
        Group(
            "caq", TUNED_GROUP, sizes.caq_seeds, hyperparams=tuple(sorted(tuned.items())), source=tuned_source
        ),
    ]
    return groups


def baseline_specs(sizes: BaselineSizes) -> list[RunSpec]:
    """Every run of the suite: each group at each budget (the short one first)."""
    groups = baseline_groups(sizes)
    return [
        RunSpec(
            g.algo,
            g.name,
            s,
            (Phase(g.env_id, steps, name="room"),),
            hyperparams=g.hyperparams,
            n_envs=g.n_envs,
            eval_episodes=sizes.eval_episodes,
            budget=budget,
            hyperparams_source=g.source,
            extra=g.extra,
        )
        for budget, steps in sizes.budgets
        for g in groups
        for s in range(g.seeds)
    ]


def baseline_settings(algo: str, env_id: str) -> tuple[dict[str, Any], int, str]:
    """The shipped RL-Zoo YAML entry, or SB3's own defaults (labelled so) when there is none."""
    try:
        return zoo_hyperparams(algo, env_id)
    except (FileNotFoundError, KeyError):
        return {"policy": "MlpPolicy"}, 1, "SB3 defaults (no shipped YAML entry)"
