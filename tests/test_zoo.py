"""RL Zoo route: rl_zoo3's own train/enjoy/-optimize run CAQ and the baselines from our shipped YAMLs.

The zoo runs happen in-process (``sb3_cq.zoo.main``), with a few hundred steps each, in a temporary
folder; they write the zoo's usual logs folder, which is checked file by file.
"""

from __future__ import annotations

import csv
import inspect
import re
from pathlib import Path

import optuna
import pytest
import yaml

from sb3_cq import zoo
from sb3_cq.zoo import HYPERPARAMS_DIR, config_for, convert_caq_params, main, sample_caq_params

# Keys the zoo consumes itself; everything else goes to the algorithm's constructor (rl_zoo3/exp_manager.py).
ZOO_KEYS = {
    "n_timesteps",
    "n_envs",
    "normalize",
    "frame_stack",
    "env_wrapper",
    "vec_env_wrapper",
    "callback",
    "monitor_kwargs",
    "env_kwargs",
    "policy",
}
OUR_IDS = (
    "WallFollowing-v1",
    "WallFollowingDiscrete-v1",
    "WallFollowingFurnished-v1",
    "WallFollowingFurnishedDiscrete-v1",
)
GYM_IDS = (  # started from sb3_cq.reflexes.gym_tasks (LunarLander on sb3_cq.wrappers.action_grid's grid)
    "Pendulum-v1",
    "MountainCarContinuous-v0",
    "CartPole-v1",
    "LunarLanderContinuous-v3",
)
SHIPPED = {
    "caq": (*OUR_IDS, *GYM_IDS),
    "dqn": ("WallFollowingDiscrete-v1", "WallFollowingFurnishedDiscrete-v1"),
    "ppo": ("WallFollowing-v1", "WallFollowingFurnished-v1"),
    "sac": ("WallFollowing-v1", "WallFollowingFurnished-v1"),
}


def _algo_class(algo: str) -> type:
    zoo.register()
    import rl_zoo3

    return rl_zoo3.ALGOS[algo]


def _load_yaml(algo: str) -> dict:
    with open(HYPERPARAMS_DIR / f"{algo}.yml") as file:
        return yaml.safe_load(file)


# ---------------------------------------------------------------------------------------------------------
# The shipped hyperparameter files


@pytest.mark.parametrize("algo", sorted(SHIPPED))
def test_yaml_has_the_promised_env_ids(algo):
    assert set(_load_yaml(algo)) == set(SHIPPED[algo])


@pytest.mark.parametrize("algo", sorted(SHIPPED))
def test_yaml_keys_are_zoo_keys_or_constructor_arguments(algo):
    accepted = set(inspect.signature(_algo_class(algo).__init__).parameters)
    for env_id, hyperparams in _load_yaml(algo).items():
        unknown = set(hyperparams) - ZOO_KEYS - accepted
        assert not unknown, f"{algo}.yml {env_id}: not a zoo key nor a {algo} argument: {unknown}"
        if env_id in GYM_IDS:
            continue  # no wallfollow info keys nor pictures on these tasks
        # The zoo evaluates a string monitor_kwargs (exp_manager._preprocess_hyperparams): a tuple.
        monitor_kwargs = eval(hyperparams["monitor_kwargs"], {})
        assert monitor_kwargs == {"info_keywords": ("failures", "collisions", "steer_total_deg")}
        names = [next(iter(entry)) if isinstance(entry, dict) else entry for entry in hyperparams["callback"]]
        ours = ("EpisodeMetricsCallback", "TrajectoryImageCallback")
        assert names == [f"sb3_cq.tools.callbacks.{name}" for name in ours]


@pytest.mark.parametrize("algo", sorted(SHIPPED))
def test_every_yaml_value_says_where_it_comes_from(algo):
    """Each ``key: value`` line of an env entry carries a comment, or sits in a commented block."""
    lines = (HYPERPARAMS_DIR / f"{algo}.yml").read_text().splitlines()
    for number, line in enumerate(lines, 1):
        if not re.match(r"^  \w+: *\S", line) or line.lstrip().startswith("<<"):
            continue
        above = lines[number - 2].strip()
        assert "#" in line or above.startswith("#"), (
            f"{algo}.yml line {number} has no source comment: {line!r}"
        )


