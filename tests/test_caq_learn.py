"""SB3 contract of ContinuousActionQ.learn(): callbacks, stopping, progress bar, logger, seeding, n_envs."""

import pathlib
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from corridor import make_corridor
from stable_baselines3.common.callbacks import (
    BaseCallback,
    CallbackList,
    CheckpointCallback,
    EvalCallback,
    StopTrainingOnMaxEpisodes,
    StopTrainingOnRewardThreshold,
)
from stable_baselines3.common.logger import configure
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnvWrapper

from sb3_cq import ContinuousActionQ

VARIANTS = [
    ("continuous", "discounted", False),
    ("continuous", "average", False),
    ("discrete", "discounted", True),
    ("discrete", "average", True),
]
IDS = [f"{a}-{r}" for a, r, _ in VARIANTS]


def make_model(action_mode="continuous", reward_mode="discounted", discrete_env=False, **kwargs):
    env = make_corridor(discrete=discrete_env)
    return ContinuousActionQ("ITPMPolicy", env, action_mode=action_mode, reward_mode=reward_mode, **kwargs)


class Recorder(BaseCallback):
    def __init__(self, stop_at=None):
        super().__init__()
        self.events, self.stop_at, self.seen_keys, self.n_steps = [], stop_at, set(), 0

    def _on_training_start(self):
        self.events.append("training_start")
        self.total = self.locals["total_timesteps"] - self.model.num_timesteps

    def _on_rollout_start(self):
        self.events.append("rollout_start")

    def _on_step(self):
        self.n_steps += 1
        self.seen_keys |= set(self.locals)
        assert isinstance(self.locals["infos"][0], dict) and "failure" in self.locals["infos"][0]
        return self.stop_at is None or self.n_steps < self.stop_at

    def _on_rollout_end(self):
        self.events.append("rollout_end")

    def _on_training_end(self):
        self.events.append("training_end")


@pytest.mark.parametrize(("action_mode", "reward_mode", "discrete_env"), VARIANTS, ids=IDS)
def test_learn_grows_the_map_and_calls_every_callback_hook(action_mode, reward_mode, discrete_env):
    model = make_model(action_mode, reward_mode, discrete_env, seed=0)
    rec = Recorder()
    assert model.learn(120, callback=rec) is model
    assert model.num_timesteps == 120 and rec.n_steps == 120
    assert {"infos", "dones", "rewards", "new_obs", "actions"} <= rec.seen_keys
    assert rec.events[0] == "training_start" and rec.events[-1] == "training_end"
    assert rec.events[1:-1] == ["rollout_start", "rollout_end"] * 3  # one rollout per 50-step episode + rest
    itpm = model.policy.itpm
    assert itpm.n_units > 3 and itpm.n_edges > 0
    assert np.isfinite(itpm.q_values).all()
    assert model._episode_num == 2


def test_on_step_false_stops_training():
    model = make_model(seed=0)
    rec = Recorder(stop_at=7)
    model.learn(1000, callback=rec)
    assert model.num_timesteps == 7
    assert rec.events[-1] == "training_end"


def test_progress_bar_total_with_reset_num_timesteps_false():
    model = make_model(seed=0)
    model.learn(60)
    rec = Recorder()
    model.learn(40, callback=rec, reset_num_timesteps=False, progress_bar=True)
    assert rec.total == 40 and model.num_timesteps == 100


def test_eval_checkpoint_and_stop_callbacks(tmp_path):
    model = make_model(seed=0)
    eval_env = Monitor(make_corridor())
    stop_reward = StopTrainingOnRewardThreshold(reward_threshold=-1e9)  # any reward: stop at the first eval
    evaluation = EvalCallback(
        eval_env,
        eval_freq=60,
        n_eval_episodes=2,
        callback_on_new_best=stop_reward,
        best_model_save_path=str(tmp_path / "best"),
        log_path=str(tmp_path / "eval"),
    )
    checkpoint = CheckpointCallback(save_freq=25, save_path=str(tmp_path / "ckpt"), name_prefix="caq")
    model.learn(1000, callback=CallbackList([checkpoint, evaluation]))
    assert model.num_timesteps == 60  # stopped by the reward threshold at the first evaluation
    assert sorted(p.name for p in (tmp_path / "ckpt").iterdir()) == ["caq_25_steps.zip", "caq_50_steps.zip"]
    assert (tmp_path / "best" / "best_model.zip").exists()
    assert np.load(tmp_path / "eval" / "evaluations.npz")["results"].shape == (1, 2)
    stop_episodes = StopTrainingOnMaxEpisodes(max_episodes=2)
    model.learn(1000, callback=stop_episodes)
    assert model.num_timesteps == 100  # two 50-step episodes


