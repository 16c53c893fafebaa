"""benchmarks/scripts/speed_against.py: the revision is extracted with its env, refused when its env cannot
run beside this checkout's sb3_cq, and the summary gives each side's medians."""

import subprocess

import pytest

from benchmarks.scripts import speed_against


def run_row(share):
    return {"cpu_share": share, "wall_share": share - 0.01, "agent_cpu_us": 40.0, "env_cpu_us": 80.0,
            "steps_per_s": 8000.0}  # fmt: skip


def test_summary_gives_each_sides_median_per_variant():
    rounds = {
        "then": [{"continuous-discounted": run_row(s)} for s in (0.40, 0.38, 0.39)],
        "now": [{"continuous-discounted": run_row(s)} for s in (0.37, 0.36, 0.50)],
    }
    lines = speed_against.summary(rounds)
    assert len(lines) == 2
    assert lines[0].split()[:2] == ["continuous-discounted", "then"] and "CPU  39.0%" in lines[0]
    assert lines[1].split()[:2] == ["continuous-discounted", "now"] and "CPU  37.0%" in lines[1]


def test_an_unknown_revision_is_refused(tmp_path):
    with pytest.raises(SystemExit, match="git archive 'no-such-revision' failed"):
        speed_against.extract("no-such-revision", tmp_path)


def test_a_revision_whose_env_imports_sb3_cq_is_refused_unless_it_is_this_env(tmp_path):
    # c358608's env imports the reflex protocol from sb3_cq and differs from today's: it cannot stand beside
    # another sb3_cq; HEAD's env is today's (in a clean checkout), the same code on both sides: taken
    known = subprocess.run(["git", "-C", str(speed_against.ROOT), "cat-file", "-e", "c358608^{commit}"])
    if known.returncode != 0:
        pytest.skip("a shallow clone without the revision")
    with pytest.raises(SystemExit, match=r"imports sb3_cq .* and differs from this checkout's"):
        speed_against.extract("c358608", tmp_path / "old")
    clean = subprocess.run(["git", "-C", str(speed_against.ROOT), "diff", "--quiet", "HEAD", "--", "envs"])
    if clean.returncode == 0:
        speed_against.extract("HEAD", tmp_path / "head")
        assert (tmp_path / "head" / "envs" / "wallfollow" / "__init__.py").is_file()


def test_issue_19s_base_revision_is_extracted_with_its_env(tmp_path):
    known = subprocess.run(["git", "-C", str(speed_against.ROOT), "cat-file", "-e", "12d140d^{commit}"])
    if known.returncode != 0:
        pytest.skip("a shallow clone without issue 19's base revision")
    speed_against.extract("12d140d", tmp_path)
    assert (tmp_path / "sb3_cq" / "__init__.py").is_file()
    assert (tmp_path / "envs" / "wallfollow" / "__init__.py").is_file()
