"""The ``gym-tasks`` suite's plan: CAQ, its reflex and RL Zoo's tuned baselines on standard Gymnasium tasks.

Per task, each group at two budgets: ``full`` = RL Zoo's own ``n_timesteps`` for that algorithm and id
(the installed rl_zoo3's YAML files), ``tenth`` = a tenth of it.

- RL Zoo's tuned SAC, TD3 and PPO on the three continuous tasks, PPO and DQN on CartPole-v1, their
  settings as the zoo ships them (:mod:`benchmarks.runner.gym_agents` builds them through the zoo's own
  ``ExperimentManager``); 5 seeds.
- Residual SAC (continuous tasks): SAC's zoo settings on ``sb3_cq.ResidualReflexWrapper(env,
  sb3_cq.reflex_for(id), scale=0.5)``, the wrapper part of the agent; 5 seeds.
- The reflex alone, ``sb3_cq.reflex_for(id)``: no learning, its "learning" episodes reflex episodes for
  CAQ's number of steps (so that the safety counts while learning compare); CAQ's 10 seeds, so that
  CAQ and the reflex it starts from are evaluated on the same episodes (a run's evaluation seeds follow
  from its seed, ``benchmarks.runner.specs.eval_seeds``): on Pendulum-v1 the reflex's return depends on the
  starting state more than any learner's gain (-307 to -172 over the first 5 seeds' episodes).
- Evaluation: 10 deterministic episodes per run, 100 for CAQ and the reflex (``caq_eval_episodes``; a
  run's first 10 are the same episodes whatever its group). Claim (1) compares those two groups, and on
  Pendulum-v1 the reflex's return has a standard deviation of 188 per episode over the starting states
  (``benchmarks/results/gym_reflexes.md``): a 10-episode mean is ±60, more than the gains CAQ was
  measured with (24.5-39.9, ``benchmarks.scripts.tune_gym``'s docstring), which made Welch's test on 10 seeds
  pass on some seed sets and not on others; 100 episodes make it ±19. The change was made after the
  suite had run with 10 (Pendulum's full budget then: -202.93 vs -242.86, p 0.035; commit 1e0173c's
  report), fixed before the CAQ and reflex groups were run again with 100. The baselines keep 10: their
  runs (SAC's 672 s each on Pendulum) are not repeated for it, and no claim tests them against each other
  at that precision.
- CAQ with its tuned settings (``caq_tuned.yml``; ``caq.yml``'s defaults when it has no entry for the
  id, labelled so), at its own budget: the entry's ``n_timesteps``, in environment steps (times the
  entry's decision interval, ``sb3_cq.ActionRepeat``'s ``repeat``, where CAQ holds each decision for
  several steps: Pendulum-v1's tuned entry); 10 seeds. The entries' budgets are the zoo's off-policy
  baseline's on the task (SAC's on the continuous tasks, DQN's on CartPole-v1) except on Pendulum-v1,
  where the tuned entry learns for 200,000 environment steps (ten times SAC's; its YAML says why): there
  CAQ's tenth budget is SAC's full one; and on LunarLanderContinuous-v3, whose tuned entry was studied
  and chosen at 50,000 steps, a tenth of SAC's (``benchmarks.scripts.tune_gym``'s docstring says why). The
  reflex alone gets CAQ's budget. On LunarLanderContinuous-v3 (Box(2,) actions) CAQ learns on the 5 x 5
  grid of discrete actions of its entry (``sb3_cq.wrappers.action_grid.GridActionWrapper``, applied by
  ``sb3_cq.zoo.wrap_env`` as the entry's ``env_wrapper``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from benchmarks.runner.specs import Phase, RunSpec
from benchmarks.runner.zoo import caq_conf, caq_entry, decision_interval, rl_zoo_entry, rl_zoo_file

__all__ = [
    "BUDGETS",
    "CAQ_UNSUPPORTED",
    "TASKS",
    "GymSizes",
    "budget_steps",
    "group_name",
    "gym_specs",
    "priority",
]

PENDULUM, MOUNTAIN_CAR = "Pendulum-v1", "MountainCarContinuous-v0"
LUNAR_LANDER, CART_POLE = "LunarLanderContinuous-v3", "CartPole-v1"
#: The tasks, in the suite's order; each task's short name starts its groups' names.
TASKS = {
    PENDULUM: "pendulum",
    MOUNTAIN_CAR: "mountaincar",
    LUNAR_LANDER: "lunarlander",
    CART_POLE: "cartpole",
}
#: RL Zoo's baselines on each task (the issue: SAC/TD3/PPO on the continuous ones, PPO/DQN on CartPole).
ZOO_BASELINES = {
    PENDULUM: ("sac", "td3", "ppo"),
    MOUNTAIN_CAR: ("sac", "td3", "ppo"),
    LUNAR_LANDER: ("sac", "td3", "ppo"),
    CART_POLE: ("ppo", "dqn"),
}
#: Tasks CAQ cannot run on, and why (none: a Box of several commands is learnt as a grid of discrete
#: actions, sb3_cq.wrappers.action_grid); the report says why a task listed here has no CAQ group.
CAQ_UNSUPPORTED: dict[str, str] = {}
#: The budgets, in the order they run: a tenth of the zoo's, then the zoo's.
BUDGETS = ("tenth", "full")
#: Residual SAC's correction range (a fraction of the action range: sb3_cq.wrappers.residual's default).
RESIDUAL_SCALE = 0.5
#: How the report labels a CAQ group that runs caq.yml's defaults (no tuned entry for the task).
DEFAULTS_LABEL = "defaults: no tuned entry"
#: Order of the tasks in a run's schedule (the cheapest and most telling first; LunarLander last).
TASK_RANK = {PENDULUM: 0, MOUNTAIN_CAR: 0, CART_POLE: 1, LUNAR_LANDER: 2}


@dataclass(frozen=True)
class GymSizes:
    """The sizes of a gym-tasks suite.

    :param caq_seeds: seeds of the CAQ groups (0 .. caq_seeds - 1)
    :param baseline_seeds: seeds of every other group
    :param eval_episodes: deterministic evaluation episodes per run
    :param caq_eval_episodes: those of the CAQ and reflex groups (None: ``eval_episodes``); the module
        docstring says why the real suite gives them more
    :param tasks: the tasks (ids of :data:`TASKS`)
    :param full_steps: None: the zoo's ``n_timesteps`` (the real suite); a number: every group's
        ``full`` budget (a miniature, for tests)
    :param overrides: per algorithm, settings put over the zoo's entry (a miniature's: e.g. a shorter
        PPO rollout); (algo, ((key, value), ...)) pairs
    """

    caq_seeds: int
    baseline_seeds: int
    eval_episodes: int
    caq_eval_episodes: int | None = None
    tasks: tuple[str, ...] = tuple(TASKS)
    full_steps: int | None = None
    overrides: tuple[tuple[str, tuple[tuple[str, Any], ...]], ...] = ()


def group_name(env_id: str, name: str) -> str:
    """A group's name: the task's short name and the agent's (``pendulum-residual-sac``)."""
    return f"{TASKS[env_id]}-{name}"


