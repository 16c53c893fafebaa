"""A product grid of discrete actions over a Box(n) action space, for ContinuousActionQ's discrete mode.

The paper (Millán, Posenato & Dedieu, 2002) controls one continuous command, the robot's steering: its
M discrete actions are M values of that command, ordered from totally left to totally right, and the
continuous action of section 3.2 blends the best of them with its two neighbours on that line. It is
silent on tasks with several commands, such as ``LunarLanderContinuous-v3`` (main and lateral engine,
``Box(2,)``). :class:`GridActionWrapper` is our extension for them: every command gets ``n_per_dim``
evenly spaced values over its bounds, and the wrapped env's action space is ``Discrete(n_per_dim ** n)``,
one discrete action per point of the product grid, which CAQ learns in its discrete mode (section 3.1,
``action_mode="discrete"``, ``n_actions=n_per_dim ** n``). The continuous blend of section 3.2 is not
applied across dimensions: a grid point has up to 2n neighbours, not the two of an ordered line, and the
paper gives no rule for weighting them, so CAQ's continuous mode refuses a Discrete space (as it does for
any) and the executed action is always a grid point.

The wrapped env's own reflex (its ``reflex`` attribute, which ``ContinuousActionQ`` takes when given
none, as for :class:`sb3_cq.ResidualReflexWrapper`) is a :class:`GridReflex`: the base reflex's
continuous action mapped to the nearest grid index. With the default 5 values per dimension the grid of
[-1, 1] is {-1, -0.5, 0, 0.5, 1}, where every action of the shipped ``LunarLanderReflex`` lies, so a new
unit favours exactly the reflex's action (section 2.1).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from numbers import Integral
from typing import Any, cast

import gymnasium as gym
import numpy as np

from sb3_cq.common.validation import MAX_ACTIONS
from sb3_cq.serialization.trust import _QUALNAME, _class_name, _resolve_class
from sb3_cq.wrappers.residual import env_reflex

__all__ = ["MAX_GRID_ACTIONS", "GridActionWrapper", "GridReflex", "grid_index", "grid_points"]

#: The most grid points a wrapper builds: CAQ's limit on M (``sb3_cq.common.validation.MAX_ACTIONS``), since
#: every unit holds 2 M floats and the grid is CAQ's action set.
MAX_GRID_ACTIONS = MAX_ACTIONS


def _check_n_per_dim(n_per_dim: Any) -> int:
    if isinstance(n_per_dim, bool) or not isinstance(n_per_dim, Integral):
        raise TypeError(f"n_per_dim must be an int >= 2, got {n_per_dim!r} ({type(n_per_dim).__name__})")
    if n_per_dim < 2:
        raise ValueError(f"n_per_dim must be at least 2 (both bounds of each dimension), got {n_per_dim}")
    return int(n_per_dim)


def _check_bounds(low: Any, high: Any) -> tuple[np.ndarray, np.ndarray]:
    """``low``, ``high`` as float64 vectors of one length, finite, with low < high in every dimension."""
    lo = np.asarray(low, dtype=np.float64)
    hi = np.asarray(high, dtype=np.float64)
    if lo.ndim != 1 or lo.shape != hi.shape or lo.size == 0:
        raise ValueError(f"low and high must be two vectors of one length, got {low!r} and {high!r}")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError(
            f"a grid needs finite bounds in every action dimension, got low={lo.tolist()}, high={hi.tolist()}"
        )
    if not np.all(lo < hi):
        raise ValueError(
            f"a grid needs low < high in every action dimension, got {lo.tolist()}, {hi.tolist()}"
        )
    return lo, hi


def _check_size(n_per_dim: int, n_dims: int) -> int:
    if n_dims > MAX_GRID_ACTIONS.bit_length():  # n_per_dim >= 2: too many, and not worth computing (2**60000)
        size: int | str = f"{n_per_dim}**{n_dims}"
    else:
        size = n_per_dim**n_dims
    if isinstance(size, str) or size > MAX_GRID_ACTIONS:
        raise ValueError(
            f"a grid of {n_per_dim} values in each of {n_dims} action dimensions has {size} actions, more "
            f"than {MAX_GRID_ACTIONS} (sb3_cq.wrappers.action_grid.MAX_GRID_ACTIONS, CAQ's limit on"
            " n_actions): "
            "use a smaller n_per_dim"
        )
    return size


def _strides(n_per_dim: int, n_dims: int) -> np.ndarray:
    # row-major: dimension 0 varies slowest, the last dimension fastest
    return n_per_dim ** np.arange(n_dims - 1, -1, -1, dtype=np.int64)


def grid_points(low: Any, high: Any, n_per_dim: int) -> np.ndarray:
    """Every point of the grid, in index order: row ``k`` is the action of discrete action ``k``.

    Index ``k`` has the digits ``j_0 ... j_{n-1}`` in base ``n_per_dim`` (dimension 0 the most
    significant), and point ``k`` is ``low + (high - low) * j / (n_per_dim - 1)`` per dimension, so
    ``j = 0`` is ``low`` and ``j = n_per_dim - 1`` is exactly ``high``.

    :param low: the lower bound of each action dimension
    :param high: the upper bound of each action dimension
    :param n_per_dim: the number of values per dimension, >= 2
    :return: a float64 array ``(n_per_dim ** n, n)``
    """
    lo, hi = _check_bounds(low, high)
    n = _check_n_per_dim(n_per_dim)
    size = _check_size(n, lo.size)
    digits = (np.arange(size, dtype=np.int64)[:, None] // _strides(n, lo.size)) % n
    points = lo + (hi - lo) * (digits / (n - 1))
    return np.where(digits == n - 1, hi, points)  # the top value is the bound itself, not lo + (hi - lo)


def grid_index(actions: Any, low: Any, high: Any, n_per_dim: int) -> np.ndarray:
    """The index of the grid point nearest to each action (per dimension; a tie goes to the higher value).

    :param actions: an array ``(m, n)`` of actions inside ``[low, high]`` (up to a tolerance of 1e-6 of
        the range)
    :param low: the lower bound of each action dimension
    :param high: the upper bound of each action dimension
    :param n_per_dim: the number of values per dimension, >= 2
    :return: an int64 array ``(m,)``
    :raises ValueError: for an action of the wrong shape, with NaN or inf, or outside the bounds
    """
    lo, hi = _check_bounds(low, high)
    n = _check_n_per_dim(n_per_dim)
    a = np.asarray(actions, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != lo.size:
        raise ValueError(f"expected actions of shape (m, {lo.size}), got shape {a.shape}")
    tol = 1e-6 * np.maximum(1.0, hi - lo)
    if not np.all(np.isfinite(a)) or np.any(a < lo - tol) or np.any(a > hi + tol):
        bad = a[~np.all(np.isfinite(a) & (a >= lo - tol) & (a <= hi + tol), axis=1)][0]
        raise ValueError(f"the action {bad.tolist()} is outside the box [{lo.tolist()}, {hi.tolist()}]")
    digits = np.clip(np.floor((a - lo) / (hi - lo) * (n - 1) + 0.5), 0, n - 1).astype(np.int64)
    return digits @ _strides(n, lo.size)


class GridReflex:
    """The reflex of a :class:`GridActionWrapper`'s env: the base reflex's action as the nearest grid index.

    Called on one observation it returns an ``int``, on a batch ``(m, obs_dim)`` an int64 array ``(m,)``,
    like the Discrete reflexes of :mod:`sb3_cq.reflexes.gym_tasks`.

    A picklable value object: ``type(r)(**r.get_params())`` rebuilds an equal one, so a model file stores
    it as plain data. A model file rebuilds an object as ``cls(**params)`` with the params as they are
    (``sb3_cq.serialization.codec``: no object nested inside another's params), so the base reflex is
    stored flat, as its class's qualified name (``"sb3_cq.reflexes.gym_tasks:LunarLanderReflex"``) and its own
    ``get_params()``. That keeps any value-object reflex (the wall-following robot's, a user's own), which
    rebuilding a shipped reflex from the env id would not. The name is resolved through the model file's
    import policy (``sb3_cq.serialization.describe_import_policy()``), so a GridReflex in a file can name
    nothing that the file could not name itself: a class outside ``sb3_cq``/``wallfollow`` must be
    registered with ``sb3_cq.serialization.register_safe_class`` before the rebuild.
    :meth:`from_reflex` builds one from a reflex object (what :class:`GridActionWrapper` does, so an
    unregistered class of the user's works until a model file is loaded); pickling stores the base reflex
    object itself.

    :param base_class: the base reflex's class, as ``"module:QualName"``
    :param base_params: the base reflex's ``get_params()`` (plain JSON values)
    :param low: the lower bound of each action dimension (finite)
    :param high: the upper bound of each action dimension (finite, > low)
    :param n_per_dim: the number of grid values per dimension, >= 2
    """

    def __init__(
        self,
        base_class: str,
        base_params: dict[str, Any],
        low: list[float],
        high: list[float],
        n_per_dim: int,
    ) -> None:
        if not isinstance(base_params, dict):
            raise TypeError(f"base_params must be a dict of plain values, got {base_params!r}")
        cls = _resolve_class(base_class, "GridReflex's base_class", need_get_params=True)
        self._setup(cls(**base_params), low, high, n_per_dim)

    @classmethod
    def from_reflex(cls, reflex: Any, low: Any, high: Any, n_per_dim: int) -> GridReflex:
        """The GridReflex of ``reflex`` (a value object with ``get_params()``) on the grid of ``[low, high]``.

        :raises TypeError: when ``reflex`` has no plain ``get_params()`` or its class is not module-level
        """
        obj = cls.__new__(cls)
        obj._setup(reflex, low, high, n_per_dim)
        return obj

    def _setup(self, base: Any, low: Any, high: Any, n_per_dim: int) -> None:
        get_params = getattr(base, "get_params", None)
        if not callable(base) or not callable(get_params) or not _QUALNAME.match(type(base).__qualname__):
            raise TypeError(
                f"the base reflex must be a callable value object of a module-level class with get_params() "
                f"(like the reflexes of sb3_cq.reflexes.gym_tasks), so that a model file stores it as plain"
                " data; got "
                f"{base!r}"
            )
        params = get_params()
        try:
            json.dumps(params)
        except (TypeError, ValueError) as error:
            raise TypeError(f"{base!r}.get_params() is not plain JSON: {error}") from None
        if not isinstance(params, dict):
            raise TypeError(f"{base!r}.get_params() returned {type(params).__name__}, not a dict")
        lo, hi = _check_bounds(low, high)
        self.n_per_dim = _check_n_per_dim(n_per_dim)
        _check_size(self.n_per_dim, lo.size)
        self.base = base
        self.low = [float(v) for v in lo]
        self.high = [float(v) for v in hi]

    def get_params(self) -> dict[str, Any]:
        """The constructor arguments as plain JSON values."""
        return {
            "base_class": _class_name(type(self.base)),
            "base_params": self.base.get_params(),
            "low": list(self.low),
            "high": list(self.high),
            "n_per_dim": self.n_per_dim,
        }

    def __call__(self, observation: Any) -> int | np.ndarray:
        single = np.ndim(observation) < 2  # a batch is (m, obs_dim), as for every reflex here
        output = np.asarray(self.base(observation))
        if output.dtype.kind not in "fiu":
            raise ValueError(f"the base reflex {self.base!r} returned {output!r}, expected numeric actions")
        n_dims = len(self.low)
        m = 1 if single else int(np.shape(observation)[0])
        if output.size != m * n_dims:
            raise ValueError(
                f"the base reflex {self.base!r} returned shape {output.shape} for "
                f"{'one observation' if single else f'{m} observations'}, expected {m * n_dims} values"
                f" ({n_dims} per observation)"
            )
        indices = grid_index(output.reshape(m, n_dims), self.low, self.high, self.n_per_dim)
        return int(indices[0]) if single else indices

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other.get_params() == self.get_params()

    def __hash__(self) -> int:
        return hash((type(self).__name__, json.dumps(self.get_params(), sort_keys=True)))

    def __repr__(self) -> str:
        return f"GridReflex({self.base!r}, low={self.low}, high={self.high}, n_per_dim={self.n_per_dim})"

    def __getstate__(self) -> dict[str, Any]:
        # pickle stores the base reflex itself (by its class, as pickle does): unpickling runs code anyway,
        # so it need not go through the model file's import policy, and a user's reflex class pickles too
        return {"base": self.base, "low": self.low, "high": self.high, "n_per_dim": self.n_per_dim}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self._setup(state["base"], state["low"], state["high"], state["n_per_dim"])


class GridActionWrapper(gym.ActionWrapper, gym.utils.RecordConstructorArgs):
    """The Box(n) action space of ``env`` as ``Discrete(n_per_dim ** n)``, one action per point of a grid.

    Discrete action ``k`` executes the grid point whose per-dimension index ``j_d`` is the ``d``-th digit
    of ``k`` in base ``n_per_dim`` (row-major: dimension 0 varies slowest), that is
    ``low_d + (high_d - low_d) * j_d / (n_per_dim - 1)``: with ``n_per_dim=5`` on LunarLander's
    ``[-1, 1]^2``, action 0 is (-1, -1), action 1 is (-1, -0.5), action 5 is (-0.5, -1) and action 24 is
    (1, 1). Observations, rewards and infos pass through unchanged.

    This is our extension of the paper, which has one continuous command (module docstring): CAQ learns
    on the wrapped env in its discrete mode (section 3.1), without the continuous blend of section 3.2,
    which is defined along one ordered line of actions and is not applied across dimensions.

    :param env: an env with a 1-D, bounded, floating-point ``Box`` action space
    :param n_per_dim: the number of values per action dimension, >= 2 (default 5: the paper's M = 5 on
        each command, and the values {-1, -0.5, 0, 0.5, 1} of [-1, 1] on which the shipped reflexes act);
        the grid may have at most :data:`MAX_GRID_ACTIONS` points
    :param reflex: the reflex the wrapped env offers as a grid index: a callable value object (with
        ``get_params()``, see :class:`GridReflex`) from an observation to an action of ``env``'s Box. None
        (the default, usable from a zoo YAML's ``env_wrapper``) takes the env's ``reflex`` attribute, or
        the reflex ``sb3_cq.reflexes.gym_tasks`` ships for its id. It is kept as ``base_reflex``; the
        wrapper's own
        ``reflex`` is the :class:`GridReflex` of it.
    """

    def __init__(self, env: gym.Env, n_per_dim: int = 5, reflex: Callable[[Any], Any] | None = None) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, n_per_dim=n_per_dim, reflex=reflex)  # env.spec
        super().__init__(env)
        space = env.action_space
        if not isinstance(space, gym.spaces.Box):
            raise TypeError(f"GridActionWrapper needs a Box action space, got {space!r}")
        if len(space.shape) != 1:
            raise ValueError(
                f"GridActionWrapper needs a 1-D Box action space (one value per command), got shape "
                f"{space.shape}"
            )
        if not np.issubdtype(space.dtype, np.floating):
            raise ValueError(f"GridActionWrapper needs a floating-point Box, got dtype {space.dtype}")
        self.n_per_dim = _check_n_per_dim(n_per_dim)
        self.grid = grid_points(space.low, space.high, self.n_per_dim).astype(space.dtype)
        if reflex is None:
            reflex = env_reflex(env, "GridActionWrapper")
        self.base_reflex = reflex
        self.reflex = GridReflex.from_reflex(reflex, space.low, space.high, self.n_per_dim)
        self.action_space = gym.spaces.Discrete(len(self.grid))

    def action(self, action: Any) -> np.ndarray:
        """The grid point executed for the discrete ``action`` (an integer in [0, n_per_dim ** n))."""
        value = np.asarray(action)
        if value.size != 1 or value.dtype.kind not in "iu":
            raise ValueError(
                f"GridActionWrapper takes one integer action of {self.action_space}, got {action!r}"
            )
        k = int(value.reshape(-1)[0])
        if not 0 <= k < len(self.grid):
            raise ValueError(f"action {k} is outside {self.action_space}")
        return self.grid[k].copy()

    def index_of(self, continuous_action: Any) -> int:
        """The discrete action whose grid point is nearest to ``continuous_action`` (an action of the Box)."""
        space = cast(gym.spaces.Box, self.env.action_space)  # __init__ checked it is a Box
        batch = np.asarray(continuous_action, dtype=np.float64).reshape(1, -1)
        return int(grid_index(batch, space.low, space.high, self.n_per_dim)[0])