def test_logger_keys_in_csv(tmp_path):
    model = ContinuousActionQ("ITPMPolicy", Monitor(make_corridor(), info_keywords=("failures",)), seed=0)
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.learn(150, log_interval=1)
    import pandas as pd

    frame = pd.read_csv(tmp_path / "progress.csv")
    expected = {
        "rollout/ep_rew_mean",
        "rollout/ep_len_mean",
        "rollout/ep_failures_mean",
        "rollout/ep_steer_mean",
        "rollout/ep_collisions_mean",
        "itpm/n_units",
        "itpm/n_edges",
        "itpm/mean_degree",
        "itpm/units_created",
        "train/td_error",
        "train/avg_reward",
        "train/learning_rate",
        "time/fps",
    }
    assert expected <= set(frame.columns)
    assert len(frame) == 3 and frame["itpm/n_units"].iloc[-1] == model.policy.itpm.n_units
    assert frame["itpm/units_created"].sum() == model.policy.itpm.n_units
    assert (frame["train/learning_rate"] == 0.1).all() and (frame["train/td_error"] > 0).all()


def test_logger_keys_on_stdout_and_in_tensorboard(tmp_path, capsys):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    model = ContinuousActionQ("ITPMPolicy", make_corridor(), seed=0, verbose=1, tensorboard_log=str(tmp_path))
    model.learn(100, log_interval=1, tb_log_name="caq")
    out = capsys.readouterr().out
    for key in ("itpm/", "n_units", "td_error", "avg_reward", "ep_failures_mean", "fps"):
        assert key in out
    (run,) = tmp_path.iterdir()
    assert run.name == "caq_1"
    events = EventAccumulator(str(run))
    events.Reload()
    tags = set(events.Tags()["scalars"])
    assert {
        "itpm/n_units",
        "itpm/n_edges",
        "itpm/mean_degree",
        "itpm/units_created",
        "train/td_error",
        "train/avg_reward",
        "train/learning_rate",
        "time/fps",
        "rollout/ep_rew_mean",
        "rollout/ep_failures_mean",
        "rollout/ep_steer_mean",
        "rollout/ep_collisions_mean",
    } <= tags
    assert [e.step for e in events.Scalars("itpm/n_units")] == [50, 100]


def test_learning_rate_schedule_reaches_the_learner():
    model = make_model(seed=0, learning_rate=lambda progress: 0.1 * progress)
    model.learn(100)
    assert model.policy.learner.learning_rate == pytest.approx(0.1 * (1 - 99 / 100))


def test_every_schedule_is_read_before_every_step():
    # α, κ and c as schedules: each read at the progress remaining before each of 5 steps (1 - t/5), then κ
    # and c where learning stopped (0) and α once more, by dump_logs at the end; α also once at the start
    seen: dict[str, list[float]] = {"α": [], "κ": [], "c": []}

    def schedule(name, value):
        return lambda progress: seen[name].append(round(progress, 9)) or value

    model = make_model(seed=0, learning_rate=schedule("α", 0.1), blend_scale=schedule("κ", 1.0),
                       exploration_bonus=schedule("c", 0.0))  # fmt: skip
    for values in seen.values():
        values.clear()
    model.learn(5)
    steps = [1.0, 0.8, 0.6, 0.4, 0.2]
    assert seen == {"α": [1.0, *steps, 0.0], "κ": [*steps, 0.0], "c": [*steps, 0.0]}


@pytest.mark.parametrize(("action_mode", "reward_mode", "discrete_env"), VARIANTS, ids=IDS)
def test_same_seed_same_map_other_seed_other_map(action_mode, reward_mode, discrete_env):
    kwargs = {"exploration_rate": 0.2} if action_mode == "discrete" else {}
    maps = []
    for seed in (3, 3, 4):
        model = make_model(action_mode, reward_mode, discrete_env, seed=seed, **kwargs)
        model.learn(200)
        maps.append(model.policy.itpm.get_state())
    for key in ("positions", "q_values", "edges"):
        np.testing.assert_array_equal(maps[0][key], maps[1][key])
    assert not np.array_equal(maps[0]["q_values"][:3], maps[2]["q_values"][:3])


