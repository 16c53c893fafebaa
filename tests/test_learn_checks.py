"""The pure check of what an env's info says while learning (issue 21, item 5): check_failure_flag names the
env, the step and the value (the rewards' checks are tested through learn(), tests/test_learn_inputs.py)."""

from __future__ import annotations

import numpy as np
import pytest

from sb3_cq.caq.stepping import check_failure_flag


@pytest.mark.parametrize(
    ("value", "expected"),
    [(True, True), (False, False), (np.bool_(True), True), (1, True), (0, False), (np.array([True]), True)],
)
def test_failure_flags(value, expected):
    assert check_failure_flag(value, env_index=0, step=1) is expected


@pytest.mark.parametrize("value", [np.array([1, 0]), 2, "yes", None, 0.5, np.array([])])
def test_an_ambiguous_failure_flag_is_named(value):
    with pytest.raises(ValueError, match=r"info\['failure'\] of env 1 at step 5 is .*expected True or False"):
        check_failure_flag(value, env_index=1, step=5)
