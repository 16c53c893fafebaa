"""The committed benchmark results: docs/results.md's results section and the README's summary are what
the scripts wrote, and the committed reports rebuild from their own CSVs (so no figure in them was typed
by hand)."""

import json
import shutil
from pathlib import Path

import pytest

from benchmarks import report
from benchmarks.report import readme

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"


def _section(path: Path, marker: str) -> str:
    text = path.read_text()
    start = text.index(marker) + len(marker)
    nxt = text.find("<!-- section: ", start)
    return text[start : nxt if nxt >= 0 else len(text)]


def test_results_page_and_readme_summary_are_the_generated_ones(tmp_path):
    for name in ("README.md", "docs/results.md"):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / name, tmp_path / name)
    readme.rewrite(tmp_path / "README.md", tmp_path / "docs" / "results.md")
    for name, marker in (("docs/results.md", readme.MARKER), ("README.md", readme.SUMMARY_MARKER)):
        assert _section(ROOT / name, marker) == _section(tmp_path / name, marker), (
            f"{name} differs from what the committed summaries give: run `python -m benchmarks.report.readme`"
        )
    summary = _section(ROOT / "README.md", readme.SUMMARY_MARKER)
    for path, _ in readme.PICTURES:
        assert f"]({path})" in summary and (ROOT / path).exists()


def test_readme_states_each_confirmation_as_its_report_does(tmp_path):
    """The README's confirmation lines are read from the tune_gym reports (seeds, episodes, the entry, the
    verdict with its figures), one per committed report; a report without the task's verdict is an error."""
    summary = _section(ROOT / "README.md", readme.SUMMARY_MARKER)
    for env_id, link in readme.CONFIRMATIONS:
        report = (ROOT / link).read_text()
        chosen = next(line for line in report.splitlines() if line.startswith(f"| {env_id} | **chosen:"))
        figures = chosen[chosen.index("(") : chosen.rindex(")") + 1].split(" (", 1)[1].rstrip(")")
        line = next(line for line in summary.splitlines() if line.startswith(f"- {env_id}, the tuned entry"))
        assert figures in line and f"]({link})" in line and "100 evaluation episodes each" in line
    fake = tmp_path / "report.md"
    fake.write_text(
        "Written by `x`. Seeds 7..16; per seed the YAML's budget of learning, then 40 evaluation "
        "episodes (x)\n| Pendulum-v1 | **chosen: residual_scaled #3** (level with the reflex on the "
        "held-out seeds, the mean above it (-1.00 vs -2.00, Welch p 0.5)) | | | | | | |\n"
    )
    assert readme.confirmation_line("Pendulum-v1", fake, "x/report.md") == (
        "- Pendulum-v1, the tuned entry (residual_scaled #3) on seeds 7-16, 40 evaluation episodes each: "
        "level with the reflex, the mean above it (-1.00 vs -2.00, Welch p 0.5) ([report.md](x/report.md))"
    )
    with pytest.raises(ValueError, match="no chosen row for CartPole-v1"):
        readme.confirmation_line("CartPole-v1", fake, "x/report.md")


def _claims_table(text: str) -> str:
    start = text.index("## Claims")
    return text[start : text.index("\n## ", start + 1)]


@pytest.mark.slow
def test_paper_report_rebuilds_from_its_csvs(tmp_path):
    committed = RESULTS / "paper"
    if not (committed / "runs.csv").exists():
        pytest.fail("benchmarks/results/paper holds no runs.csv: the paper suite's results must be committed")
    copy = tmp_path / "paper"
    shutil.copytree(committed, copy, ignore=shutil.ignore_patterns("*.png"))
    assert report.main([str(copy)]) == 0
    rebuilt = (copy / "report.md").read_text()
    assert _claims_table(rebuilt) == _claims_table((committed / "report.md").read_text())
    assert (copy / "figure3.png").stat().st_size > 10_000
    with pytest.raises(SystemExit):
        report.main([str(tmp_path / "nothing-here")])


