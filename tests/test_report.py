"""benchmarks/report/: the README and results page rewrite, the moonshot line, the safe reflex column,
the trajectory figures' failure points."""

from __future__ import annotations

import numpy as np
import pytest


def test_readme_rewrites_only_the_results_section_and_the_summary(tmp_path):
    from benchmarks.report import readme

    page, front = tmp_path / "results.md", tmp_path / "README.md"
    page.write_text(
        "# x\n\n<!-- section: zoo -->\nzoo text\n\n<!-- section: results -->\nOLD-CONTENT-42\n\n"
        "<!-- section: reliability -->\nkept\n"
    )
    front.write_text("# y\n\n<!-- section: summary -->\nOLD-SUMMARY-7\n\n<!-- section: docs -->\nlinks\n")
    readme.rewrite(front, page)
    text, head = page.read_text(), front.read_text()
    assert "zoo text" in text and text.endswith("<!-- section: reliability -->\nkept\n")
    assert "OLD-CONTENT-42" not in text and "python -m benchmarks.suites paper" in text
    assert "](../benchmarks/results/" in text  # links re-rooted for docs/
    assert "OLD-SUMMARY-7" not in head and head.endswith("<!-- section: docs -->\nlinks\n")
    assert "## Results in short" in head and "docs/results.md" in head
    readme.rewrite(front, page)  # idempotent
    assert page.read_text() == text and front.read_text() == head
    page.write_text("no marker")
    with pytest.raises(ValueError, match="section: results"):
        readme.rewrite(front, page)


# ------------------------------------------------------------------------------------------------
# the moonshot line, on made-up summaries
# ------------------------------------------------------------------------------------------------


def _moonshot_data(tuned_reward=20.0, tuned_failures=10.0, missing=(), budgets=("10k", "100k")):
    import pandas as pd

    from benchmarks.report import Data

    rows, specs = [], []
    values = {  # group -> (evaluation reward, failures while learning) at the long budget
        "dqn": (2.0, 17_000.0),
        "ppo": (-10.0, 5_000.0),
        "sac": (18.0, 3_000.0),
        "residual-sac": (12.0, 400.0),
    }
    for budget in budgets:
        steps = int(budget[:-1]) * 1000
        # the shipped tuned entry's group (benchmarks.suites.baselines.TUNED_GROUP)
        for group, algo, n in (("caq-tuned-34", "caq", 3), *((g, g.replace("-", "_"), 2) for g in values)):
            reward, failures = (tuned_reward, tuned_failures) if group == "caq-tuned-34" else values[group]
            for seed in range(n):
                run_id = f"{group}-{budget}-s{seed}"
                if run_id in missing:
                    continue
                rows.append(
                    {
                        "run_id": run_id, "group": group, "algo": algo, "budget": budget, "seed": seed,
                        "eval/failures": 0.0, "eval/reward": reward + 0.1 * seed,
                        "room/cum_failures": failures + seed, "room/cum_collisions": 0.0,
                        "room/steps_to_learned": np.nan, "room/wall_to_learned": np.nan,
                        "room/steps_per_second": 100.0, "room/steps": float(steps),
                    }
                )  # fmt: skip
                specs.append({"group": group, "budget": budget, "phases": [{"steps": steps}]})
    empty = pd.DataFrame()
    return Data(None, pd.DataFrame(rows), empty, empty, empty, {"missing_runs": list(missing)}, specs)


def test_moonshot_holds_does_not_hold_and_not_measurable():
    from benchmarks.report import moonshot

    line = moonshot(_moonshot_data())
    assert "tuned CAQ at 10,000 steps reaches the evaluation reward of the best baseline" in line
    assert "100,000 steps" in line and "**holds**" in line
    # IQMs of the made-up runs: tuned CAQ 20.1 and 11 (3 runs), SAC 18.05 and 3,000.5 (2 runs)
    assert "tuned CAQ 20.10 [" in line and "vs sac 18.05 [" in line and "11.00 vs sac's 3,000" in line
    # the reward is not reached
    assert "**does not hold**" in moonshot(_moonshot_data(tuned_reward=17.0))
    # more than a tenth of the best baseline's failures (IQM 300.2 against sac's 3,000.5 is just over)
    assert "**does not hold**" in moonshot(_moonshot_data(tuned_failures=299.2))
    assert "**holds**" in moonshot(_moonshot_data(tuned_failures=299.0))
    # a partial suite: the long budget's SAC runs are not there yet
    partial = moonshot(_moonshot_data(missing=("sac-100k-s0", "sac-100k-s1")))
    assert "**not measurable**" in partial and "sac (100k)" in partial
    assert "**not measurable**" in moonshot(_moonshot_data(budgets=("10k",)))


