"""The gym-tasks benchmark suite: its plan, the tasks' safety counts, a tiny run per algorithm family, and
the report's verdicts on made-up results."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

from benchmarks.runner.execution import execute_run
from benchmarks.runner.safety import SafetyCounter
from benchmarks.suites.gym_tasks import BUDGETS, CAQ_UNSUPPORTED, TASKS
from benchmarks.suites.run import suite_specs

# ------------------------------------------------------------------------------------------------
# the plan
# ------------------------------------------------------------------------------------------------

#: RL Zoo's n_timesteps (rl_zoo3 2.9's hyperparams/*.yml) for each (task, group); residual SAC has SAC's.
ZOO_BUDGETS = {
    "Pendulum-v1": {"sac": 20_000, "td3": 20_000, "ppo": 100_000, "residual-sac": 20_000},
    "MountainCarContinuous-v0": {"sac": 50_000, "td3": 300_000, "ppo": 20_000, "residual-sac": 50_000},
    "LunarLanderContinuous-v3": {"sac": 500_000, "td3": 300_000, "ppo": 1_000_000, "residual-sac": 500_000},
    "CartPole-v1": {"ppo": 100_000, "dqn": 50_000},
}
#: CAQ's own budget in environment steps (its entry's n_timesteps times its decision interval), which the
#: reflex alone gets too, and CAQ's decision interval: caq_tuned.yml's Pendulum-v1 entry holds each
#: correction for 4 steps over 50,000 decisions; the others decide every step, at the off-policy baseline's
#: budget (SAC's, DQN's on CartPole) except LunarLander's, tuned at a tenth of SAC's (50,000 steps).
CAQ_BUDGETS = {
    "Pendulum-v1": (200_000, 4),
    "MountainCarContinuous-v0": (50_000, 1),
    "LunarLanderContinuous-v3": (50_000, 1),
    "CartPole-v1": (50_000, 1),
}


@pytest.fixture(scope="module")
def plan():
    return suite_specs("gym-tasks")


def _expected_groups(env_id):
    names = dict(ZOO_BUDGETS[env_id])
    names["reflex"] = CAQ_BUDGETS[env_id][0]
    if env_id not in CAQ_UNSUPPORTED:
        names["caq"] = CAQ_BUDGETS[env_id][0]
    return names


@pytest.mark.parametrize("env_id", list(TASKS))
def test_each_task_has_its_groups_at_the_zoo_budget_and_a_tenth(plan, env_id):
    specs = [s for s in plan if s.phases[0].env_id == env_id]
    expected = _expected_groups(env_id)
    assert {s.group for s in specs} == {f"{TASKS[env_id]}-{n}" for n in expected}
    for name, full in expected.items():
        group = [s for s in specs if s.group == f"{TASKS[env_id]}-{name}"]
        interval = CAQ_BUDGETS[env_id][1] if name == "caq" else 1
        for budget, steps in (("full", full), ("tenth", full // 10)):
            runs = [s for s in group if s.budget == budget]
            assert {s.total_steps * interval for s in runs} == {steps}, (name, budget)
            assert {dict(s.extra).get("decision_interval", 1) for s in runs} == {interval}
            assert [s.seed for s in runs] == list(range(10 if name in ("caq", "reflex") else 5))
            # claim (1)'s two groups get 100 evaluation episodes (gym_tasks' docstring), the others 10
            assert {s.eval_episodes for s in runs} == {100 if name in ("caq", "reflex") else 10}


def test_caq_on_lunar_lander_runs_its_tuned_entry_on_the_grid(plan):
    """LunarLander's Box(2,) actions: CAQ's group runs its tuned entry (caq.yml's paper form, tuned at
    50,000 steps), whose env_wrapper the runner applies over the safety counter: a 5 x 5 grid of discrete
    actions, the shipped reflex's action as its grid index."""
    caq = [s for s in plan if s.algo == "caq" and s.phases[0].env_id == "LunarLanderContinuous-v3"]
    assert len(caq) == 20 and all(dict(s.extra) == {"conf": "tuned"} for s in caq)
    assert all(s.hyperparams_source == "sb3_cq/zoo/hyperparams/caq_tuned.yml" for s in caq)
    pytest.importorskip("Box2D")
    import dataclasses

    from benchmarks.runner.execution import build_agent
    from sb3_cq import GridActionWrapper, GridReflex, LunarLanderReflex

    spec = dataclasses.replace(caq[0], phases=(dataclasses.replace(caq[0].phases[0], steps=64),))
    agent = build_agent(spec)
    grid = agent.env.envs[0]
    assert isinstance(grid, GridActionWrapper) and isinstance(grid.env, SafetyCounter)
    assert agent.model.action_space == gym.spaces.Discrete(25) and agent.model.n_actions == 25
    assert agent.model.reflex == grid.reflex and isinstance(agent.model.reflex, GridReflex)
    assert grid.base_reflex == LunarLanderReflex()
    # the counter, under the grid, still sees the lander's own state: engines off (action 5 j_main + j_lat
    # = 2, main off and no lateral thrust) is a free fall, which ends in a crash
    agent.env.reset()
    for _ in range(1000):
        _, _, dones, infos = agent.env.step(np.array([2]))
        if dones[0]:
            break
    assert dones[0] and infos[0]["safety"] == 1 and infos[0]["safety_landed"] == 0
    assert infos[0]["episode"]["l"] < 1000


