"""The ``paper`` suite: the paper's section 4, with the v1 envs' "paper" reflex and again with the safe one,
and with each learner's settings from our own exploratory phase.

The reflex-only robot (both rooms), the four learners (figures 3, 4, 5, 7, trajectories of figure 6),
re-training in the furnished room after the room (figures 8 and 9) and learning the furnished room from
scratch (the shaping effect); Table 1's settings, 15 runs each, 40 episodes of 250 steps (10,000 steps).
Every experiment runs twice: with the v1 envs' "paper" reflex (groups ``reflex-room``, ...) and with
``reflex="safe"`` (the same groups with a ``-safe`` suffix), and a third time with the paper reflex and
each learner's settings from the exploratory phase that Table 1 came from, redone in our world
(:mod:`benchmarks.scripts.paper_explore`, its choices in ``paper_explored.yml`` beside this file; groups
with an ``-explored`` suffix; the re-training and shaping experiments use the continuous discounted
learner's). The groups' names are shared with the report that reads them (:mod:`benchmarks.report.paper`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from benchmarks.runner.specs import Phase, RunSpec

__all__ = [
    "EXPLORED_SUFFIX",
    "EXPLORED_YAML",
    "FURNISHED",
    "ROOM",
    "SAFE",
    "SAFE_SUFFIX",
    "VARIANTS",
    "PaperSizes",
    "explored_settings",
    "paper_specs",
    "variant_group",
]

ROOM = "WallFollowing-v1"
FURNISHED = "WallFollowingFurnished-v1"

#: The four learners of the paper (sections 3.1-3.3): (action_mode, reward_mode).
VARIANTS = (
    ("discrete", "discounted"),
    ("continuous", "discounted"),
    ("discrete", "average"),
    ("continuous", "average"),
)
#: The suffix of the paper suite's second column: the same experiments with the env's safe reflex.
SAFE_SUFFIX = "-safe"

#: The paper suite's second column: every experiment again with the env's "safe" reflex (the ``-v0``
#: ids' reflex, ~0.1 failures per episode in the room), groups named with SAFE_SUFFIX.
SAFE = (("reflex", "safe"),)

#: The suffix of the paper suite's third column: the paper reflex, each learner with its explored settings.
EXPLORED_SUFFIX = "-explored"
#: Each learner's settings from the exploratory phase (written by :mod:`benchmarks.scripts.paper_explore`).
EXPLORED_YAML = Path(__file__).with_name("paper_explored.yml")
#: Where Table 1's settings come from (the constructor's defaults).
TABLE_1 = "Table 1 (constructor defaults)"

Settings = dict[tuple[str, str], tuple[tuple[tuple[str, Any], ...], str]]


def explored_settings(path: Path = EXPLORED_YAML) -> Settings:
    """(action_mode, reward_mode) -> (its explored settings beyond the mode flags, where they came from)."""
    import yaml

    table = yaml.safe_load(path.read_text())
    out: Settings = {}
    for am, rm in VARIANTS:
        entry = table[f"{am}-{rm}"]
        source = f"the exploratory phase, trial {entry['trial']} (benchmarks/suites/{path.name})"
        out[(am, rm)] = (tuple(entry["settings"].items()), source)
    return out


def variant_group(action_mode: str, reward_mode: str) -> str:
    """The group of one of the four learners (``caq-continuous-discounted``)."""
    return f"caq-{action_mode}-{reward_mode}"


@dataclass(frozen=True)
class PaperSizes:
    seeds: int
    steps: int  # learning steps per experiment (the paper: 10,000 = 40 episodes)
    shaping_cap: int  # budget cap when learning the furnished room until "learned"
    eval_episodes: int


def paper_specs(sizes: PaperSizes) -> list[RunSpec]:
    """Every experiment of the paper's section 4 (seeds 0 .. seeds-1 for each), with the v1 envs' paper
    reflex, then all of them again with the safe reflex (groups suffixed ``-safe``), then again with the
    paper reflex and the explored settings (groups suffixed ``-explored``)."""
    return (
        _paper_specs(sizes)
        + _paper_specs(sizes, SAFE, SAFE_SUFFIX)
        + _paper_specs(sizes, suffix=EXPLORED_SUFFIX, settings=explored_settings())
    )


def _paper_specs(
    sizes: PaperSizes, env_kwargs: tuple = (), suffix: str = "", settings: Settings | None = None
) -> list[RunSpec]:
    """One column: ``settings`` gives each learner's settings beyond its mode flags (default: Table 1's)."""
    specs: list[RunSpec] = []
    seeds = range(sizes.seeds)

    def learner(action_mode: str, reward_mode: str) -> tuple[tuple[tuple[str, Any], ...], str]:
        extra, source = settings[(action_mode, reward_mode)] if settings else ((), TABLE_1)
        return (("action_mode", action_mode), ("reward_mode", reward_mode), *extra), source

    def phase(env_id: str, steps: int, **kw: Any) -> Phase:
        return Phase(env_id, steps, env_kwargs=env_kwargs, **kw)

    for env_id, group in ((ROOM, "reflex-room"), (FURNISHED, "reflex-furnished")):
        specs += [
            RunSpec(
                "reflex",
                group + suffix,
                s,
                (phase(env_id, sizes.steps, name="room" if env_id == ROOM else "furnished"),),
                eval_episodes=0,
                record_trajectory=True,
                hyperparams_source="the env's reflex",
            )
            for s in seeds
        ]
    for action_mode, reward_mode in VARIANTS:
        hp, source = learner(action_mode, reward_mode)
        specs += [
            RunSpec(
                "caq",
                variant_group(action_mode, reward_mode) + suffix,
                s,
                (phase(ROOM, sizes.steps, name="room"),),
                hyperparams=hp,
                eval_episodes=sizes.eval_episodes,
                record_trajectory=True,
                hyperparams_source=source,
            )
            for s in seeds
        ]
    best, best_source = learner("continuous", "discounted")
    # Figures 8-9: learn in the room, then re-train in the furnished room with the same map. The
    # furnished phase runs at least the paper's 10,000 steps, and on until "learned" (capped), which
    # also measures the shaping effect's "after the room" arm.
    furnished_after = phase(
        FURNISHED, sizes.shaping_cap, until_learned=True, min_steps=sizes.steps, name="furnished"
    )
    specs += [
        RunSpec(
            "caq",
            "retrain-furnished" + suffix,
            s,
            (phase(ROOM, sizes.steps, name="room"), furnished_after),
            hyperparams=best,
            eval_episodes=sizes.eval_episodes,
            record_trajectory=True,
            hyperparams_source=best_source,
        )
        for s in seeds
    ]
    # Shaping, "from scratch" arm: the furnished room only, same stopping rule and cap.
    specs += [
        RunSpec(
            "caq",
            "scratch-furnished" + suffix,
            s,
            (furnished_after,),
            hyperparams=best,
            eval_episodes=sizes.eval_episodes,
            record_trajectory=True,
            hyperparams_source=best_source,
        )
        for s in seeds
    ]
    return specs
