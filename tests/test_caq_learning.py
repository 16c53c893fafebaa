"""The learning check of issue 3 on WallFollowing-v1 (Table 1 defaults, continuous discounted, 10,000 steps).

benchmarks/learning_check.py prints the same figures. The issue asks that CAQ's failures per episode over
its last 5 episodes be below the reflex-only robot's, on 3 seeds. With this env's reflex (far better than
the paper's: the paper's reflex-only robot failed 7 times per episode) that does not reproduce; the test
says so (strict xfail: it turns into a failure, asking for the README to be updated, the day it passes).
What CAQ does do within 10,000 steps is learn: its failures fall from its first to its last episodes.
"""

import numpy as np
import pytest

from benchmarks.learning_check import WINDOW, check

SEEDS = (0, 1, 2)


@pytest.fixture(scope="module")
def results():
    return [check(seed, 10_000) for seed in SEEDS]


def test_caq_failures_fall_while_it_learns(results):
    first = np.mean([r["caq_first"] for r in results])
    last = np.mean([r["caq_last"] for r in results])
    assert all(r["episodes"] == 40 for r in results)
    assert last < first, f"failures per episode: first {WINDOW} episodes {first:.2f}, last {last:.2f}"


@pytest.mark.xfail(
    strict=True,
    reason="does not reproduce with this env's reflex (see the README's algorithm section and "
    "benchmarks/learning_check.py for the figures)",
)
def test_caq_beats_the_reflex_only_robot_within_10000_steps_on_3_seeds(results):
    assert all(r["caq_last"] < r["reflex_mean"] for r in results), results
