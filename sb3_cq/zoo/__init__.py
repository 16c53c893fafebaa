"""RL Zoo glue: run :class:`sb3_cq.ContinuousActionQ` with rl_zoo3 itself (2.9.x), not a look-alike.

RL Zoo has no plugin API. Its documented way to add an algorithm without forking it is a wrapper
script that puts the class into ``rl_zoo3.ALGOS`` and then calls the zoo's own ``train()`` (the zoo's
docs do exactly this for SBX). :func:`register` does that for ``"caq"``, adds a CAQ hyperparameter
sampler to ``rl_zoo3.hyperparams_opt.HYPERPARAMS_SAMPLER`` (and its converter to
``HYPERPARAMS_CONVERTER``) so that ``-optimize`` works, and imports :mod:`wallfollow` so that our env
ids are registered without ``--gym-packages wallfollow``.

:func:`main` (``python -m sb3_cq.zoo SCRIPT ...``, a script of :data:`SCRIPTS`: the zoo's
train, enjoy, plots, record_video, push_to_hub and load_from_hub, the last two through
:mod:`sb3_cq.zoo.hub`) registers, then hands every argument to the zoo's own script, so every zoo flag
works. Two defaults differ from the bare zoo, and only when the user did not set them:

- ``train``: without ``-conf``, the hyperparameters come from the files shipped in
  ``sb3_cq/zoo/hyperparams/<algo>.yml`` when that file has an entry for the env id (our ids); for any
  other env id the zoo's own files are used, as usual.
- ``enjoy`` and ``record_video``: without ``-f``, the folder is ``logs`` (where ``train`` writes), not the
  zoo's ``rl-trained-agents``, which would try to download from the Hugging Face hub.

This module is top glue (docs/architecture.md): it is the only layer, with the demo and watch, that
imports :mod:`wallfollow`, and it does so lazily, inside :func:`register`.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from functools import cache
from pathlib import Path
from typing import Any

import yaml

__all__ = [
    "HYPERPARAMS_DIR",
    "SCRIPTS",
    "config_file",
    "config_for",
    "convert_caq_params",
    "entry",
    "hyperparameters",
    "main",
    "register",
    "sample_caq_params",
    "shipped_configurations",
    "wrap_env",
]

#: The rl-zoo-format hyperparameter files shipped with the package (one per algorithm, keyed by env id).
HYPERPARAMS_DIR = Path(__file__).parent / "hyperparams"

#: The zoo scripts that ``python -m sb3_cq.zoo`` hands over to (as rl_zoo3's own ``cli.py`` does).
SCRIPTS = (
    "train", "enjoy", "plot_train", "plot_from_file", "all_plots",
    "record_video", "push_to_hub", "load_from_hub",
)  # fmt: skip


def convert_caq_params(sampled_params: dict[str, Any]) -> dict[str, Any]:
    """Turn Optuna's raw CAQ parameters into ``ContinuousActionQ`` keyword arguments.

    Used by the sampler and, as ``HYPERPARAMS_CONVERTER["caq"]``, by the zoo when it reloads a trial
    (``--storage ... --study-name ... --trial-id``). ``one_minus_gamma`` becomes ``gamma`` (as the zoo's
    own converters do) and ``neighbor_ratio`` becomes ``neighbor_lr = neighbor_ratio * nearest_lr``
    (δ_r as a fraction of δ, so the neighbours never move more than the nearest unit).

    :param sampled_params: the trial's parameters, as named by :func:`sample_caq_params`
    :return: keyword arguments for ``ContinuousActionQ``
    """
    hyperparams = dict(sampled_params)
    if "one_minus_gamma" in hyperparams:
        hyperparams["gamma"] = 1.0 - hyperparams.pop("one_minus_gamma")
    if "neighbor_ratio" in hyperparams:
        ratio = hyperparams.pop("neighbor_ratio")
        if "nearest_lr" not in hyperparams:
            raise ValueError("neighbor_ratio needs nearest_lr in the same trial (δ_r = ratio · δ)")
        hyperparams["neighbor_lr"] = ratio * hyperparams["nearest_lr"]
    return hyperparams


def sample_caq_params(
    trial: Any, n_actions: int, n_envs: int, additional_args: dict[str, Any]
) -> dict[str, Any]:
    """Optuna sampler for ContinuousActionQ, with the zoo's sampler signature.

    The ranges bracket the paper's Table 1 values (Millán, Posenato & Dedieu 2002, section 4), which the
    authors found "in an initial exploratory phase" without searching exhaustively. The observation is
    d_i = 1/(1 + dist_i) in about [0.29, 1] over 16 dimensions, so receptive fields from 0.05 (very many
    units) to 0.5 (a handful) cover the useful range. δ goes down to 1e-4 (units that hardly move
    once created: freezing them helped in the v1 world, ``benchmarks/scripts/regime.py``), λ up to 0.98, and
    ``other_q_fraction`` (f, where a new unit's other Q-values are drawn: [0, f k_q]) from 0 to the
    paper's 1/2.
    Not sampled: ``n_actions`` (M = 5 is the task's action set), ``exploration_rate`` (Table 1: ε = 0 was
    best, and the continuous method does not use it), ``action_mode`` and ``reward_mode`` (the variant
    is chosen in the YAML or with ``-params``).
    ``average_reward_lr`` is sampled but only used by ``reward_mode="average"``.

    :param trial: the Optuna trial
    :param n_actions: dimension of a Box action space (unused: the zoo passes it to every sampler)
    :param n_envs: number of envs (unused)
    :param additional_args: the zoo's extra arguments (unused)
    :return: keyword arguments for ``ContinuousActionQ``
    """
    del n_actions, n_envs, additional_args  # the zoo's sampler signature; CAQ needs none of them
    sampled = {
        "receptive_field": trial.suggest_float("receptive_field", 0.05, 0.5, log=True),  # k_r, Table 1: 0.2
        "initial_q": trial.suggest_float("initial_q", 0.5, 6.0),  # k_q, Table 1: 3.0
        "nearest_lr": trial.suggest_float("nearest_lr", 1e-4, 0.2, log=True),  # δ, Table 1: 0.05
        "neighbor_ratio": trial.suggest_float("neighbor_ratio", 0.01, 0.5, log=True),  # δ_r/δ, Table 1: 0.1
        "trace_decay": trial.suggest_float("trace_decay", 0.0, 0.98),  # λ, Table 1: 0.7
        "one_minus_gamma": trial.suggest_float("one_minus_gamma", 0.005, 0.2, log=True),  # 1-γ, T. 1: 0.05
        "learning_rate": trial.suggest_float("learning_rate", 0.01, 0.5, log=True),  # α, Table 1: 0.1
        "average_reward_lr": trial.suggest_float("average_reward_lr", 0.01, 0.5, log=True),  # β0, T. 1: 0.1
        "other_q_fraction": trial.suggest_float("other_q_fraction", 0.0, 0.5),  # f, section 2.1: 1/2
    }
    return convert_caq_params(sampled)


_registered = False


def register() -> None:
    """Make RL Zoo know ContinuousActionQ as ``"caq"`` and our env ids. Idempotent.

    Puts the class into ``rl_zoo3.ALGOS`` (the dict the zoo's train/enjoy read, also at import time for
    their ``--algo`` choices, so call this before them), the sampler and converter into
    ``rl_zoo3.hyperparams_opt``, and imports :mod:`wallfollow` (which registers its ids).
    """
    global _registered
    if _registered:
        return
    try:
        import rl_zoo3
    except ImportError as error:
        from sb3_cq.zoo.extras import install_hint

        raise ImportError(f"sb3_cq.zoo runs RL Zoo: {install_hint('zoo')}") from error
    import rl_zoo3.hyperparams_opt as zoo_opt
    import wallfollow  # noqa: F401  (registers WallFollowing-v1 and friends in gymnasium's registry)

    from sb3_cq import ContinuousActionQ

    rl_zoo3.ALGOS["caq"] = ContinuousActionQ
    zoo_opt.HYPERPARAMS_SAMPLER["caq"] = sample_caq_params
    zoo_opt.HYPERPARAMS_CONVERTER["caq"] = convert_caq_params
    _registered = True


@cache
def _env_ids_in(path: Path) -> frozenset[str]:
    return frozenset(_read_table(path))


def _read_table(path: Path) -> dict[str, Any]:
    """A shipped YAML file as a dict, read with ``yaml.safe_load``: a tag such as ``!!python/object`` (which
    the safe loader never constructs) gets a ValueError naming the file instead of a raw ConstructorError."""
    try:
        with open(path) as file:
            table = yaml.safe_load(file) or {}
    except yaml.YAMLError as error:
        problem = str(error).splitlines()[0][:200]
        raise ValueError(
            f"{path.name} is not a plain rl-zoo YAML file ({problem}); the shipped files hold only plain "
            "values: no !!python tags"
        ) from None
    if not isinstance(table, dict):
        raise ValueError(f"{path.name} must map env ids to entries, got a {type(table).__name__}")
    return table


@cache
def shipped_configurations() -> dict[str, tuple[str | None, ...]]:
    """The configurations shipped in :data:`HYPERPARAMS_DIR`: ``{algo: (None, conf, ...)}``.

    ``<algo>.yml`` is an algorithm's default file (None) and ``<algo>_<conf>.yml`` its named configuration
    ``conf``. These names are the only ones :func:`config_file`, :func:`entry`, :func:`hyperparameters` and
    :func:`wrap_env` accept, so no argument of theirs selects a file outside the package.
    """
    stems = sorted(path.stem for path in HYPERPARAMS_DIR.glob("*.yml") if path.is_file())
    algos = [stem for stem in stems if not any(stem.startswith(f"{other}_") for other in stems)]
    return {
        algo: (None, *(stem[len(algo) + 1 :] for stem in stems if stem.startswith(f"{algo}_")))
        for algo in algos
    }


def _check_names(algo: object, conf: object) -> None:
    """Refuse an ``algo`` or ``conf`` that is not a shipped name, with the valid names."""
    shipped = shipped_configurations()
    if not isinstance(algo, str) or algo not in shipped:
        raise ValueError(f"algo must be one of the shipped algorithms {sorted(shipped)}, got {_short(algo)}")
    if conf not in shipped[algo] or (conf is not None and not isinstance(conf, str)):
        names = [name for name in shipped[algo] if name is not None]
        raise ValueError(
            f"no shipped configuration {_short(conf)} for {algo!r}: conf must be None ({algo}.yml) or one of "
            f"{names}"
        )


def _short(value: object, limit: int = 80) -> str:
    text = repr(value)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def config_file(algo: str, conf: str | None = None) -> Path:
    """The shipped file of a named configuration: ``<algo>.yml`` (None: the paper's / the defaults) or
    ``<algo>_<conf>.yml`` (e.g. ``conf="tuned"``).

    :param algo: a shipped algorithm name (:func:`shipped_configurations`)
    :param conf: None or one of that algorithm's shipped configuration names
    :raises ValueError: when ``algo`` or ``conf`` is not a shipped name (the message lists them)
    """
    _check_names(algo, conf)
    return HYPERPARAMS_DIR / (f"{algo}.yml" if conf is None else f"{algo}_{conf}.yml")


def config_for(algo: str, env_id: str, conf: str | None = None) -> Path | None:
    """The shipped hyperparameter file for ``algo`` if it has an entry for ``env_id``, else None.

    :param algo: the zoo's algorithm name (``caq``, ``dqn``, ``ppo``, ``sac``, ...)
    :param env_id: a Gymnasium env id
    :param conf: None (``<algo>.yml``: Table 1 for CAQ) or a named configuration (``"tuned"``:
        ``<algo>_tuned.yml``)
    :return: the path to ``sb3_cq/zoo/hyperparams/<algo>[_<conf>].yml``, or None (the zoo's own files apply;
        also when ``algo`` or ``conf`` is not a shipped name: no other file is ever selected)
    """
    if not isinstance(algo, str) or conf not in shipped_configurations().get(algo, ()):
        return None
    path = config_file(algo, conf)
    return path if env_id in _env_ids_in(path) else None


#: Keys of a zoo entry that the zoo consumes itself; everything else goes to the algorithm's constructor
#: (rl_zoo3/exp_manager.py, ``_preprocess_hyperparams`` and ``create_envs``).
ZOO_ONLY_KEYS = frozenset(
    {
        "n_timesteps", "n_envs", "normalize", "monitor_kwargs", "callback", "env_wrapper",
        "vec_env_wrapper", "frame_stack", "env_kwargs", "eval_env_wrapper",
    }
)  # fmt: skip


def hyperparameters(algo: str, env_id: str, conf: str | None = None) -> dict[str, Any]:
    """The constructor keyword arguments RL Zoo would pass for ``algo`` on ``env_id``, for scripts.

    ``ContinuousActionQ(env=env, **hyperparameters("caq", "WallFollowing-v1", conf="tuned"))`` builds
    the model that ``python -m sb3_cq.zoo train --algo caq --env WallFollowing-v1 -conf tuned`` trains
    (the zoo's schedule strings such as ``lin_0.1`` become schedules, as the zoo does; the zoo-only keys
    ``n_timesteps``, ``n_envs``, ``monitor_kwargs``, ``callback``... are left out).

    :param algo: a shipped algorithm: ``caq``, ``dqn``, ``ppo``, ``sac``
    :param env_id: an env id with an entry in the file
    :param conf: None (the shipped defaults: Table 1 for CAQ) or a shipped configuration name (``"tuned"``,
        ``"residual"``...: :func:`shipped_configurations`)
    :return: keyword arguments (``policy`` included)
    :raises ValueError: when ``algo`` or ``conf`` is not a shipped name (see :func:`entry`)
    """
    kwargs = {k: v for k, v in entry(algo, env_id, conf).items() if k not in ZOO_ONLY_KEYS}
    if not any(isinstance(v, str) and v.startswith("lin_") for v in kwargs.values()):
        return kwargs  # nothing for the zoo to preprocess (rl_zoo3 not needed)
    from rl_zoo3 import exp_manager

    return exp_manager.ExperimentManager._preprocess_schedules(kwargs)


def entry(algo: str, env_id: str, conf: str | None = None) -> dict[str, Any]:
    """The YAML entry of ``env_id`` in the shipped file of ``algo`` (and ``conf``), as written: the zoo's own
    keys (``n_timesteps``, ``env_wrapper``, ...) included; a copy.

    :param algo: a shipped algorithm name (:func:`shipped_configurations`)
    :param env_id: an env id with an entry in the file
    :param conf: None or one of that algorithm's shipped configuration names
    :raises ValueError: when ``algo`` or ``conf`` is not a shipped name, the file is not plain YAML, or it has
        no entry for ``env_id``
    """
    path = config_file(algo, conf)
    table = _read_table(path)
    if not isinstance(env_id, str) or env_id not in table:
        raise ValueError(f"{path.name} has no entry for {_short(env_id)}; entries: {sorted(table)}")
    if not isinstance(table[env_id], dict):
        raise ValueError(f"{path.name}: the entry of {env_id!r} must be a mapping of settings")
    return dict(table[env_id])


def wrap_env(env: Any, algo: str, env_id: str, conf: str | None = None) -> Any:
    """``env`` wrapped as RL Zoo wraps it for ``algo`` on ``env_id``: the entry's ``env_wrapper`` applied.

    The companion of :func:`hyperparameters` for scripts: ``ContinuousActionQ(env=wrap_env(gym.make(id),
    "caq", id, conf="tuned"), **hyperparameters("caq", id, conf="tuned"))`` is the model the zoo's
    ``train --algo caq --env id -conf tuned`` builds (on Pendulum-v1 and MountainCarContinuous-v0 the
    tuned settings learn on ``sb3_cq.ResidualReflexWrapper``). The wrappers are built by the zoo's own
    ``rl_zoo3.utils.get_wrapper_class`` (same format: a class path, or a list of ``{path: kwargs}``).

    Only shipped files are read (``algo`` and ``conf`` must be shipped names, as for :func:`entry`): an
    entry's ``env_wrapper`` is imported and called, so a file chosen by an argument would run its code.

    :param env: a Gymnasium env
    :param algo: a shipped algorithm name (:func:`shipped_configurations`)
    :param env_id: an env id with an entry in the file
    :param conf: None or one of that algorithm's shipped configuration names
    :return: the wrapped env, or ``env`` itself when the entry has no ``env_wrapper``
    :raises ValueError: when ``algo`` or ``conf`` is not a shipped name, or the file has no entry for
        ``env_id``
    """
    settings = entry(algo, env_id, conf)
    if settings.get("env_wrapper") is None:
        return env
    from rl_zoo3.utils import get_wrapper_class

    wrapper = get_wrapper_class(settings)
    assert wrapper is not None
    return wrapper(env)


def _with_default_config(args: list[str]) -> list[str]:
    """Add ``--conf-file <ours>`` to a train command line that has no ``-conf`` and names one of our ids."""
    parser = argparse.ArgumentParser(add_help=False)
    # The zoo's own defaults for these three (rl_zoo3/train.py).
    parser.add_argument("--algo", default="ppo")
    parser.add_argument("--env", default="CartPole-v1")
    parser.add_argument("-conf", "--conf-file", default=None)
    known, _ = parser.parse_known_args(args)
    conf = known.conf_file
    if conf is not None and not (isinstance(conf, str) and conf.isidentifier() and "." not in conf):
        return args  # a path or a python module: the zoo's own -conf
    path = config_for(known.algo, known.env, conf)
    if conf is not None:  # a named configuration of ours (e.g. -conf tuned): replace it by its file
        if path is None:
            _check_registered(known.env)
            try:
                reason = f"{config_file(known.algo, conf).name} has no entry for it"
            except ValueError as error:  # not a shipped name
                reason = str(error)
            where = f"--algo {known.algo} --env {known.env}"
            raise SystemExit(f"no shipped configuration {conf!r} for {where}: {reason}")
        args = _without_conf(args)
    return args if path is None else [*args, "--conf-file", str(path)]


def _check_registered(env_id: str) -> None:
    """Stop with the closest registered ids when ``env_id`` is not a Gymnasium id at all."""
    import difflib

    from gymnasium.envs.registration import registry

    if env_id not in registry:
        close = difflib.get_close_matches(env_id, list(registry), n=3)
        hint = f", did you mean {' or '.join(close)}?" if close else ""
        raise SystemExit(f"--env {env_id} is not a registered Gymnasium id{hint}")


def _without_conf(args: list[str]) -> list[str]:
    out, skip = [], False
    for arg in args:
        if skip:
            skip = False
            continue
        if arg in ("-conf", "--conf-file"):
            skip = True
            continue
        if arg.startswith("--conf-file=") or arg.startswith("-conf="):
            continue
        out.append(arg)
    return out


def _with_default_folder(args: list[str]) -> list[str]:
    """Add ``-f logs`` to an enjoy command line that has no ``-f``: where ``train`` writes by default."""
    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("-f", "--folder", default=None)
    known, _ = parser.parse_known_args(args)
    return args if known.folder is not None else [*args, "--folder", "logs"]


def _script(name: str) -> Callable[[], None]:
    if name in ("record_video", "push_to_hub", "load_from_hub"):  # rl_zoo3's `python -m` scripts
        from sb3_cq.zoo import hub, video

        return {"record_video": video.record_video, "push_to_hub": hub.push_to_hub,
                "load_from_hub": hub.load_from_hub}[name]  # fmt: skip
    if name == "train":
        from rl_zoo3.train import train

        return train
    if name == "enjoy":
        from rl_zoo3.enjoy import enjoy

        return enjoy
    from rl_zoo3 import plots

    return getattr(plots, name)


_USAGE = f"""usage: python -m sb3_cq.zoo {{{",".join(SCRIPTS)}}} [zoo arguments ...]

Runs RL Zoo's own script with ContinuousActionQ registered as --algo caq and the wallfollow ids known.
Every rl_zoo3 argument works; see `python -m sb3_cq.zoo train --help`.
Without -conf, `train` reads sb3_cq/zoo/hyperparams/<algo>.yml for our env ids (CAQ: Table 1);
`-conf tuned` reads <algo>_tuned.yml (CAQ's settings tuned with the zoo's optimizer).
`-n` counts the algorithm's steps: on an entry with ActionRepeat (CAQ's -conf residual_repeat and
residual_scaled, and -conf tuned on Pendulum-v1) each step is one decision held for several env steps.
Without -f, `enjoy` and `record_video` load from ./logs (where train writes).
`push_to_hub` and `load_from_hub` share a run on the Hugging Face Hub (rl_zoo3's scripts and flags).
The plot scripts take `--output FILE` to write the figure instead of showing it (headless machines).

example:
  python -m sb3_cq.zoo train --algo caq --env WallFollowing-v1 --seed 0 -tb runs/
  python -m sb3_cq.zoo enjoy --algo caq --env WallFollowing-v1 --no-render -n 250
"""


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of ``python -m sb3_cq.zoo SCRIPT [zoo arguments]``.

    :param argv: the command line without the program name (default: ``sys.argv[1:]``)
    """
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help"):
        print(_USAGE)
        return
    name, rest = args[0], args[1:]
    if name not in SCRIPTS:
        raise SystemExit(f"unknown script {name!r}: expected one of {', '.join(SCRIPTS)}\n\n{_USAGE}")
    register()
    from sb3_cq.zoo.extras import check_box2d

    check_box2d(rest)
    if name == "train":
        rest = _with_default_config(rest)
    elif name in ("enjoy", "record_video"):
        rest = _with_default_folder(rest)
    output = None
    if name in ("plot_train", "plot_from_file", "all_plots"):
        rest, output = _without_output(rest)
    script = _script(name)
    saved_argv = sys.argv
    # The zoo's scripts parse sys.argv themselves.
    sys.argv = [f"python -m sb3_cq.zoo {name}", *rest]
    try:
        if output is None:
            script()
        else:
            _plot_to_file(script, output)
    finally:
        sys.argv = saved_argv


def _without_output(args: list[str]) -> tuple[list[str], Path | None]:
    """Take our ``--output FILE`` (a plot script's figure, written instead of shown) out of the zoo args."""
    if "--output" not in args:
        return args, None
    i = args.index("--output")
    if i + 1 >= len(args):
        raise SystemExit("--output needs a file name, e.g. --output plot.png")
    return args[:i] + args[i + 2 :], Path(args[i + 1])


def _plot_to_file(script: Callable[[], None], output: Path) -> None:
    """Run a zoo plot script headless, saving its figure(s) to ``output`` instead of ``plt.show()``
    (which draws nothing without a display): ``plot.png``, then ``plot-2.png``... for more figures."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    saved: list[Path] = []

    def show(*_args: Any, **_kwargs: Any) -> None:
        for number in plt.get_fignums():
            later = output.with_name(f"{output.stem}-{len(saved) + 1}{output.suffix}")
            target = output if not saved else later
            plt.figure(number).savefig(target, bbox_inches="tight")
            saved.append(target)
        plt.close("all")

    original, plt.show = plt.show, show
    try:
        script()
    finally:
        plt.show = original
    for path in saved:
        print(f"wrote {path}")