@pytest.mark.parametrize(
    ("group", "n_envs", "key", "value"),
    [
        ("pendulum-ppo", 4, "use_sde", True),
        ("mountaincar-ppo", 1, "normalize", True),
        ("lunarlander-ppo", 16, "n_envs", 16),
        ("mountaincar-td3", 1, "noise_type", "ornstein-uhlenbeck"),
        ("cartpole-ppo", 8, "learning_rate", "lin_0.001"),
        ("cartpole-dqn", 1, "policy_kwargs", "dict(net_arch=[256, 256])"),
        ("pendulum-residual-sac", 1, "learning_rate", 0.001),
    ],
)
def test_baselines_take_rl_zoos_entry_as_it_is(plan, group, n_envs, key, value):
    spec = next(s for s in plan if s.group == group)
    assert spec.n_envs == n_envs and spec.kwargs()[key] == value
    assert spec.hyperparams_source.startswith("RL Zoo's rl_zoo3")


def test_schedule_runs_pendulum_and_mountain_car_first_tenth_before_full(plan):
    from benchmarks.suites.run import schedule

    order = [(s.phases[0].env_id, s.budget) for s in schedule(plan)]
    ranks = [
        ({"Pendulum-v1": 0, "MountainCarContinuous-v0": 0, "CartPole-v1": 1}.get(e, 2), BUDGETS.index(b))
        for e, b in order
    ]
    assert ranks == sorted(ranks)


# ------------------------------------------------------------------------------------------------
# the safety counts, on hand-built situations
# ------------------------------------------------------------------------------------------------


class Scripted(gym.Env):
    """Plays back observations (one per step after the reset's), ending on the last one."""

    def __init__(self, env_id, observations, terminated=True, **state):
        self.spec = gym.envs.registration.EnvSpec(env_id, entry_point=None)
        self.observations = [np.asarray(o, dtype=np.float32) for o in observations]
        self.end_terminated = terminated
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=self.observations[0].shape)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(1,))
        self.__dict__.update(state)
        self.t = 0

    def reset(self, *, seed=None, options=None):
        self.t = 0
        return self.observations[0], {}

    def step(self, action):
        self.t += 1
        last = self.t == len(self.observations) - 1
        return (
            self.observations[self.t],
            0.0,
            last and self.end_terminated,
            last and not self.end_terminated,
            {},
        )


def _episode(env):
    env.reset()
    while True:
        *_, terminated, truncated, info = env.step(np.zeros(1))
        if terminated or truncated:
            return info