def test_same_seed_same_map_in_two_processes():
    code = textwrap.dedent(
        """
        import hashlib, sys
        sys.path.insert(0, {tests!r})
        from corridor import make_corridor
        from sb3_cq import ContinuousActionQ
        model = ContinuousActionQ("ITPMPolicy", make_corridor(), seed=11, action_mode="discrete",
                                  exploration_rate=0.3)
        model.learn(300)
        s = model.policy.itpm.get_state()
        blob = b"".join(s[k].tobytes() for k in ("positions", "q_values", "edges"))
        print(hashlib.sha256(blob).hexdigest())
        """
    ).format(tests=str(pathlib.Path(__file__).parent))
    outs = [
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
        for _ in range(2)
    ]
    assert outs[0] == outs[1] and len(outs[0].strip()) == 64


class Passthrough(VecEnvWrapper):
    """A VecEnv wrapper that changes nothing (forces learn()'s generic VecEnv path)."""

    def reset(self):
        return self.venv.reset()

    def step_wait(self):
        return self.venv.step_wait()


class InfoRecorder(BaseCallback):
    def __init__(self):
        super().__init__()
        self.infos, self.actions, self.action_copies = [], [], []

    def _on_step(self):
        self.infos.append(dict(self.locals["infos"][0]))
        self.actions.append(self.locals["actions"])  # the array itself: a later step must not overwrite it
        self.action_copies.append(self.locals["actions"].copy())
        assert self.locals["new_obs"].shape == (1, 16) and self.locals["new_obs"].dtype == np.float32
        assert self.locals["rewards"].dtype == np.float32 and self.locals["dones"].shape == (1,)
        return True


@pytest.mark.parametrize(("action_mode", "reward_mode", "discrete_env"), VARIANTS, ids=IDS)
def test_direct_dummy_vec_env_path_equals_the_generic_vec_env_path(action_mode, reward_mode, discrete_env):
    kwargs = {"exploration_rate": 0.2} if action_mode == "discrete" else {}
    states, infos, recorders = [], [], []
    for wrap in (False, True):
        venv = DummyVecEnv([lambda: Monitor(make_corridor(discrete=discrete_env))])
        model = ContinuousActionQ(
            "ITPMPolicy",
            Passthrough(venv) if wrap else venv,
            action_mode=action_mode,
            reward_mode=reward_mode,
            seed=2,
            **kwargs,
        )
        rec = InfoRecorder()
        model.learn(160, callback=rec)
        recorders.append(rec)
        states.append(model.policy.learner.get_state())
        infos.append(rec.infos)
    for key in ("positions", "q_values", "traces", "edges"):
        np.testing.assert_array_equal(states[0][key], states[1][key])
    assert len(infos[0]) == len(infos[1]) == 160
    for rec in recorders:
        assert rec.actions[0].shape == ((1, 1) if action_mode == "continuous" else (1,))
        for action, copy in zip(rec.actions, rec.action_copies, strict=True):  # a fresh array each step
            np.testing.assert_array_equal(action, copy)
    np.testing.assert_array_equal(*(np.concatenate(rec.action_copies) for rec in recorders))
    assert sum("terminal_observation" in info for info in infos[0]) == 3
    for a, b in zip(infos[0], infos[1], strict=True):
        assert a.keys() == b.keys()
        assert a["TimeLimit.truncated"] == b["TimeLimit.truncated"]
        if "terminal_observation" in a:
            np.testing.assert_array_equal(a["terminal_observation"], b["terminal_observation"])


def test_max_units_caps_the_map_with_one_warning():
    model = make_model(seed=0, max_units=5, receptive_field=0.02)
    with pytest.warns(RuntimeWarning, match="max_units=5") as record:
        model.learn(300)
    assert model.policy.itpm.n_units == 5
    assert sum("max_units" in str(w.message) for w in record) == 1
    assert np.isfinite(model.policy.itpm.q_values).all()