def test_caq_yaml_is_table_1():
    """caq.yml repeats the paper's Table 1, which are also ContinuousActionQ's defaults."""
    table_1 = {
        "receptive_field": 0.2,
        "initial_q": 3.0,
        "nearest_lr": 0.05,
        "neighbor_lr": 0.005,
        "exploration_rate": 0.0,
        "trace_decay": 0.7,
        "gamma": 0.95,
        "learning_rate": 0.1,
        "average_reward_lr": 0.1,
        "n_actions": 5,
    }
    defaults = inspect.signature(_algo_class("caq").__init__).parameters
    for env_id, hyperparams in _load_yaml("caq").items():
        for name, value in table_1.items():
            assert defaults[name].default == value, name
            if env_id in GYM_IDS:  # the entry sets what the task needs; whatever it leaves out is Table 1's
                assert set(hyperparams) - ZOO_KEYS <= {
                    "action_mode", "reward_mode", "receptive_field", "observation_scale", "n_actions",
                }, env_id  # fmt: skip
                continue
            assert hyperparams[name] == value, (env_id, name)
    assert _load_yaml("caq")["WallFollowing-v1"]["n_timesteps"] == 10_000


# ---------------------------------------------------------------------------------------------------------
# The glue: registration, default -conf, the sampler


def test_register_is_idempotent_and_complete():
    zoo.register()
    zoo.register()
    import gymnasium as gym
    import rl_zoo3
    from rl_zoo3.hyperparams_opt import HYPERPARAMS_CONVERTER, HYPERPARAMS_SAMPLER

    from sb3_cq import ContinuousActionQ

    assert rl_zoo3.ALGOS["caq"] is ContinuousActionQ
    assert HYPERPARAMS_SAMPLER["caq"] is sample_caq_params
    assert HYPERPARAMS_CONVERTER["caq"] is convert_caq_params
    assert set(OUR_IDS) <= set(gym.registry)


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--algo", "caq", "--env", "WallFollowing-v1"], HYPERPARAMS_DIR / "caq.yml"),
        (["--algo=dqn", "--env=WallFollowingDiscrete-v1"], HYPERPARAMS_DIR / "dqn.yml"),
        (["--env", "WallFollowingFurnished-v1", "--algo", "sac", "-n", "5"], HYPERPARAMS_DIR / "sac.yml"),
        (["--env", "WallFollowing-v1"], HYPERPARAMS_DIR / "ppo.yml"),  # the zoo's default algo is ppo
        (["--algo", "ppo", "--env", "CartPole-v1"], None),  # not ours: the zoo's own file
        (["--algo", "td3", "--env", "WallFollowing-v1"], None),  # no td3.yml shipped
        (["--algo", "dqn", "--env", "WallFollowing-v1"], None),  # dqn.yml has no Box-action entry
        (["--algo", "caq", "--env", "WallFollowing-v1", "-conf", "mine.yml"], "mine.yml"),
        (["--algo", "caq", "--env", "WallFollowing-v1", "--conf-file", "mine.yml"], "mine.yml"),
    ],
)
def test_default_config(args, expected):
    result = zoo._with_default_config(list(args))
    if expected is None:
        assert result == args
    elif expected == "mine.yml":
        assert result == args, "an explicit -conf must be kept as it is"
    else:
        assert result == [*args, "--conf-file", str(expected)]


def test_config_for():
    assert config_for("caq", "WallFollowing-v1") == HYPERPARAMS_DIR / "caq.yml"
    assert config_for("caq", "CartPole-v1") == HYPERPARAMS_DIR / "caq.yml"
    assert config_for("caq", "Acrobot-v1") is None
    assert config_for("nope", "WallFollowing-v1") is None


@pytest.mark.parametrize(
    ("args", "expected"),
    [([], ["--folder", "logs"]), (["-f", "x"], []), (["--folder", "x"], []), (["--folder=x"], [])],
)
def test_enjoy_default_folder(args, expected):
    assert zoo._with_default_folder(list(args)) == [*args, *expected]


