"""The paper's exploratory phase (benchmarks.scripts.paper_explore): its trials, its rule of choice and its
report, on hand-made tables."""

from __future__ import annotations

from benchmarks.scripts.paper_explore import (
    SEEDS,
    TABLE_1,
    TrialResult,
    choose,
    report,
    trial_results,
    trial_settings,
    trials,
)


def test_the_search_covers_the_paper_suites_room_and_learners() -> None:
    from benchmarks.scripts import paper_explore
    from benchmarks.suites import paper

    assert (paper_explore.ROOM, paper_explore.VARIANTS) == (paper.ROOM, paper.VARIANTS)
    groups = {s.group for s in paper_explore.specs()}
    assert len(groups) == 4 * 17 and all(s.seed in SEEDS for s in paper_explore.specs())


def test_trial_zero_is_table_1_and_the_rest_are_distinct_and_in_range() -> None:
    all_trials = trials()
    assert all_trials[0] == TABLE_1
    assert len(all_trials) == 17
    assert len({tuple(t.values()) for t in all_trials}) == 17
    for t in all_trials[1:]:
        assert 0.01 <= t["learning_rate"] <= 0.5
        assert 0.8 <= t["gamma"] <= 0.995
        assert 0.0 < t["neighbor_lr"] <= 0.5 * t["nearest_lr"] * 1.001  # δ_r never above δ/2
        assert 0.0 <= t["exploration_rate"] <= 0.2
    assert trials() == all_trials  # seeded: the same points every time


def test_each_variant_gets_only_the_parameters_it_uses() -> None:
    values = dict(TABLE_1)
    assert "average_reward_lr" not in trial_settings("continuous", "discounted", values)
    assert "exploration_rate" not in trial_settings("continuous", "average", values)
    assert trial_settings("discrete", "average", values)["exploration_rate"] == 0.0
    assert trial_settings("discrete", "average", values)["average_reward_lr"] == 0.1


def test_choice_takes_the_best_collision_free_trial_and_breaks_ties_by_failures_then_trial() -> None:
    results = [
        TrialResult("continuous-discounted", 0, mean_reward=-5.0, mean_failures=5.0, collisions=0),
        TrialResult("continuous-discounted", 1, mean_reward=3.0, mean_failures=2.0, collisions=1),  # collided
        TrialResult("continuous-discounted", 2, mean_reward=1.0, mean_failures=3.0, collisions=0),
        TrialResult("continuous-discounted", 3, mean_reward=1.0, mean_failures=2.5, collisions=0),
        TrialResult("discrete-average", 0, mean_reward=2.0, mean_failures=1.0, collisions=0),
        TrialResult("discrete-average", 4, mean_reward=2.0, mean_failures=1.0, collisions=0),
        TrialResult("discrete-discounted", 0, mean_reward=-1.0, mean_failures=1.0, collisions=2),
        TrialResult("discrete-discounted", 5, mean_reward=-3.0, mean_failures=1.0, collisions=1),
    ]
    chosen = choose(results)
    assert chosen["continuous-discounted"] == (results[3], True)  # 1 collided; 3 fails less than 2
    assert chosen["discrete-average"] == (results[4], True)  # a full tie: the lower trial (Table 1)
    assert chosen["discrete-discounted"] == (results[6], False)  # nothing collision-free: all of them


def _rows() -> list[dict[str, object]]:
    rows = []
    for trial, values in enumerate(trials()[:3]):
        for seed in SEEDS:
            rows.append(
                {
                    "variant": "continuous-discounted",
                    "trial": str(trial),
                    "seed": str(seed),
                    **{k: str(v) for k, v in values.items()},
                    "average_reward_lr": "",
                    "exploration_rate": "",
                    "mean_reward": str(float(trial == 2) - 1.0 + 0.01 * seed),
                    "mean_failures": "2.0",
                    "final_reward": "0.5",
                    "final_failures": "1.0",
                    "collisions": "0",
                    "n_units": "300.0",
                    "steps_per_second": "5000.0",
                }
            )
    return rows


def test_report_marks_the_choice_and_the_yaml_holds_its_settings() -> None:
    session = {"command": "cmd", "git_commit": "abc", "workers": 1, "runs_executed": 9, "wall_seconds": 60.0}
    meta = {"n_runs": 9, "code_versions": ["h"], "sessions": [session | {"finished_utc": "now"}]}
    rows = _rows()
    text, chosen_yaml = report(rows, meta)
    assert trial_results(rows)[2].mean_reward > trial_results(rows)[0].mean_reward
    assert "| 2 **(chosen)** |" in text
    assert "| continuous-discounted | 2 |" in text
    assert "run by `cmd` (git abc, 1 worker(s), 9 runs, 1.0 min, finished now UTC)." in text
    import yaml

    table = yaml.safe_load(chosen_yaml)
    assert table["continuous-discounted"]["trial"] == 2
    assert table["continuous-discounted"]["settings"]["gamma"] == trials()[2]["gamma"]
    assert "average_reward_lr" not in table["continuous-discounted"]["settings"]
