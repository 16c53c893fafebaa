"""Write a learner search's trial into the continuous wall-following entries of ``caq_tuned.yml`` (issue 20).

    python -m benchmarks.scripts.ship_search [--round 22] [--trial 70]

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

from benchmarks.runner.zoo import tune_caq_choice
from benchmarks.scripts.learner_rounds import search_file
from benchmarks.scripts.tune_caq import ENTRY_TAIL, TUNED_YAML, WALLFOLLOW_PART, write_part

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


def discrete_choice() -> tuple[str, dict[str, Any]]:
    """tune_caq's choice (the discrete entries' settings before round 32): its trial's name and settings."""
    return tune_caq_choice()


def label(search: int, number: int) -> str:
    """How the rounds name a search's trial: "search #70" (round 22), "search 27 #N" (round 27)."""
    return f"search #{number}" if search == 22 else f"search {search} #{number}"


#: the learner_options round that shipped a search's trial in the discrete entries (search #70: round 32)
DISCRETE_ROUND = 32


def shipped(part: str) -> tuple[int, int, bool]:
    """The (search round, trial, whether the discrete entries hold it too) of a part :func:`ship` wrote."""
    found = re.search(r"WallFollowingFurnished-v1: search (?:(\d+) )?#(\d+) of", part)
    if found is None:
        raise ValueError(f"{TUNED_YAML}: the wall-following part names no learner search's trial")
    return int(found.group(1) or 22), int(found.group(2)), "The discrete entries: the same trial" in part


def ship(number: int, search: int = 22, discrete: bool = False) -> str:
    """The wall-following part with trial ``number`` of round ``search``'s search in the continuous entries
    and, with ``discrete``, in the discrete ones too (else they keep tune_caq's choice)."""
    trials = json.loads(search_file(search).read_text())["trials"]
    changes = next(t["changes"] for t in trials if t["number"] == number)
    name = label(search, number)
    old_name, old = discrete_choice()
    if discrete:
        about_discrete = [
            "# The discrete entries: the same trial in discrete mode, shipped by learner_options round"
            f" {DISCRETE_ROUND}",
            "# (confirmed in the discrete rooms on held-out seeds). Everything not named here is Table 1's.",
        ]
    else:
        about_discrete = [
            f"# The discrete entries: trial {old_name} of RL Zoo's optimizer, chosen on held-out seeds in",
            "# both rooms (benchmarks/results/tuning/report.md, benchmarks.scripts.tune_caq); the trial"
            " shipped",
            "# above was not measured in discrete mode. Everything not named here is Table 1's.",
        ]
    lines = [
        "# ContinuousActionQ's `tuned` settings (rl-zoo format). WallFollowing-v1 and",
        f"# WallFollowingFurnished-v1: {name} of the learner search (issue 20; `python -m",
        f"# benchmarks.scripts.learner_search --round {search}`), shipped by learner_options round"
        f" {26 if search == 22 else search + 1}",
        "# (benchmarks/results/learner/summary.md), written by `python -m benchmarks.scripts.ship_search`.",
        *about_discrete,
        "#   python -m sb3_cq.zoo train --algo caq --env WallFollowing-v1 -conf tuned",
        "",
        *entry("WallFollowing-v1", "caq-tuned", "continuous", changes),
        "",
        "WallFollowingFurnished-v1:",
        "  <<: *caq-tuned",
        "",
        *entry(DISCRETE, "caq-tuned-discrete", "discrete", changes if discrete else old),
        "",
        "WallFollowingFurnishedDiscrete-v1:",
        "  <<: *caq-tuned-discrete",
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--round", type=int, default=22, help="the search's round (learner_search --round)")
    parser.add_argument("--trial", type=int, default=70)
    parser.add_argument(
        "--discrete", action="store_true", help="the discrete entries too (round 32), not tune_caq's choice"
    )
    args = parser.parse_args(argv)
    write_part(TUNED_YAML, WALLFOLLOW_PART, ship(args.trial, args.round, args.discrete))
    print(f"wrote {label(args.round, args.trial)} into {TUNED_YAML}'s continuous wall-following entries")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
