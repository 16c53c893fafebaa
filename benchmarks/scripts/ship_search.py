"""Write a learner search's trial into the continuous wall-following entries of ``caq_tuned.yml`` (issue 20).

    python -m benchmarks.scripts.ship_search [--round 22] [--trial 70]

Round 26 of ``benchmarks.scripts.learner_options`` (its protocol is that script's docstring) shipped trial
70 of ``benchmarks.scripts.learner_search`` (round 22) in ``-conf tuned`` for WallFollowing-v1 and
WallFollowingFurnished-v1: confirmed in the room on 60 held-out seeds, and in the furnished room with no
more failures (learning and deployed) and no more runs with a collision than the entry it replaces
(``benchmarks/results/learner/summary.md``). This script writes that trial's settings, read from
``benchmarks/results/learner/search-22.json``, into the wall-following part of
``sb3_cq/zoo/hyperparams/caq_tuned.yml`` (``benchmarks.scripts.tune_caq.write_part``). Without ``--discrete``
the discrete entries (WallFollowingDiscrete-v1, WallFollowingFurnishedDiscrete-v1) get the settings
``tune_caq`` chose, as its report records them (``benchmarks.runner.zoo.tune_caq_choice``); with it (round
32) the trial in discrete mode. ``--setting ROUND:NAME`` adds a learner_options round's setting on top of the
trial in the continuous entries (round 34: κ = 0). Running ``tune_caq`` again rewrites the whole part with
its own choice; run this script after it to ship the trial again.
"""

from __future__ import annotations

import argparse
import json
import re
from typing import Any, NamedTuple

from benchmarks.runner.zoo import tune_caq_choice
from benchmarks.scripts.learner_rounds import ROUNDS, search_file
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


def label(search: int, number: int) -> str:
    """How the rounds name a search's trial: "search #70" (round 22), "search 27 #N" (round 27)."""
    return f"search #{number}" if search == 22 else f"search {search} #{number}"


#: the learner_options round that shipped a search's trial in the discrete entries (search #70: round 32)
DISCRETE_ROUND = 32


class Shipped(NamedTuple):
    """What a wall-following part written by :func:`ship` holds."""

    search: int  # the search's round (learner_search --round)
    number: int  # its trial
    discrete: bool  # the discrete entries hold the trial too (round 32), not tune_caq's choice
    setting: tuple[int, str] | None  # a learner_options round's setting on top of the trial, if any


def shipped(part: str) -> Shipped:
    """What a part :func:`ship` wrote holds, read back from its header."""
    found = re.search(r"WallFollowingFurnished-v1: search (?:(\d+) )?#(\d+) of", part)
    if found is None:
        raise ValueError(f"{TUNED_YAML}: the wall-following part names no learner search's trial")
    on_top = re.search(r'with learner_options round (\d+)\'s setting "(.+?)"', part.replace("\n# ", " "))
    setting = (int(on_top.group(1)), on_top.group(2)) if on_top else None
    discrete = "The discrete entries: the same trial" in part
    return Shipped(int(found.group(1) or 22), int(found.group(2)), discrete, setting)


def ship(
    number: int, search: int = 22, discrete: bool = False, setting: tuple[int, str] | None = None
) -> str:
    """The wall-following part with trial ``number`` of round ``search``'s search in the continuous entries
    and, with ``discrete``, in the discrete ones too (else they keep tune_caq's choice); ``setting`` (round,
    name): that learner_options round's setting on top of the trial in the continuous entries (it names its
    changes from the tuned entry, which held the trial when the round ran)."""
    trials = json.loads(search_file(search).read_text())["trials"]
    changes = next(t["changes"] for t in trials if t["number"] == number)
    name = label(search, number)
    continuous = changes
    shipped_by = [f" {26 if search == 22 else search + 1}"]
    if setting is not None:
        extra = ROUNDS[setting[0]][setting[1]]
        continuous = {**changes, **extra}
        said = ", ".join(f"{key} {value!r}" for key, value in sorted(extra.items()))
        shipped_by = [
            f" {setting[0]} with",
            f'# learner_options round {setting[0]}\'s setting "{setting[1]}" ({said}) on top',
        ]
    old_name, old = tune_caq_choice()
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
        + shipped_by[0],
        *shipped_by[1:],
        "# (benchmarks/results/learner/summary.md), written by `python -m benchmarks.scripts.ship_search`.",
        *about_discrete,
        "#   python -m sb3_cq.zoo train --algo caq --env WallFollowing-v1 -conf tuned",
        "",
        *entry("WallFollowing-v1", "caq-tuned", "continuous", continuous),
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
    parser.add_argument(
        "--setting",
        metavar="ROUND:NAME",
        help='a learner_options round\'s setting on top of the trial (round 34: 34:"search #70, κ=0")',
    )
    args = parser.parse_args(argv)
    setting = None
    if args.setting is not None:
        number, _, name = args.setting.partition(":")
        if not number.isdigit() or name not in ROUNDS.get(int(number), {}):
            parser.error(f"--setting {args.setting!r}: expected ROUND:NAME, a setting of that round")
        setting = (int(number), name)
    write_part(TUNED_YAML, WALLFOLLOW_PART, ship(args.trial, args.round, args.discrete, setting))
    print(f"wrote {label(args.round, args.trial)} into {TUNED_YAML}'s continuous wall-following entries")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
