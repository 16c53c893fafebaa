"""Saving, checking and restoring a TDLearner's whole state (``get_state`` / ``set_state``).

A state is a dict of numpy arrays and Python scalars: the map's (``sb3_cq.map.itpm.ITPM.get_state``), ρ, β,
the current pair, the active traces and the learner's RNG, and, when several robots share the map, each
other robot's pair and traces (``robot<k>_*``); with the exploration bonus (counts kept), the visit counts
N(i, ϱ) (``visits``). ``set_state`` checks every entry (types, shapes, finite
values, indices in range) before anything changes, so a damaged or hostile state (a model file) never
reaches a compiled kernel.
"""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from sb3_cq.learners.replay import buffer_keys, buffer_state, check_buffer_state, restore_buffer
from sb3_cq.map.kernels import MAX_BLEND, Pair
from sb3_cq.map.limits import MAX_ABS_VALUE, InvalidMapStateError

if TYPE_CHECKING:
    from sb3_cq.learners.robot import Robot
    from sb3_cq.map.itpm import ITPM

__all__ = ["BIT_GENERATORS", "MAX_ROBOTS", "PRUNE_EVERY", "STATE_KEYS", "LearnerStateMixin"]

PRUNE_EVERY = 16  # [steps] how often the learner drops traces under the cutoff from the active set
MAX_ROBOTS = 1024  # envs that may share one map (a bound on what a model file may ask for)
# the entries of a learner state (get_state / set_state)
STATE_KEYS = frozenset(
    (
        "positions",
        "q_values",
        "traces",
        "edges",
        "rho",
        "beta",
        "unit",
        "action_index",
        "right",
        "left",
        "greedy",
        "max_units_warned",
        "since_prune",
        "active",
        "rng_state",
    )
)
#: The numpy bit generators a saved learner state may name (its ``rng_state``; model files are checked
#: against the same list).
BIT_GENERATORS = frozenset(("PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64"))
_MAX_RNG_STATE_CHARS = 2**16  # a bit generator's JSON state is under 100 characters (MT19937: ~7 KB)


_ROBOT_PARTS = ("traces", "active", "pair", "weights")  # the entries of robot k >= 1 in a state
# neighbor_smoothing (then required; else refused): the units and weights of each robot's current blend
# (``blend_*`` for robot 0, ``robot<k>_blend_*`` for robot k)
_BLEND_PARTS = ("blend_units", "blend_weights")


def _blend_keys(n_robots: int) -> set[str]:
    return set(_BLEND_PARTS) | {f"robot{k}_{part}" for k in range(1, n_robots) for part in _BLEND_PARTS}


def _check_blend(state: dict[str, Any], prefix: str, unit: int, n: int) -> None:
    # a robot's current blend (neighbor_smoothing): none without a current situation, else the pair's unit
    # first, then distinct units of the map, at most MAX_BLEND, with weights in [0, 1] summing to 1
    units, weights = state[f"{prefix}blend_units"], state[f"{prefix}blend_weights"]
    for key, value, dtype in (("blend_units", units, np.int64), ("blend_weights", weights, np.float64)):
        if not isinstance(value, np.ndarray) or value.dtype != dtype or value.ndim != 1:
            raise InvalidMapStateError(f"entry '{prefix}{key}': expected a 1-D {np.dtype(dtype)} array")
    size = len(units)
    fits = len(weights) == size and (size == 0 if unit < 0 else 1 <= size <= MAX_BLEND)
    if fits and size:
        fits = (
            int(units[0]) == unit
            and units.min() >= 0
            and units.max() < n
            and len(np.unique(units)) == size
            and bool(((weights >= 0.0) & (weights <= 1.0)).all())
            and abs(float(weights.sum()) - 1.0) <= 1e-9
        )
    if not fits:
        raise InvalidMapStateError(
            f"entries '{prefix}blend_units'/'{prefix}blend_weights' (the current pair's blend): expected"
            f" none without a current situation, else the pair's unit {unit} first and at most {MAX_BLEND}"
            f" distinct units in [0, {n}) with weights in [0, 1] summing to 1"
        )


_MAX_VISITS = 2.0**53  # a visit count is an integer-valued float64: exact up to 2**53
OPTIONAL_KEYS = frozenset(("n_robots", "visits"))  # entries a state may leave out