def test_sampler_brackets_table_1_and_converts():
    sampled = sample_caq_params(
        optuna.trial.FixedTrial(
            {
                "receptive_field": 0.2,
                "initial_q": 3.0,
                "nearest_lr": 0.05,
                "neighbor_ratio": 0.1,
                "trace_decay": 0.7,
                "one_minus_gamma": 0.05,
                "learning_rate": 0.1,
                "average_reward_lr": 0.1,
                "other_q_fraction": 0.5,
            }
        ),
        1,
        1,
        {},
    )
    assert sampled == pytest.approx(
        {
            "receptive_field": 0.2,
            "initial_q": 3.0,
            "nearest_lr": 0.05,
            "neighbor_lr": 0.005,
            "trace_decay": 0.7,
            "gamma": 0.95,
            "learning_rate": 0.1,
            "average_reward_lr": 0.1,
            "other_q_fraction": 0.5,
        }
    )
    accepted = set(inspect.signature(_algo_class("caq").__init__).parameters)
    assert set(sampled) <= accepted
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    for _ in range(20):
        params = sample_caq_params(study.ask(), 1, 1, {})
        assert 0.05 <= params["receptive_field"] <= 0.5
        assert 0.8 <= params["gamma"] <= 0.995
        assert params["neighbor_lr"] < params["nearest_lr"]


def test_converter_needs_nearest_lr_for_the_ratio():
    with pytest.raises(ValueError, match="neighbor_ratio needs nearest_lr"):
        convert_caq_params({"neighbor_ratio": 0.1})


def test_unknown_script_is_named(capsys):
    with pytest.raises(SystemExit, match="unknown script 'trian'"):
        main(["trian", "--algo", "caq"])
    main(["--help"])
    assert "python -m sb3_cq.zoo" in capsys.readouterr().out


# ---------------------------------------------------------------------------------------------------------
# rl_zoo3 itself, end to end


def _train(tmp_path: Path, algo: str, env_id: str, *extra: str) -> Path:
    main(
        [
            "train",
            "--algo",
            algo,
            "--env",
            env_id,
            "-n",
            "300",
            "--seed",
            "0",
            "-f",
            str(tmp_path / "logs"),
            "--eval-freq",
            "-1",
            *extra,
        ]
    )
    runs = sorted((tmp_path / "logs" / algo).glob(f"{env_id}_*"))
    assert runs, f"no run folder under {tmp_path / 'logs' / algo}"
    return runs[-1]


def _monitor_rows(run: Path) -> list[dict[str, str]]:
    with open(run / "0.monitor.csv") as file:
        next(file)  # the JSON header line
        return list(csv.DictReader(file))


@pytest.mark.parametrize(
    ("algo", "env_id"), [("caq", "WallFollowing-v1"), ("dqn", "WallFollowingDiscrete-v1")]
)
def test_train_writes_the_zoo_logs_folder_and_enjoy_loads_it(tmp_path, monkeypatch, capsys, algo, env_id):
    monkeypatch.chdir(tmp_path)
    run = _train(tmp_path, algo, env_id, "--eval-freq", "250", "--eval-episodes", "1", "--save-freq", "200")
    assert run.name == f"{env_id}_1"
    assert (run / f"{env_id}.zip").is_file()
    assert (run / "best_model.zip").is_file() and (run / "evaluations.npz").is_file()
    assert (run / "rl_model_200_steps.zip").is_file()
    config = yaml.load((run / env_id / "config.yml").read_text(), Loader=yaml.UnsafeLoader)
    shipped = _load_yaml(algo)[env_id]
    assert config["gamma"] == shipped["gamma"] and config["policy"] == shipped["policy"]
    assert (run / env_id / "args.yml").is_file() and (run / env_id / "command.txt").is_file()
    rows = _monitor_rows(run)
    assert len(rows) == 1 and int(rows[0]["l"]) == 250
    for key in ("failures", "collisions", "steer_total_deg"):
        assert key in rows[0], f"monitor.csv lacks the info keyword {key}"
    assert float(rows[0]["steer_total_deg"]) >= 0.0
    capsys.readouterr()

    main(
        [
            "enjoy",
            "--algo",
            algo,
            "--env",
            env_id,
            "-f",
            str(tmp_path / "logs"),
            "--no-render",
            "-n",
            "260",
            "--deterministic",
        ]
    )
    out = capsys.readouterr().out
    assert f"Loading {run / f'{env_id}.zip'}" in out
    assert "Episode Reward:" in out and "Episode Length 250" in out

    # The zoo's training-curve plot reads the monitor file (matplotlib's Agg backend: no window).
    monkeypatch.setenv("MPLBACKEND", "Agg")
    import matplotlib.pyplot as plt

    main(["plot_train", "-a", algo, "-e", env_id, "-f", str(tmp_path / "logs"), "-w", "1"])
    assert plt.get_fignums(), "plot_train drew no figure"
    plt.close("all")


