"""The value-object protocol of every shipped reflex: a reflex *is* its parameters.

``get_params()`` returns the constructor's arguments as plain JSON values; equality, hashing, ``repr``
and pickling derive from it, so ``type(r)(**r.get_params())`` rebuilds an equal reflex and a model file
stores a reflex as its class name and parameters (:mod:`sb3_cq.serialization`).

Written once, for the Gymnasium tasks' reflexes (:mod:`sb3_cq.reflexes.gym_tasks`) and the wall-following
robot's (``wallfollow.reflex``, which imports it: the environment may use this layer, the algorithm never
imports the environment). It imports only the standard library, and ``import sb3_cq`` loads the SB3
algorithm lazily, so importing the environment does not import torch.
"""

from __future__ import annotations

__all__ = ["ReflexParams"]


class ReflexParams:
    """Equality, hash, ``repr`` and pickling through ``get_params()``; a subclass implements it."""

    def get_params(self) -> dict:  # pragma: no cover - abstract
        """The constructor arguments as plain JSON values."""
        raise NotImplementedError

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other.get_params() == self.get_params()

    def __hash__(self) -> int:
        return hash((type(self).__name__, *sorted(self.get_params().items())))

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"{type(self).__name__}({args})"

    def __getstate__(self) -> dict:
        return self.get_params()

    def __setstate__(self, state: dict) -> None:
        self.__init__(**state)  # type: ignore[misc]
