"""The learning check on WallFollowing-v1 (benchmarks/scripts/learning_check.py prints the same figures).

In the paper's regime (the v1 world: the calibrated "paper" reflex, the reflexes acting after a failure)
CAQ must end better than the reflex-only robot it starts from, within 10,000 steps, on seeds 0-2:
Table 1's settings in failures once deployed (the paper's failure claim; its reward does not beat the
reflex's, see the README results), the tuned settings in failures and reward both while learning and
deployed. Runs are deterministic for a seed, so these are not statistical tests; the statistics over 15
seeds are in the benchmark suites' reports.
"""

import numpy as np
import pytest

from benchmarks.scripts.learning_check import check

SEEDS = (0, 1, 2)


@pytest.fixture(scope="module")
def results():
    return [check(seed, 10_000) for seed in SEEDS]


def _mean(results, setting, where, key):
    return float(np.mean([r[setting][where][key] for r in results]))


def test_table1_caq_deployed_fails_less_than_the_reflex(results):
    assert _mean(results, "table1", "eval", "failures") < _mean(results, "table1", "reflex", "failures")


def test_deployed_failures_agree_with_final_learning_failures(results):
    # the stock predict loop gets the reflexes after a failure from the env, as learn() does
    for setting in ("table1", "tuned"):
        deployed = _mean(results, setting, "eval", "failures")
        assert deployed <= 2 * _mean(results, setting, "learn", "failures") + 0.5, setting


@pytest.mark.parametrize("where", ["learn", "eval"])
def test_tuned_caq_beats_the_reflex_in_failures_and_reward_on_every_seed(results, where):
    for r in results:
        assert r["tuned"][where]["failures"] < r["tuned"]["reflex"]["failures"], r["tuned"]
        assert r["tuned"][where]["reward"] > r["tuned"]["reflex"]["reward"], r["tuned"]
        assert r["tuned"]["learn_collisions"] == 0 and r["tuned"]["eval"]["collisions"] == 0
