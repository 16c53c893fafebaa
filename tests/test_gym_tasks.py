"""CAQ on standard Gymnasium tasks: the shipped reflex is taken by itself, and the zoo entries work."""

from __future__ import annotations

import gymnasium as gym
import pytest

from sb3_cq import ContinuousActionQ
from sb3_cq.reflexes import CartPoleReflex, MountainCarReflex, PendulumReflex
from sb3_cq.zoo import hyperparameters, main

TASKS = {
    "Pendulum-v1": PendulumReflex,
    "MountainCarContinuous-v0": MountainCarReflex,
    "CartPole-v1": CartPoleReflex,
}


@pytest.mark.parametrize("env_id", list(TASKS))
def test_the_shipped_reflex_is_taken_for_a_known_id(env_id):
    model = ContinuousActionQ(env=gym.make(env_id), seed=0, **hyperparameters("caq", env_id))
    assert isinstance(model.reflex, TASKS[env_id])
    model.learn(300)
    assert model.policy.itpm.n_units >= 1


def test_an_env_without_a_reflex_is_refused_with_the_known_ids():
    with pytest.raises(ValueError, match=r"Acrobot-v1\) has no `reflex` attribute.*Pendulum-v1"):
        ContinuousActionQ("ITPMPolicy", gym.make("Acrobot-v1"), action_mode="discrete", n_actions=3)


def test_zoo_entries_measure_k_r_in_shares_of_the_bounds():
    for env_id in ("Pendulum-v1", "MountainCarContinuous-v0"):
        assert hyperparameters("caq", env_id)["observation_scale"] == "bounds"
    assert hyperparameters("caq", "CartPole-v1")["action_mode"] == "discrete"


def test_the_zoo_trains_caq_on_pendulum(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    main(["train", "--algo", "caq", "--env", "Pendulum-v1", "-n", "400", "--eval-freq", "-1", "--seed", "0"])
    assert list(tmp_path.glob("logs/caq/Pendulum-v1_*/Pendulum-v1.zip"))
