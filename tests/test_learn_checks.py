"""Pure checks of what an env returns while learning (issue 21, items 2 and 5), for the learn loop to call:
check_reward and check_failure_flag name the env, the step and the value."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sb3_cq.validation import FLOAT32_MAX, check_failure_flag, check_reward


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        (0.1, 0.1),
        (-3, -3.0),
        (np.float32(0.5), 0.5),
        (np.array([2.0]), 2.0),
        (np.array(1), 1.0),
        (FLOAT32_MAX, FLOAT32_MAX),
    ],
)
def test_finite_rewards_come_back_as_floats(value, expected):
    reward = check_reward(value, env_index=0, step=7)
    assert type(reward) is float and reward == expected


@pytest.mark.parametrize(
    ("value", "said"),
    [
        (math.nan, "nan"),
        (math.inf, "inf"),
        (-math.inf, "-inf"),
        (np.float64(3.5e38), "3.5e+38"),  # its float32 cast is inf
        (10**400, "an integer too large for a float"),
        (None, "NoneType None"),
        ("0.1", "str '0.1'"),
        (1 + 2j, "complex"),
        (np.array([1.0, 2.0]), "ndarray of shape (2,)"),
        (np.array(["a"]), "ndarray of shape (1,)"),
        (True, "bool True"),
    ],
)
def test_every_malformed_reward_is_named_with_the_env_and_the_step(value, said):
    with pytest.raises(ValueError) as error:
        check_reward(value, env_index=3, step=11)
    message = str(error.value)
    assert message.startswith("the reward of env 3 at step 11 is ")
    assert said in message and "expected a finite real number with |reward| <= 3.4e+38 (float32)" in message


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
