"""AffineReward: the learner's reward in the paper's units; the form `-conf residual_scaled` of Pendulum-v1
starts exactly from the reflex, learns on the scaled reward and is evaluated on the env's own return;
tune_gym's screening of a study's trials on training seeds."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

from sb3_cq import ActionRepeat, AffineReward, ContinuousActionQ, ResidualReflexWrapper, reflex_for
from sb3_cq.zoo import entry, hyperparameters, wrap_env

ENV = "Pendulum-v1"


@pytest.mark.parametrize(("offset", "scale"), [(0.0, 1.0), (1.313, 0.047623), (-2.5, 3.0)])
def test_every_reward_becomes_scale_times_reward_plus_offset(offset, scale):
    plain, env = gym.make(ENV), AffineReward(gym.make(ENV), offset=offset, scale=scale)
    plain.reset(seed=3)
    env.reset(seed=3)
    for _ in range(20):
        action = np.array([0.7], dtype=np.float32)
        obs, z, *_ = plain.step(action)
        obs2, z2, *_ = env.step(action)
        np.testing.assert_array_equal(obs, obs2)
        assert z2 == scale * (float(z) + offset)


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"scale": 0.0}, ValueError, "scale must be > 0"),
        ({"scale": -1.0}, ValueError, "scale must be > 0"),
        ({"scale": math.inf}, ValueError, "scale must be finite"),
        ({"offset": math.nan}, ValueError, "offset must be finite"),
        ({"offset": "1"}, TypeError, "offset must be a real number"),
        ({"scale": True}, TypeError, "scale must be a real number"),
    ],
)
def test_a_bad_offset_or_scale_is_refused(kwargs, error, message):
    with pytest.raises(error, match=message):
        AffineReward(gym.make(ENV), **kwargs)


def test_the_scaled_form_s_constants_follow_from_the_reward_definition_and_the_reflex_s_score():
    """caq_residual_scaled.yml: offset = minus the reflex's mean reward per step in
    benchmarks/results/gym_reflexes.md; scale = the paper's reward width 3.1 over one decision's width."""
    from pathlib import Path

    wrappers = [next(iter(w)) for w in entry("caq", ENV, "residual_scaled")["env_wrapper"]]
    assert wrappers == [
        "sb3_cq.wrappers.residual.ResidualReflexWrapper",
        "sb3_cq.wrappers.reward_scale.AffineReward",
        "sb3_cq.wrappers.action_repeat.ActionRepeat",
    ]
    affine = entry("caq", ENV, "residual_scaled")["env_wrapper"][1][
        "sb3_cq.wrappers.reward_scale.AffineReward"
    ]
    table = (Path(__file__).resolve().parent.parent / "benchmarks/results/gym_reflexes.md").read_text()
    shipped = f"| {ENV} | `PendulumReflex(pump_torque=1.0"
    row = next(line for line in table.splitlines() if line.startswith(shipped))
    reflex_return = float(row.split("|")[3].split("±")[0])
    assert affine["offset"] == pytest.approx(-reflex_return / 200, abs=5e-4)
    width = 4 * (math.pi**2 + 0.1 * 8.0**2 + 0.001 * 2.0**2)
    assert affine["scale"] == pytest.approx(3.1 / width, abs=1e-6)


def test_the_scaled_form_starts_from_the_reflex_and_learns_on_the_scaled_reward(tmp_path):
    """Before any TD update the executed actions are the reflex's (every unit favours the zero
    correction); the rewards the learner sees are the affine ones, summed over a decision's 4 steps."""
    from sb3_cq.wrappers.residual import ZeroCorrection

    env = wrap_env(gym.make(ENV), "caq", ENV, conf="residual_scaled")
    assert isinstance(env, ActionRepeat) and isinstance(env.env, AffineReward)
    assert isinstance(env.env.env, ResidualReflexWrapper)
    kwargs = hyperparameters("caq", ENV, conf="residual_scaled")
    model = ContinuousActionQ(env=env, seed=0, **{**kwargs, "other_q_fraction": 0.0})
    assert model.reflex == ZeroCorrection(1)
    reflex, plain = reflex_for(ENV), gym.make(ENV)
    obs, _ = env.reset(seed=5)
    expected, _ = plain.reset(seed=5)
    for _ in range(20):
        correction, _ = model.predict(obs, deterministic=True)
        assert correction[0] == 0.0
        obs, z, *_ = env.step(correction)
        total = 0.0
        for _ in range(4):
            expected, r, *_ = plain.step(reflex(expected))
            total += env.env.scale * (float(r) + env.env.offset)
        np.testing.assert_array_equal(obs, expected)
        assert z == pytest.approx(total, rel=1e-12)
    model.learn(200)
    model.save(tmp_path / "m.zip")
    assert ContinuousActionQ.load(tmp_path / "m.zip").reflex == ZeroCorrection(1)