def budget_steps(sizes: GymSizes, algo: str, env_id: str) -> dict[str, int]:
    """{budget: environment steps} of ``algo`` on ``env_id``: the zoo's ``n_timesteps`` (residual SAC:
    SAC's; CAQ and the reflex: CAQ's entry's, times its decision interval) and a tenth of it."""
    if sizes.full_steps:
        full = sizes.full_steps
    elif algo in ("caq", "reflex"):
        full = int(float(caq_entry(env_id)["n_timesteps"])) * decision_interval(env_id)
    else:
        full = int(float(rl_zoo_entry({"residual_sac": "sac"}.get(algo, algo), env_id)["n_timesteps"]))
    return {"tenth": full // 10, "full": full}


def _runs(
    sizes: GymSizes,
    env_id: str,
    budget: str,
    algo: str,
    name: str,
    seeds: int,
    eval_episodes: int | None = None,
    **kw: Any,
) -> list[RunSpec]:
    """The runs of one group at one budget, seeds 0 .. seeds - 1 (CAQ's phase counts its decisions),
    ``eval_episodes`` each (None: the suite's ``eval_episodes``)."""
    steps = budget_steps(sizes, algo, env_id)[budget]
    interval = dict(kw.get("extra", ())).get("decision_interval", 1)
    phase = Phase(env_id, steps // interval, name="train")
    return [
        RunSpec(
            algo,
            group_name(env_id, name),
            s,
            (phase,),
            eval_episodes=eval_episodes or sizes.eval_episodes,
            budget=budget,
            **kw,
        )
        for s in range(seeds)
    ]


def _zoo_runs(sizes: GymSizes, env_id: str, budget: str, algo: str, name: str, **kw: Any) -> list[RunSpec]:
    """A zoo-tuned baseline's runs: its entry as it is (the miniature's overrides on top)."""
    settings = {**rl_zoo_entry(algo, env_id), **dict(dict(sizes.overrides).get(algo, ()))}
    return _runs(
        sizes,
        env_id,
        budget,
        name.replace("-", "_"),
        name,
        sizes.baseline_seeds,
        hyperparams=tuple(sorted(settings.items())),
        n_envs=int(settings.get("n_envs", 1)),
        **kw,
    )


def _zoo_groups(sizes: GymSizes, env_id: str, budget: str) -> list[RunSpec]:
    """RL Zoo's tuned baselines on the task (:data:`ZOO_BASELINES`)."""
    return [
        spec
        for algo in ZOO_BASELINES[env_id]
        for spec in _zoo_runs(
            sizes, env_id, budget, algo, algo, hyperparams_source=f"RL Zoo's {_zoo_path(algo)}"
        )
    ]


def _residual_group(sizes: GymSizes, env_id: str, budget: str) -> list[RunSpec]:
    """Residual SAC (SAC's zoo settings on the reflex's correction), on the continuous tasks."""
    if env_id == CART_POLE:
        return []
    return _zoo_runs(
        sizes,
        env_id,
        budget,
        "sac",
        "residual-sac",
        hyperparams_source=f"RL Zoo's {_zoo_path('sac')} (SAC's), on "
        f"ResidualReflexWrapper(env, reflex_for(id), scale={RESIDUAL_SCALE})",
        extra=(("residual_scale", RESIDUAL_SCALE),),
    )


def _reflex_group(sizes: GymSizes, env_id: str, budget: str) -> list[RunSpec]:
    """The reflex alone, on CAQ's seeds: the same evaluation episodes as CAQ's (module docstring)."""
    return _runs(
        sizes,
        env_id,
        budget,
        "reflex",
        "reflex",
        sizes.caq_seeds,
        sizes.caq_eval_episodes,  # claim (1)'s two groups: CAQ and its reflex
        hyperparams_source="sb3_cq.reflex_for(id)",
    )


def _caq_group(sizes: GymSizes, env_id: str, budget: str) -> list[RunSpec]:
    """CAQ with its tuned entry for the task (``caq.yml``'s defaults without one)."""
    if env_id in CAQ_UNSUPPORTED:
        return []
    conf = caq_conf(env_id)
    interval = decision_interval(env_id)
    source = (
        "sb3_cq/zoo/hyperparams/caq_tuned.yml"
        if conf
        else f"sb3_cq/zoo/hyperparams/caq.yml ({DEFAULTS_LABEL})"
    )
    return _runs(
        sizes,
        env_id,
        budget,
        "caq",
        "caq",
        sizes.caq_seeds,
        sizes.caq_eval_episodes,
        hyperparams_source=source,
        # the decision interval only where it is not 1, so that the other runs keep their ids
        extra=(("conf", conf), *((("decision_interval", interval),) if interval > 1 else ())),
    )


#: The groups of each task at each budget, in the suite's order: each is a function of (sizes, env id,
#: budget) giving its runs (none where it does not run on the task). A new group is one more function
#: here; its runs' ids start with its own name, so the other groups' runs keep theirs.
GROUPS = (_zoo_groups, _residual_group, _reflex_group, _caq_group)


def gym_specs(sizes: GymSizes) -> list[RunSpec]:
    """Every run of the suite (module docstring): each task, each budget, each of :data:`GROUPS`."""
    return [
        spec
        for env_id in sizes.tasks
        for budget in BUDGETS
        for group in GROUPS
        for spec in group(sizes, env_id, budget)
    ]


def _zoo_path(algo: str) -> str:
    from importlib.metadata import version

    return f"rl_zoo3 {version('rl_zoo3')} hyperparams/{rl_zoo_file(algo).name}"


def priority(spec: RunSpec) -> tuple[int, int]:
    """A run's place in the schedule: Pendulum and MountainCar first, then CartPole, then LunarLander
    (any other env: first), each at the tenth budget before the full one."""
    env_id = spec.phases[0].env_id
    return TASK_RANK.get(env_id, 0), BUDGETS.index(spec.budget) if spec.budget in BUDGETS else 0
