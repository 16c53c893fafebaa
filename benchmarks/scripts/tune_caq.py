"""Choose CAQ's ``tuned`` settings on held-out seeds from RL Zoo's own optimizer studies, and write them.

    python -m benchmarks.scripts.tune_caq [--top 3] [--seeds 10] [--first-seed 2000] [--workers 2]

The studies come from the zoo's optimizer on training seed 1000 in the room (one seed per trial, as the
zoo does), stored in ``benchmarks/results/tuning/caq_room_v1.db``:

    python -m sb3_cq.zoo train --algo caq --env WallFollowing-v1 -optimize --n-trials 60 --n-jobs 1 \\
        --sampler tpe --pruner none --n-evaluations 1 --eval-episodes 10 --seed 1000 --no-optim-plots \\
        --storage sqlite:///benchmarks/results/tuning/caq_room_v1.db --study-name caq-room-v1[-f]

(``caq-room-v1`` ran the sampler without ``other_q_fraction``, ``caq-room-v1-f`` with it;
``caq-furnished-v1-f`` is the same with ``--env WallFollowingFurnished-v1``.) One seed per trial
over-fits that seed, so the ``--top`` best trials of each study are re-measured here, with the
paper's Table 1 beside them, on held-out seeds (2000.., never used by the optimizer nor by the suites'
0..14) in **both** rooms, through ``benchmarks.scripts.regime`` (10,000 steps, then 10 evaluation episodes per
seed through the stock predict loop). The rule: among the candidates whose mean evaluation failures
are below the reflex's in both rooms **and that collided nowhere** (learning and evaluation, both rooms),
the one with the largest smaller-of-the-two reward gain over the reflex (so a setting must work in the
room it was not tuned in); if no candidate is collision-free, the same rule without that condition,
and the report says so.

History: the first selection (``benchmarks/results/tuning/report-selection1.md``) used the two room
studies only and had no collision condition; its choice collided 3 times while learning the furnished
room. Collisions are the paper's safety requirement, so the second selection adds the furnished-room
study and the collision condition. The choice is
written to ``sb3_cq/zoo/hyperparams/caq_tuned.yml`` (the zoo's format, for ``-conf``) and the
measurements to ``benchmarks/results/tuning/report.md``.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import time
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.paths import ROOT
from benchmarks.scripts.learner_tables import collision_count
from benchmarks.scripts.regime import run_one, summarize

DB = ROOT / "benchmarks" / "results" / "tuning" / "caq_room_v1.db"
STUDIES = ("caq-room-v1", "caq-room-v1-f", "caq-furnished-v1-f")
ROOMS = ("WallFollowing-v1", "WallFollowingFurnished-v1")
TUNED_YAML = ROOT / "sb3_cq" / "zoo" / "hyperparams" / "caq_tuned.yml"
REPORT = ROOT / "benchmarks" / "results" / "tuning" / "report.md"


def candidates(top: int) -> dict[str, dict[str, Any]]:
    import optuna

    from sb3_cq.zoo import convert_caq_params

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    out: dict[str, dict[str, Any]] = {"paper": {}}
    for name in STUDIES:
        study = optuna.load_study(study_name=name, storage=f"sqlite:///{DB}")
        done = [t for t in study.trials if t.value is not None]
        for trial in sorted(done, key=lambda t: -t.value)[:top]:
            params = convert_caq_params(dict(trial.params))
            params.pop("average_reward_lr", None)  # only used by reward_mode="average"
            out[f"{name}#{trial.number}"] = {k: round(float(v), 6) for k, v in params.items()}
    return out


def gains(results: list[dict[str, Any]], name: str) -> dict[str, dict[str, float]]:
    out = {}
    for room in ROOMS:
        sel = [r for r in results if r["setting"] == name and r["env"] == room]
        out[room] = {
            "failures": float(np.mean([r["eval"]["failures"] for r in sel])),
            "reflex_failures": float(np.mean([r["reflex"]["failures"] for r in sel])),
            "reward_gain": float(np.mean([r["eval"]["reward"] - r["reflex"]["reward"] for r in sel])),
            # [total] while learning and in evaluation (per-seed evaluation means x episodes)
            "collisions": collision_count(sel),
        }
    return out


#: the end of every wall-following entry: the episode metrics the zoo's Monitor keeps, and the callbacks
ENTRY_TAIL = (
    "  monitor_kwargs: \"dict(info_keywords=('failures', 'collisions', 'steer_total_deg'))\"",
    "  callback:",
    "    - sb3_cq.tools.callbacks.EpisodeMetricsCallback:",
    "        verbose: 0",
    "    - sb3_cq.tools.callbacks.TrajectoryImageCallback:",
    "        picture_freq: 10",
    "        verbose: 0",
)


def write_yaml(name: str, params: dict[str, Any]) -> None:
    lines = [
        "# ContinuousActionQ's `tuned` settings (rl-zoo format), written by "
        "`python -m benchmarks.scripts.tune_caq`:",
        f"# trial {name} of RL Zoo's optimizer, chosen on held-out seeds in both rooms",
        "# (benchmarks/results/tuning/report.md). Everything not named here is Table 1's.",
        "#   python -m sb3_cq.zoo train --algo caq --env WallFollowing-v1 -conf tuned",
        "",
        "WallFollowing-v1: &caq-tuned",
        "  n_timesteps: 10000",
        "  policy: ITPMPolicy",
        "  action_mode: continuous",
        "  reward_mode: discounted",
        *(f"  {key}: {value}" for key, value in sorted(params.items())),
        *ENTRY_TAIL,
        "",
        "WallFollowingDiscrete-v1:",
        "  <<: *caq-tuned",
        "  action_mode: discrete",
        "",
        "WallFollowingFurnished-v1:",
        "  <<: *caq-tuned",
        "",
        "WallFollowingFurnishedDiscrete-v1:",
        "  <<: *caq-tuned",
        "  action_mode: discrete",
        "",
    ]
    write_part(TUNED_YAML, WALLFOLLOW_PART, "\n".join(lines))


WALLFOLLOW_PART = "# --- wallfollow (benchmarks.scripts.tune_caq) ---"
GYM_PART = "# --- Gymnasium tasks (benchmarks.scripts.tune_gym) ---"
COMPARISON_PART = "# --- how each entry compares (benchmarks.scripts.tuned_comments) ---"
PARTS = (WALLFOLLOW_PART, GYM_PART, COMPARISON_PART)  # the parts of caq_tuned.yml, each one script's


def read_part(path: Path, marker: str) -> str:
    """The part of ``path`` that ``write_part(path, marker, ...)`` wrote ("" when there is none)."""
    if not path.exists():
        return ""
    lines, inside = [], False
    for line in path.read_text().splitlines(keepends=True):
        if line.rstrip("\n") in PARTS:
            inside = line.rstrip("\n") == marker
            continue
        if inside:
            lines.append(line)
    return "".join(lines)


def write_part(path: Path, marker: str, text: str) -> None:
    """Write ``text`` as the part of ``path`` that starts at ``marker`` (up to the next part's marker), so
    that benchmarks.scripts.tune_caq, benchmarks.scripts.tune_gym and benchmarks.scripts.tuned_comments
    each rewrite only their own part of one file."""
    parts = dict.fromkeys(PARTS, "")
    if path.exists():
        current = None
        for line in path.read_text().splitlines(keepends=True):
            if line.rstrip("\n") in parts:
                current = line.rstrip("\n")
                continue
            if current is not None:
                parts[current] += line
            elif WALLFOLLOW_PART in parts:  # a file from before the parts existed: all of it is wallfollow's
                parts[WALLFOLLOW_PART] += line
    parts[marker] = text
    # each part ends with one blank line, however often the file is rewritten
    path.write_text(
        "".join(f"{m}\n{body.strip(chr(10))}\n\n" for m, body in parts.items() if body.strip()).rstrip("\n")
        + "\n",
        encoding="utf-8",
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--top", type=int, default=3)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=2000)
    parser.add_argument("--steps", type=int, default=10_000)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    settings = candidates(args.top)
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    jobs = [(name, kw, room, s, args.steps) for name, kw in settings.items() for room in ROOMS for s in seeds]
    t0 = time.perf_counter()
    with mp.get_context("spawn").Pool(args.workers) as pool:
        results = pool.map(run_one, jobs, chunksize=1)
    for job, result in zip(jobs, results, strict=True):
        result["env"] = job[2]
    table = {name: gains(results, name) for name in settings}
    fewer = [
        n for n in settings
        if n != "paper" and all(g["failures"] < g["reflex_failures"] for g in table[n].values())
    ]  # fmt: skip
    safe = [n for n in fewer if all(g["collisions"] == 0 for g in table[n].values())]
    ok = safe or fewer
    chosen = max(ok, key=lambda n: min(g["reward_gain"] for g in table[n].values())) if ok else None
    lines = [
        "# CAQ tuned settings: held-out choice",
        "",
        f"Written by `python -m benchmarks.scripts.tune_caq --top {args.top} --seeds {args.seeds} "
        f"--first-seed {args.first_seed} --steps {args.steps}` ({time.perf_counter() - t0:.0f} s). "
        f"Candidates: Table 1 and the {args.top} best trials of each zoo study ({', '.join(STUDIES)}); seeds "
        f"{seeds.start}..{seeds.stop - 1} in both rooms. Rule (the script's docstring): failures below the "
        "reflex's in both rooms and no collision anywhere, then the largest smaller-of-the-two reward gain. "
        "The first selection, without the furnished-room study and the collision condition, is in "
        "report-selection1.md.",
        "",
        "| candidate | settings | room: failures (reflex) | room: reward gain | room: collisions "
        "| furnished: failures (reflex) | furnished: reward gain | furnished: collisions |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, kw in settings.items():
        g_room, g_furn = (table[name][room] for room in ROOMS)
        mark = " **(chosen)**" if name == chosen else ""
        lines.append(
            f"| {name}{mark} | {kw or 'Table 1'} "
            f"| {g_room['failures']:.2f} ({g_room['reflex_failures']:.2f}) "
            f"| {g_room['reward_gain']:+.2f} | {g_room['collisions']:.0f} "
            f"| {g_furn['failures']:.2f} ({g_furn['reflex_failures']:.2f}) "
            f"| {g_furn['reward_gain']:+.2f} | {g_furn['collisions']:.0f} |"
        )
    for room in ROOMS:
        sel = [r for r in results if r["env"] == room]
        lines += ["", f"## {room}", "", summarize(sel, list(settings))]
    if ok and not safe:
        lines += ["", "No candidate with fewer failures than the reflex was collision-free in both rooms: "
                  "the choice below ignores collisions (see the collision columns)."]  # fmt: skip
    if chosen is None:
        lines += ["", "No candidate had fewer failures than the reflex in both rooms: nothing was written."]
    else:
        write_yaml(chosen, settings[chosen])
        lines += ["", f"Chosen: **{chosen}**, written to `sb3_cq/zoo/hyperparams/caq_tuned.yml`."]
    REPORT.parent.mkdir(parents=True, exist_ok=True)
    REPORT.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
