"""Write a learner search's trial into the continuous wall-following entries of ``caq_tuned.yml`` (issue 20).

    python -m benchmarks.scripts.ship_search [--trial 70]

Round 26 of ``benchmarks.scripts.learner_options`` (its protocol is that script's docstring) shipped trial
70 of ``benchmarks.scripts.learner_search`` (round 22) in ``-conf tuned`` for WallFollowing-v1 and
WallFollowingFurnished-v1: confirmed in the room on 60 held-out seeds, and in the furnished room with no
more failures (learning and deployed) and no more runs with a collision than the entry it replaces
(``benchmarks/results/learner/summary.md``). This script writes that trial's settings, read from
``benchmarks/results/learner/search-22.json``, into the wall-following part of
``sb3_cq/zoo/hyperparams/caq_tuned.yml`` (``benchmarks.scripts.tune_caq.write_part``). The discrete entries
(WallFollowingDiscrete-v1, WallFollowingFurnishedDiscrete-v1) keep the settings ``tune_caq`` chose, read
back from the file's own discrete entry: the trial was never measured in discrete mode. Running
``tune_caq`` again rewrites the whole part with its own choice; run this script after it to ship the trial
again.
"""

from __future__ import annotations

import argparse
import json
import re
from typing import Any

import yaml

from benchmarks.scripts.learner_rounds import SEARCH_22
from benchmarks.scripts.tune_caq import ENTRY_TAIL, TUNED_YAML, WALLFOLLOW_PART, read_part, write_part

DISCRETE = "WallFollowingDiscrete-v1"
#: the keys of an entry that are not the tuned hyperparameters
FIXED = ("n_timesteps", "policy", "action_mode", "reward_mode", "monitor_kwargs", "callback")


def _value(value: Any) -> str:
    # a YAML scalar that reads back as the same Python value (floats by repr: the values the runs used)
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value)


def entry(env_id: str, anchor: str, action_mode: str, params: dict[str, Any]) -> list[str]:
    """One wall-following entry in the zoo's format, anchored for the furnished room's entry to merge."""
    return [
        f"{env_id}: &{anchor}",
        "  n_timesteps: 10000",
        "  policy: ITPMPolicy",
        f"  action_mode: {action_mode}",
        "  reward_mode: discounted",
        *(f"  {key}: {_value(value)}" for key, value in sorted(params.items())),
        *ENTRY_TAIL,
    ]


def discrete_choice(part: str) -> tuple[str, dict[str, Any]]:
    """tune_caq's choice as the part holds it: its trial's name and the discrete entry's hyperparameters."""
    name = re.search(r"trial[\s#]+(\S+) of RL Zoo's optimizer", part)  # over a comment's line break too
    if name is None:
        raise ValueError(f"{TUNED_YAML}: the wall-following part does not name tune_caq's trial")
    settings = yaml.safe_load(part)[DISCRETE]
    return name.group(1), {k: v for k, v in settings.items() if k not in FIXED}


def ship(number: int) -> str:
    """The wall-following part with trial ``number``'s settings in the continuous entries."""
    trials = json.loads(SEARCH_22.read_text())["trials"]
    changes = next(t["changes"] for t in trials if t["number"] == number)
    old_name, old = discrete_choice(read_part(TUNED_YAML, WALLFOLLOW_PART))
    lines = [
        "# ContinuousActionQ's `tuned` settings (rl-zoo format). WallFollowing-v1 and",
        f"# WallFollowingFurnished-v1: search #{number} of `python -m benchmarks.scripts.learner_search`"
        " (issue 20,",
        "# round 22), shipped by learner_options round 26 (benchmarks/results/learner/summary.md), written",
        "# by `python -m benchmarks.scripts.ship_search`. The discrete entries: trial",
        f"# {old_name} of RL Zoo's optimizer, chosen on held-out seeds in both rooms",
        "# (benchmarks/results/tuning/report.md, benchmarks.scripts.tune_caq); search"
        f" #{number} was not measured in",
        "# discrete mode. Everything not named here is Table 1's.",
        "#   python -m sb3_cq.zoo train --algo caq --env WallFollowing-v1 -conf tuned",
        "",
        *entry("WallFollowing-v1", "caq-tuned", "continuous", changes),
        "",
        "WallFollowingFurnished-v1:",
        "  <<: *caq-tuned",
        "",
        *entry(DISCRETE, "caq-tuned-discrete", "discrete", old),
        "",
        "WallFollowingFurnishedDiscrete-v1:",
        "  <<: *caq-tuned-discrete",
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trial", type=int, default=70)
    args = parser.parse_args(argv)
    write_part(TUNED_YAML, WALLFOLLOW_PART, ship(args.trial))
    print(f"wrote search #{args.trial} into {TUNED_YAML}'s continuous wall-following entries")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
