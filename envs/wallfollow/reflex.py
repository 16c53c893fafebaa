"""The built-in reflexes of the wall-following robot (paper, section 4, after Matarić 1992).

Two reflexes ship, both avoid-obstacle + track-boundary as a pure function of the 16 inputs
d_i = 1 / (1 + dist_i), both returning one of the paper's 5 actions:

- :class:`PaperReflex` (``reflex="paper"``, the default of the ``-v1`` ids): four rules, calibrated once to
  the paper's *starting* statistics (its reflex-only robot: 7 failures and 1,220° of steering per 250-step
  episode) before any learner was measured on it; see ``benchmarks/scripts/reflex_calibration.py`` and
  ``benchmarks/results/reflex_calibration.md``. Safe (no collision) but inefficient: it leaves the lane
  several times an episode and zig-zags, which leaves the learner room to improve, as in the paper.
- :class:`WallFollowingReflex` (``reflex="safe"``, the ``-v0`` ids), described below: many more rules,
  tuned to almost never fail (about 0.1 failures per episode) at the cost of steering.

The safe reflex's rules:

- **avoid-obstacle**: something close ahead (sector 0, or sector 1 ahead on the followed side, nearer
  than ``avoid_distance``) → turn hard away from the followed side (+30° when following the left
  wall). Obstacles ahead on the other side are left to track-boundary, which turns away from them
  towards the followed side (else a robot in a narrow passage would spin on the spot).
- **track-boundary**: with r = min_i dist_i and k its sector, when r nears r− (below
  ``near_distance``; by 30° below ``hard_near_distance``) turn away from the side of sector k.
  Otherwise track the followed wall, read off the followed side's sectors 1..7 (their minimum r_s,
  in sector k_s): when r_s nears r+ (above ``far_distance``) head for it (straight on if k_s lies
  ahead of the side, else turn towards the side, by 30° if k_s lies behind it or r_s is beyond
  ``hard_far_distance``); in the lane, turn 15° to undo a heading that converges on (k_s ahead of the
  side) or diverges from (k_s behind it) the wall, else go straight. Tracking the followed side, not
  the nearest obstacle, keeps the robot on its wall when furniture on the other side comes nearer.

Bang-bang by design (environment.md, note 13): safe, but jerky and inefficient. The result is one of
the paper's M = 5 actions −30°, −15°, 0°, +15°, +30° (+ = right turn), returned in the env's own action
space: for a Box env the float32 action ``steer / 30°`` (shape (1,), or (n, 1) for a batch), for a
Discrete env the action index 0..4 (an int, or an int64 array (n,) for a batch).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, ClassVar

import numpy as np
from numba import njit

from sb3_cq.reflexes.protocol import ReflexParams
from wallfollow.world.grid import N_SECTORS

ACTIONS_DEG = (-30.0, -15.0, 0.0, 15.0, 30.0)  # the paper's M = 5 actions, left to right
FOLLOW_SIDES = {"left": 1, "right": -1}
R_MINUS_PAPER, R_PLUS_PAPER = 0.5, 1.1  # [m] the paper's lane (Table 1), where the defaults sit
#: PaperReflex's (avoid, near, far) distances [m] in the paper's lane, from
#: benchmarks/scripts/reflex_calibration.py (benchmarks/results/reflex_calibration.md); fixed before any
#: learner was measured on this reflex.
PAPER_DISTANCES = (0.85, 0.58, 1.0)


@njit(cache=True)
def followed_side_distances(d: np.ndarray, side: int) -> tuple[np.ndarray, int]:
    """The 16 distances [m] of an observation d (16,) (d = 1 / (1 + dist)), and the nearest one's sector.

    The sectors are mirrored for right-wall following (``side`` = −1), so that in both reflexes "left"
    always means the followed side.
    """
    dist = np.empty(N_SECTORS)
    for s in range(N_SECTORS):
        ds = d[s if side > 0 else (N_SECTORS - s) % N_SECTORS]
        dist[s] = 1.0 / max(ds, 1e-6) - 1.0
    k = 0
    for s in range(1, N_SECTORS):
        if dist[s] < dist[k]:
            k = s
    return dist, k


@njit(cache=True)
def _mirrored(idx: int, side: int) -> int:
    # an action index chosen on mirrored sectors, back in the robot's frame: left and right turns swap
    # when following the right wall (side = −1)
    return 4 - idx if side < 0 else idx


@njit(cache=True)
def reflex_index(
    d: np.ndarray,
    side: int,
    avoid_distance: float,
    hard_near_distance: float,
    near_distance: float,
    far_distance: float,
    hard_far_distance: float,
) -> int:
    """The reflex's discrete action index (0 = −30° … 4 = +30°) for one observation d (16,).

    ``side`` is +1 when following the left wall, −1 for the right wall (sectors mirrored).
    """
    dist, k = followed_side_distances(d, side)
    r = dist[k]
    front = min(dist[0], dist[1])  # ahead, and ahead on the followed side
    away = 4  # +30°: away from the followed side
    toward = 0  # −30°: towards it
    if front < avoid_distance:  # avoid-obstacle
        idx = away
    elif r < near_distance:  # track-boundary: too close
        hard = r < hard_near_distance
        if 9 <= k <= 15:  # the nearest obstacle is on the other side: turn towards the followed side
            idx = toward if hard else 1
        else:
            idx = away if hard else 3
    else:
        # track the followed side's boundary: its nearest sector among 1..7 and its distance
        ks = 1
        for s in range(2, 8):
            if dist[s] < dist[ks]:
                ks = s
        rs = dist[ks]
        if rs > far_distance:  # too far from the followed wall: head for it
            if ks <= 3:  # ahead on the followed side: approaching already
                idx = 2
            elif ks == 4:
                idx = 1 if rs <= hard_far_distance else toward
            else:  # behind on the followed side: turn round towards it
                idx = toward
        elif ks <= 3:  # in the lane, converging on the wall
            idx = 3
        elif ks >= 5:  # in the lane, diverging from it
            idx = 1
        else:
            idx = 2
    return _mirrored(idx, side)


@njit(cache=True)
def paper_reflex_index(
    d: np.ndarray, side: int, avoid_distance: float, near_distance: float, far_distance: float
) -> int:
    """:class:`PaperReflex`'s discrete action index (0 = −30° … 4 = +30°) for one observation d (16,).

    ``side`` is +1 when following the left wall, −1 for the right wall (sectors mirrored).
    """
    dist, k = followed_side_distances(d, side)
    r = dist[k]
    front = min(dist[15], min(dist[0], dist[1]))  # the three sectors ahead
    if front < avoid_distance:  # avoid-obstacle: turn hard away from the followed side
        idx = 4
    elif r < near_distance:  # track-boundary, too close: turn 15° away from the nearest obstacle
        idx = 1 if 9 <= k <= 15 else 3
    elif r > far_distance:  # track-boundary, too far: turn 15° towards the followed side
        idx = 1
    else:
        idx = 2
    return _mirrored(idx, side)


def _check_distances(values: dict[str, Any]) -> None:
    for name, value in values.items():
        number = isinstance(value, int | float) and not isinstance(value, bool)
        if not number or not math.isfinite(value) or value <= 0:
            raise ValueError(f"{name} must be a finite number > 0, got {value!r}")


def _no_index_kernel(d: np.ndarray, side: int, *distances: float) -> int:
    raise NotImplementedError


class _Reflex(ReflexParams):
    """What both reflexes share: a picklable callable from an observation (16,) or a batch (n, 16) to an
    action of the env's own action space; ``type(reflex)(**reflex.get_params())`` rebuilds an equal one
    (equality, hash, repr and pickling: :class:`sb3_cq.reflexes.protocol.ReflexParams`, shared with the
    Gymnasium tasks' reflexes).

    A subclass declares its constructor's parameters as one table, ``_DEFAULTS`` (``_COMMON``, then its
    distances [m] with their defaults, in its kernel's argument order: ``_DISTANCES``; the class's signature
    is the table's, :class:`sb3_cq.reflexes.protocol.ReflexParams`), checks their order
    (``_check_order``) and names its compiled kernel for one observation (a batch is that kernel row by
    row).
    """

    #: the parameters every reflex takes first, with their defaults
    _COMMON: ClassVar[dict[str, Any]] = {"continuous": True, "follow_side": "left", "max_steer_deg": 30.0}
    _DISTANCES: ClassVar[tuple[str, ...]] = ()

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        cls._DISTANCES = tuple(name for name in cls._DEFAULTS if name not in cls._COMMON)

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        if not self._DEFAULTS:
            names = sorted(cls.__name__ for cls in REFLEXES.values())
            raise TypeError(f"{type(self).__name__} is abstract: use one of {names}")
        distances = self._bind(args, kwargs)
        continuous, follow_side, max_steer_deg = (distances.pop(name) for name in self._COMMON)
        if follow_side not in FOLLOW_SIDES:
            raise ValueError(f"follow_side must be one of {sorted(FOLLOW_SIDES)}, got {follow_side!r}")
        _check_distances({"max_steer_deg": max_steer_deg, **distances})
        self.continuous = bool(continuous)
        self.follow_side = follow_side
        self.max_steer_deg = float(max_steer_deg)
        for name in self._DISTANCES:
            setattr(self, name, float(distances[name]))
        self._box_actions = (np.asarray(ACTIONS_DEG, dtype=np.float64) / self.max_steer_deg).astype(
            np.float32
        )
        self._check_order()

    def _check_order(self) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    # the subclass's compiled kernel: (observation, side, *distances in _DISTANCES' order) -> action index
    _index_kernel: ClassVar[Callable[..., int]] = staticmethod(_no_index_kernel)

    def get_params(self) -> dict:
        """The constructor arguments as plain JSON values."""
        return {name: getattr(self, name) for name in self._DEFAULTS}

    def kernel_args(self) -> tuple:
        """The arguments of the index kernel after the observation."""
        return (FOLLOW_SIDES[self.follow_side], *(getattr(self, name) for name in self._DISTANCES))

    def box_actions(self) -> np.ndarray:
        """The Box action (float32) of each of the 5 discrete actions."""
        return self._box_actions.copy()

    def index(self, observation: np.ndarray) -> int:
        """The discrete action index (0..4) for one observation (16,)."""
        obs = np.ascontiguousarray(observation, dtype=np.float32)
        return int(self._index_kernel(obs, *self.kernel_args()))

    def __call__(self, observation: np.ndarray) -> np.ndarray | int:
        # float32, the observation space's dtype (one compiled specialisation for the env and for users)
        obs = np.ascontiguousarray(observation, dtype=np.float32)
        if obs.ndim == 1 and obs.shape[0] == N_SECTORS:
            idx = self._index_kernel(obs, *self.kernel_args())
            if self.continuous:
                return self._box_actions[idx : idx + 1].copy()
            return int(idx)
        if obs.ndim == 2 and obs.shape[1] == N_SECTORS:
            args = self.kernel_args()
            idxs = np.array([self._index_kernel(row, *args) for row in obs], dtype=np.int64)
            if self.continuous:
                return self._box_actions[idxs].reshape(-1, 1)
            return idxs
        raise ValueError(
            f"the reflex expects an observation of shape (16,) or a batch (n, 16), got {obs.shape}"
        )


class WallFollowingReflex(_Reflex):
    """The "safe" built-in reflexes (section 4): avoid-obstacle and track-boundary, after Matarić (1992),
    tuned to almost never leave the lane (the ``-v0`` ids' reflex; ``reflex="safe"``).

    A picklable callable from an observation (16,) or a batch (n, 16) to an action of the env's own
    action space; ``type(reflex)(**reflex.get_params())`` rebuilds an equal reflex.

    :param continuous: return Box actions (float32 ``steer / max_steer_deg``) instead of Discrete indices
    :param follow_side: ``"left"`` (the paper's clockwise run around the room) or ``"right"``
    :param max_steer_deg: the steering [deg] of the Box action 1.0 (the env's ``max_steer_deg``)
    :param avoid_distance: avoid-obstacle fires when an obstacle ahead is nearer than this [m]
    :param hard_near_distance: r below this turns away by 30° [m]
    :param near_distance: r below this turns away by 15° [m] (r− = 0.5 m)
    :param far_distance: r above this turns towards the wall by 15° [m] (r+ = 1.1 m)
    :param hard_far_distance: r above this turns towards the wall by 30° [m]
    """

    _DEFAULTS: ClassVar[dict[str, Any]] = {
        **_Reflex._COMMON,
        "avoid_distance": 1.0,
        "hard_near_distance": 0.58,
        "near_distance": 0.68,
        "far_distance": 0.92,
        "hard_far_distance": 1.02,
    }
    _index_kernel = staticmethod(reflex_index)
    avoid_distance: float
    hard_near_distance: float
    near_distance: float
    far_distance: float
    hard_far_distance: float

    def _check_order(self) -> None:
        hard_near, near, far, hard_far = (
            self.hard_near_distance, self.near_distance, self.far_distance, self.hard_far_distance,
        )  # fmt: skip
        if not hard_near <= near < far <= hard_far:
            raise ValueError(
                "need hard_near_distance <= near_distance < far_distance <= hard_far_distance, got "
                f"{hard_near}, {near}, {far}, {hard_far}"
            )

    @classmethod
    def for_lane(cls, r_minus: float, r_plus: float, **kwargs) -> WallFollowingReflex:
        """The reflex with its distances placed in the lane (r−, r+) [m] as the defaults sit in the paper's
        (0.5, 1.1): hard/near at 13 % / 30 % of the lane's width inside r−, far/hard at 30 % / 13 % inside
        r+, avoid-obstacle at 17 % inside r+."""
        w = _lane_width(r_minus, r_plus)
        return cls(
            avoid_distance=round(r_plus - w / 6.0, 9),
            hard_near_distance=round(r_minus + w * 0.08 / 0.6, 9),
            near_distance=round(r_minus + w * 0.3, 9),
            far_distance=round(r_plus - w * 0.3, 9),
            hard_far_distance=round(r_plus - w * 0.08 / 0.6, 9),
            **kwargs,
        )


class PaperReflex(_Reflex):
    """The reflex calibrated to the paper's starting point (section 4; ``reflex="paper"``, the ``-v1``
    ids' default): four rules, easy to program, safe but inefficient.

    - avoid-obstacle: something nearer than ``avoid_distance`` in the three sectors ahead → +30°, hard
      away from the followed side;
    - track-boundary, too close: r < ``near_distance`` → 15° away from the nearest obstacle's side;
    - track-boundary, too far: r > ``far_distance`` → 15° towards the followed side;
    - otherwise straight on.

    Its three distances were chosen once, by ``benchmarks/scripts/reflex_calibration.py`` (every candidate
    tried, in order, with its score: ``benchmarks/results/reflex_calibration.md``), as the candidate closest
    to the paper's reflex-only robot (7 failures, 1,220° of steering per 250-step episode) among those with no
    collision, 4-10 failures and 800-1,700° in the room over 100 episodes. That was decided before any learner
    was measured on it, and is never revisited after (environment.md, note 13): the reward
    (about −5 per episode here; the paper's −11.5 cannot hold with 7 failures and 1,220° and 5 actions)
    follows from the world.

    :param continuous: return Box actions (float32 ``steer / max_steer_deg``) instead of Discrete indices
    :param follow_side: ``"left"`` (the paper's clockwise run around the room) or ``"right"``
    :param max_steer_deg: the steering [deg] of the Box action 1.0 (the env's ``max_steer_deg``)
    :param avoid_distance: avoid-obstacle fires when an obstacle ahead is nearer than this [m]
    :param near_distance: r below this turns away by 15° [m] (r− = 0.5 m)
    :param far_distance: r above this turns towards the followed wall by 15° [m] (r+ = 1.1 m)
    """

    _DEFAULTS: ClassVar[dict[str, Any]] = {
        **_Reflex._COMMON,
        "avoid_distance": PAPER_DISTANCES[0],
        "near_distance": PAPER_DISTANCES[1],
        "far_distance": PAPER_DISTANCES[2],
    }
    _index_kernel = staticmethod(paper_reflex_index)
    avoid_distance: float
    near_distance: float
    far_distance: float

    def _check_order(self) -> None:
        if not self.near_distance < self.far_distance:
            raise ValueError(
                f"need near_distance < far_distance, got {self.near_distance} and {self.far_distance}"
            )

    @classmethod
    def for_lane(cls, r_minus: float, r_plus: float, **kwargs) -> PaperReflex:
        """The reflex with its distances placed in the lane (r−, r+) [m] as the defaults sit in the paper's
        (0.5, 1.1): each at the same fraction of the lane's width from r−."""
        w = _lane_width(r_minus, r_plus)
        a, n, f = ((value - R_MINUS_PAPER) / (R_PLUS_PAPER - R_MINUS_PAPER) for value in PAPER_DISTANCES)
        return cls(
            avoid_distance=round(r_minus + w * a, 9),
            near_distance=round(r_minus + w * n, 9),
            far_distance=round(r_minus + w * f, 9),
            **kwargs,
        )


def _lane_width(r_minus: float, r_plus: float) -> float:
    w = r_plus - r_minus  # [m] lane width
    if not w > 0:
        raise ValueError(f"the lane needs r_minus < r_plus, got {r_minus} and {r_plus}")
    return w


#: The env's ``reflex`` argument: name -> class (each with ``for_lane``).
REFLEXES: dict[str, type[PaperReflex] | type[WallFollowingReflex]] = {
    "paper": PaperReflex,
    "safe": WallFollowingReflex,
}
