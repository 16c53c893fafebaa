"""The committed benchmark results: the README's results section is what the scripts wrote, and the
committed reports rebuild from their own CSVs (so no figure in them was typed by hand)."""

import shutil
from pathlib import Path

import pytest

from benchmarks import readme, report

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"


def test_readme_results_section_is_the_generated_one():
    text = (ROOT / "README.md").read_text()
    start = text.index(readme.MARKER) + len(readme.MARKER)
    end = text.index("<!-- section: ", start)
    assert text[start:end] == "\n\n" + readme.section_text() + "\n", (
        "README's results section differs from the committed summaries: run `python -m benchmarks.readme`"
    )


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
    """`python -m benchmarks.frozen SUITE` exports the commit with git archive and runs the suite there."""
    import subprocess
    import sys

    result = subprocess.run(
        [sys.executable, "-m", "benchmarks.frozen", "no-such-suite"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
        timeout=1800,
    )
    # the exported copy's benchmarks.suite parsed the arguments (and refused the suite's name)
    assert "from an export of" in result.stdout, result.stdout + result.stderr
    assert result.returncode == 2 and "invalid choice: 'no-such-suite'" in result.stderr
    bad = subprocess.run(
        [sys.executable, "-m", "benchmarks.frozen", "quick", "--commit", "no-such-commit"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
        timeout=1800,
    )
    assert bad.returncode == 2 and "is not a commit" in bad.stderr
