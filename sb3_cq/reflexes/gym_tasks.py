"""Deliberately crude reflexes for standard Gymnasium tasks (issue 12, "Beyond the wall-following robot").

The paper's reflexes (section 2.1) are *easy-to-program* controllers that are safe but inefficient: they
make the learner operational from its first step, and continuous-action Q-learning improves on them. Each
class here is such a reflex for one Gymnasium task, a few lines of bang-bang control:

- ``Pendulum-v1``, :class:`PendulumReflex`: pumps energy with half the torque, then holds upright by
  bang-bang (a slow swing-up);
- ``MountainCarContinuous-v0``, :class:`MountainCarReflex`: full push along the velocity (it reaches the
  goal, spending the most energy doing it);
- ``LunarLanderContinuous-v3``, :class:`LunarLanderReflex`: main engine on when falling faster than a
  threshold, side engines to stay upright (it lands slowly, off the pad, burning fuel);
- ``CartPole-v1``, :class:`CartPoleReflex`: pushes towards where the pole will lean (it never drops the
  pole but drifts off the track).

Their measured scores (100 episodes, seeds 1000..1099) are in each class's docstring and in
``benchmarks/results/gym_reflexes.md``, written by ``python -m benchmarks.scripts.gym_reflexes``.

Every reflex is a picklable callable from one observation (the env's observation shape) or a batch
``(n, obs_dim)`` to an action of the env's own action space: for a Box space a float32 array
``(act_dim,)`` (``(n, act_dim)`` for a batch), for a Discrete space an ``int`` (an int64 array ``(n,)``
for a batch). ``type(r)(**r.get_params())`` rebuilds an equal reflex, so a model file stores it as its
class name and plain parameters (:mod:`sb3_cq.serialization`). The continuous reflexes output values of
the 5-point grid of their action space (ContinuousActionQ's default ``n_actions=5``), so a reflex action
maps exactly onto one of CAQ's discrete actions.

Only numpy and :mod:`sb3_cq.reflexes.protocol` are imported: the environments are not (sb3_cq never
imports an environment package).
"""

from __future__ import annotations

import math
from typing import Any, ClassVar, NamedTuple

import numpy as np

from sb3_cq.reflexes.protocol import ReflexParams

__all__ = [
    "REFLEXES",
    "CartPoleReflex",
    "GymReflex",
    "LunarLanderReflex",
    "MountainCarReflex",
    "PendulumReflex",
    "reflex_for",
    "shipped_reflex",
]


