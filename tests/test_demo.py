"""The main job (``make demo`` = ``python -m sb3_cq.tools.demo``), end to end, and its pieces."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import imageio.v3 as iio
import numpy as np
import pytest

from sb3_cq.tools.demo import EpisodeSeeds, run_reflex
from sb3_cq.tools.demo import main as demo_main

# Subprocess time-outs only guard against a hang; they are never a speed check (a loaded CI machine
# can be several times slower than a developer's).
HANG_GUARD_S = 1800.0


def _demo(tmp_path: Path, *args: str, timeout: float = HANG_GUARD_S) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "sb3_cq.tools.demo", *args],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    """Exactly what ``make demo`` runs (``python -m sb3_cq.tools.demo``, defaults), in a fresh folder."""
    tmp = tmp_path_factory.mktemp("demo")
    result = _demo(tmp)
    assert result.returncode == 0, result.stderr[-3000:]
    return tmp, result.stdout


def _table(out: str) -> list[str]:
    return [line for line in out.splitlines() if re.match(r"^\s*\d+-\d+\s+\d+ \|", line)]


def test_demo_reports_its_budget_and_time(demo_run):
    # The time is printed for the user, never asserted: speed is measured by benchmarks/ scripts.
    _, out = demo_run
    assert re.search(r"10000 steps, 40 episodes in [\d.]+ s", out)


def test_demo_says_plainly_which_is_better(demo_run):
    _, out = demo_run
    for what in ("learning, last 5 episodes", "deployed, 5 new episodes"):
        block = out.split(f"which is better ({what}")[1].splitlines()[1:5]
        names = [line.split()[0] for line in block]
        assert names == ["failures", "reward", "steering", "collisions"], block
        for line in block:
            caq, reflex = (float(v) for v in line.rsplit("(", 1)[1].rstrip(")").split(" vs "))
            winner = line.split("]")[-1].split()[0] if "steering" in line else line.split()[1]
            lower_better = not line.startswith("  reward")
            expected = "a" if caq == reflex else ("CAQ" if (caq < reflex) == lower_better else "the")
            assert winner == expected, line


def test_deploy_is_the_stock_loop_and_the_reflex_reference():
    from sb3_cq.tools.demo import deploy

    rows = deploy(None, [7])
    env = gym.make("WallFollowing-v1")
    from wallfollow import run_reflex_episode

    ref = run_reflex_episode(env, seed=7)
    assert rows[0]["failures"] == ref["failures"] and rows[0]["reward"] == pytest.approx(ref["reward"])


def test_demo_prints_a_table_beside_the_reflex_robot(demo_run):
    _, out = demo_run
    assert "same seeds for both" in out
    rows = _table(out)
    assert [row.split()[0] for row in rows] == [f"{k + 1}-{k + 5}" for k in range(0, 40, 5)]
    assert [int(row.split()[1]) for row in rows] == list(range(1250, 10_001, 1250))
    # The reflex column is the reflex-only robot on the demo's episode seeds 0..4.
    learner, reflex = rows[0].split("|")[1:]
    expected = run_reflex(5, seed=0)
    failures, reward, steer, collisions = (float(value) for value in reflex.split())
    assert failures == pytest.approx(np.mean([row["failures"] for row in expected]), abs=0.051)
    assert reward == pytest.approx(np.mean([row["reward"] for row in expected]), abs=0.051)
    assert steer == pytest.approx(np.mean([row["steer_deg"] for row in expected]), abs=0.51)
    assert collisions == pytest.approx(np.mean([row["collisions"] for row in expected]), abs=0.051)
    units_new, map_units = (int(value) for value in learner.split()[4:6])
    assert 0 < units_new <= map_units
    # The map only grows: its size column never decreases, and the new units add up to it.
    sizes = [int(row.split("|")[1].split()[5]) for row in rows]
    assert sizes == sorted(sizes)
    assert sum(int(row.split("|")[1].split()[4]) for row in rows) == sizes[-1]


def test_demo_writes_model_png_and_tensorboard_and_says_where(demo_run):
    tmp, out = demo_run
    model_file = tmp / "demo_output" / "caq_wallfollowing.zip"
    assert f"model:       {Path('demo_output') / 'caq_wallfollowing.zip'}" in out
    assert "open it with: .venv/bin/tensorboard --logdir runs" in out
    from sb3_cq import ContinuousActionQ

    model = ContinuousActionQ.load(model_file)
    action, _ = model.predict(np.full(16, 0.5, dtype=np.float32), deterministic=True)
    assert action.shape == (1,) and -1.0 <= float(action[0]) <= 1.0
    for name in ("last_trajectory.png", "last_map_units.png"):
        image = iio.imread(tmp / "demo_output" / name)
        assert image.ndim == 3 and image.shape[2] in (3, 4) and image.shape[0] > 100
        assert image.std() > 0, f"{name} is blank"
    assert "(episode 40)" in out  # pictures after episode 1 and every 5th: the last one is episode 40
    assert list((tmp / "runs").rglob("events.out.tfevents.*"))


@pytest.mark.parametrize("steps", ["0", "-5"])
def test_bad_step_count_is_named(capsys, steps):
    with pytest.raises(SystemExit) as error:
        demo_main(["--steps", steps])
    assert error.value.code == 2
    assert f"--steps must be a positive number of steps, got {steps}" in capsys.readouterr().err


def test_short_demo_in_process(tmp_path, capsys):
    files = demo_main(
        ["--steps", "300", "--output", str(tmp_path / "o"), "--tensorboard-log", str(tmp_path / "tb")]
    )
    out = capsys.readouterr().out
    assert "300 steps, 1 episodes" in out and not _table(out)  # fewer than 5 episodes: no table row
    assert files["model"].is_file() and files["trajectory"].is_file()
    assert "(episode 1)" in out


def test_episode_seeds_give_both_robots_the_same_starts():
    import wallfollow  # noqa: F401

    first, second = (EpisodeSeeds(gym.make("WallFollowing-v1"), seed=11) for _ in range(2))
    obs_a, _ = first.reset()
    obs_b, _ = second.reset()
    np.testing.assert_array_equal(obs_a, obs_b)
    # Different actions in episode 1 ...
    for _ in range(20):
        first.step(np.array([1.0], dtype=np.float32))
        second.step(np.array([-1.0], dtype=np.float32))
    # ... the same start in episode 2, equal to a fresh env reset with seed 12.
    obs_a, _ = first.reset()
    obs_b, _ = second.reset()
    np.testing.assert_array_equal(obs_a, obs_b)
    fresh, _ = gym.make("WallFollowing-v1").reset(seed=12)
    np.testing.assert_array_equal(obs_a, fresh)
    # An explicit seed restarts the sequence.
    again, _ = first.reset(seed=11)
    start, _ = gym.make("WallFollowing-v1").reset(seed=11)
    np.testing.assert_array_equal(again, start)


def test_reflex_run_is_deterministic_and_complete():
    rows = run_reflex(2, seed=4)
    assert rows == run_reflex(2, seed=4)
    assert all(row["length"] == 250 for row in rows)
    assert all(row["collisions"] == 0 for row in rows)  # the reflexes are safe (section 4)
