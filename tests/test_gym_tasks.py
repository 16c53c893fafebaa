"""CAQ on standard Gymnasium tasks: the shipped reflex is taken by itself, and the zoo entries work."""

from __future__ import annotations

import gymnasium as gym
import pytest

from sb3_cq import ContinuousActionQ
from sb3_cq.reflexes.gym_tasks import CartPoleReflex, MountainCarReflex, PendulumReflex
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


# ---------------------------------------------------------------------------------------------------------
# The residual form: CAQ learns corrections of the reflex (sb3_cq.wrappers.residual, -conf residual)

RESIDUAL_IDS = ("Pendulum-v1", "MountainCarContinuous-v0")


def test_zero_correction_is_a_value_object():
    import pickle

    import numpy as np

    from sb3_cq.wrappers.residual import ZeroCorrection

    z = ZeroCorrection(2)
    np.testing.assert_array_equal(z(np.ones(3)), np.zeros(2, np.float32))
    assert z(np.ones((4, 3))).shape == (4, 2)
    assert type(z)(**z.get_params()) == z != ZeroCorrection(1)
    assert pickle.loads(pickle.dumps(z)) == z and hash(z) == hash(ZeroCorrection(2))
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="size"):
            ZeroCorrection(bad)


@pytest.mark.parametrize("env_id", RESIDUAL_IDS)
def test_the_residual_wrapper_takes_the_shipped_reflex_and_offers_the_zero_correction(env_id):
    import numpy as np

    from sb3_cq import ResidualReflexWrapper, reflex_for
    from sb3_cq.wrappers.residual import ZeroCorrection

    env = ResidualReflexWrapper(gym.make(env_id))
    assert env.base_reflex == reflex_for(env_id)
    assert env.reflex == ZeroCorrection(1)
    obs, _ = env.reset(seed=3)
    np.testing.assert_array_equal(env.action(env.reflex(obs)), reflex_for(env_id)(obs))


def test_the_residual_wrapper_names_the_known_ids_for_an_env_without_a_reflex():
    from gymnasium.envs.classic_control.pendulum import PendulumEnv

    from sb3_cq import ResidualReflexWrapper

    with pytest.raises(ValueError, match=r"no registered id\) has no `reflex` attribute.*Pendulum-v1"):
        ResidualReflexWrapper(PendulumEnv())  # an env made without its id: nothing to look up


@pytest.mark.parametrize("env_id", RESIDUAL_IDS)
def test_caq_on_the_residual_form_starts_exactly_from_the_reflex(env_id, tmp_path):
    """Every unit is inserted favouring the zero correction: before any TD update changes a Q-value,
    the executed action is the reflex's own, however coarse the map; a model file keeps the reflex."""
    import numpy as np

    from sb3_cq import ResidualReflexWrapper, reflex_for
    from sb3_cq.wrappers.residual import ZeroCorrection
    from sb3_cq.zoo import wrap_env

    env = wrap_env(gym.make(env_id), "caq", env_id, conf="residual")
    assert isinstance(env, ResidualReflexWrapper) and env.scale == 0.5
    kwargs = hyperparameters("caq", env_id, conf="residual")
    model = ContinuousActionQ(env=env, seed=0, **{**kwargs, "other_q_fraction": 0.0})
    assert model.reflex == ZeroCorrection(1)
    base = reflex_for(env_id)
    obs, _ = env.reset(seed=5)
    for _ in range(50):  # an empty map (predict inserts no unit): the zero correction
        correction, _ = model.predict(obs, deterministic=True)
        assert correction[0] == 0.0
        np.testing.assert_array_equal(env.action(correction), base(obs))
        obs, *_ = env.step(correction)
    model.learn(300)
    q = model.policy.itpm.q_values[: model.policy.itpm.n_units]
    assert q.shape[1] == 5 and (q.argmax(axis=1) == 2).mean() > 0.5  # index 2: the zero correction
    model.save(tmp_path / "m.zip")
    loaded = ContinuousActionQ.load(tmp_path / "m.zip")
    assert loaded.reflex == ZeroCorrection(1)


def test_wrap_env_applies_only_the_entrys_env_wrapper():
    from sb3_cq import ResidualReflexWrapper
    from sb3_cq.zoo import wrap_env

    plain = gym.make("Pendulum-v1")
    assert wrap_env(plain, "caq", "Pendulum-v1") is plain  # caq.yml: no env_wrapper
    wrapped = wrap_env(gym.make("Pendulum-v1"), "caq", "Pendulum-v1", "residual")
    assert isinstance(wrapped, ResidualReflexWrapper)
    with pytest.raises(ValueError, match="no entry for 'CartPole-v1'"):
        wrap_env(gym.make("CartPole-v1"), "caq", "CartPole-v1", "residual")
    with pytest.raises(ValueError, match="no shipped configuration 'nope'"):
        wrap_env(plain, "caq", "Pendulum-v1", "nope")


