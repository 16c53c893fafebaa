"""The committed benchmark results: docs/results.md's results section and the README's summary are what
the scripts wrote, and the committed reports rebuild from their own CSVs (so no figure in them was typed
by hand)."""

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
