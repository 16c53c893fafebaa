"""``python -m sb3_cq.zoo push_to_hub`` / ``load_from_hub``: CAQ runs on the Hugging Face Hub, the zoo's way.

Both run RL Zoo's own scripts (``rl_zoo3/push_to_hub.py``, ``rl_zoo3/load_from_hub.py``): the same flags,
the same run folders (``logs/<algo>/<env>_<id>/``) and repository files (``<algo>-<env>.zip``,
``config.yml``, ``args.yml``, ``env_kwargs.yml``, ``train_eval_metrics.zip``, ``results.json``), after
:func:`sb3_cq.zoo.register`. Three things are changed at our boundary, only while a script runs:

- rl_zoo3 2.9's push_to_hub imports ``generate_metadata`` from ``huggingface_sb3.push_to_hub``, which
  sb3-team-hf-integration 3.2 renamed ``_generate_metadata`` (same arguments): the script fails at import
  for every algorithm. No release can be pinned instead: rl-zoo3 requires sb3-team-hf-integration>=3.0,<4,
  and 3.2 is its only release on the index. :func:`hub_metadata` is put under the old name.
- The model card of a CAQ run (:func:`model_card`) names sb3-cq, how to install it and the exact load
  calls, and its metadata says ``library_name: sb3-cq``: the file is sb3-cq's pickle-free model format,
  which SB3's own ``load`` does not read. Other algorithms keep the zoo's card.
- rl_zoo3's load_from_hub treats a repository without ``vec_normalize.pkl`` (every CAQ run) as having
  none by catching ``requests``' HTTPError, but huggingface_hub 2 raises its own (httpx-based)
  ``RemoteEntryNotFoundError``: the download is wrapped to raise what the script catches.
"""

from __future__ import annotations

import ast
import contextlib
import importlib
import inspect
import sys
from collections.abc import Callable, Iterator
from pprint import pformat
from types import ModuleType
from typing import Any

__all__ = ["hub_metadata", "load_from_hub", "model_card", "push_to_hub"]

#: The name under which the zoo registers ContinuousActionQ (``--algo caq``).
CAQ = "caq"


def _hf_push() -> ModuleType:
    # the module: huggingface_sb3's package namespace has a function of the same name
    return importlib.import_module("huggingface_sb3.push_to_hub")


def hub_metadata(model_name: str, env_id: str, mean_reward: float, std_reward: float) -> dict[str, Any]:
    """``generate_metadata`` as rl_zoo3 2.9 calls it: the card metadata as a dict (which its
    ``save_model_card`` writes with ``metadata_save``), from huggingface_sb3 3.2's ``_generate_metadata``
    (a ``ModelCardData``, which ``metadata_save`` would dump as a Python object tag); for CAQ with
    ``library_name: sb3-cq`` and the tag ``sb3-cq``.

    :param model_name: the algorithm's class name (the zoo passes ``ALGOS[algo].__name__``)
    :param env_id: the env id
    :param mean_reward: the zoo's evaluation mean
    :param std_reward: its standard deviation
    :return: the metadata (``library_name``, ``tags``, ``model-index``)
    """
    metadata = _hf_push()._generate_metadata(model_name, env_id, mean_reward, std_reward).to_dict()
    if model_name == "ContinuousActionQ":
        metadata["library_name"] = "sb3-cq"
        metadata["tags"] = [*metadata["tags"], "sb3-cq"]
    return metadata


def model_card(
    algo_name: str,
    organization: str,
    repo_name: str,
    env_id: str,
    hyperparams: dict[str, Any],
    env_kwargs: dict[str, Any],
) -> str:
    """The README of a CAQ run's repository: what it is, how to install sb3-cq and load the model.

    :param algo_name: the zoo's name of the algorithm (``caq``)
    :param organization: the Hub user or organization (``-orga``)
    :param repo_name: the repository's name (``-name``; the zoo's default is ``<algo>-<env>``)
    :param env_id: the env id
    :param hyperparams: the run's hyperparameters (its ``config.yml``)
    :param env_kwargs: the env's keyword arguments
    :return: the card's Markdown (the metadata header is added by the zoo's script)
    """
    import sb3_cq

    filename = f"{algo_name}-{env_id}.zip"
    orga = organization
    name_flag = "" if repo_name == f"{algo_name}-{env_id}" else f" -name {repo_name}"
    wallfollow = "WallFollowing" in env_id
    register_env = "import wallfollow  # registers the WallFollowing-* ids\n" if wallfollow else ""
    repo_flags = f"--algo {algo_name} --env {env_id} -orga {orga}{name_flag} -f logs/"
    kwargs = f"\n## Environment arguments\n\n```python\n{pformat(env_kwargs)}\n```\n" if env_kwargs else ""
    return f"""
# **ContinuousActionQ** (sb3-cq) agent playing **{env_id}**

Continuous-action Q-learning (Millán, Posenato & Dedieu, Machine Learning 49, 2002) trained with
sb3-cq {sb3_cq.__version__}, a [Stable-Baselines3](https://github.com/DLR-RM/stable-baselines3) plugin,
through RL Zoo (`--algo {algo_name}`). The model file `{filename}` is sb3-cq's pickle-free format: loading it
needs sb3-cq (SB3's own `load` does not read it), and loading runs no code from the file.

## Install

sb3-cq is not on a package index: in a checkout of its source, with Python 3.11 or newer,

```bash
pip install -e ".[zoo]"
```

## Load it

With RL Zoo's folders (`logs/{algo_name}/{env_id}_1/`), then watch it:

```bash
TRUST_REMOTE_CODE=True python -m sb3_cq.zoo load_from_hub {repo_flags}
python -m sb3_cq.zoo enjoy --algo {algo_name} --env {env_id} -f logs/
```

(`TRUST_REMOTE_CODE=True` is huggingface_sb3's consent: the zoo reads the repository's `args.yml` and
`config.yml` with PyYAML's unsafe loader.) In Python, with no YAML read:

```python
import gymnasium as gym
from huggingface_hub import hf_hub_download
{register_env}from sb3_cq import ContinuousActionQ

model = ContinuousActionQ.load(hf_hub_download("{orga}/{repo_name}", "{filename}"))
env = gym.make("{env_id}")
obs, _ = env.reset(seed=0)
action, _ = model.predict(obs, deterministic=True)
```

## Train it again

```bash
python -m sb3_cq.zoo train --algo {algo_name} --env {env_id} -f logs/
python -m sb3_cq.zoo push_to_hub {repo_flags}
```

## Hyperparameters

```python
{pformat(hyperparams)}
```
{kwargs}"""