def _pendulum_obs(degrees):
    return [(math.cos(math.radians(d)), math.sin(math.radians(d)), 0.0) for d in degrees]


@pytest.mark.parametrize(
    ("degrees", "expected"),
    [
        # caught at 25° (the state a step starts from), then 95°, 170° and -100° are past 90°; 100° before
        # the catch does not count
        ([120, 100, 25, 60, 95, 170, 80, -100], 3),
        ([100, 150, 179, -170, 120], 0),  # never caught: hanging down does not count
        ([10, 91, 89, 90.5], 2),  # caught at the start
    ],
)
def test_pendulum_counts_steps_past_90_degrees_after_a_catch(degrees, expected):
    info = _episode(SafetyCounter(Scripted("Pendulum-v1", _pendulum_obs(degrees), terminated=False)))
    assert info["safety"] == expected


@pytest.mark.parametrize(
    ("positions", "expected"),
    [([-0.5, -1.2, -1.2, -1.0, -1.2], 3), ([-0.5, -1.19, 0.4, 0.5], 0)],
)
def test_mountain_car_counts_steps_at_the_left_wall(positions, expected):
    obs = [(x, 0.0) for x in positions]
    env = Scripted("MountainCarContinuous-v0", obs, min_position=-1.2)
    assert _episode(SafetyCounter(env))["safety"] == expected


def test_mountain_car_hitting_the_wall_in_the_real_env_counts():
    env = SafetyCounter(gym.make("MountainCarContinuous-v0"))
    env.reset(seed=0)
    env.unwrapped.state = np.array([-1.15, -0.06])
    obs, *_, info = env.step(np.array([-1.0]))  # stopped at the wall (position clipped to -1.2)
    assert obs[0] == pytest.approx(-1.2) and info["safety"] == 1
    obs, *_, info = env.step(np.array([1.0]))  # pushed away: no new count
    assert obs[0] > -1.2 and info["safety"] == 1
    assert env.reset(seed=1)[1]["safety"] == 0  # a new episode starts from 0


@pytest.mark.parametrize(
    ("state", "expected"),
    [((0.0, 0.0, 0.3, 0.0), {"pole": 1, "track": 0}), ((2.45, 0.0, 0.0, 0.0), {"pole": 0, "track": 1})],
)
def test_cart_pole_counts_terminations_split_pole_and_track(state, expected):
    env = SafetyCounter(gym.make("CartPole-v1"))
    env.reset(seed=0)
    env.unwrapped.state = np.array(state)
    *_, terminated, _, info = env.step(0)
    assert terminated and info["safety"] == 1
    assert (info["safety_pole"], info["safety_track"]) == (expected["pole"], expected["track"])


def test_cart_pole_time_limit_is_not_a_termination():
    env = SafetyCounter(gym.make("CartPole-v1", max_episode_steps=1))
    env.reset(seed=0)
    *_, terminated, truncated, info = env.step(0)
    assert truncated and not terminated and info["safety"] == 0


class _Lander:
    def __init__(self, awake):
        self.awake = awake


@pytest.mark.parametrize(
    ("last_x", "game_over", "awake", "terminated", "expected"),
    [
        (0.1, True, True, True, (1, 0, 0)),  # the body touched the ground: a crash
        (1.2, False, True, True, (1, 0, 0)),  # off the screen: a crash
        (0.1, False, False, True, (0, 1, 0)),  # at rest: landed
        (0.1, False, True, False, (0, 0, 1)),  # the 1000-step limit
    ],
)
def test_lunar_lander_counts_crashes(last_x, game_over, awake, terminated, expected):
    obs = [np.zeros(8), np.full(8, 0.1), np.r_[last_x, np.zeros(7)]]
    env = Scripted(
        "LunarLanderContinuous-v3", obs, terminated=terminated, game_over=game_over, lander=_Lander(awake)
    )
    info = _episode(SafetyCounter(env))
    assert (info["safety"], info["safety_landed"], info["safety_timed_out"]) == expected