def optional_array(
    state: dict[str, Any], key: str, dtype: type, shape: tuple[int, ...], what: str
) -> np.ndarray | None:
    """An optional entry of a state: None when absent, else checked to be a ``dtype`` array of ``shape``.

    :raises InvalidMapStateError: naming the entry, what it holds and what it was
    """
    value = state.get(key)
    if value is None:
        return None
    if not isinstance(value, np.ndarray) or value.dtype != dtype or value.shape != shape:
        got = type(value).__name__
        if isinstance(value, np.ndarray):
            got = f"{value.dtype} array of shape {value.shape}"
        raise InvalidMapStateError(
            f"entry {key!r}: expected a {np.dtype(dtype)} array of shape {shape} ({what}), got {got}"
        )
    return value


def _check_visits(state: dict[str, Any], n: int, m: int) -> None:
    # the visit counts N(i, ϱ) of the exploration bonus (an optional entry): (n, M) float64 whole numbers
    value = optional_array(state, "visits", np.float64, (n, m), "the visit counts N(i, ϱ)")
    if (
        value is not None
        and len(value)
        and not (((value >= 0.0) & (value <= _MAX_VISITS)).all() and (value == np.floor(value)).all())
    ):
        raise InvalidMapStateError(
            "entry 'visits': expected visit counts, whole numbers in [0, 2**53] (NaN and inf refused)"
        )


def _check_advice(state: dict[str, Any], n_robots: int, omega: float) -> None:
    # reflex_advice (then required; else refused): Φ(x, a) of each robot's current pair, in [0, ω]
    value = optional_array(state, "advice", np.float64, (n_robots,), "Φ(x, a) of each robot's pair")
    if value is not None and not ((value >= 0.0) & (value <= omega)).all():  # NaN fails too
        raise InvalidMapStateError(f"entry 'advice': expected values in [0, ω = {omega}] (reflex_advice)")


def _check_reflex_choice(state: dict[str, Any], n_robots: int, m: int, pairs: list[tuple[int, int]]) -> None:
    # reflex_as_action (then required; else refused): each robot's reflex action index, in [0, M) when its
    # pair (unit, action) is the reflex's column R = M, else -1
    value = optional_array(state, "reflex_choice", np.int64, (n_robots,), "the reflex's action of each pair")
    if value is None:
        return
    for (unit, best), choice in zip(pairs, value.tolist(), strict=True):
        if not ((0 <= choice < m) if unit >= 0 and best == m else choice == -1):
            raise InvalidMapStateError(
                f"entry 'reflex_choice': expected an action index in [0, {m}) where a robot's pair is the"
                f" reflex's column (action {m}), else -1, got {choice} for the pair ({unit}, {best})"
            )


def _check_robot(state: dict[str, Any], k: int, n: int, m: int, fixed: int) -> None:
    # robot k's entries of a state (several robots sharing the map), as strictly as robot 0's: m columns of
    # Q and of the traces, of which the first ``fixed`` are the ordered actions (the last, R, with
    # reflex_as_action)
    def array(part: str, dtype: type, shape: tuple[int, ...] | None, ndim: int) -> np.ndarray:
        key = f"robot{k}_{part}"
        value = state[key]
        if (
            not isinstance(value, np.ndarray)
            or value.dtype != dtype
            or value.ndim != ndim
            or (shape is not None and value.shape != shape)
        ):
            got = (
                f"{value.dtype} array of shape {value.shape}"
                if isinstance(value, np.ndarray)
                else (type(value).__name__)
            )
            want = f"shape {shape}" if shape is not None else f"{ndim} dimension"
            raise InvalidMapStateError(
                f"entry {key!r}: expected a {np.dtype(dtype)} array of {want}, got {got}"
            )
        return value

    traces = array("traces", np.float64, (n, m), 2)
    if not ((traces >= 0.0) & (traces <= 1.0)).all():  # NaN fails too
        raise InvalidMapStateError(f"entry 'robot{k}_traces': expected replacing traces in [0, 1]")
    active = array("active", np.int64, None, 1)
    if len(active) and (active.min() < 0 or active.max() >= n or len(np.unique(active)) != len(active)):
        raise InvalidMapStateError(f"entry 'robot{k}_active': expected distinct unit indices in [0, {n})")
    unit, best, since_prune, greedy = array("pair", np.int64, (4,), 1).tolist()
    if not (-1 <= unit < n and 0 <= best < m and 0 <= since_prune <= PRUNE_EVERY and greedy in (0, 1)):
        raise InvalidMapStateError(
            f"entry 'robot{k}_pair' (robot {k}'s current pair): expected (unit in [-1, {n}), action in"
            f" [0, {m}), since_prune in [0, {PRUNE_EVERY}], greedy 0 or 1),"
            f" got {(unit, best, since_prune, greedy)}"
        )
    right, left = array("weights", np.float64, (2,), 1).tolist()
    if (
        not (0.0 <= right <= 0.5 and 0.0 <= left <= 0.5)
        or (right and best >= fixed - 1)
        or (left and not 1 <= best < fixed)
    ):
        raise InvalidMapStateError(
            f"entry 'robot{k}_weights': expected blend weights in [0, 1/2], 0 toward a missing neighbour of"
            f" action {best} (M = {fixed}), got {(right, left)}"
        )