@pytest.mark.slow
def test_report_safe_reflex_and_explored_columns(tmp_path):
    """The committed paper results' Table 1 column copied as a made-up safe-reflex column (each group
    again with the "-safe" suffix) and a made-up explored column ("-explored"): the paper reflex's claims
    table comes first and is unchanged, the safe reflex's follows with the paper reflex's verdicts beside
    its own, the explored column's last with both others' verdicts beside its own and its settings; each
    column's figures have their own files."""
    import json
    import shutil
    from pathlib import Path

    import pandas as pd

    from benchmarks.report import build_report

    committed = Path(__file__).resolve().parents[1] / "benchmarks" / "results" / "paper"
    out = tmp_path / "paper"
    shutil.copytree(committed, out, ignore=shutil.ignore_patterns("*.png"))
    runs = pd.read_csv(out / "runs.csv")
    suffixed = ("-safe", "-explored")
    runs = runs[~runs["group"].str.endswith(suffixed)]  # the Table 1 column only
    for path in (out / "episodes").glob("*.csv"):
        if path.stem not in set(runs["run_id"]):
            path.unlink()
    assert all(r == f"{g}-s{s}" for r, g, s in zip(runs["run_id"], runs["group"], runs["seed"], strict=True))
    copies = {
        sfx: {
            r: f"{g}{sfx}-s{s}" for r, g, s in zip(runs["run_id"], runs["group"], runs["seed"], strict=True)
        }
        for sfx in suffixed
    }
    tables = {name: pd.read_csv(out / name) for name in ("evaluation.csv", "trajectories.csv")}
    tables = {name: t[t["run_id"].isin(runs["run_id"])] for name, t in tables.items()}
    specs = [sp for sp in json.loads((out / "specs.json").read_text()) if sp["run_id"] in set(runs["run_id"])]
    all_runs, all_specs = [runs], list(specs)
    for sfx, ids in copies.items():
        all_runs.append(runs.assign(run_id=runs["run_id"].map(ids), group=runs["group"] + sfx))
        all_specs += [{**sp, "group": sp["group"] + sfx, "run_id": ids[sp["run_id"]]} for sp in specs]
        for path in [p for p in (out / "episodes").glob("*.csv") if p.stem in ids]:
            t = pd.read_csv(path)
            t.assign(run_id=t["run_id"].map(ids)).to_csv(
                out / "episodes" / f"{ids[path.stem]}.csv", index=False
            )
    pd.concat(all_runs).to_csv(out / "runs.csv", index=False)
    for name, t in tables.items():
        parts = [t, *(t.assign(run_id=t["run_id"].map(ids)) for ids in copies.values())]
        pd.concat(parts).to_csv(out / name, index=False)
    (out / "specs.json").write_text(json.dumps(all_specs))
    text = build_report(out).read_text()
    first = text.index("## Claims of section 4 and the conclusions\n")
    second = text.index("## Claims of section 4 and the conclusions, with the safe reflex")
    third = text.index("## Claims of section 4 and the conclusions, with the explored settings")
    assert first < second < third
    old = (committed / "report.md").read_text()
    table = old[old.index("## Claims") : old.index("\n## ", old.index("## Claims") + 1)]
    assert text[first : first + len(table)] == table
    safe_table = text[second : text.index("\n## ", second + 1)]
    assert "| verdict | verdict, paper reflex | criterion |" in safe_table
    explored_table = text[third : text.index("\n## ", third + 1)]
    assert "| verdict | verdict, Table 1 | verdict, safe reflex | criterion |" in explored_table
    # the same data in every column: every row's verdicts agree
    rows = [r.split(" | ") for r in safe_table.splitlines() if r.startswith("| §")]
    assert rows and all(r[4].strip("*") == r[5] for r in rows)
    rows = [r.split(" | ") for r in explored_table.splitlines() if r.startswith("| §")]
    assert rows and all(r[4].strip("*") == r[5] == r[6] for r in rows)
    assert "## The settings (with the explored settings)" in text
    for name in ("figure3", "figure9", "figure6a"):
        assert (out / f"{name}-safe.png").stat().st_size > 10_000 and (out / f"{name}.png").exists()
        assert (out / f"{name}-explored.png").stat().st_size > 10_000
    summary = (out / "summary.md").read_text()
    assert summary.index("claims of the paper hold.") < summary.index(
        "claims of the paper hold, with the safe"
    )
    assert summary.index("hold, with the safe") < summary.index("hold, with the explored settings")


def _magenta(png) -> int:
    import imageio.v3 as iio

    image = iio.imread(png)[..., :3].astype(int)
    return int(((image[..., 0] > 150) & (image[..., 1] < 90) & (image[..., 2] > 150)).sum())


def test_trajectory_figures_draw_the_failure_points(tmp_path):
    from benchmarks.report import plots

    xy = np.array([[1.0, 1.0], [2.0, 1.0], [3.0, 1.5], [4.0, 1.5]])
    plain = plots.trajectory("WallFollowing-v1", [xy], tmp_path / "plain.png", "no failures")
    failed = plots.trajectory("WallFollowing-v1", [xy], tmp_path / "failed.png", "two", failures=xy[1:3])
    # the rings (and their legend entry) are magenta; nothing else in the figure is
    assert _magenta(plain) == 0 and _magenta(failed) > 50