@pytest.mark.parametrize("action_mode", ["continuous", "discrete"])
@pytest.mark.parametrize("reward_mode", ["discounted", "average"])
def test_the_four_variants_are_selected_by_params(tmp_path, monkeypatch, action_mode, reward_mode):
    monkeypatch.chdir(tmp_path)
    run = _train(
        tmp_path,
        "caq",
        "WallFollowing-v1",
        "-params",
        f"action_mode:'{action_mode}'",
        f"reward_mode:'{reward_mode}'",
        "trace_decay:0.5",
    )
    config = yaml.load((run / "WallFollowing-v1" / "config.yml").read_text(), Loader=yaml.UnsafeLoader)
    assert (config["action_mode"], config["reward_mode"], config["trace_decay"]) == (
        action_mode,
        reward_mode,
        0.5,
    )
    model = _algo_class("caq").load(run / "WallFollowing-v1.zip")
    assert (model.action_mode, model.reward_mode, model.trace_decay) == (action_mode, reward_mode, 0.5)


def test_gym_packages_flag_still_works(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    run = _train(tmp_path, "caq", "WallFollowing-v1", "--gym-packages", "wallfollow", "-P")
    assert (run / "WallFollowing-v1.zip").is_file()


def test_optimize_runs_two_trials(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    main(
        [
            "train",
            "--algo",
            "caq",
            "--env",
            "WallFollowing-v1",
            "-optimize",
            "--n-trials",
            "2",
            "-n",
            "300",
            "--n-evaluations",
            "1",
            "--eval-episodes",
            "1",
            "--sampler",
            "random",
            "--pruner",
            "none",
            "--seed",
            "0",
            "--no-optim-plots",
            "-f",
            str(tmp_path / "logs"),
        ]
    )
    reports = list((tmp_path / "logs" / "caq").glob("report_WallFollowing-v1_2-trials-300-random-none_*.csv"))
    assert len(reports) == 1
    with open(reports[0]) as file:
        trials = list(csv.DictReader(file))
    assert [trial["state"] for trial in trials] == ["COMPLETE", "COMPLETE"]
    assert all(trial["value"] not in ("", "nan") for trial in trials)
    assert trials[0]["params_receptive_field"] != trials[1]["params_receptive_field"]


def test_the_glue_imports_wallfollow_only_when_it_runs():
    """docs/architecture.md: only the top glue imports wallfollow, lazily; the callbacks never do."""
    import subprocess
    import sys

    modules = ("sb3_cq.tools.callbacks", "sb3_cq.zoo", "sb3_cq.tools.demo", "sb3_cq.tools.watch")
    code = f"import sys, {', '.join(modules)}\nraise SystemExit(1 if 'wallfollow' in sys.modules else 0)\n"
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def test_an_explicit_conf_file_replaces_ours(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    mine = _load_yaml("caq")["WallFollowing-v1"]
    mine.update(receptive_field=0.3, callback=None)
    (tmp_path / "mine.yml").write_text(yaml.safe_dump({"WallFollowing-v1": mine}))
    run = _train(tmp_path, "caq", "WallFollowing-v1", "-conf", "mine.yml")
    config = yaml.load((run / "WallFollowing-v1" / "config.yml").read_text(), Loader=yaml.UnsafeLoader)
    assert config["receptive_field"] == 0.3
    assert _algo_class("caq").load(run / "WallFollowing-v1.zip").receptive_field == 0.3