def test_frozen_runs_the_suite_from_an_export():
    """`python -m benchmarks.suites.frozen SUITE` exports the commit with git archive and runs the suite
    there."""
    import subprocess
    import sys

    result = subprocess.run(
        [sys.executable, "-m", "benchmarks.suites.frozen", "no-such-suite"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
        timeout=1800,
    )
    # the exported copy's benchmarks.suites parsed the arguments (and refused the suite's name)
    assert "from an export of" in result.stdout, result.stdout + result.stderr
    assert result.returncode == 2 and "invalid choice: 'no-such-suite'" in result.stderr
    bad = subprocess.run(
        [sys.executable, "-m", "benchmarks.suites.frozen", "quick", "--commit", "no-such-commit"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
        timeout=1800,
    )
    assert bad.returncode == 2 and "is not a commit" in bad.stderr


def test_the_learner_summary_is_the_generated_one():
    from benchmarks.scripts import learner_summary

    committed = (RESULTS / "learner" / "summary.md").read_text()
    expected = learner_summary.summary() + learner_summary.gym_summary() + learner_summary.missed_targets()
    assert committed == "\n".join(expected) + "\n", (
        "benchmarks/results/learner/summary.md is not what"
        " `python -m benchmarks.scripts.learner_summary` writes"
    )


def _report(rows: str, verdict: str = "") -> str:
    head = (
        "# Learner options on WallFollowing-v1: confirm\n\nWritten by ...: seeds 2000-2009, ...\n"
        "The reflex alone on the same evaluation episodes: reward -7.04 ± 3.56, failures 8.21, steering 1591"
        " deg per episode.\n\n| setting | eval reward | p reward | eval failures | eval steer [deg]"
        " | failures while learning | p failures | collisions (learn + eval) | units"
        " | learn() CPU steps/s |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n"
        "| tuned (κ=1) | 8.98 ± 2.55 |  | 1.12 ± 0.71 | 2523.34 ± 338.00 | 145.50 ± 82.39 |  | 0 | 174"
        " | 7,968 |\n"
    )
    return head + rows + verdict


@pytest.mark.parametrize(
    ("row", "verdict", "targets"),
    [
        # higher at p < 0.05, fewer failures while learning, straighter than the reflex, above 14.26
        ("| a | 15.00 ± 1.00 | 0.01 | 0.1 ± 0.1 | 1500.00 ± 9.00 | 100.00 ± 9.00 | 0.2 | 0 | 9 | 1,000 |\n",
         "confirmed", "yes | yes | yes | yes"),
        # higher but p 0.2
        ("| a | 15.00 ± 1.00 | 0.2 | 0.1 ± 0.1 | 1500.00 ± 9.00 | 100.00 ± 9.00 | 0.2 | 0 | 9 | 1,000 |\n",
         "not confirmed", "yes | yes | yes | yes"),
        # significant but it failed more while learning and collided
        ("| a | 12.00 ± 1.00 | 0.01 | 0.1 ± 0.1 | 2500.00 ± 9.00 | 200.00 ± 9.00 | 0.2 | 3 | 9 | 1,000 |\n",
         "not confirmed", "no | no | no | no"),
    ],
)  # fmt: skip
def test_the_learner_summary_reads_a_report_by_the_protocols_rule(tmp_path, row, verdict, targets):
    from benchmarks.scripts import learner_summary

    path = tmp_path / "confirm.md"
    path.write_text(_report(row))
    report = learner_summary.read_report(path)
    assert (report["round"], report["env"], report["seeds"], report["reflex_steer"]) == (
        1,
        ROOM_ID,
        "2000-2009",
        1591,
    )
    assert learner_summary._verdict(report) == verdict
    assert learner_summary._targets(report, "a") == targets
    # a report that states its verdict is read as it states it
    path = tmp_path / "confirm-8-WallFollowingFurnished-v1.md"
    path.write_text(_report(row, "\n**a: not confirmed.**\n"))
    stated = learner_summary.read_report(path)
    assert (stated["round"], stated["env"], learner_summary._verdict(stated)) == (
        8,
        "WallFollowingFurnished-v1",
        "not confirmed",
    )


ROOM_ID = "WallFollowing-v1"


@pytest.mark.parametrize(
    ("env_id", "row", "met"),
    [
        (
            "CartPole-v1",
            "| a | 450.00 ± 9.00 | +30.00 | 0.01 | 0.2 | 9 | 1,000 |",
            "yes",
        ),  # above, paired p < 0.05
        ("CartPole-v1", "| a | 450.00 ± 9.00 | +30.00 | 0.2 | 0.2 | 9 | 1,000 |", "no"),  # above, p 0.2
        ("CartPole-v1", "| a | 400.00 ± 9.00 | -20.00 | 0.01 | 0.2 | 9 | 1,000 |", "no"),  # below at p < 0.05
        ("CartPole-v1", "| a | 420.00 ± 9.00 | +0.00 |  | 0.2 | 9 | 1,000 |", "no"),  # the reflex itself
        ("Pendulum-v1", "| a | -150.00 ± 9.00 | +80.00 | 0.01 | 0.2 | 9 | 1,000 |", "yes"),  # 80 above
        ("Pendulum-v1", "| a | -160.00 ± 9.00 | +70.00 | 0.01 | 0.2 | 9 | 1,000 |", "no"),
        # MountainCar: no worse than the tuned entry (93.00 here): lower at Welch's p < 0.05 fails
        ("MountainCarContinuous-v0", "| a | 90.00 ± 1.00 | +5.00 | 0.01 | 0.01 | 9 | 1,000 |", "no"),
        ("MountainCarContinuous-v0", "| a | 90.00 ± 1.00 | +5.00 | 0.01 | 0.2 | 9 | 1,000 |", "yes"),
        ("MountainCarContinuous-v0", "| a | 95.00 ± 1.00 | +10.00 | 0.01 | 0.01 | 9 | 1,000 |", "yes"),
    ],
)
def test_the_learner_summary_reads_the_gym_targets(tmp_path, env_id, row, met):
    from benchmarks.scripts import learner_summary

    path = tmp_path / "gym-confirm-cartpole-16.md"
    path.write_text(
        f"# Learner options on {env_id}: confirm\n\nWritten by ...: seeds 2010-2019, ...\n\n"
        "The reflex alone on the same evaluation episodes: return 420.00.\n\n"
        "| setting | eval return | gain over the reflex | p (vs reflex, paired) | p (vs tuned) | units"
        " | learn() CPU decisions/s |\n|---|---|---|---|---|---|---|\n" + row + "\n"
    )
    report = learner_summary.read_gym_report(path)
    assert (report["env"], report["phase"], report["round"], report["seeds"], report["reflex"]) == (
        env_id, "confirm", 16, "2010-2019", 420.0,
    )  # fmt: skip
    assert learner_summary._gym_target(env_id, report["rows"]["a"], 93.0) == met


def test_the_gym_options_table_reads_gain_and_welch_by_hand():
    from benchmarks.scripts import learner_gym

    rows = [
        {
            "setting": "tuned",
            "seed": 0,
            "caq": -200.0,
            "reflex": -240.0,
            "units": 60,
            "decisions_per_s": 1000.0,
        },
        {
            "setting": "tuned",
            "seed": 1,
            "caq": -180.0,
            "reflex": -230.0,
            "units": 70,
            "decisions_per_s": 1200.0,
        },
        {
            "setting": "c=0.5",
            "seed": 0,
            "caq": -150.0,
            "reflex": -240.0,
            "units": 80,
            "decisions_per_s": 900.0,
        },
        {
            "setting": "c=0.5",
            "seed": 1,
            "caq": -160.0,
            "reflex": -230.0,
            "units": 90,
            "decisions_per_s": 1100.0,
        },
    ]
    lines = learner_gym.table(rows, ["tuned", "c=0.5"])
    assert lines[0] == "The reflex alone on the same evaluation episodes: return -235.00."
    # tuned: mean -190 (std 14.14), gain +45; c=0.5: mean -155 (std 7.07), gain +80, Welch's p of the two
    p = __import__("scipy.stats", fromlist=["ttest_ind"]).ttest_ind(
        [-150, -160], [-200, -180], equal_var=False
    )
    # the gain's paired t-test over the seeds: tuned +40, +50; c=0.5 +90, +70
    paired = [
        __import__("scipy.stats", fromlist=["ttest_rel"]).ttest_rel(caq, [-240, -230]).pvalue
        for caq in ([-200, -180], [-150, -160])
    ]
    assert lines[4] == f"| tuned | -190.00 ± 14.14 | +45.00 | {paired[0]:.3g} |  | 65 | 1,100 |"
    assert lines[5] == f"| c=0.5 | -155.00 ± 7.07 | +80.00 | {paired[1]:.3g} | {p.pvalue:.3g} | 85 | 1,000 |"


def test_the_gym_options_resolve_omega_from_the_entrys_initial_q():
    from benchmarks.scripts import learner_gym
    from sb3_cq.zoo import hyperparameters

    k_q = float(hyperparameters("caq", "CartPole-v1", "tuned")["initial_q"])
    assert learner_gym.setting_kwargs("CartPole-v1", "ω=0.25 k_q")["reflex_advice"] == 0.25 * k_q
    assert learner_gym.setting_kwargs("CartPole-v1", "ω=k_q")["reflex_advice"] == k_q
    assert "reflex_advice" not in learner_gym.setting_kwargs("Pendulum-v1", "c=0.5")
    lead = learner_gym.setting_kwargs("CartPole-v1", "R lead μ=0.1 k_q", 16)  # round 16: μ in units of k_q
    assert lead["reflex_as_action"] and lead["reflex_action_lead"] == pytest.approx(0.1 * k_q)
    assert "reflex_action_lead" not in learner_gym.setting_kwargs("LunarLanderContinuous-v3", "R", 16)
    assert "policy" not in learner_gym.setting_kwargs("LunarLanderContinuous-v3", "tuned")
    assert list(learner_gym.SETTINGS["Pendulum-v1"]) == ["tuned", "c=0.5", "c=1.5", "ς=0.5", "ς=1",
                                                          "replay K=10000 n=4"]  # fmt: skip


def test_the_gym_diagnosis_refuses_a_task_without_the_residual_form(capsys):
    from benchmarks.scripts import learner_gym

    with pytest.raises(SystemExit):
        learner_gym.main(["diagnose", "--round", "39", "--env", "LunarLanderContinuous-v3"])
    assert "is not a residual form: its reflex is not the zero correction" in capsys.readouterr().err


def test_the_gym_options_resolve_k_r_from_the_entrys_receptive_field():
    from benchmarks.scripts import learner_gym
    from sb3_cq.zoo import hyperparameters

    env_id = "LunarLanderContinuous-v3"
    own = hyperparameters("caq", env_id, "tuned")
    name = "R lead μ=0.1 k_q, yields at crashes, k_r×3, ε=0.05"  # round 39: k_r in units of the entry's
    kwargs = learner_gym.setting_kwargs(env_id, name, 39)
    assert kwargs["receptive_field"] == pytest.approx(3 * own["receptive_field"])
    assert kwargs["exploration_rate"] == 0.05 and kwargs["reflex_as_action"] is True
    assert learner_gym.setting_kwargs(env_id, "tuned", 39)["receptive_field"] == own["receptive_field"]
    changes = learner_gym.shipped_changes(env_id, 39, name)  # what ship would write: numbers, no multiples
    assert changes["receptive_field"] == pytest.approx(3 * own["receptive_field"])
    assert learner_gym.FIELD_OF_K_R not in changes
    assert changes["reflex_action_lead"] == pytest.approx(0.1 * own["initial_q"])
    long = "R lead μ=0.1 k_q, yields at crashes, k_r×2, 200k steps"  # round 42: a budget, not an argument
    assert "n_timesteps" not in learner_gym.setting_kwargs(env_id, long, 42)
    assert learner_gym.setting_kwargs(env_id, long, 42)["receptive_field"] == pytest.approx(
        2 * own["receptive_field"]
    )
    assert learner_gym.shipped_changes(env_id, 42, long)["n_timesteps"] == 200_000
    pendulum = learner_gym.setting_kwargs("Pendulum-v1", "R, ε_f=0.2", 38)
    assert pendulum["fixed_action_exploration"] == 0.2 and pendulum["reflex_as_action"] is True


def test_the_tuned_entries_comparisons_are_the_generated_ones():
    from benchmarks.scripts import tuned_comments
    from benchmarks.scripts.tune_caq import COMPARISON_PART, TUNED_YAML, read_part

    assert read_part(TUNED_YAML, COMPARISON_PART).strip("\n") == tuned_comments.comments(), (
        "caq_tuned.yml's last part is not what `python -m benchmarks.scripts.tuned_comments` writes"
    )
    lines = tuned_comments.comments().splitlines()
    assert all(line.startswith("# ") and len(line) <= 110 for line in lines)  # comments only, wrapped
    assert "WallFollowing-v1 (baselines suite, 10,000 steps" in tuned_comments.comments()


def test_a_tuned_comparison_says_above_or_below_from_the_numbers():
    from benchmarks.scripts.tuned_comments import _verdict

    assert _verdict(8.0, -6.0, 14.0) == "above its reflex, below residual SAC"
    assert _verdict(-250.0, -240.0, None) == "not above its reflex"
    assert _verdict(93.0, 89.0, 90.0) == "above its reflex, above residual SAC"


def _paired_results(name: str, reward_gains: list[float], fewer_failures: list[float]) -> list[dict]:
    # one setting's runs whose evaluation beats the reflex's on the same episodes by the given amounts
    return [
        {
            "setting": name,
            "eval": {"reward": 5.0 + gain, "failures": 8.0 - fewer},
            "reflex": {"reward": 5.0, "failures": 8.0},
        }
        for gain, fewer in zip(reward_gains, fewer_failures, strict=True)
    ]


def test_the_paired_test_against_the_reflex_by_hand_and_as_the_summary_reads_it(tmp_path):
    # round 21's test (benchmarks.scripts.learner_tables.against_reflex). Three seeds, so the paired t has 2
    # degrees of freedom and its two-sided p is 1 − |t| / √(t² + 2). "a": reward gains 1, 2, 3 (mean 2, sd 1,
    # t = 2√3, p = 1 − √12/√14 = 0.0742: not significant), failures 2, 2.5, 3 fewer (mean 2.5, sd 0.5,
    # t = 5√3, p = 1 − √75/√77 = 0.0131). "b": gains 2, 4, 6 and 4, 5, 6 fewer: the same t for the reward,
    # so not significant either; "c": gains 2, 2.5, 3 (p 0.0131) and 2, 2.5, 3 fewer: beats the reflex
    from benchmarks.scripts import learner_summary, learner_tables

    results = (
        _paired_results("a", [1, 2, 3], [2, 2.5, 3])
        + _paired_results("b", [2, 4, 6], [4, 5, 6])
        + _paired_results("c", [2, 2.5, 3], [2, 2.5, 3])
    )
    lines = learner_tables.against_reflex(results, ["a", "b", "c"])
    assert lines[2] == (
        "- a: reward +2.00 (p 0.0742), failures -2.50 an episode (p 0.0131):"
        " **beats the reflex in both at p < 0.05: no.**"
    )
    assert lines[3].startswith("- b: reward +4.00 (p 0.0742), failures -5.00 an episode (p 0.0131)")
    assert lines[4].endswith("(p 0.0131): **beats the reflex in both at p < 0.05: yes.**")
    path = tmp_path / "confirm-21-WallFollowingFurnished-v1.md"
    path.write_text(_report("") + "\n".join(lines) + "\n")
    report = learner_summary.read_report(path)
    assert report["against_reflex"]["a"] == ["+2.00", "0.0742", "-2.50", "0.0131", "no"]
    said = learner_summary._against_reflex([report])
    assert said[-1].startswith("The furnished room's target") and said[-1].count("met by c (round 21") == 1
    assert "met by a" not in said[-1] and "; b (" not in said[-1]


def test_the_summary_counts_the_tuned_entrys_own_collisions_and_reads_a_search(tmp_path, monkeypatch):
    from benchmarks.scripts import learner_summary

    def furnished(seeds: str, collisions: int) -> dict:
        rows = {"tuned (κ=1)": {"collisions": collisions}}
        return {"env": "WallFollowingFurnished-v1", "seeds": seeds, "rows": rows, "round": 25}

    # 2 + 0 + 1 collisions in 30 + 10 + 30 runs: 3 in 70 runs over 3 reports, in 2 of them; the room's ignored
    reports = [furnished("2000-2029", 2), furnished("2030-2039", 0), furnished("2040-2069", 1)]
    reports.append({**furnished("2000-2029", 5), "env": ROOM_ID})
    said = learner_summary._tuned_collisions(reports)[-1]
    assert said.endswith(": 3 in 70 runs over 3 reports, in 2 of them.")
    reports[0]["round"] = 24  # a report of before round 25 counted evaluation collisions as means
    assert learner_summary._tuned_collisions(reports)[-1].endswith(
        "so their counts are lower bounds" + (" (benchmarks.scripts.learner_tables.collision_count).")
    )
    # a search that chose nothing names its best trial under round 9's conditions (not the best overall)
    room = {ROOM_ID: {"reward": 5.0}}
    trials = [
        {"number": 3, "objective": 4.0, "admissible": False, "means": {ROOM_ID: {"reward": 20.0}}},
        {"number": 7, "objective": -1.5, "admissible": True, "means": {ROOM_ID: {"reward": 12.0}}},
    ]
    path = tmp_path / "search-22.json"
    path.write_text(json.dumps({"tuned": room, "trials": trials, "choice": None}))
    row, chose = learner_summary._search_row(path)
    assert row.endswith("| none (best under round 9's conditions: search #7, objective -1.50) | 12.00 (5.00)")
    assert not chose
    path.write_text(json.dumps({"tuned": room, "trials": trials, "choice": 7}))
    assert learner_summary._search_row(path) == (learner_summary._search_row(path)[0], True)
    assert learner_summary._search_row(path)[0].endswith("| search #7 | 12.00 (5.00)")
    assert learner_summary._search_row(path, 27)[0].endswith("| search 27 #7 | 12.00 (5.00)")


def _run(name: str, reward: float, steer: float, learn_failures: float = 100.0) -> dict:
    return {
        "setting": name,
        "eval": {"reward": reward, "steer": steer, "collisions": 0.0},
        "learn_failures_total": learn_failures,
        "learn_collisions": 0.0,
    }


def test_round_24s_rule_takes_the_straightest_setting_at_the_references_reward():
    from benchmarks.scripts.learner_tables import choose_straighter

    # the tuned entry (never chosen), the reference "ref" (reward 15), then: "a" straighter but below the
    # reference's reward, "b" at the reference's reward and 1,700 degrees, "c" straighter still but failing
    # more while learning than the tuned entry in the other room, "d" 1,700 degrees too (a tie: "b" first)
    room = [
        _run("tuned (κ=1)", 5.0, 2800.0, 130.0),
        _run("ref", 15.0, 1900.0),
        _run("a", 14.9, 1500.0),
        _run("b", 15.0, 1700.0),
        _run("c", 16.0, 1600.0),
        _run("d", 15.5, 1700.0),
    ]
    other = [_run(r["setting"], 0.0, 0.0, 700.0 if r["setting"] == "c" else 600.0) for r in room]
    other[0]["learn_failures_total"] = 680.0
    names = [r["setting"] for r in room]
    assert choose_straighter(room, names, other, "ref") == "b"
    assert choose_straighter(room, ["tuned (κ=1)", "ref", "a", "c"], other, "ref") == "ref"  # none qualifies


def test_round_25s_collision_count_and_fisher_test_by_hand():
    from benchmarks.scripts.learner_tables import collision_runs

    # "a": 1 of 4 runs collided (one while learning), "b": 2 of 4 (one in evaluation, one twice while
    # learning). Fisher's exact test of [[1, 3], [2, 2]]: the tables with the margins (3 collided, 8 runs,
    # 4 each) have probabilities C(4,k) C(4,3-k) / C(8,3) = 4, 24, 24, 4 over 56 for k = 0..3; those no
    # likelier than the observed k = 1 (24/56): all of them, so p = 1
    def run(name: str, learn: float, evaluation: float) -> dict:
        return {"setting": name, "learn_collisions": learn, "eval": {"collisions": evaluation}}

    results = [run("a", 1, 0), run("a", 0, 0), run("a", 0, 0), run("a", 0, 0)]
    results += [run("b", 0, 0.1), run("b", 2, 0), run("b", 0, 0), run("b", 0, 0)]
    said = collision_runs(results, ["a", "b"])[-1]
    assert (
        said
        == "Runs with a collision (learning or evaluation): a: 1 of 4; b: 2 of 4; Fisher's exact test p 1."
    )
    # 0 of 10 against 6 of 10: p = 2 · C(10,6) C(10,0) / C(20,6) = 2 · 210 / 38760 = 0.0108
    results = [run("a", 0, 0)] * 10 + [run("b", 1, 0)] * 6 + [run("b", 0, 0)] * 4
    assert collision_runs(results, ["a", "b"])[-1].endswith(
        "a: 0 of 10; b: 6 of 10; Fisher's exact test p 0.0108."
    )


def test_the_tuned_entrys_comments_read_the_suites_shipped_group():
    from benchmarks.scripts import tuned_comments
    from benchmarks.suites.baselines import TUNED_GROUP

    assert tuned_comments.TUNED == TUNED_GROUP


def test_the_shipped_wallfollow_entries_are_what_ship_search_writes():
    import yaml

    from benchmarks.runner.zoo import tune_caq_choice
    from benchmarks.scripts import ship_search
    from benchmarks.scripts.tune_caq import TUNED_YAML, WALLFOLLOW_PART, read_part

    committed = read_part(TUNED_YAML, WALLFOLLOW_PART)
    search, number, discrete, setting = ship_search.shipped(committed)
    assert discrete  # round 32 shipped search #70 in the discrete entries too
    assert setting == (34, "search #70, κ=0")  # round 34 shipped it with κ = 0 in the continuous ones
    part = ship_search.ship(number, search, discrete, setting)
    assert committed.strip("\n") == part.strip("\n"), (
        "caq_tuned.yml's wall-following part is not what `python -m benchmarks.scripts.ship_search` writes"
    )
    entries = yaml.safe_load(part)
    trials = json.loads(ship_search.search_file(search).read_text())["trials"]
    trial = next(t for t in trials if t["number"] == number)
    modes = {"WallFollowing-v1": "continuous", "WallFollowingFurnished-v1": "continuous"}
    modes |= {"WallFollowingDiscrete-v1": "discrete", "WallFollowingFurnishedDiscrete-v1": "discrete"}
    on_top = {"blend_scale": 0.0}  # round 34's setting, in the continuous entries only
    for env_id, mode in modes.items():  # the search's trial, exactly as it ran, in each entry's mode
        expected = {**trial["changes"], **(on_top if mode == "continuous" else {})}
        assert {k: v for k, v in entries[env_id].items() if k not in ship_search.FIXED} == expected
        assert entries[env_id]["action_mode"] == mode
    # without --discrete the discrete entries get tune_caq's choice, as its report records it
    before = yaml.safe_load(ship_search.ship(number, search))
    for env_id in ("WallFollowingDiscrete-v1", "WallFollowingFurnishedDiscrete-v1"):
        settings = {k: v for k, v in before[env_id].items() if k not in ship_search.FIXED}
        assert settings == tune_caq_choice()[1] and settings["receptive_field"] == 0.306704
        assert before[env_id]["action_mode"] == "discrete"
    assert ship_search.shipped(ship_search.ship(number, search)) == (search, number, False, None)


def test_the_summary_pools_the_shipped_entry_with_the_tuned_rows_after_it_shipped():
    from benchmarks.scripts import learner_summary

    def room(number: int, seeds: str, rows: dict[str, float]) -> dict:
        return {
            "env": ROOM_ID,
            "round": number,
            "seeds": seeds,
            "rows": {n: {"reward": r} for n, r in rows.items()},
        }

    # round 23 measured search #70 by name (30 seeds, 15); round 26 shipped it, so round 29's tuned row is it
    # (60 seeds, 12); round 24's tuned row (before it shipped) is not; the furnished room is not read
    reports = [
        room(23, "2000-2029", {"tuned (κ=1)": 1.0, "search #70": 15.0}),
        room(24, "2030-2059", {"tuned (κ=1)": 99.0}),
        room(29, "2060-2119", {"tuned (κ=1)": 12.0, "M=25": 30.0}),
        {**room(29, "2060-2119", {"tuned (κ=1)": 99.0}), "env": "WallFollowingFurnished-v1"},
    ]
    said = learner_summary._pooled(reports, "search #70", ("search #70", 26, None))[-1]
    assert "(rounds 23, 29; 90 seeds" in said and ": 13.00, against the target 14.26: not met." in said
    assert "the shipped entry from round 26 (the tuned row after it)" in said
    assert learner_summary._pooled(reports, "search #70") == []  # by name alone: one report, no pooled line
    # replaced after round 28: round 29's tuned row is another entry, so search #70 has one report left
    assert learner_summary._pooled(reports, "search #70", ("search #70", 26, 28)) == []


def test_steering_sources_reports_the_means_over_seeds_and_the_shares_of_steps():
    from benchmarks.scripts import steering_sources

    def run(seed: int, reward: float, kinds: dict[str, int]) -> dict:
        policies = {
            name: {"reward": reward, "failures": 1.0, "steer": 1000.0, "collisions": 0.0}
            for name in steering_sources.POLICIES
        }
        return {"env": ROOM_ID, "seed": seed, "policies": policies, "kinds": kinds, "units": 40 + seed}

    straight = "R | made outside every field | straight | straight"
    turns = "a_l = -15° | made at a failure | turns | straight"
    rare = "a_l = +30° | made at a failure | turns | turns"
    # 2 seeds: rewards 10 and 20 (mean 15); 600 + 399 + 1 = 1,000 steps: 60%, 39.9%, 0.1% (left out)
    text = steering_sources.report(
        [run(0, 10.0, {straight: 300, turns: 200}), run(1, 20.0, {straight: 300, turns: 199, rare: 1})],
        "cmd",
        1.0,
    )
    assert "| learner | 15.00 | 1.00 | 1,000 | 0.00 |" in text
    assert f"| {straight} | 60.0% |" in text and f"| {turns} | 39.9% |" in text and rare not in text
    assert "seeds 0-1" in text and "Units after learning: 40.5" in text
    assert "WallFollowingFurnished-v1" not in text  # a room without runs gets no section


def test_the_shipped_gym_settings_are_what_learner_gym_ship_writes():
    from benchmarks.scripts import learner_gym
    from benchmarks.scripts.tune_caq import GYM_PART, TUNED_YAML, read_part
    from benchmarks.scripts.tune_gym import _entry_blocks

    blocks = dict(_entry_blocks(read_part(TUNED_YAML, GYM_PART)))
    car = blocks["MountainCarContinuous-v0"]
    # round 35 shipped κ = 0 there (confirmed on held-out seeds); shipping again changes nothing
    assert learner_gym.shipped_block(car, "MountainCarContinuous-v0", 35, "κ=0") == car
    assert "  blend_scale: 0.0" in car and any("shipped by learner_gym round 35" in line for line in car)
    from sb3_cq.zoo import hyperparameters

    assert hyperparameters("caq", "MountainCarContinuous-v0", conf="tuned")["blend_scale"] == 0.0
    assert "blend_scale" not in hyperparameters("caq", "Pendulum-v1", conf="tuned")  # its screen kept κ = 1
    with pytest.raises(ValueError, match="does not confirm 'κ=0' on Pendulum-v1: nothing to ship"):
        learner_gym.ship("Pendulum-v1", 35, "κ=0")
    # round 36 shipped R with the yield at CartPole's falls: its wrapper, and μ = 0.5 k_q as a number
    pole = blocks["CartPole-v1"]
    chosen = "R lead μ=0.5 k_q, yields at falls"
    assert learner_gym.shipped_block(pole, "CartPole-v1", 36, chosen) == pole
    cartpole = hyperparameters("caq", "CartPole-v1", conf="tuned")
    assert cartpole["reflex_action_lead"] == pytest.approx(0.5 * cartpole["initial_q"])
    assert cartpole["reflex_as_action"] is True and cartpole["reflex_yields_at_failures"] is True
    from sb3_cq.zoo import entry

    assert entry("caq", "CartPole-v1", "tuned")["env_wrapper"] == [
        "sb3_cq.wrappers.failures.TerminationFailure"
    ]


def test_the_readme_gives_the_learner_summarys_shipping_verdicts_and_counts_the_rest():
    from benchmarks.report.readme import learner_verdicts

    summary = "\n".join(
        [
            "# title",
            "Best held-out evaluation reward of one report in the room: **A**, 15.00.",
            "A, the shipped entry from round 3 (the tuned row after it), over all its held-out room reports"
            " (rounds 3; 60 seeds): 15.00, against the target 14.26: met.",
            "Round 2's rule to ship B in `-conf tuned`: confirmed in the room: no. **B does not ship.**",
            "Round 3's rule to ship A in `-conf tuned`: confirmed in the room: yes. **A ships.**",
            "Round 4's rule to ship C in `-conf tuned`: confirmed in the room: no. **C does not ship.**",
            "The furnished room's target (paired): met by tuned (κ=1) (round 2, seeds 1-2: reward +1.00,"
            " p 0.01; failures -1.00 an episode, p 0.02); A (round 3, seeds 3-4: reward +2.00, p 0.001;"
            " failures -2.00 an episode, p 0.002).",
            "## The targets not met, and the measured reason",
            "- **Moonshot** (…): not met. Measured reason: …",
            "- **Pendulum-v1** (…): not met. Measured reason: …",
        ]
    )
    verdicts = learner_verdicts(summary)
    lines = summary.splitlines()
    assert verdicts[:3] == [*lines[1:3], lines[4]]  # the best report, the pooled line, the one that ships
    assert (
        verdicts[3]
        == "The rules of 2 other rounds kept their setting out of `-conf tuned` (the summary gives each)."
    )
    assert verdicts[4] == (
        "The furnished room's target (paired): met in 2 report rows, most recently by A (round 3, seeds 3-4:"
        " reward +2.00, p 0.001; failures -2.00 an episode, p 0.002)."
    )
    assert (
        verdicts[5]
        == "Not met, each with its measured reason in the summary's last section: Moonshot, Pendulum-v1."
    )
    assert len(verdicts) == 6


def test_the_missed_targets_read_the_steering_and_diagnosis_tables_by_hand(tmp_path):
    from benchmarks.scripts import learner_summary

    steering = tmp_path / "steering.md"
    steering.write_text(
        "\n".join(
            [
                "## WallFollowing-v1",
                "| column | nearest unit | executed | the reflex | share of steps |",
                "|---|---|---|---|---|",
                "| R | made at a failure | straight | straight | 50.0% |",
                "| a_l = -15° | made at a failure | turns | straight | 12.5% |",
                "| R | made at a failure | turns | turns | 30.0% |",
                "| a_l = +0° | made at a failure | straight | turns | 7.5% |",
                "## WallFollowingFurnished-v1",
                "| a_l = -15° | made at a failure | turns | straight | 99.0% |",  # the other room: not read
            ]
        )
    )
    assert learner_summary._steering_shares(steering) == (12.5, 57.5)
    diagnosis = tmp_path / "diagnose.md"
    diagnosis.write_text(
        "\n".join(
            [
                "| setting | seed | units | best | its Q | others | start |",
                "| tuned | 1 | 60 | 50 | -1.00 / 12.00 / 30.00 | -1.00 / 0.60 / 5.00 | [0, 0.067] |",
                "| tuned | 2 | 61 | 51 | -2.00 / 14.00 / 35.00 | -2.00 / 0.70 / 6.00 | [0, 0.067] |",
                "| R, ε_f=0.1 | 1 | 70 | 40 | -3.00 / 4.00 / 99.00 | -3.00 / 0.40 / 9.00 | [0, 0.067] |",
            ]
        )
    )
    # over the tuned rows only: the largest Q's range, its median's range, the others' median's range
    assert learner_summary._diagnosed_q(diagnosis) == ("30.00-35.00", "12.00-14.00", "0.60-0.70")