def test_evaluation_reports_the_env_s_own_return_not_the_learner_s_reward():
    """benchmarks.runner.evaluation.evaluate and tune_gym's episode_return under the scaled form's wrappers: a
    model that runs exactly the reflex scores exactly the reflex's own return on the same seeds."""
    from benchmarks.runner.evaluation import evaluate
    from benchmarks.scripts.tune_gym import episode_return, recorded

    env = wrap_env(gym.make(ENV), "caq", ENV, conf="residual_scaled")
    kwargs = hyperparameters("caq", ENV, conf="residual_scaled")
    model = ContinuousActionQ(env=env, seed=0, **kwargs)  # an empty map: the zero correction
    seeds = [11, 12]
    reflex = [episode_return(recorded(ENV), reflex_for(ENV), s) for s in seeds]
    wrapper = lambda e: wrap_env(e, "caq", ENV, "residual_scaled")  # noqa: E731
    rows = evaluate(model, ENV, seeds, wrapper=wrapper, columns=())
    assert [r["reward"] for r in rows] == pytest.approx(reflex, rel=1e-12)
    scaled = wrap_env(recorded(ENV), "caq", ENV, "residual_scaled")
    act = lambda o: model.predict(o, deterministic=True)[0]  # noqa: E731
    assert [episode_return(scaled, act, s) for s in seeds] == pytest.approx(reflex, rel=1e-12)
    assert reflex[0] < -1.0  # a return in the env's units, not the learner's (about 0 for the reflex)


class _Pool:
    def map(self, fn, jobs, chunksize=1):
        return [fn(job) for job in jobs]


def test_screening_keeps_the_trials_best_on_average_over_the_training_seeds(monkeypatch):
    """The study's best trial on its one seed is not kept when others do better on the screening seeds;
    the defaults always go on; the report lists every screened trial with its study value."""
    import benchmarks.scripts.tune_gym as tune_gym

    score = {"#1": [-100.0, -300.0, -300.0], "#2": [-200.0, -200.0, -190.0], "#3": [-250.0, -150.0, -160.0]}
    seeds = range(1002, 1005)

    def fake_run(job):
        env_id, form, name, _, seed, eval_episodes = job
        assert seed in seeds and name != "defaults" and eval_episodes == 7
        return {"env": env_id, "form": form, "name": name, "seed": seed, "caq": score[name][seed - 1002]}

    monkeypatch.setattr(tune_gym, "run_one", fake_run)
    monkeypatch.setattr(tune_gym, "trial_values", lambda e, f: {"#1": -90.0, "#2": -120.0, "#3": -130.0})
    settings = {(ENV, "residual_scaled"): {"defaults": {}, "#1": {"a": 1}, "#2": {"a": 2}, "#3": {"a": 3}}}
    kept, lines = tune_gym.screen(_Pool(), settings, seeds, top=2, eval_episodes=7)
    assert kept == {(ENV, "residual_scaled"): {"defaults": {}, "#2": {"a": 2}, "#3": {"a": 3}}}
    rows = [line for line in lines if line.startswith(f"| {ENV}")]
    assert [r.split("|")[3].strip() for r in rows] == ["#3", "#2", "#1"]  # by mean: -186.7, -196.7, -233.3
    assert rows[-1].split("|")[4].strip() == "-90.00" and rows[-1].split("|")[6].strip() == ""


def test_tune_gym_refuses_bad_screening_seeds_or_evaluation_episodes(capsys):
    from benchmarks.scripts.tune_gym import main

    with pytest.raises(SystemExit):
        main(["--screen", "5", "--screen-first-seed", "2005", "--tasks", ENV, "--forms", "residual_scaled"])
    with pytest.raises(SystemExit):
        main(["--screen", "2", "--top", "3", "--tasks", ENV, "--forms", "residual_scaled"])
    for bad in ("0", "101"):  # a seed's evaluation episodes are seeded seed * 100 + 500000 + k
        with pytest.raises(SystemExit):
            main(["--eval-episodes", bad, "--tasks", ENV, "--forms", "residual_scaled"])
        err = capsys.readouterr().err
        assert "--eval-episodes must be in 1..100 (" in err and err.rstrip().endswith(f"got {bad}")


def test_tune_gym_measures_the_reflex_once_per_seed_on_the_candidates_evaluation_episodes():
    """Every candidate of a seed meets the same reflex returns: computed once (cached), equal to the
    shipped reflex's own episodes from the seed's evaluation seeds, which are disjoint across seeds."""
    from benchmarks.scripts import tune_gym
    from sb3_cq import reflex_for

    tune_gym.reflex_returns.cache_clear()
    first = tune_gym.reflex_returns(ENV, 7, 3)
    assert tune_gym.reflex_returns(ENV, 7, 3) is first and tune_gym.reflex_returns.cache_info().hits == 1
    plain = tune_gym.recorded(ENV)
    direct = [tune_gym.episode_return(plain, reflex_for(ENV), s) for s in (500_700, 500_701, 500_702)]
    assert list(first) == direct
    assert tune_gym.eval_seeds(7, 3) == [500_700, 500_701, 500_702]
    last = tune_gym.eval_seeds(7, tune_gym.MAX_EVAL_EPISODES)[-1]
    assert last < tune_gym.eval_seeds(8, 1)[0]  # the most a seed may have still ends before the next's
