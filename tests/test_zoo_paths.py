"""The zoo glue reads only the shipped hyperparameter files (issue 21, item 1).

``wrap_env`` imports and calls an entry's ``env_wrapper``, so a file selected by an argument would run its
code: ``algo`` and ``conf`` must be names from the shipped set, and a ``!!python`` tag is refused by name.
"""

from __future__ import annotations

import os
from pathlib import Path

import gymnasium as gym
import pytest

from sb3_cq import zoo
from sb3_cq.zoo import (
    HYPERPARAMS_DIR,
    config_file,
    config_for,
    entry,
    hyperparameters,
    shipped_configurations,
    wrap_env,
)


def _evil_config(folder: Path, marker: Path) -> Path:
    """A zoo file whose ``env_wrapper`` would run ``touch marker`` (the attack of issue 21)."""
    path = folder / "x.yml"
    path.write_text(
        "Pendulum-v1:\n"
        "  policy: ITPMPolicy\n"
        f"  env_wrapper:\n    - pydoc.pipepager: {{cmd: 'touch {marker}'}}\n"
    )
    return path


def _traversals(folder: Path) -> list[str]:
    """``algo`` values that, joined to HYPERPARAMS_DIR as ``<algo>.yml``, name ``folder/x.yml``."""
    return [os.path.relpath(folder / "x", HYPERPARAMS_DIR), str(folder / "x")]


def test_the_shipped_set_lists_every_file_and_only_those():
    shipped = shipped_configurations()
    assert set(shipped) == {"caq", "dqn", "ppo", "sac"}
    assert {"tuned", "residual", "residual_repeat", "residual_scaled"} <= set(shipped["caq"])
    files = {config_file(algo, conf) for algo, confs in shipped.items() for conf in confs}
    assert files == set(HYPERPARAMS_DIR.glob("*.yml"))


@pytest.mark.parametrize("function", [wrap_env, hyperparameters, entry])
def test_an_algo_that_is_a_path_is_refused_and_runs_nothing(tmp_path, function):
    marker = tmp_path / "PWNED"
    _evil_config(tmp_path, marker)
    for algo in _traversals(tmp_path):
        args = (gym.make("Pendulum-v1"), algo) if function is wrap_env else (algo,)
        with pytest.raises(ValueError, match=r"algo must be one of the shipped algorithms \['caq', 'dqn'"):
            function(*args, "Pendulum-v1")  # type: ignore[operator]
    assert not marker.exists()


@pytest.mark.parametrize("conf", ["../caq", "../../x", "/etc/passwd", "tuned.yml", "", 3, ["tuned"]])
def test_a_conf_outside_the_shipped_set_is_refused_with_the_valid_names(conf):
    with pytest.raises(ValueError, match=r"conf must be None \(caq.yml\) or one of \['residual'"):
        wrap_env(gym.make("Pendulum-v1"), "caq", "Pendulum-v1", conf)
    with pytest.raises(ValueError, match="no shipped configuration"):
        hyperparameters("caq", "Pendulum-v1", conf)


def test_a_name_of_one_algorithm_is_not_a_conf_of_another():
    with pytest.raises(ValueError, match="for 'dqn'"):
        config_file("dqn", "tuned")  # caq_tuned.yml exists, dqn_tuned.yml does not


def test_config_for_selects_no_file_for_names_outside_the_shipped_set(tmp_path):
    _evil_config(tmp_path, tmp_path / "PWNED")
    for algo in _traversals(tmp_path):
        assert config_for(algo, "Pendulum-v1") is None
    assert config_for("caq", "Pendulum-v1", conf="../caq_tuned") is None
    assert config_for("caq", "Pendulum-v1", conf="tuned") == HYPERPARAMS_DIR / "caq_tuned.yml"


def test_the_command_line_adds_no_file_for_a_traversing_algo(tmp_path):
    _evil_config(tmp_path, tmp_path / "PWNED")
    for algo in _traversals(tmp_path):
        args = ["--algo", algo, "--env", "Pendulum-v1"]
        assert zoo._with_default_config(list(args)) == args  # left to the zoo, which refuses the --algo
        with pytest.raises(SystemExit, match="algo must be one of the shipped algorithms"):
            zoo._with_default_config([*args, "-conf", "tuned"])


@pytest.fixture
def hyperparams_dir(tmp_path, monkeypatch):
    """A replacement HYPERPARAMS_DIR (the shipped files cannot be edited by a test)."""
    monkeypatch.setattr(zoo, "HYPERPARAMS_DIR", tmp_path)
    shipped_configurations.cache_clear()
    yield tmp_path
    shipped_configurations.cache_clear()


def test_a_python_tag_gets_a_named_error_not_a_constructor_error(hyperparams_dir):
    (hyperparams_dir / "caq.yml").write_text(
        "Pendulum-v1:\n  policy: ITPMPolicy\n  env_wrapper: !!python/name:os.system\n"
    )
    for call in (
        lambda: wrap_env(gym.make("Pendulum-v1"), "caq", "Pendulum-v1"),
        lambda: hyperparameters("caq", "Pendulum-v1"),
    ):
        with pytest.raises(ValueError, match=r"caq.yml is not a plain rl-zoo YAML file .*no !!python tags"):
            call()


def test_a_file_that_is_not_a_table_is_refused_by_name(hyperparams_dir):
    (hyperparams_dir / "caq.yml").write_text("- just\n- a list\n")
    with pytest.raises(ValueError, match=r"caq\.yml must map env ids to entries, got a list"):
        entry("caq", "Pendulum-v1")
    (hyperparams_dir / "caq.yml").write_text("Pendulum-v1: 3\n")
    with pytest.raises(ValueError, match="the entry of 'Pendulum-v1' must be a mapping"):
        entry("caq", "Pendulum-v1")


def test_a_long_hostile_name_gives_a_bounded_message():
    with pytest.raises(ValueError) as error:
        config_file("x" * 100_000)
    assert len(str(error.value)) < 300