class LearnerStateMixin:
    """``get_state`` / ``set_state`` of ``sb3_cq.learners.td.TDLearner``."""

    itpm: ITPM

    if TYPE_CHECKING:  # defined by TDLearner, which this mixin is part of
        n_actions: int
        neighbor_smoothing: float
        counts_visits: bool
        replay_size: int
        reflex_advice: float
        reflex_as_action: bool
        records_failures: bool
        made_at_failure: list[bool]

        @property
        def n_robots(self) -> int: ...
        def use_robot(self, k: int) -> None: ...
        def _new_robot(self) -> Robot: ...
        def _action_of(self, pair: Pair, reflex_choice: int = -1) -> float: ...
        def _commit(self, pair: Pair, greedy: bool, reflex_choice: int = -1) -> None: ...

    def get_state(self) -> dict[str, Any]:
        """All learning state: the map, ρ, β, the current pair, the active traces and the RNG (and, when
        several robots share the map, each other robot's pair and traces as ``robot<k>_*`` entries)."""
        self.use_robot(0)
        robot = self.robot
        pair = robot.pair
        state = self.itpm.get_state()
        state.update(
            rho=float(self.rho),
            beta=float(self.beta),
            unit=int(pair.unit),
            action_index=int(pair.best),
            right=float(pair.right),
            left=float(pair.left),
            greedy=bool(robot.greedy),
            max_units_warned=bool(self.max_units_warned),
            since_prune=int(robot.since_prune),
            active=np.array(robot.active, dtype=np.int64),
            rng_state=json.dumps(self.rng.bit_generator.state),
        )
        if self.records_failures:  # which units were made at failure states (sb3_cq.learners.fields)
            state["made_at_failure"] = np.array(self.made_at_failure, dtype=bool)
        if self.reflex_advice > 0.0:  # Φ(x, a) of each robot's current pair (sb3_cq.learners.advice)
            state["advice"] = np.array([one.advice for one in self.robots], dtype=np.float64)
        if (
            self.reflex_as_action
        ):  # the reflex's action of each robot's pair R (sb3_cq.learners.reflex_column)
            state["reflex_choice"] = np.array([one.reflex_choice for one in self.robots], dtype=np.int64)
        if self.counts_visits:  # the exploration bonus's counts N(i, ϱ)
            state["visits"] = self.itpm.visits.copy()
        if self.n_robots > 1:
            state["n_robots"] = self.n_robots
            n = self.itpm.n_units
            for k in range(1, self.n_robots):
                other = self.robots[k]
                traces = other.traces if other.traces is not None else self.itpm.new_traces()
                state[f"robot{k}_traces"] = np.array(traces[:n], dtype=np.float64)
                state[f"robot{k}_active"] = np.array(other.active, dtype=np.int64)
                state[f"robot{k}_pair"] = np.array(
                    [other.pair.unit, other.pair.best, other.since_prune, int(other.greedy)], dtype=np.int64
                )
                state[f"robot{k}_weights"] = np.array([other.pair.right, other.pair.left], dtype=np.float64)
        for k, prefix in self._replay_prefixes(self.n_robots):  # replay_size > 0: each robot's buffer
            buffer = self.robots[k].replay
            assert buffer is not None
            state.update(buffer_state(buffer, prefix))
        if self.neighbor_smoothing > 0.0:
            for k, one in enumerate(self.robots):
                prefix = f"robot{k}_" if k else ""
                assert one.blend is not None  # every robot of a smoothing learner has its blends
                units, weights, size, _ = one.blend
                used = size[0] if one.pair.unit >= 0 else 0
                state[f"{prefix}blend_units"] = units[:used].copy()
                state[f"{prefix}blend_weights"] = weights[:used].copy()
        return state

    def _replay_prefixes(self, n_robots: int) -> list[tuple[int, str]]:
        # (robot, prefix of its replay buffer's state entries); none without replay (the paper's state)
        if not self.replay_size:
            return []
        return [(k, "replay_" if k == 0 else f"robot{k}_replay_") for k in range(n_robots)]

    def check_state(self, state: dict[str, Any]) -> tuple[Any, list[int], dict[str, Any]]:  # noqa: C901
        """Check every entry of a state without changing anything (``set_state`` calls it first).

        :return: (the RNG, the active units, the checked scalars)
        :raises InvalidMapStateError: naming the entry and what was expected
        """
        if not isinstance(state, dict):
            raise InvalidMapStateError(f"expected a dict of state entries, got {type(state).__name__}")
        n_robots = state.get("n_robots", 1)
        if (
            isinstance(n_robots, bool)
            or not isinstance(n_robots, (int, np.integer))
            or not 1 <= n_robots <= MAX_ROBOTS
        ):
            raise InvalidMapStateError(
                f"entry 'n_robots': expected an integer in [1, {MAX_ROBOTS}] (sb3_cq.learners.td.MAX_ROBOTS),"
                f" got {n_robots!r:.50}"
            )
        robot_keys = {f"robot{k}_{part}" for k in range(1, int(n_robots)) for part in _ROBOT_PARTS}
        prefixes = self._replay_prefixes(int(n_robots))
        required = STATE_KEYS | robot_keys | {key for _, prefix in prefixes for key in buffer_keys(prefix)}
        if self.neighbor_smoothing > 0.0:
            required = required | _blend_keys(int(n_robots))
        if self.reflex_advice > 0.0:
            required = required | {"advice"}
        if self.reflex_as_action:
            required = required | {"reflex_choice"}
        if self.records_failures:
            required = required | {"made_at_failure"}
        missing = sorted(required - set(state))
        unknown = sorted(set(state) - required - OPTIONAL_KEYS, key=str)
        if missing or unknown:
            raise InvalidMapStateError(
                f"expected the entries {sorted(STATE_KEYS)}: missing {missing}, unknown {unknown}"
            )
        arrays = self.itpm.check_state(state)
        n, m, fixed = len(arrays[0]), self.itpm.n_actions, self.n_actions  # Q's columns, the ordered actions

        def integer(key: str, low: int, high: int) -> int:
            value = state[key]
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not low <= value < high:
                raise InvalidMapStateError(
                    f"entry {key!r}: expected an integer in [{low}, {high}), got {value!r}"
                )
            return int(value)

        def real(key: str, low: float, high: float) -> float:
            value = state[key]
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise InvalidMapStateError(f"entry {key!r}: expected a real number, got {value!r}")
            try:
                number = float(value)
            except OverflowError:
                number = math.inf
            if not low <= number <= high:  # NaN fails too
                raise InvalidMapStateError(
                    f"entry {key!r}: expected a finite number in [{low}, {high}], got {value!r}"
                )
            return number

        for key in ("greedy", "max_units_warned"):
            if not isinstance(state[key], (bool, np.bool_)):
                raise InvalidMapStateError(f"entry {key!r}: expected a bool, got {state[key]!r}")
        checked = {
            "rho": real("rho", -MAX_ABS_VALUE, MAX_ABS_VALUE),
            "beta": real("beta", np.finfo(float).tiny, 1.0),  # β0 in (0, 1], then β / (1 + β)
            "unit": integer("unit", -1, n),
            "action_index": integer("action_index", 0, m),
            "right": real("right", 0.0, 0.5),  # 1 / (2 + d²)
            "left": real("left", 0.0, 0.5),
            "since_prune": integer("since_prune", 0, 2**62),
        }
        if (checked["right"] and checked["action_index"] >= fixed - 1) or (
            checked["left"] and not 1 <= checked["action_index"] < fixed
        ):
            raise InvalidMapStateError(
                f"entries 'right'/'left': a blend weight toward a missing neighbour of action"
                f" {checked['action_index']} (M = {fixed}): expected 0 at the ends of the action range"
            )
        active = state["active"]
        if not isinstance(active, np.ndarray) or active.dtype != np.int64 or active.ndim != 1:
            raise InvalidMapStateError(f"entry 'active': expected a 1-D int64 array, got {active!r:.100}")
        if len(active) and (active.min() < 0 or active.max() >= n or len(np.unique(active)) != len(active)):
            raise InvalidMapStateError(
                f"entry 'active': expected distinct unit indices in [0, {n}) (the number of units)"
            )
        for k in range(1, int(n_robots)):
            _check_robot(state, k, n, m, fixed)
        if self.neighbor_smoothing > 0.0:
            _check_blend(state, "", int(checked["unit"]), n)
            for k in range(1, int(n_robots)):
                _check_blend(state, f"robot{k}_", int(state[f"robot{k}_pair"][0]), n)
        _check_visits(state, n, m)
        _check_advice(state, int(n_robots), self.reflex_advice)
        pairs = [(int(checked["unit"]), int(checked["action_index"]))]  # (unit, action) of each robot
        for k in range(1, int(n_robots)):
            unit, best = state[f"robot{k}_pair"][:2].tolist()
            pairs.append((int(unit), int(best)))
        _check_reflex_choice(state, int(n_robots), fixed, pairs)
        optional_array(state, "made_at_failure", np.bool_, (n,), "one flag per unit")
        for _, prefix in prefixes:
            try:
                check_buffer_state(state, prefix, (self.replay_size, self.itpm.obs_dim, m), MAX_ABS_VALUE)
            except ValueError as error:
                raise InvalidMapStateError(str(error)) from None
        raw_rng = state["rng_state"]
        try:
            if not isinstance(raw_rng, str) or len(raw_rng) > _MAX_RNG_STATE_CHARS:
                raise TypeError("not a JSON string of bounded length")
            rng_state = json.loads(raw_rng)
            name = rng_state["bit_generator"]
            if name not in BIT_GENERATORS:
                raise ValueError(f"unknown bit generator {name!r}")
            rng = np.random.Generator(getattr(np.random, name)())
            rng.bit_generator.state = rng_state
        except Exception as error:  # a hostile state can raise anything numpy's setter raises
            raise InvalidMapStateError(
                f"entry 'rng_state': expected a numpy bit generator's state ({error!r:.200})"
            ) from error
        return rng, active.tolist(), checked

    def _restore_robots(self, state: dict[str, Any]) -> None:
        # the robots 1..n-1 of get_state (robot 0 is restored by set_state), from entries that check_state
        # (_check_robot) has checked: their dtypes, shapes and ranges hold here
        n_robots = int(state.get("n_robots", 1))
        self.robots = [self._new_robot() for _ in range(n_robots)]
        self.robot = self.robots[0]
        n = self.itpm.n_units
        for k in range(1, n_robots):
            unit, best, since_prune, greedy = state[f"robot{k}_pair"].tolist()
            right, left = state[f"robot{k}_weights"].tolist()
            robot = self.robots[k]
            robot.traces = self.itpm.new_traces()
            robot.traces[:n] = state[f"robot{k}_traces"]
            robot.set_active(state[f"robot{k}_active"].tolist())
            robot.since_prune = since_prune
            robot.pair, robot.greedy = Pair(unit, best, right, left), bool(greedy)
            robot.reflex_choice = int(state["reflex_choice"][k]) if "reflex_choice" in state else -1
            robot.action_value = self._action_of(robot.pair, robot.reflex_choice)

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state saved by ``get_state``, after checking every entry (nothing changes on an error).

        :raises InvalidMapStateError: naming the entry and what was expected (types, shapes, finite values,
            indices in range: the units of ``active``, ``unit``, the edges, ``action_index`` in [0, M))
        """
        rng, active, checked = self.check_state(state)
        self.itpm.set_state(state)
        if "visits" in state:  # checked: (n, M) whole numbers
            self.itpm.visits[:] = state["visits"]
            self.counts_visits = True
        self._restore_robots(state)  # the robots' entries were checked with the rest
        if "made_at_failure" in state:  # checked: one flag per unit
            self.made_at_failure = state["made_at_failure"].tolist()
        if "advice" in state:  # checked: (n_robots,) in [0, ω]
            for one, advice in zip(self.robots, state["advice"].tolist(), strict=True):
                one.advice = advice
        for k, prefix in self._replay_prefixes(self.n_robots):
            buffer = self.robots[k].replay
            assert buffer is not None
            restore_buffer(buffer, state, prefix)
        self.rho, self.beta = checked["rho"], checked["beta"]
        self.max_units_warned = bool(state["max_units_warned"])
        robot = self.robot
        robot.since_prune = checked["since_prune"]
        robot.set_active(active)
        self.rng = rng
        if checked["unit"] >= 0:
            pair = Pair(checked["unit"], checked["action_index"], checked["right"], checked["left"])
            choice = int(state["reflex_choice"][0]) if "reflex_choice" in state else -1
            self._commit(pair, bool(state["greedy"]), choice)
        if self.neighbor_smoothing > 0.0:
            for k, one in enumerate(self.robots):
                prefix = f"robot{k}_" if k else ""
                assert one.blend is not None  # every robot of a smoothing learner has its blends
                units, weights, size, _ = one.blend
                saved = state[f"{prefix}blend_units"]
                size[0] = len(saved)
                units[: len(saved)] = saved
                weights[: len(saved)] = state[f"{prefix}blend_weights"]