def test_the_zoo_trains_caq_on_the_residual_form(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    args = ["train", "--algo", "caq", "--env", "MountainCarContinuous-v0", "-conf", "residual", "-n", "400"]
    main([*args, "--eval-freq", "-1", "--seed", "0"])
    assert list(tmp_path.glob("logs/caq/MountainCarContinuous-v0_*/MountainCarContinuous-v0.zip"))


@pytest.mark.parametrize("conf", ["residual", "residual_repeat", "residual_scaled", "tuned"])
def test_every_gymnasium_entry_of_a_named_configuration_builds_its_model(conf):
    """Each Gymnasium entry of caq_<conf>.yml holds only zoo keys and CAQ arguments, and
    ``wrap_env`` + ``hyperparameters`` build the model the zoo would train (with the reflex it starts
    from)."""
    import inspect

    import yaml

    from sb3_cq.zoo import config_file, wrap_env

    table = yaml.safe_load(config_file("caq", conf).read_text()) or {}
    gym_ids = [env_id for env_id in table if not env_id.startswith("WallFollowing")]
    if conf == "residual":
        assert gym_ids == ["Pendulum-v1", "MountainCarContinuous-v0"]
    accepted = set(inspect.signature(ContinuousActionQ.__init__).parameters)
    zoo_keys = {"n_timesteps", "n_envs", "env_wrapper", "policy", "monitor_kwargs", "callback"}
    for env_id in gym_ids:
        assert set(table[env_id]) <= accepted | zoo_keys, env_id
        env = wrap_env(gym.make(env_id), "caq", env_id, conf)
        model = ContinuousActionQ(env=env, seed=0, **hyperparameters("caq", env_id, conf))
        wrappers = [_wrapper_path(w) for w in table[env_id].get("env_wrapper", [])]
        if "sb3_cq.wrappers.residual.ResidualReflexWrapper" in wrappers:
            from sb3_cq.wrappers.residual import ZeroCorrection

            assert model.reflex == ZeroCorrection(1)
        elif "sb3_cq.wrappers.action_grid.GridActionWrapper" in wrappers:  # the reflex's action as its index
            assert model.reflex == env.get_wrapper_attr("reflex")
        model.learn(100)
        assert model.policy.itpm.n_units >= 1


def _wrapper_path(wrapper: str | dict) -> str:
    # an env_wrapper item as RL Zoo takes it: "module.Class", or {"module.Class": {its arguments}}
    return wrapper if isinstance(wrapper, str) else next(iter(wrapper))


@pytest.mark.parametrize("conf", [None, "residual", "residual_repeat", "residual_scaled", "tuned"])
def test_gym_make_of_the_spec_rebuilds_every_shipped_wrapper_chain(conf):
    """Every wrapper an entry's env_wrapper names records its constructor arguments (Gymnasium's
    RecordConstructorArgs): ``gym.make(env.spec)`` builds the same chain, which steps the same."""
    import numpy as np
    import yaml

    from sb3_cq.zoo import config_file, wrap_env

    table = yaml.safe_load(config_file("caq", conf).read_text()) or {}
    wrapped = [e for e, v in table.items() if not e.startswith("WallFollowing") and "env_wrapper" in v]
    assert wrapped or conf is None
    for env_id in wrapped:
        env = wrap_env(gym.make(env_id), "caq", env_id, conf)
        again = gym.make(env.spec)
        assert str(again) == str(env)
        names = [_wrapper_path(w).rsplit(".", 1)[1] for w in table[env_id]["env_wrapper"]]
        assert [w.name for w in env.spec.additional_wrappers] == names
        env.action_space.seed(0)
        actions = [env.action_space.sample() for _ in range(10)]
        for e in (env, again):
            e.reset(seed=4)
        for action in actions:
            one, two = env.step(action), again.step(action)
            np.testing.assert_array_equal(one[0], two[0])
            assert one[1:4] == two[1:4]


def test_tune_gym_keeps_the_entries_of_tasks_it_did_not_measure(tmp_path):
    from benchmarks.scripts.tune_caq import COMPARISON_PART, GYM_PART, WALLFOLLOW_PART, read_part, write_part
    from benchmarks.scripts.tune_gym import _entry_blocks, _yaml_entry

    path = tmp_path / "caq_tuned.yml"
    entry = {
        "n_timesteps": 10,
        "env_wrapper": [{"sb3_cq.wrappers.residual.ResidualReflexWrapper": {"scale": 0.5}}],
    }
    part = "\n".join(["# header", "", "# residual form, candidate #1", *_yaml_entry("Pendulum-v1", entry)])
    part += "\n\n" + "\n".join(["# paper form, candidate #2", *_yaml_entry("CartPole-v1", {"gamma": 0.9})])
    write_part(path, WALLFOLLOW_PART, "WallFollowing-v1:\n  gamma: 0.5")
    write_part(path, GYM_PART, part)
    assert read_part(path, WALLFOLLOW_PART).strip() == "WallFollowing-v1:\n  gamma: 0.5"
    blocks = _entry_blocks(read_part(path, GYM_PART))
    assert [env_id for env_id, _ in blocks] == ["Pendulum-v1", "CartPole-v1"]
    assert blocks[0][1][0] == "# residual form, candidate #1"
    import yaml

    assert yaml.safe_load("\n".join(blocks[0][1]))["Pendulum-v1"] == entry
    before = path.read_text()
    write_part(path, GYM_PART, read_part(path, GYM_PART))  # rewriting a part changes nothing
    assert path.read_text() == before
    # the comparisons' part (benchmarks.scripts.tuned_comments) comes last and leaves the others as they are
    write_part(path, COMPARISON_PART, "# compared")
    assert path.read_text().startswith(before.rstrip("\n")) and path.read_text().endswith("# compared\n")
    assert read_part(path, COMPARISON_PART) == "# compared\n"
    assert read_part(path, GYM_PART).strip("\n") == part.strip("\n")


class _InlinePool:
    """multiprocessing's Pool, run inline (the context manager and map that tune_gym uses)."""

    def __init__(self, *args) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        pass

    def map(self, fn, jobs, chunksize=1):
        return [fn(job) for job in jobs]


@pytest.mark.parametrize("above", [True, False])
def test_tune_gym_writes_its_best_candidate_with_its_verdict_and_budget(tmp_path, monkeypatch, above):
    """The candidate with the highest held-out mean is written whether or not it beats the reflex (its
    comment says which); --n-timesteps is every candidate's budget and the written entry's."""
    import types

    import yaml

    import benchmarks.scripts.tune_gym as tune_gym
    from benchmarks.scripts.tune_caq import GYM_PART, read_part

    path = tmp_path / "caq_tuned.yml"
    tune_gym_yaml = tune_gym.TUNED_YAML.read_text().replace("gamma: 0.991822", "gamma: 0.5")
    path.write_text(tune_gym_yaml)
    monkeypatch.setattr(tune_gym, "TUNED_YAML", path)
    inline = types.SimpleNamespace(Pool=_InlinePool)
    monkeypatch.setattr(tune_gym, "mp", types.SimpleNamespace(get_context=lambda _: inline))
    monkeypatch.setattr(tune_gym, "candidates", lambda e, f, top: {"defaults": {}, "#4": {"gamma": 0.9}})
    budgets, episodes = [], []

    def fake_run(job):
        env_id, form, name, params, seed, eval_episodes = job
        budgets.append(params["n_timesteps"])
        episodes.append(eval_episodes)
        caq = (420.0 if above else 300.0) + seed % 3 if name == "#4" else 100.0 + seed % 2
        reflex = 400.0 + seed % 5
        return {"env": env_id, "form": form, "name": name, "seed": seed, "caq": caq, "reflex": reflex}

    monkeypatch.setattr(tune_gym, "run_one", fake_run)
    report = tmp_path / "report.md"
    args = ["--tasks", "CartPole-v1", "--forms", "paper", "--n-timesteps", "123", "--report", str(report)]
    assert tune_gym.main(args) == 0
    assert set(budgets) == {123} and set(episodes) == {tune_gym.EVAL_EPISODES}
    blocks = dict(tune_gym._entry_blocks(read_part(path, GYM_PART)))
    written = yaml.safe_load("\n".join(blocks["CartPole-v1"]))["CartPole-v1"]
    assert written["gamma"] == 0.9 and written["n_timesteps"] == 123 and written["action_mode"] == "discrete"
    comment = blocks["CartPole-v1"][0]
    assert comment.startswith("# paper form, candidate #4: ")
    assert ("beats the reflex" in comment) == above and ("below the reflex" in comment) != above
    assert "MountainCarContinuous-v0" in blocks  # the other tasks' entries are kept
    assert "**chosen: paper #4**" in report.read_text()
    lines = report.read_text().splitlines()
    row = next(line for line in lines if line.startswith("| CartPole-v1 | paper | #4 "))
    assert row.endswith(f"| {10 if above else 0} of 10 |")  # seed by seed against the reflex
    with pytest.raises(SystemExit):  # --only names candidates the study does not have
        tune_gym.main([*args, "--only", "#5"])
    path.write_text(tune_gym_yaml)  # CartPole-v1 at gamma 0.5: a write would make it 0.9
    assert tune_gym.main([*args, "--no-write"]) == 0  # a confirmation: the report only
    assert path.read_text() == tune_gym_yaml and "--no-write" in report.read_text()
    episodes.clear()  # a confirmation with more evaluation episodes per seed: every job gets them
    assert tune_gym.main([*args, "--no-write", "--eval-episodes", "40"]) == 0
    assert set(episodes) == {40}
    text = report.read_text()
    assert "--eval-episodes 40" in text and "then 40 evaluation episodes" in text
