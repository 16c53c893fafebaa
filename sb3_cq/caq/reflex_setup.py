"""The reflex a ContinuousActionQ learns from (section 2.1: units are created from it), found and checked.

``reflex=None`` takes the env's ``reflex`` attribute, else the crude reflex ``sb3_cq.reflexes.gym_tasks``
ships for its Gymnasium id; ``reflex="none"`` asks for unbiased initialisation; any reflex is checked on the
spaces before learning (``sb3_cq.common.validation.check_reflex``).
"""

from __future__ import annotations

from typing import Any

from stable_baselines3.common.vec_env import VecEnv

from sb3_cq.common.validation import NO_REFLEX, action_values, check_reflex

__all__ = ["resolve_reflex"]


def resolve_reflex(env: VecEnv, reflex: Any, n_actions: int) -> Any:
    """The reflex for ``env``: ``reflex`` itself, or with None the env's (or the shipped one), checked.

    :param env: the model's VecEnv
    :param reflex: a callable observation -> action, ``"none"`` or None
    :param n_actions: M, the discrete actions the reflex's outputs are read as
    :return: the reflex (or ``"none"``)
    :raises ValueError: when the env's reflex is not callable or a reflex does not fit the spaces
    """
    if reflex is None:
        try:
            reflex = env.get_attr("reflex")[0]
        except AttributeError:
            reflex = _shipped_reflex(env)
        if not callable(reflex):
            raise ValueError(f"the env's `reflex` attribute is not callable: {reflex!r}")
    if reflex != NO_REFLEX:
        check_reflex(
            reflex,
            env.observation_space,  # type: ignore[arg-type]
            env.action_space,
            action_values(env.action_space, n_actions),
        )
    return reflex


def _shipped_reflex(env: VecEnv) -> Any:
    # an env without a `reflex` attribute: the crude reflex sb3_cq ships for its Gymnasium id, if any
    from sb3_cq.reflexes.gym_tasks import shipped_reflex

    try:
        spec = env.get_attr("spec")[0]
    except AttributeError:
        spec = None
    how = (
        "pass reflex=<callable observation -> action>, or reflex='none' to ask for unbiased "
        "initialisation (no built-in reflex)"
    )
    return shipped_reflex(getattr(spec, "id", None), how)
