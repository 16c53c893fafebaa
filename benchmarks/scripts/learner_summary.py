"""Issue 20's search in one table: every round of ``benchmarks.scripts.learner_options`` against the targets.

    python -m benchmarks.scripts.learner_summary

Reads the reports ``learner_options`` wrote in ``benchmarks/results/learner/`` (``screen*.md``,
``confirm*.md``; nothing is re-run) and writes ``benchmarks/results/learner/summary.md``: per round, the
settings screened, the screen's choice and, where a confirmation ran, the choice and the tuned entry on the
held-out seeds; then every held-out measurement against the room targets of issue 20, which were fixed
before anything was measured: evaluation reward >= 14.26 after 10,000 steps (residual SAC at 10k),
steering at or below the reflex's on the same episodes, failures while learning no more than the tuned
entry's, and no collision. A last section reads ``learner_gym``'s reports (``gym-screen*.md``,
``gym-confirm*.md``: Pendulum-v1, CartPole-v1, LunarLanderContinuous-v3) against those tasks' targets.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from benchmarks.paths import ROOT
from benchmarks.scripts.learner_rounds import FAILURE_REFERENCE

OUT = ROOT / "benchmarks" / "results" / "learner"
ROOM = "WallFollowing-v1"
FURNISHED = "WallFollowingFurnished-v1"
REWARD_TARGET = 14.26  # issue 20: residual SAC's evaluation reward at 10,000 steps (baselines suite)
BASELINE = "tuned (κ=1)"
DISCRETE_ROOMS = ("WallFollowingDiscrete-v1", "WallFollowingFurnishedDiscrete-v1")
DISCRETE_ROUNDS = (32,)  # rounds measured in the discrete rooms (their rule reads those in place of ours)


def _round(path: Path) -> int:
    # screen.md / confirm.md: round 1; screen-5.md, confirm-8-<env>.md: the number
    match = re.match(r"[a-z]+-(\d+)", path.stem)
    return int(match.group(1)) if match else 1


def _env(path: Path) -> str:
    match = re.match(r"[a-z]+(?:-\d+)?-([A-Za-z].*)$", path.stem)
    return match.group(1) if match else ROOM


def _mean(cell: str) -> float:
    return float(cell.split("±")[0].replace(",", ""))


def read_report(path: Path) -> dict:
    """A screen or confirm report: its seeds, the reflex's line, each setting's row and the choice/verdict."""
    text = path.read_text()
    seeds = re.search(r"seeds (\d+-\d+)", text)
    reflex = re.search(r"reward (-?[\d.]+) ± [\d.]+, failures ([\d.]+), steering (\d+) deg", text)
    rows = {}
    for line in text.splitlines():
        if line.startswith("## "):  # a second room's table (a two-room screen): the first room's rows only
            break
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 10 or cells[0] in ("setting", "---") or cells[0].startswith("-"):
            continue
        rows[cells[0]] = {
            "reward": _mean(cells[1]),
            "p_reward": cells[2],
            "failures": _mean(cells[3]),
            "steer": _mean(cells[4]),
            "learn_failures": _mean(cells[5]),
            "collisions": float(cells[7]),
        }
    paired = re.findall(
        r"^- (.+): reward ([-+][\d.]+) \(p ([^)]+)\), failures ([-+][\d.]+) an episode \(p ([^)]+)\):"
        r" \*\*beats the reflex in both at p < 0.05: (yes|no)\.\*\*$",
        text,
        re.MULTILINE,
    )
    collided = re.search(
        r"^Runs with a collision \(learning or evaluation\): (.+); Fisher's", text, re.MULTILINE
    )
    choice = re.search(r"Choice by the protocol's rule[^*]*\*\*(.+?)\*\*", text)
    verdict = re.search(r"\*\*(.+?): (confirmed|not confirmed)\.\*\*", text)
    return {
        "round": _round(path),
        "env": _env(path),
        "seeds": seeds.group(1) if seeds else "",
        "reflex_reward": float(reflex.group(1)) if reflex else float("nan"),
        "reflex_steer": float(reflex.group(3)) if reflex else float("nan"),
        "rows": rows,
        "choice": choice.group(1) if choice else None,
        "verdict": verdict.group(2) if verdict else None,
        "against_reflex": {name: rest for name, *rest in paired},
        "collision_runs": _collision_runs(collided.group(1)) if collided else {},
    }


def _collision_runs(said: str) -> dict[str, int]:
    # "tuned (κ=1): 4 of 60; search #70: 1 of 60" -> each setting's runs with a collision
    return {name: int(hits) for name, hits in re.findall(r"(.+?): (\d+) of \d+(?:; |$)", said)}


def _verdict(report: dict) -> str:
    # the sentence's verdict, or (round 1's report has none) the same rule read from the table: reward higher
    # at Welch's p < 0.05, failures while learning not higher, no collision
    if report["verdict"]:
        return report["verdict"]
    base = report["rows"][BASELINE]
    row = next(r for n, r in report["rows"].items() if n != BASELINE)
    ok = (
        row["reward"] > base["reward"]
        and float(row["p_reward"]) < 0.05
        and row["learn_failures"] <= base["learn_failures"]
        and row["collisions"] == 0
    )
    return "confirmed" if ok else "not confirmed"


def _targets(report: dict, name: str) -> str:
    # failures while learning against the round's cap: the tuned entry's, or (rounds 31, 34) the reference's
    row = report["rows"][name]
    base = report["rows"].get(FAILURE_REFERENCE.get(report["round"], BASELINE), report["rows"][BASELINE])
    checks = (
        row["reward"] >= REWARD_TARGET,
        row["steer"] <= report["reflex_steer"],
        row["learn_failures"] <= base["learn_failures"],
        row["collisions"] == 0,
    )
    return " | ".join("yes" if ok else "no" for ok in checks)


def summary() -> list[str]:
    screens = sorted((read_report(p) for p in OUT.glob("screen*.md")), key=lambda r: r["round"])
    confirms = sorted((read_report(p) for p in OUT.glob("confirm*.md")), key=lambda r: (r["round"], r["env"]))
    lines = [
        "# Issue 20's search: the learner options against the targets",
        "",
        "Written by `python -m benchmarks.scripts.learner_summary` from the reports of"
        " `benchmarks.scripts.learner_options` in this folder (each round's protocol is that script's"
        " docstring, committed before the round ran). 10,000 learning steps in every run; means over seeds.",
        "",
        "## Rounds (training seeds)",
        "",
        "| round | settings screened | screen's choice | its evaluation reward (tuned entry)"
        " | held-out verdict |",
        "|---|---|---|---|---|",
    ]
    by_round = {screen["round"]: screen for screen in screens}
    searches = {number: _search_row(path, number) for number, path in _searches()}
    for number in sorted(set(by_round) | {c["round"] for c in confirms} | set(searches)):
        if number in searches:  # a search (benchmarks.scripts.learner_search) in place of a screen
            cells, chose = searches[number]
            then = f"confirmed or not as round {number + 1}" if chose else "nothing to confirm"
            lines.append(f"| {number} | {cells} | {then} |")
            continue
        room = DISCRETE_ROOMS[0] if number in DISCRETE_ROUNDS else ROOM
        verdicts = [
            f"{_verdict(c)} ({c['seeds']})" for c in confirms if c["round"] == number and c["env"] == room
        ]
        verdict = "; ".join(verdicts) or "nothing to confirm"
        screen = by_round.get(number)
        if screen is None:  # a confirmation of an earlier round's choice on other seeds
            names = [n for c in confirms if c["round"] == number for n in c["rows"] if n != BASELINE]
            lines.append(f"| {number} | {'; '.join(dict.fromkeys(names))} | (no screen) | | {verdict} |")
            continue
        names = [name for name in screen["rows"] if name != BASELINE]  # joined by "; " (names hold commas)
        chosen = screen["rows"].get(screen["choice"], screen["rows"][BASELINE])
        lines.append(
            f"| {number} | {'; '.join(names)} | {screen['choice']} | {chosen['reward']:.2f}"
            f" ({screen['rows'][BASELINE]['reward']:.2f}) | {verdict} |"
        )
    lines += [
        "",
        "## Held-out measurements against the room targets",
        "",
        f"Targets (issue 20, fixed before measuring): evaluation reward >= {REWARD_TARGET} (residual SAC at"
        " 10,000 steps); steering at or below the reflex's on the same episodes; failures while learning no"
        " more than the tuned entry's in the same report (rounds 31 and 34: the entry before round 26's,"
        " issue 20's own reference); no collision.",
        "",
        "| report | seeds | setting | eval reward | reflex reward | eval steer [deg] | reflex steer [deg]"
        " | failures while learning | reward >= target | steer <= reflex | failures <= tuned"
        " | no collision |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    best = None
    for report in confirms:
        for name, row in report["rows"].items():
            lines.append(
                f"| round {report['round']} {report['env']} | {report['seeds']} | {name}"
                f" | {row['reward']:.2f}"
                f" | {report['reflex_reward']:.2f} | {row['steer']:.0f} | {report['reflex_steer']:.0f}"
                f" | {row['learn_failures']:.1f} | {_targets(report, name)} |"
            )
            if report["env"] == ROOM and (best is None or row["reward"] > best[2]["reward"]):
                best = (report, name, row)
    if best is not None:
        report, name, row = best
        lines += [
            "",
            f"Best held-out evaluation reward of one report in the room: **{name}**, {row['reward']:.2f}"
            f" (round {report['round']}, seeds {report['seeds']}),"
            f" {'above' if row['reward'] >= REWARD_TARGET else 'below'} the target {REWARD_TARGET} in that"
            " report (the pooled lines below read every report of a setting).",
        ]
        if name not in (era[0] for era in SHIPPED):
            lines += _pooled(confirms, name)
        for era in SHIPPED:
            lines += _pooled(confirms, era[0], era)
    for number in SHIP_ROUNDS + MEASURE_ROUNDS:
        lines += _shipping(confirms, number)
    return lines + _tuned_collisions(confirms) + _against_reflex(confirms)


def _seed_count(seeds: str) -> int:
    first, last = seeds.split("-")
    return int(last) - int(first) + 1


#: each entry shipped in -conf tuned by a round, the round that shipped it and the round that replaced it
#: (None: still shipped): in the rounds between, the reports' tuned row is that entry
SHIPPED: tuple[tuple[str, int, int | None], ...] = (("search #70", 26, 34), ("search #70, κ=0", 34, None))


def _as(report: dict, name: str, era: tuple[str, int, int | None] | None) -> str | None:
    # the row of ``report`` that measured ``name``: its own, or (era) the tuned row while it was shipped
    if name in report["rows"]:
        return name
    if era is None or BASELINE not in report["rows"]:
        return None
    _, since, until = era
    shipped = report["round"] > since and (until is None or report["round"] <= until)
    return BASELINE if shipped else None


def _pooled(confirms: list[dict], name: str, era: tuple[str, int, int | None] | None = None) -> list[str]:
    # a setting over every held-out room report that measured it (seed-weighted), not its best one; a
    # shipped entry (``era``) also as the tuned row of the reports while it was shipped
    reports = [(c, row) for c in confirms if c["env"] == ROOM and (row := _as(c, name, era)) is not None]
    if len(reports) < 2:
        return []
    seeds = [_seed_count(c["seeds"]) for c, _ in reports]
    mean = sum(n * c["rows"][row]["reward"] for n, (c, row) in zip(seeds, reports, strict=True)) / sum(seeds)
    rounds = ", ".join(str(c["round"]) for c, _ in reports)
    verdict = "met" if mean >= REWARD_TARGET else "not met"
    who = name
    if era is not None:
        until = (
            " (the tuned row after it)"
            if era[2] is None
            else f" until round {era[2]} (the tuned row in between)"
        )
        who = f"{name}, the shipped entry from round {era[1]}{until},"
    return [
        "",
        f"{who} over all its held-out room reports (rounds {rounds}; {sum(seeds)} seeds, the means weighted"
        f" by seeds): {mean:.2f}, against the target {REWARD_TARGET}: {verdict}.",
    ]


def _tuned_collisions(confirms: list[dict]) -> list[str]:
    # how often the tuned entry itself collides where round 8's rule asks a candidate for none
    reports = [c for c in confirms if c["env"] == FURNISHED and BASELINE in c["rows"]]
    if not reports:
        return []
    counts = [c["rows"][BASELINE]["collisions"] for c in reports]
    runs = sum(_seed_count(c["seeds"]) for c in reports)
    colliding = sum(n > 0 for n in counts)
    return [
        "",
        "The tuned entry's own collisions in the furnished room's held-out reports (learning and"
        f" evaluation): {sum(counts):.0f} in {runs} runs over {len(reports)} reports, in {colliding} of"
        " them."
        + (
            " Reports before round 25 added evaluation collisions as means per episode, so their counts are"
            " lower bounds (benchmarks.scripts.learner_tables.collision_count)."
            if any(c["round"] < 25 for c in reports)
            else ""
        ),
    ]


def _searches() -> list[tuple[int, Path]]:
    # search-<round>.json, written by benchmarks.scripts.learner_search
    return sorted((_round(path), path) for path in OUT.glob("search-*.json"))


def _search_row(path: Path, number: int = 22) -> tuple[str, bool]:
    # the rounds table's cells for a search (what it searched, its choice, the reward behind it), and whether
    # it chose a trial; a trial is "search #N" in round 22's search, "search <round> #N" in the later ones
    name = "search" if number == 22 else f"search {number}"
    data = json.loads(path.read_text())
    trials, tuned = data["trials"], data["tuned"][ROOM]["reward"]
    fits = [t for t in trials if t["admissible"]]
    best = max(fits, key=lambda t: t["objective"], default=None)
    kappa = ", κ" if any("blend_scale" in t.get("changes", {}) for t in trials) else ""
    searched = f"search: {len(trials)} trials (the map's hyperparameters with R; ς, μ, the yield{kappa})"
    if data["choice"] is not None:
        chosen = next(t for t in trials if t["number"] == data["choice"])
        reward = chosen["means"][ROOM]["reward"]
        return f"{searched} | {name} #{data['choice']} | {reward:.2f} ({tuned:.2f})", True
    if best is None:
        return f"{searched} | none | ({tuned:.2f})", False
    return (
        f"{searched} | none (best under round 9's conditions: {name} #{best['number']}, objective"
        f" {best['objective']:+.2f}) | {best['means'][ROOM]['reward']:.2f} ({tuned:.2f})"
    ), False


def _against_reflex(confirms: list[dict]) -> list[str]:
    # round 21 on: each setting against the reflex on the same episodes (learner_options.against_reflex)
    rows = [(c, name, said) for c in confirms for name, said in c["against_reflex"].items()]
    if not rows:
        return []
    lines = [
        "",
        "## Against the reflex on the same evaluation episodes",
        "",
        "Target (issue 20) in the furnished room: beat the reflex in failures and reward at p < 0.05 (paired"
        " t-test over the seeds, from round 21's protocol on).",
        "",
        "| report | seeds | setting | reward gain over the reflex | p | failures against the reflex"
        " [per episode] | p | beats the reflex in both |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for c, name, said in rows:
        lines.append(
            f"| round {c['round']} {c['env']} | {c['seeds']} | {name} | {said[0]} | {said[1]} | {said[2]}"
            f" | {said[3]} | {said[4]} |"
        )
    furnished = [(c, name, said) for c, name, said in rows if c["env"] == FURNISHED]
    met = [
        f"{name} (round {c['round']}, seeds {c['seeds']}: reward {said[0]}, p {said[1]}; failures {said[2]}"
        f" an episode, p {said[3]})"
        for c, name, said in furnished
        if said[4] == "yes"
    ]
    if furnished:
        lines += [
            "",
            "The furnished room's target (beat the reflex in failures and reward at p < 0.05, paired): "
            + (f"met by {'; '.join(met)}." if met else "not met."),
        ]
    return lines


MEASURE_ROUNDS = (18, 21, 25)  # held-out measurements that choose and ship nothing by their protocol
#: the rounds with a rule to ship their choice
SHIP_ROUNDS = (8, 9, 10, 13, 15, 20, 23, 26, 28, 29, 30, 31, 32, 33, 34, 41)
#: round 26 on: runs with a collision against the tuned entry's
RELATIVE_COLLISION_ROUNDS = (26, 28, 29, 30, 31, 32, 33, 34, 41)


def _shipping(confirms: list[dict], number: int) -> list[str]:
    # rounds 8-9's rule to ship a setting in -conf tuned (learner_options' docstring): confirmed in the room;
    # in the furnished room failures while learning and evaluation failures not higher, and no collision
    rooms = DISCRETE_ROOMS if number in DISCRETE_ROUNDS else (ROOM, FURNISHED)
    room = [c for c in confirms if c["round"] == number and c["env"] == rooms[0]]
    furnished = [c for c in confirms if c["round"] == number and c["env"] == rooms[1]]
    if not room or not furnished:
        return []
    reference = FAILURE_REFERENCE.get(number)  # round 31: the failures while learning against this setting's
    name = next(n for n in furnished[0]["rows"] if n not in (BASELINE, reference))
    row, base = furnished[0]["rows"][name], furnished[0]["rows"][BASELINE]
    limit = furnished[0]["rows"][reference] if reference else base
    than = f" than {reference}'s" if reference else ""
    checks = {
        "confirmed in the room": _verdict(room[0]) == "confirmed",
        f"furnished room: failures while learning not higher{than}": row["learn_failures"]
        <= limit["learn_failures"],
        "furnished room: evaluation failures not higher": row["failures"] <= base["failures"],
    }
    if number in RELATIVE_COLLISION_ROUNDS:  # round 26's revised condition (learner_options' docstring)
        runs = furnished[0]["collision_runs"]
        checks["furnished room: runs with a collision no more than the tuned entry's"] = (
            runs[name] <= runs[BASELINE]
        )
    else:
        checks["furnished room: no collision"] = row["collisions"] == 0
    ships = all(checks.values())
    said = "; ".join(f"{check}: {'yes' if ok else 'no'}" for check, ok in checks.items())
    if number in MEASURE_ROUNDS:
        return [
            "",
            f"Round {number} (a measurement: nothing ships by its protocol) read with round 8's rule for"
            f" {name}: {said}. **It would {'' if ships else 'not '}have shipped.**",
        ]
    entries = " (the discrete entries, read in the discrete rooms)" if number in DISCRETE_ROUNDS else ""
    return [
        "",
        f"Round {number}'s rule to ship {name} in `-conf tuned`{entries}: {said}."
        f" **{name} {'ships' if ships else 'does not ship'}.**",
    ]


#: issue 20's targets on the Gymnasium tasks, against the reflex on the same starting states
GYM_TARGETS = {
    "Pendulum-v1": "at least 80 above the reflex within 50,000 decisions",
    "CartPole-v1": "above the reflex at p < 0.05, paired",
    "LunarLanderContinuous-v3": "above the reflex at p < 0.05, paired",
    "MountainCarContinuous-v0": "no worse than today (the tuned entry: not lower at Welch's p < 0.05)",
}


def read_gym_report(path: Path) -> dict:
    """A ``learner_gym`` report: its task, phase, round, seeds, the reflex's return and each setting's row
    (the cells by the table's own header)."""
    text = path.read_text()
    title = re.match(r"# Learner options on (\S+): (screen|confirm)", text)
    assert title is not None, f"{path.name}: not a learner_gym report"
    numbered = re.search(r"-(\d+)$", path.stem)
    env_id = title.group(1)
    number = int(numbered.group(1)) if numbered else (11 if env_id == "Pendulum-v1" else 12)
    reflex = re.search(r"The reflex alone on the same evaluation episodes: return (-?\d+(?:\.\d+)?)", text)
    rows, header = {}, None
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")] if line.startswith("|") else []
        if cells and cells[0] == "setting":
            header = cells
        elif cells and header and not cells[0].startswith("-"):
            rows[cells[0]] = dict(zip(header, cells, strict=True))
    seeds = re.search(r"seeds (\d+-\d+)", text)
    return {
        "env": env_id,
        "phase": title.group(2),
        "round": number,
        "seeds": seeds.group(1) if seeds else "",
        "reflex": float(reflex.group(1)) if reflex else float("nan"),
        "rows": rows,
    }


def gym_reports() -> list[dict]:
    """Every ``learner_gym`` screen and confirmation report in this folder (its diagnoses left out)."""
    return [read_gym_report(p) for p in sorted(OUT.glob("gym-*.md")) if not p.name.startswith("gym-diagnose")]


def _gym_target(env_id: str, row: dict, tuned: float | None = None) -> str:
    # tuned: the tuned entry's mean return in the same report (MountainCar's target is relative to it)
    gain = float(row["gain over the reflex"])
    if env_id == "MountainCarContinuous-v0":
        mean, p = float(row["eval return"].split(" ± ")[0]), row.get("p (vs tuned)", "")
        lower = tuned is not None and mean < tuned and p != "" and float(p) < 0.05
        return "no" if lower else "yes"
    if env_id == "Pendulum-v1":
        return "yes" if gain >= 80.0 else "no"
    paired = row.get("p (vs reflex, paired)", "")
    return "yes" if gain > 0.0 and paired and float(paired) < 0.05 else "no"


def gym_summary() -> list[str]:
    """The ``learner_gym`` rounds against issue 20's targets on the Gymnasium tasks: every setting of every
    screen (training seeds) and confirmation (held-out seeds)."""
    reports = sorted(
        gym_reports(),
        key=lambda r: (r["env"], r["round"], r["phase"] == "confirm"),
    )
    lines = [
        "",
        "## The Gymnasium tasks (`benchmarks.scripts.learner_gym`)",
        "",
        "Targets (issue 20): "
        + "; ".join(f"{env_id}: {target}" for env_id, target in GYM_TARGETS.items())
        + ". Each run learns its task's tuned entry's budget; 10 evaluation episodes a seed, the reflex"
        " alone on the same starting states.",
        "",
        "| task | round | phase (seeds) | setting | eval return | reflex return | gain over the reflex"
        " | p (vs reflex, paired) | target met |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for report in reports:
        base = report["rows"].get("tuned")
        tuned = float(base["eval return"].split(" ± ")[0]) if base else None
        for name, row in report["rows"].items():
            lines.append(
                f"| {report['env']} | {report['round']} | {report['phase']} ({report['seeds']}) | {name}"
                f" | {row['eval return']} | {report['reflex']:.2f} | {row['gain over the reflex']}"
                f" | {row.get('p (vs reflex, paired)', '')} | {_gym_target(report['env'], row, tuned)} |"
            )
    return lines


#: the room rounds that screened finer fixed actions (``n_actions``), the moonshot's measured reason
FINER_ACTION_ROUNDS = (29, 30, 41)
BASELINES_SUMMARY = OUT.parent / "baselines" / "summary.md"


def _steering_shares(path: Path) -> tuple[float, float]:
    # steering_sources' room table: the share of deployed steps that turn where the reflex goes straight, and
    # the share that go straight (|a| <= 5°, the only steps that earn the lane reward)
    text = path.read_text().split("## WallFollowingFurnished-v1")[0]
    turns_where_straight = straight = 0.0
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 5 and cells[4].endswith("%"):
            share = float(cells[4].rstrip("%"))
            straight += share if cells[2] == "straight" else 0.0
            turns_where_straight += share if (cells[2], cells[3]) == ("turns", "straight") else 0.0
    return turns_where_straight, straight


def _diagnosed_q(path: Path) -> tuple[str, str, str]:
    # gym-diagnose's tuned rows: the ranges over seeds of the reflex's action's largest Q, its median, and of
    # the other fixed actions' median
    rows = [
        [c.strip() for c in line.strip().strip("|").split("|")]
        for line in path.read_text().splitlines()
        if line.startswith("| tuned |")
    ]
    own = [[float(v) for v in row[4].split(" / ")] for row in rows]
    others = [[float(v) for v in row[5].split(" / ")] for row in rows]

    def span(values: list[float]) -> str:
        return f"{min(values):.2f}-{max(values):.2f}" if min(values) != max(values) else f"{min(values):.2f}"

    return span([o[2] for o in own]), span([o[1] for o in own]), span([o[1] for o in others])


def _finer_actions() -> list[str]:
    # each finer-action round's held-out room confirmation: the choice's reward against the tuned entry's
    found = []
    for path in sorted(OUT.glob("confirm-*.md")):
        report = read_report(path)
        if report["round"] not in FINER_ACTION_ROUNDS or report["env"] != ROOM:
            continue
        rows = report["rows"]
        for name in rows:
            if name in (BASELINE, FAILURE_REFERENCE.get(report["round"])):
                continue
            mine, tuned = rows[name]["reward"], rows[BASELINE]["reward"]
            found.append(
                f"round {report['round']}, {name}: {mine:.2f} against {tuned:.2f} ({report['verdict']})"
            )
    return found


def _moonshot() -> list[str]:
    lines = [line for line in BASELINES_SUMMARY.read_text().splitlines() if line.startswith("- Moonshot")]
    if not lines or "does not hold" not in lines[0]:
        return []
    reward = re.search(r"Evaluation reward \(IQM \[95% CI\]\): (.*?): not reached", lines[0])
    turns, straight = _steering_shares(OUT / "steering-34.md")
    return [
        "- **Moonshot** (the room's reward of SAC at 100,000 steps reached at 10,000 steps, with at most a"
        " tenth of its failures while learning): not met"
        + (f" ({reward.group(1)}, the baselines suite)." if reward else ".")
        + f" Measured reason (`steering-34.md`, the shipped entry on the training seeds): {straight:.1f}% of"
        " its deployed steps are straight (|a| <= 5°, the only steps that earn the lane reward), and"
        f" {turns:.1f}% turn where the reflex goes straight. The five fixed actions offer no correction"
        " inside the straight band. Finer fixed actions, which do, were not confirmed on held-out seeds: "
        + "; ".join(_finer_actions())
        + "."
    ]


GYM_BASELINE = "tuned"  # learner_gym's name for a task's tuned entry


def _gym_gain(item: tuple[dict, str, dict]) -> float:
    return float(item[2]["gain over the reflex"])


def missed_targets() -> list[str]:
    """The targets of issue 20 the search has not met, each with the measured reason, read from the
    committed reports (the baselines suite's moonshot line, ``steering-34.md``, the finer-action rounds'
    confirmations, ``gym-diagnose-40.md`` and the Gymnasium reports)."""
    lines = ["", "## The targets not met, and the measured reason", "", *_moonshot()]
    reports = gym_reports()
    pendulum = [(r, n, row) for r in reports if r["env"] == "Pendulum-v1" for n, row in r["rows"].items()]
    if pendulum:
        tuned = [item for item in pendulum if item[1] == GYM_BASELINE]
        report, _, row = max(tuned, key=lambda item: item[0]["round"])  # the latest report's tuned row
        best = max((item for item in pendulum if item[1] != GYM_BASELINE), key=_gym_gain)
        top, median, others = _diagnosed_q(OUT / "gym-diagnose-40.md")
        lines.append(
            "- **Pendulum-v1** (at least 80 above the reflex): not met. On the training seeds the tuned entry"
            f" gains {row['gain over the reflex']} over the reflex (round {report['round']}); the best other"
            f" setting screened, {best[1]} (round {best[0]['round']}), {best[2]['gain over the reflex']}."
            " Measured reason (`gym-diagnose-40.md`): after 50,000 decisions the tuned map's zero correction"
            f" (the reflex's own action) is valued up to {top} (median {median} over the units). The other"
            f" corrections' largest Q-value has median {others}, near its start in [0, f k_q]: they are never"
            " valued against it. Trying them (ε_f, round 38), lifting them to R's value on their first"
            " try (round 40), averaging their first tries (round 44, whose maps then prefer them in most"
            " units: `gym-diagnose-44.md`), or learning relative values (the paper's average-reward rule,"
            " round 43: `gym-diagnose-43.md`) did not raise the return."
        )
    lunar = sorted(
        (r for r in reports if r["env"] == "LunarLanderContinuous-v3" and r["phase"] == "confirm"),
        key=lambda r: r["round"],
    )
    if lunar:
        confirms = "; ".join(
            f"round {r['round']}, {n}: {row['gain over the reflex']}"
            f" (paired p {row['p (vs reflex, paired)']})"
            for r in lunar
            for n, row in r["rows"].items()
            if n != GYM_BASELINE
        )
        units = [
            float(row["units"])
            for r in reports
            if r["env"] == "LunarLanderContinuous-v3" and r["phase"] == "screen"
            for n, row in r["rows"].items()
            if "units" in row and "k_r×" not in n and "steps" not in n  # the entry's k_r and budget
        ]
        lines.append(
            "- **LunarLanderContinuous-v3** (above the reflex at p < 0.05, paired): not met. Each held-out"
            f" confirmation's gain over the reflex: {confirms}. Measured reason: at the entry's k_r the map"
            f" holds {min(units):,.0f}-{max(units):,.0f} units after 50,000 steps in every setting screened,"
            f" about {50_000 / max(units):.0f}-{50_000 / min(units):.0f} decisions a unit for its 25"
            " actions. A coarser map with the reflex's column (round 39, k_r × 2) and four times the budget"
            " (round 42, 200,000 steps) were not confirmed either."
        )
    return lines


def main() -> int:
    lines = summary() + gym_summary() + missed_targets()
    (OUT / "summary.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
