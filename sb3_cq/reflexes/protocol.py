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

import inspect
from typing import Any, ClassVar

__all__ = ["ReflexParams"]


class ReflexParams:
    """Equality, hash, ``repr`` and pickling through ``get_params()``; a subclass implements it.

    A subclass may declare its constructor's parameters as a table instead of writing them out:
    ``_DEFAULTS``, name -> default in the constructor's order. The class's signature (``inspect.signature``,
    ``help``) is then the table's, each parameter annotated with the name of its default's type, and
    ``_bind`` reads a call's arguments by it, positional or keyword, with a TypeError naming the class for
    an unknown or a repeated one (``inspect.Signature.bind``'s words). The reflexes of both packages do
    this, so that one table, not one signature per class, holds their parameters and defaults.
    """

    _DEFAULTS: ClassVar[dict[str, Any]] = {}

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if cls._DEFAULTS:
            cls.__signature__ = cls._table_signature()  # type: ignore[attr-defined]

    @classmethod
    def _table_signature(cls) -> inspect.Signature:
        # the constructor's signature as written out (annotations as strings, as under
        # `from __future__ import annotations`): every parameter positional or keyword, with its default
        kind = inspect.Parameter.POSITIONAL_OR_KEYWORD
        parameters = [
            inspect.Parameter(name, kind, default=value, annotation=type(value).__name__)
            for name, value in cls._DEFAULTS.items()
        ]
        return inspect.Signature(parameters, return_annotation="None")

    @classmethod
    def _bind(cls, args: tuple, kwargs: dict[str, Any]) -> dict[str, Any]:
        """A constructor call's arguments by name, in ``_DEFAULTS``' order, the defaults filled in.

        :raises TypeError: for an unknown argument, a repeated one or too many positional ones
        """
        try:
            bound = cls._table_signature().bind(*args, **kwargs)
        except TypeError as error:  # inspect's words, after the class's name
            raise TypeError(f"{cls.__name__}() {error}") from None
        bound.apply_defaults()
        return dict(bound.arguments)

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