def _finite(name: str, value: Any, *, low: float, high: float = math.inf, low_open: bool = False) -> float:
    """``value`` as a float, checked finite and in [low, high] (``(low, high]`` when ``low_open``)."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ValueError(f"{name} must be a finite number, got {value!r} ({type(value).__name__})")
    v = float(value)
    inside = (v > low if low_open else v >= low) and v <= high
    if not math.isfinite(v) or not inside:
        interval = f"{'(' if low_open else '['}{low}, {high}{']' if math.isfinite(high) else ')'}"
        raise ValueError(f"{name} must be a finite number in {interval}, got {value!r}")
    return v


class Param(NamedTuple):
    """A reflex parameter: its default and the interval ``_finite`` checks it in."""

    default: float
    low: float
    high: float = math.inf
    low_open: bool = False  # (low, high] instead of [low, high]


class GymReflex(ReflexParams):
    """The shared machinery of the reflexes: parameters, shape checks, batching (equality, hash, repr and
    pickling through ``get_params``: :class:`sb3_cq.reflexes.protocol.ReflexParams`).

    A subclass sets ``env_id``, ``obs_dim``, ``act_dim`` (0 for a Discrete action), ``_params`` (the
    constructor's parameters in order, name -> ``Param``: each is checked by ``_finite`` and stored as an
    attribute of the same name; the class's signature is the table's) and implements ``_act(batch)`` from
    a float64 batch ``(n, obs_dim)`` to ``(n, act_dim)`` actions (``(n,)`` indices when Discrete).
    """

    env_id: ClassVar[str]
    obs_dim: ClassVar[int]
    act_dim: ClassVar[int]  # 0: a Discrete action (an index)
    _params: ClassVar[dict[str, Param]]

    def __init_subclass__(cls, **kwargs: Any) -> None:
        cls._DEFAULTS = {name: param.default for name, param in cls._params.items()}
        super().__init_subclass__(**kwargs)

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        for name, value in self._bind(args, kwargs).items():
            low, high, low_open = self._params[name][1:]
            setattr(self, name, _finite(name, value, low=low, high=high, low_open=low_open))

    def _act(self, obs: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def get_params(self) -> dict:
        """The constructor arguments as plain JSON values."""
        return {name: getattr(self, name) for name in self._params}

    def __call__(self, observation: Any) -> np.ndarray | int:
        obs = np.asarray(observation)
        if obs.dtype.kind not in "fiub":
            raise ValueError(f"{type(self).__name__} needs a numeric observation, got dtype {obs.dtype}")
        if obs.shape == (self.obs_dim,):
            single = True
        elif obs.ndim == 2 and obs.shape[1] == self.obs_dim:
            single = False
        else:
            raise ValueError(
                f"{type(self).__name__} ({self.env_id}) expects an observation of shape ({self.obs_dim},) "
                f"or a batch (n, {self.obs_dim}), got shape {obs.shape}"
            )
        batch = obs.reshape(-1, self.obs_dim).astype(np.float64)
        if not np.isfinite(batch).all():
            raise ValueError(f"{type(self).__name__} got an observation with NaN or inf: {observation!r}")
        if self.act_dim == 0:
            indices = self._act(batch).astype(np.int64)
            return int(indices[0]) if single else indices
        actions = self._act(batch).astype(np.float32).reshape(-1, self.act_dim)
        return actions[0].copy() if single else actions


def _sign(x: np.ndarray) -> np.ndarray:
    """+1 where x >= 0, else -1 (a bang-bang switch that never rests at 0)."""
    return np.where(x >= 0.0, 1.0, -1.0)


class PendulumReflex(GymReflex):
    """A crude swing-up for ``Pendulum-v1``: pump energy with half the torque, then hold by bang-bang.

    Observation (cos θ, sin θ, θ̇), θ = 0 upright; action: the torque in [-2, 2]. Within
    ``catch_angle_deg`` of upright it pushes ±``hold_torque`` against θ + ``damping`` θ̇ (0 when that is
    exactly 0); elsewhere it pumps ±``pump_torque`` along θ̇ while the pendulum's energy
    ½ θ̇² + 15 cos θ (Pendulum-v1's g = 10, m = l = 1) is below the upright energy 15, and coasts (0)
    above it. With the defaults every action is one of -2, -1, 0, 1, 2 (CAQ's 5-point grid).

    Safe but inefficient: once caught it stays up (0 steps past 90° after being within 30° of upright
    over the 100 benchmark episodes), but pumping with half the available torque swings up slowly, and the
    bang-bang hold chatters. Measured (100 episodes, seeds 1000..1099): return -262.6 ± 188.3; a random
    policy scores -1268.5 ± 308.1. Why ``pump_torque=1``: pumping with the full torque 2 scores
    -161.9 ± 100.6, not far from good Pendulum agents (about -150), and is less safe: its faster swings
    overshoot the catch (18 steps past 90° after one). ``SCORE_RANGE``: the mean over 10 episodes lies in
    [-450, -100].

    :param pump_torque: the swing-up torque, in (0, 2]
    :param hold_torque: the balancing torque near upright, in (0, 2]
    :param catch_angle_deg: the half-width of the balancing zone around upright [deg], in (0, 90]
    :param damping: the weight of θ̇ in the balancing switch [s], >= 0
    """

    env_id = "Pendulum-v1"
    obs_dim = 3
    act_dim = 1
    _params: ClassVar[dict[str, Param]] = {
        "pump_torque": Param(1.0, 0.0, 2.0, low_open=True),
        "hold_torque": Param(2.0, 0.0, 2.0, low_open=True),
        "catch_angle_deg": Param(30.0, 0.0, 90.0, low_open=True),
        "damping": Param(0.3, 0.0),
    }
    SCORE_RANGE: ClassVar[tuple[float, float]] = (-450.0, -100.0)
    pump_torque: float
    hold_torque: float
    catch_angle_deg: float
    damping: float

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._cos_catch = math.cos(math.radians(self.catch_angle_deg))

    def _act(self, obs: np.ndarray) -> np.ndarray:
        cos, sin, omega = obs[:, 0], obs[:, 1], obs[:, 2]
        theta = np.arctan2(sin, cos)
        hold = -self.hold_torque * np.sign(theta + self.damping * omega)
        energy = 0.5 * omega**2 + 15.0 * cos
        pump = np.where(energy < 15.0, self.pump_torque * _sign(omega), 0.0)
        return np.where(cos > self._cos_catch, hold, pump)[:, None]


class MountainCarReflex(GymReflex):
    """A bang-bang push along the velocity for ``MountainCarContinuous-v0``.

    Observation (position, velocity); action: the force in [-1, 1]. It pushes ``push`` in the direction
    the car moves (forward when at rest), which pumps the car up the hill in one back swing.

    Safe but inefficient: it always reaches the goal, but at full force on every step, while the reward
    charges 0.1 a² per step; its back swing ends against the left wall, where the car just stops (100
    steps at the wall over the 100 benchmark episodes). Measured (100 episodes, seeds 1000..1099): return
    89.3 ± 0.2 in 107 ± 2 steps (good agents score about 93-95, a random policy -33.3 ± 0.9).
    ``SCORE_RANGE``: the mean over 10 episodes lies in [88, 91].

    :param push: the force, in (0, 1] (1 and 0.5 lie on CAQ's 5-point grid of [-1, 1])
    """

    env_id = "MountainCarContinuous-v0"
    obs_dim = 2
    act_dim = 1
    _params: ClassVar[dict[str, Param]] = {"push": Param(1.0, 0.0, 1.0, low_open=True)}
    SCORE_RANGE: ClassVar[tuple[float, float]] = (88.0, 91.0)
    push: float

    def _act(self, obs: np.ndarray) -> np.ndarray:
        return (self.push * _sign(obs[:, 1]))[:, None]


class LunarLanderReflex(GymReflex):
    """A crude lander for ``LunarLanderContinuous-v3`` (``gym.make("LunarLander-v3", continuous=True)``).

    Observation (x, y, ẋ, ẏ, θ, θ̇, left leg, right leg); action (main, lateral) in [-1, 1]². The main
    engine fires at full power when the lander falls faster than ``descent_speed`` (ẏ < -descent_speed),
    else it is off (-1). The side engines fire at full power (±1) to hold the lander upright, against
    θ - ``drift_gain`` ẋ + ``spin_gain`` θ̇ beyond ±``deadband`` (tilting against the horizontal drift),
    else they are off (0). Once both legs touch the ground, both engines are off. Every action component
    is -1, 0 or 1 (on the 5-point grid of [-1, 1]).

    Safe but inefficient: it does not steer towards the pad, so it lands wherever its drift has died down,
    after a slow, fuel-burning descent. Measured (100 episodes, seeds 1000..1099): return 190.5 ± 56.1
    over 520 ± 86 steps, 4 crashes, 95 landings, 1 time-out (the env's ``reward_threshold`` is 200);
    Gymnasium's own ``heuristic`` (which steers to the pad) scores 279.5 ± 41.3 (1 crash), a random policy
    -224.6 ± 123.2 (100 crashes). ``SCORE_RANGE``: the mean over 10 episodes lies in [110, 250].

    ContinuousActionQ's actions are one command (``sb3_cq.common.validation.check_spaces``): it learns from
    this 2-D reflex on ``sb3_cq.wrappers.action_grid.GridActionWrapper``, a 5 x 5 grid of discrete actions on
    which every action of the reflex lies.

    :param descent_speed: the falling speed above which the main engine fires (observation units), > 0
    :param drift_gain: the weight of ẋ in the attitude switch, >= 0
    :param spin_gain: the weight of θ̇ in the attitude switch [s], >= 0
    :param deadband: the attitude error below which the side engines are off [rad], >= 0
    """

    env_id = "LunarLanderContinuous-v3"
    obs_dim = 8
    act_dim = 2
    _params: ClassVar[dict[str, Param]] = {
        "descent_speed": Param(0.15, 0.0, low_open=True),
        "drift_gain": Param(0.5, 0.0),
        "spin_gain": Param(1.0, 0.0),
        "deadband": Param(0.05, 0.0),
    }
    SCORE_RANGE: ClassVar[tuple[float, float]] = (110.0, 250.0)
    descent_speed: float
    drift_gain: float
    spin_gain: float
    deadband: float

    def _act(self, obs: np.ndarray) -> np.ndarray:
        main = np.where(obs[:, 3] < -self.descent_speed, 1.0, -1.0)
        error = obs[:, 4] - self.drift_gain * obs[:, 2] + self.spin_gain * obs[:, 5]
        lateral = np.where(error > self.deadband, 1.0, np.where(error < -self.deadband, -1.0, 0.0))
        down = (obs[:, 6] > 0.5) & (obs[:, 7] > 0.5)
        return np.stack([np.where(down, -1.0, main), np.where(down, 0.0, lateral)], axis=1)


class CartPoleReflex(GymReflex):
    """Push towards where the pole is about to lean, for ``CartPole-v1``.

    Observation (x, ẋ, θ, θ̇), θ > 0 leaning right; action 1 (push right) when θ + ``lead`` θ̇ > 0,
    else 0 (push left). The cart's position is ignored.

    Safe but inefficient: the pole never falls (0 of the 100 benchmark episodes), but nothing keeps the cart
    in the middle, so it drifts and runs off the track (|x| > 2.4), in 45 of the 100 episodes.
    Measured (100 episodes, seeds 1000..1099): return 412.5 ± 121.8 (500 is the maximum and CartPole-v1
    counts as solved at 475; a random policy scores 21.9 ± 9.6). Why ``lead=2``: ``lead=1`` scores
    484.7 ± 47.4, i.e. it solves the task, which leaves CAQ nothing to show; pushing on the lean alone
    (``lead=0``) drops the pole in every episode, after 42 ± 10 steps: not safe. ``SCORE_RANGE``: the mean
    over 10 episodes lies in [290, 500].

    :param lead: the weight of θ̇ in the switch [s], >= 0
    """

    env_id = "CartPole-v1"
    obs_dim = 4
    act_dim = 0
    _params: ClassVar[dict[str, Param]] = {"lead": Param(2.0, 0.0)}
    SCORE_RANGE: ClassVar[tuple[float, float]] = (290.0, 500.0)
    lead: float

    def _act(self, obs: np.ndarray) -> np.ndarray:
        return (obs[:, 2] + self.lead * obs[:, 3] > 0.0).astype(np.int64)


#: The default reflex class of each supported env id.
REFLEXES: dict[str, type[GymReflex]] = {
    cls.env_id: cls for cls in (PendulumReflex, MountainCarReflex, LunarLanderReflex, CartPoleReflex)
}


def reflex_for(env_id: str, **params: Any) -> GymReflex:
    """The default reflex for ``env_id`` (keyword arguments go to its constructor).

    :raises ValueError: for an env id without a reflex here, listing the known ones.
    """
    try:
        cls = REFLEXES[env_id]
    except (KeyError, TypeError):
        raise ValueError(f"no reflex for env id {env_id!r}: known ids are {sorted(REFLEXES)}") from None
    return cls(**params)


def shipped_reflex(env_id: str | None, how_to_pass: str) -> GymReflex:
    """The default reflex for an env that has no ``reflex`` attribute, found by its id.

    :param env_id: the env's registered id (None: made without one)
    :param how_to_pass: what the caller's user can do instead, ending the error message
    :raises ValueError: for an id without a reflex here, naming the known ids
    """
    if env_id not in REFLEXES:
        raise ValueError(
            f"the env ({env_id or 'no registered id'}) has no `reflex` attribute and sb3_cq ships no reflex "
            f"for it (it has reflexes for {sorted(REFLEXES)}): {how_to_pass}"
        )
    return REFLEXES[env_id]()
