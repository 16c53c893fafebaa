"""The settings a run reads from the zoo's YAML files: the shipped ``sb3_cq/zoo/hyperparams/`` and the
installed rl_zoo3's own, and CAQ's entry on a Gymnasium task (its ``conf``, its decision interval).

Each returns plain data, so that a :class:`~benchmarks.runner.specs.RunSpec` stays printable; the
settings are preprocessed (as rl_zoo3 does) only when a model is built.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import gymnasium as gym

from benchmarks.paths import ROOT

__all__ = [
    "HYPERPARAMS_DIR",
    "ZOO_ALGOS",
    "caq_conf",
    "caq_entry",
    "decision_interval",
    "preprocess_like_zoo",
    "rl_zoo_entry",
    "rl_zoo_file",
    "search_trial",
    "tune_caq_choice",
    "wrap_caq",
    "zoo_hyperparams",
]

HYPERPARAMS_DIR = ROOT / "sb3_cq" / "zoo" / "hyperparams"
#: the report of ``benchmarks.scripts.tune_caq``, whose row marked **(chosen)** records its choice
TUNE_CAQ_REPORT = ROOT / "benchmarks" / "results" / "tuning" / "report.md"


def search_trial(search: int, number: int) -> dict[str, Any]:
    """Trial ``number`` of ``benchmarks.scripts.learner_search``'s round ``search``: its ContinuousActionQ
    settings as they ran (``benchmarks/results/learner/search-<round>.json``)."""
    import json

    path = ROOT / "benchmarks" / "results" / "learner" / f"search-{search}.json"
    trials = json.loads(path.read_text())["trials"]
    found = [t["changes"] for t in trials if t["number"] == number]
    if not found:
        raise ValueError(f"{path}: no trial {number}")
    return dict(found[0])


def tune_caq_choice(report: Path = TUNE_CAQ_REPORT) -> tuple[str, dict[str, Any]]:
    """The trial ``benchmarks.scripts.tune_caq`` chose and its settings, as its report records them: the
    wall-following entries of ``-conf tuned`` before issue 20's round 26, the discrete ones until round 32
    (``benchmarks.scripts.ship_search``), and the baselines suite's ``caq-tuned`` group."""
    import ast

    for line in report.read_text().splitlines():
        if "**(chosen)**" in line:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            return cells[0].split()[0], ast.literal_eval(cells[1])
    raise ValueError(f"{report}: no row marked **(chosen)**")


def zoo_hyperparams(algo: str, env_id: str, conf: str | None = None) -> tuple[dict[str, Any], int, str]:
    """Read a baseline's settings for ``env_id`` from the shipped RL-Zoo YAML file
    ``sb3_cq/zoo/hyperparams/<algo>.yml`` and preprocess them as rl_zoo3 2.9 does
    (``ExperimentManager._preprocess_hyperparams``: ``lin_<x>`` schedules, ``policy_kwargs`` strings,
    list ``train_freq`` to tuple), dropping the zoo-only keys.

    Returns (the entry's constructor settings as the YAML writes them, n_envs, source file); they are
    preprocessed when the model is built, so a spec stays plain, printable data.
    """
    import yaml

    from sb3_cq.zoo import ZOO_ONLY_KEYS, config_file

    path = config_file(algo, conf)
    if not path.exists():
        raise FileNotFoundError(f"no RL-Zoo hyperparameter file for {algo!r}: {path} does not exist")
    with path.open() as fh:
        table = yaml.safe_load(fh)
    if env_id not in table:
        raise KeyError(f"{path} has no entry for {env_id!r} (entries: {sorted(table)})")
    raw = dict(table[env_id])
    n_envs = int(raw.get("n_envs", 1))
    kwargs = {k: v for k, v in raw.items() if k not in ZOO_ONLY_KEYS}
    return kwargs, n_envs, str(path.relative_to(ROOT))


def preprocess_like_zoo(kwargs: dict[str, Any]) -> dict[str, Any]:
    from rl_zoo3 import exp_manager

    out = exp_manager.ExperimentManager._preprocess_schedules(dict(kwargs))
    if isinstance(out.get("train_freq"), list):
        out["train_freq"] = tuple(out["train_freq"])
    for key in ("policy_kwargs", "replay_buffer_kwargs"):
        if isinstance(out.get(key), str):
            # The zoo evaluates these strings in its own module namespace; do exactly the same.
            out[key] = eval(out[key], vars(exp_manager))
    return out


#: The RL-Zoo algorithm whose settings a run uses (residual SAC: SAC's).
ZOO_ALGOS = {"sac": "sac", "td3": "td3", "ppo": "ppo", "dqn": "dqn", "residual_sac": "sac"}


def rl_zoo_file(algo: str) -> Path:
    """The installed rl_zoo3's own hyperparameter file for ``algo`` (``rl_zoo3/hyperparams/<algo>.yml``),
    found without importing the package (which imports much)."""
    import importlib.util

    spec = importlib.util.find_spec("rl_zoo3")
    if spec is None or spec.origin is None:
        raise ModuleNotFoundError("rl_zoo3 is not installed (the `zoo` extra)")
    return Path(spec.origin).resolve().parent / "hyperparams" / f"{ZOO_ALGOS[algo]}.yml"


@functools.cache
def _zoo_table(path: Path) -> dict[str, Any]:
    import yaml

    return yaml.safe_load(path.read_text())


def rl_zoo_entry(algo: str, env_id: str) -> dict[str, Any]:
    """RL Zoo's tuned entry for ``algo`` on ``env_id``, as its YAML writes it (``n_timesteps``,
    ``n_envs``, ``normalize``... included); a copy."""
    table = _zoo_table(rl_zoo_file(algo))
    if env_id not in table:
        raise KeyError(f"{rl_zoo_file(algo)} has no entry for {env_id!r}")
    return dict(table[env_id])


def caq_conf(env_id: str) -> str | None:
    """``"tuned"`` when ``caq_tuned.yml`` has an entry for ``env_id``, else None (the defaults)."""
    from sb3_cq.zoo import config_for

    return "tuned" if config_for("caq", env_id, conf="tuned") is not None else None


def caq_entry(env_id: str) -> dict[str, Any]:
    """The zoo entry CAQ's group runs on ``env_id``: ``caq_tuned.yml``'s, else ``caq.yml``'s (a copy)."""
    from sb3_cq.zoo import entry

    return entry("caq", env_id, caq_conf(env_id))


def decision_interval(env_id: str) -> int:
    """Environment steps per decision of CAQ's group on ``env_id``: the product of the ``repeat`` of every
    ``sb3_cq.ActionRepeat`` in the env its entry builds (``sb3_cq.zoo.wrap_env``), 1 without one."""
    from sb3_cq.wrappers.action_repeat import ActionRepeat

    env = wrap_caq(gym.make(env_id), env_id, caq_conf(env_id))
    interval, layer = 1, env
    while isinstance(layer, gym.Wrapper):
        interval *= layer.repeat if isinstance(layer, ActionRepeat) else 1
        layer = layer.env
    env.close()
    return interval


def wrap_caq(env: gym.Env, env_id: str, conf: str | None) -> gym.Env:
    """CAQ's env as RL Zoo wraps it for the entry (its ``env_wrapper``; ``env`` when it has none)."""
    from sb3_cq.zoo import wrap_env

    return wrap_env(env, "caq", env_id, conf=conf)