def _main_block(module: ModuleType) -> Any:
    """The code of a script's ``if __name__ == "__main__":`` block, compiled against its own file."""
    tree = ast.parse(inspect.getsource(module))
    blocks = [
        node
        for node in tree.body
        if isinstance(node, ast.If) and ast.unparse(node.test).replace('"', "'") == "__name__ == '__main__'"
    ]
    if len(blocks) != 1:
        raise RuntimeError(f"{module.__name__} has no single `if __name__ == '__main__':` block to run")
    body = ast.Module(body=blocks[0].body, type_ignores=[])
    return compile(body, module.__file__ or module.__name__, "exec")


@contextlib.contextmanager
def _attributes(*changes: tuple[Any, str, Any]) -> Iterator[None]:
    """Set ``(owner, name, value)`` attributes for the duration of the block, then restore them."""
    missing = object()
    saved = [(owner, name, getattr(owner, name, missing)) for owner, name, _ in changes]
    for owner, name, value in changes:
        setattr(owner, name, value)
    try:
        yield
    finally:
        for owner, name, value in saved:
            if value is missing:
                delattr(owner, name)
            else:
                setattr(owner, name, value)


def _repo_name(argv: list[str], algo: str, env_id: str) -> str:
    for flag in ("-name", "--repo-name"):
        if flag in argv and argv.index(flag) + 1 < len(argv):
            return argv[argv.index(flag) + 1]
    return f"{algo}-{env_id}"


def _card_maker(original: Callable[..., tuple[str, Any]]) -> Callable[..., tuple[str, Any]]:
    """The zoo's ``generate_model_card`` with :func:`model_card` as the text of CAQ runs."""

    def generate_model_card(*args: Any, **kwargs: Any) -> tuple[str, Any]:
        # the zoo's own signature (algo_name, algo_class_name, organization, env_id, mean_reward, std_reward,
        # hyperparams, env_kwargs), bound by name so that the zoo may pass its arguments as it likes
        text, metadata = original(*args, **kwargs)
        run = inspect.signature(original).bind(*args, **kwargs).arguments
        if run["algo_name"] != CAQ:
            return text, metadata
        algo, env_id = run["algo_name"], run["env_id"]
        repo_name = _repo_name(sys.argv, algo, env_id)
        card = model_card(algo, run["organization"], repo_name, env_id, run["hyperparams"], run["env_kwargs"])
        return card, metadata

    return generate_model_card


def push_to_hub() -> None:
    """Run ``rl_zoo3.push_to_hub`` on ``sys.argv`` (set by ``sb3_cq.zoo.main``), changed as above."""
    with _attributes((_hf_push(), "generate_metadata", hub_metadata)):
        import rl_zoo3.push_to_hub as script

        with _attributes((script, "generate_model_card", _card_maker(script.generate_model_card))):
            exec(_main_block(script), vars(script))


def _download_raising_requests_errors(download: Callable[[str, str], str]) -> Callable[[str, str], str]:
    def load_from_hub(repo_id: str, filename: str) -> str:
        from huggingface_hub.errors import RemoteEntryNotFoundError
        from requests.exceptions import HTTPError

        try:
            return download(repo_id, filename)
        except RemoteEntryNotFoundError as error:
            raise HTTPError(str(error)) from error

    return load_from_hub


def load_from_hub() -> None:
    """Run ``rl_zoo3.load_from_hub`` on ``sys.argv`` (set by ``sb3_cq.zoo.main``), changed as above."""
    import huggingface_sb3

    wrapped = _download_raising_requests_errors(huggingface_sb3.load_from_hub)
    # the module itself, not runpy: rl_zoo3.enjoy imports it, so it may already be loaded in this process
    import rl_zoo3.load_from_hub as script

    with _attributes((huggingface_sb3, "load_from_hub", wrapped), (script, "load_from_hub", wrapped)):
        exec(_main_block(script), vars(script))
