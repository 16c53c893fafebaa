"""The environment's behaviour fingerprint (tests/env_fingerprint.py): exact, complete and reproducible."""

from __future__ import annotations

import numpy as np
import pytest
from env_fingerprint import STATE, _bytes, digest, fingerprint, rollout_records


@pytest.mark.parametrize("policy", ["reflex", "random"])
def test_same_seed_same_fingerprint_other_seed_another(policy):
    a = fingerprint("WallFollowing-v1", "grid", policy, steps=30, seed=3)
    assert a == fingerprint("WallFollowing-v1", "grid", policy, steps=30, seed=3)
    assert a[0] != fingerprint("WallFollowing-v1", "grid", policy, steps=30, seed=4)[0]


def test_every_step_records_the_state_and_every_info_key():
    records = list(rollout_records("WallFollowingDiscrete-v1", "grid", "random", steps=3))
    assert len(records) == 4  # the reset, then one per step
    info_keys = ("failure", "collision", "recovery", "steer_deg", "distance", "reflex_action", "pose")
    for rec in records:
        for name in (*STATE, *info_keys):
            assert f"|{name}=".encode() in rec, name


def test_byte_form_tells_apart_what_compares_equal():
    # 0 and 0.0, float32 and float64 zeros, (2,) and (1, 2) arrays are equal under ==, not here
    assert _bytes(0) != _bytes(0.0)
    assert _bytes(np.zeros(2, np.float32)) != _bytes(np.zeros(2, np.float64))
    assert _bytes(np.zeros(2)) != _bytes(np.zeros((1, 2)))
    assert _bytes(0.1 + 0.2) != _bytes(0.3)  # the exact float, not a rounded one
    assert digest(iter([b"ab", b"c"])) != digest(iter([b"a", b"bc"]))  # records are length-prefixed