def test_counts_per_env_in_a_vec_env():
    """Each of a VecEnv's envs counts its own episodes; the recorder reads them at each episode's end."""
    from stable_baselines3.common.env_util import make_vec_env

    from benchmarks.runner.recorder import EpisodeRecorder

    env = make_vec_env("CartPole-v1", n_envs=2, seed=0, wrapper_class=SafetyCounter)
    recorder = EpisodeRecorder(2, "train", columns=(("safety", "safety", True),), monitor_reward=True)
    env.reset()
    for t in range(200):  # a constant push: every episode ends with a fall, after ~10 steps
        _, rewards, dones, infos = env.step(np.array([t % 2, 1]))
        recorder.step(rewards, dones, infos, t + 1)
    assert len({e["env_index"] for e in recorder.episodes}) == 2
    assert all(e["safety"] == 1 for e in recorder.episodes)
    assert all(e["reward"] == pytest.approx(e["reward"] // 1) and e["reward"] >= 1 for e in recorder.episodes)


def test_an_unknown_task_is_refused():
    with pytest.raises(ValueError, match="no safety count for 'Acrobot-v1'"):
        SafetyCounter(gym.make("Acrobot-v1"))


# ------------------------------------------------------------------------------------------------
# a tiny run of each algorithm family (the gym-quick miniature)
# ------------------------------------------------------------------------------------------------

QUICK = {s.run_id: s for s in suite_specs("gym-quick")}


@pytest.mark.parametrize(
    "run_id",
    [
        "pendulum-sac-full-s0",
        "pendulum-td3-full-s0",
        "pendulum-ppo-full-s0",
        "pendulum-residual-sac-full-s0",
        "pendulum-reflex-full-s0",
        "pendulum-caq-full-s0",
        "cartpole-dqn-full-s0",
        "cartpole-caq-full-s0",
    ],
)
def test_tiny_run_records_returns_safety_and_evaluation(run_id):
    spec = QUICK[run_id]
    result = execute_run(spec)
    summary, episodes = result["summary"], result["episodes"]
    assert summary["train/steps"] >= spec.total_steps
    assert summary["run_seconds"] >= summary["learn_seconds"] > 0
    steps = [e["steps"] for e in episodes]
    assert steps == sorted(steps) and all(s <= summary["train/steps"] for s in steps)
    assert summary["train/cum_safety"] == sum(e["safety"] for e in episodes)
    assert len(result["evaluation"]) == spec.eval_episodes
    assert all(e["eval_seed"] >= 1_000_003 for e in result["evaluation"])
    assert np.isfinite(summary["eval/reward"]) and summary["eval/safety"] >= 0
    if spec.algo == "reflex":  # the reflex alone: its evaluation is its deterministic episode
        assert summary["eval/reward"] > -400  # it swings up and holds (the reflex's stated score)


def test_normalised_learner_is_evaluated_with_frozen_statistics():
    """PPO on MountainCar learns on VecNormalize (RL Zoo's `normalize: True`): its evaluation
    normalises the observations with the training statistics, which it does not change."""
    import dataclasses

    from benchmarks.runner.evaluation import evaluate, observation_filter
    from benchmarks.runner.execution import build_agent

    spec = next(s for s in suite_specs("gym-tasks") if s.group == "mountaincar-ppo")
    spec = dataclasses.replace(spec, phases=(dataclasses.replace(spec.phases[0], steps=64),))
    agent = build_agent(spec)
    agent.model.learn(64)
    norm = agent.model.get_env()
    mean = norm.obs_rms.mean.copy()
    assert observation_filter(agent.model) is not None
    evaluate(agent.model, "MountainCarContinuous-v0", [5], wrapper=agent.wrapper, columns=agent.columns)
    assert np.array_equal(norm.obs_rms.mean, mean) and not norm.training


# ------------------------------------------------------------------------------------------------
# the report, on made-up results
# ------------------------------------------------------------------------------------------------

PENDULUM_GROUPS = {"caq": 10, "reflex": 10, "sac": 5, "td3": 5, "ppo": 5, "residual-sac": 5}


def _data(caq_return=-150.0, caq_safety=1.0, missing=(), sac_full=-160.0, caq_interval=1):
    import pandas as pd

    from benchmarks.report import Data

    values = {  # group -> (evaluation return, safety events while learning) at either budget
        "caq": (caq_return, caq_safety),
        "reflex": (-220.0, 3.0),
        "sac": (-900.0, 200.0),
        "td3": (-1300.0, 190.0),
        "ppo": (-1100.0, 150.0),
        "residual-sac": (-200.0, 4.0),
    }
    rows, specs = [], []
    caq_extra = {"conf": "tuned", **({"decision_interval": caq_interval} if caq_interval > 1 else {})}
    for budget in BUDGETS:
        for name, n in PENDULUM_GROUPS.items():
            reward, safety = values[name]
            if name == "sac" and budget == "full":
                reward = sac_full
            group = f"pendulum-{name}"
            for seed in range(n):
                run_id = f"{group}-{budget}-s{seed}"
                if run_id in missing:
                    continue
                rows.append(
                    {
                        "run_id": run_id, "group": group, "algo": name.replace("-", "_"), "budget": budget,
                        "seed": seed, "env_id": "Pendulum-v1", "eval/reward": reward + seed,
                        "eval/safety": 0.0, "train/cum_safety": safety + seed % 2, "train/steps": 2000.0,
                        "train/mean_return": reward, "run_seconds": 1.0,
                    }
                )  # fmt: skip
                specs.append(
                    {"group": group, "budget": budget, "algo": name, "phases": [{"env_id": "Pendulum-v1"}],
                     "extra": caq_extra if name == "caq" else {}, "hyperparams": {},
                     "hyperparams_source": "test", "n_envs": 1}
                )  # fmt: skip
    empty = pd.DataFrame(columns=["run_id", "group", "budget", "steps", "reward"])
    return Data(None, pd.DataFrame(rows), empty, empty, empty, {"missing_runs": list(missing)}, specs)


@pytest.mark.parametrize(
    ("kwargs", "claim", "words"),
    [
        ({}, "beats_reflex", ["tenth: **holds**", "full: **holds**"]),
        ({"caq_return": -221.0}, "beats_reflex", ["tenth: **does not hold**"]),
        ({}, "fewer_unsafe", ["tenth: **holds**", "full: **holds**"]),
        ({"caq_safety": 4.0}, "fewer_unsafe", ["**does not hold**"]),  # 4.5 per run; residual SAC 4.4
        ({}, "tenth_reaches_full", ["**holds**", "SAC (RL Zoo): -158"]),  # IQM -148 vs SAC's -158
        ({"sac_full": -140.0}, "tenth_reaches_full", ["**does not hold**"]),
        ({"missing": ("pendulum-caq-tenth-s3",)}, "beats_reflex", ["tenth: **not measurable** on the full"]),
        (
            {"missing": tuple(f"pendulum-td3-full-s{k}" for k in range(5))},
            "tenth_reaches_full",
            ["**not measurable** (runs missing: pendulum-td3 (full))"],
        ),
    ],
)
def test_verdicts(kwargs, claim, words):
    from benchmarks.report.gym import verdicts

    text = verdicts(_data(**kwargs), "Pendulum-v1")[claim]
    for w in words:
        assert w in text


@pytest.mark.parametrize(
    ("caq_return", "expected"),
    [(-150.0, "10 of 10 (mean difference 70.00)"), (-224.5, "0 of 10 (mean difference -4.50)")],
)
def test_the_welch_table_compares_caq_and_its_reflex_seed_by_seed(caq_return, expected):
    """Both groups' run of seed k scored (value + k) in the made-up data: seed by seed CAQ is above its
    reflex where caq_return > -220, by caq_return + 220 on each of the 10 seeds both ran."""
    from benchmarks.report.gym import _welch_rows

    rows = _welch_rows(_data(caq_return=caq_return), "Pendulum-v1")
    assert [r[0] for r in rows] == list(BUDGETS)
    assert [r[-1] for r in rows] == [expected] * len(BUDGETS)


@pytest.mark.parametrize("interval", [1, 4])
def test_report_counts_environment_steps_of_a_caq_holding_its_decisions(interval):
    """A CAQ run records its decisions (SB3's num_timesteps); the report's steps are environment steps."""
    from benchmarks.report.gym import group_rows, verdicts

    data = _data(caq_interval=interval)
    rows = {r["group"]: r for r in group_rows(data, "Pendulum-v1", "full")}
    assert rows["pendulum-caq"]["steps"] == 2000.0 * interval
    assert rows["pendulum-sac"]["steps"] == rows["pendulum-reflex"]["steps"] == 2000.0
    # the safety verdict compares per-run totals: it names the budgets when they differ
    unequal = "per run CAQ learns 8,000 environment steps, SAC (RL Zoo) 2,000"
    assert (unequal in verdicts(data, "Pendulum-v1")["fewer_unsafe"]) == (interval == 4)


def test_lunar_lander_verdicts_wait_for_its_caq_runs():
    from benchmarks.report.gym import verdicts

    claims = verdicts(_data(), "LunarLanderContinuous-v3")
    assert all("**not measurable**" in v for v in claims.values())
    assert "lunarlander-caq (tenth)" in claims["tenth_reaches_full"]


def test_a_task_without_caq_says_why(monkeypatch):
    from benchmarks.report.gym import verdicts
    from benchmarks.suites.gym_tasks import CAQ_UNSUPPORTED

    monkeypatch.setitem(CAQ_UNSUPPORTED, "LunarLanderContinuous-v3", "a made-up reason")
    assert all(
        "no CAQ group (a made-up reason)" in v for v in verdicts(_data(), "LunarLanderContinuous-v3").values()
    )


def test_report_from_raw_results(tmp_path):
    """The whole report from a miniature suite's saved runs: tables, the verdicts, a figure per task,
    results.json, and the runs not run listed with their counts."""
    import json

    from benchmarks.report import build_report
    from benchmarks.runner.machine import machine_info
    from benchmarks.runner.store import write_results

    fake = []
    for spec in suite_specs("gym-quick"):
        if spec.phases[0].env_id != "CartPole-v1" or spec.run_id == "cartpole-ppo-full-s0":
            continue
        steps = spec.total_steps
        fake.append(
            {
                "summary": {
                    "run_id": spec.run_id, "algo": spec.algo, "group": spec.group, "budget": spec.budget,
                    "seed": spec.seed, "env_id": "CartPole-v1", "eval/reward": 100.0 + spec.seed,
                    "eval/safety": 1.0, "train/cum_safety": 3, "train/steps": steps,
                    "train/mean_return": 50.0, "run_seconds": 2.0, "code_version": "x",
                },
                "episodes": [
                    {"run_id": spec.run_id, "phase": "train", "episode": k, "steps": (k + 1) * steps // 3,
                     "reward": 10.0 * k, "safety": 1}
                    for k in range(3)
                ],
                "evaluation": [{"run_id": spec.run_id, "eval_episode": 0, "eval_seed": 1, "reward": 100.0}],
                "trajectory": [],
                "spec": {"group": spec.group, "budget": spec.budget, "algo": spec.algo, "seed": spec.seed,
                         "phases": [{"env_id": "CartPole-v1", "steps": steps}], "extra": dict(spec.extra),
                         "hyperparams": dict(spec.hyperparams), "hyperparams_source": "test", "n_envs": 1,
                         "eval_episodes": spec.eval_episodes},
            }
        )  # fmt: skip
    meta = {
        **machine_info(),
        "suite": "gym-quick",
        "command": "pytest",
        "backend": "pool",
        "n_runs": len(fake),
        "n_planned": len(fake) + 1,
        "missing_runs": ["cartpole-ppo-full-s0"],
        "started_utc": "t0",
        "finished_utc": "t1",
        "wall_seconds": 1.0,
    }
    write_results(tmp_path, fake, meta)
    report = build_report(tmp_path).read_text()
    assert "## CartPole-v1" in report and "### CartPole-v1, tenth budget" in report
    assert "| PPO (RL Zoo) | 0 (1 not run) |" in report
    assert "cartpole-ppo-full: 1 not run" in report
    assert (
        "(3) CAQ at a tenth of the budget" in report
        and "**not measurable** (runs missing: cartpole-ppo (full))" in report
    )
    assert (tmp_path / "cartpole-learning.png").stat().st_size > 1000
    results = json.loads((tmp_path / "results.json").read_text())
    assert {r["group"] for r in results["groups"]} == {
        "cartpole-caq",
        "cartpole-reflex",
        "cartpole-ppo",
        "cartpole-dqn",
    }
    assert "CartPole-v1" in (tmp_path / "summary.md").read_text()


def test_committed_report_rebuilds_from_its_csvs(tmp_path):
    """The committed gym-tasks report's tables and verdicts are what its CSVs give (none typed by hand)."""
    import shutil
    from pathlib import Path

    from benchmarks.report import build_report

    committed = Path(__file__).resolve().parents[1] / "benchmarks" / "results" / "gym-tasks"
    if not (committed / "runs.csv").exists():
        pytest.skip("no gym-tasks results committed yet")
    copy = tmp_path / "gym-tasks"
    shutil.copytree(committed, copy, ignore=shutil.ignore_patterns("*.png", "raw"))
    build_report(copy)
    start = "# CAQ on standard Gymnasium tasks"

    def body(folder):
        text = (folder / "report.md").read_text()
        return text[text.index(start) :]

    assert body(copy) == body(committed)
    claims = [ln for ln in (committed / "summary.md").read_text().splitlines() if ln.startswith("- ")]
    assert claims and claims == [
        ln for ln in (copy / "summary.md").read_text().splitlines() if ln.startswith("- ")
    ]


def test_envs_and_algos_choose_which_runs_run_now(tmp_path):
    """``--envs`` with ``--algos`` runs only those runs (the others stay planned, not run)."""
    from benchmarks.runner.store import load_raw
    from benchmarks.suites.run import run_suite, suite_specs

    run_suite(
        "gym-quick", 1, out=tmp_path, progress=False, report=False, envs=("CartPole-v1",), algos=("reflex",)
    )
    ran = set(load_raw(tmp_path))
    specs = suite_specs("gym-quick")
    expected = {s.run_id for s in specs if s.algo == "reflex" and s.phases[0].env_id == "CartPole-v1"}
    assert ran == expected and expected


def test_the_settings_table_says_how_many_evaluation_episodes_each_group_ran():
    """One row per group of the task, with its spec's evaluation episodes (CAQ's and the reflex's are
    more than the baselines' in the real suite) beside its settings."""
    import types

    from benchmarks.report.gym import _settings_rows

    def spec(group, algo, episodes, env_id="Pendulum-v1", hyperparams=None):
        return {
            "group": group, "algo": algo, "hyperparams_source": f"{algo}.yml", "n_envs": 1,
            "eval_episodes": episodes, "hyperparams": hyperparams or {}, "phases": [{"env_id": env_id}],
        }  # fmt: skip

    d = types.SimpleNamespace(
        specs=[
            spec("pendulum-caq", "caq", 100),
            spec("pendulum-caq", "caq", 100),
            spec("pendulum-sac", "sac", 10, hyperparams={"gamma": 0.9, "batch_size": 64}),
            spec("cartpole-dqn", "dqn", 10, env_id="CartPole-v1"),
        ]
    )
    assert _settings_rows(d, "Pendulum-v1") == [
        ["pendulum-caq", "caq", "caq.yml", "1", "100", ""],
        ["pendulum-sac", "sac", "sac.yml", "1", "10", "batch_size=64, gamma=0.9"],
    ]
