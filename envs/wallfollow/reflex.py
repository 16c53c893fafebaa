"""The built-in reflexes of the wall-following robot (paper, section 4, after Matarić 1992).

Two reactive behaviours, as a pure function of the 16 inputs d_i = 1 / (1 + dist_i):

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

import numpy as np
from numba import njit

N_SECTORS = 16
ACTIONS_DEG = (-30.0, -15.0, 0.0, 15.0, 30.0)  # the paper's M = 5 actions, left to right
FOLLOW_SIDES = {"left": 1, "right": -1}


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
    dist = np.empty(N_SECTORS)
    for s in range(N_SECTORS):
        # mirror the sectors for right-wall following: then "left" below always means the followed side
        ds = d[s if side > 0 else (N_SECTORS - s) % N_SECTORS]
        dist[s] = 1.0 / max(ds, 1e-6) - 1.0  # [m] d = 1 / (1 + dist)
    k = 0
    for s in range(1, N_SECTORS):
        if dist[s] < dist[k]:
            k = s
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
    if side < 0:
        idx = 4 - idx  # mirror left and right turns
    return idx


@njit(cache=True)
def reflex_indices(
    d: np.ndarray,
    side: int,
    avoid_distance: float,
    hard_near_distance: float,
    near_distance: float,
    far_distance: float,
    hard_far_distance: float,
) -> np.ndarray:
    """``reflex_index`` for every row of a batch (n, 16)."""
    out = np.empty(d.shape[0], dtype=np.int64)
    for i in range(d.shape[0]):
        out[i] = reflex_index(
            d[i], side, avoid_distance, hard_near_distance, near_distance, far_distance, hard_far_distance
        )
    return out


class WallFollowingReflex:
    """The paper's built-in reflexes (section 4): avoid-obstacle and track-boundary, after Matarić (1992).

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

    def __init__(
        self,
        continuous: bool = True,
        follow_side: str = "left",
        max_steer_deg: float = 30.0,
        avoid_distance: float = 1.0,
        hard_near_distance: float = 0.58,
        near_distance: float = 0.68,
        far_distance: float = 0.92,
        hard_far_distance: float = 1.02,
    ) -> None:
        if follow_side not in FOLLOW_SIDES:
            raise ValueError(f"follow_side must be one of {sorted(FOLLOW_SIDES)}, got {follow_side!r}")
        values = {
            "max_steer_deg": max_steer_deg,
            "avoid_distance": avoid_distance,
            "hard_near_distance": hard_near_distance,
            "near_distance": near_distance,
            "far_distance": far_distance,
            "hard_far_distance": hard_far_distance,
        }
        for name, value in values.items():
            if (
                isinstance(value, bool)
                or not isinstance(value, int | float)
                or not math.isfinite(value)
                or value <= 0
            ):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        if not hard_near_distance <= near_distance < far_distance <= hard_far_distance:
            raise ValueError(
                "need hard_near_distance <= near_distance < far_distance <= hard_far_distance, got "
                f"{hard_near_distance}, {near_distance}, {far_distance}, {hard_far_distance}"
            )
        self.continuous = bool(continuous)
        self.follow_side = follow_side
        self.max_steer_deg = float(max_steer_deg)
        self.avoid_distance = float(avoid_distance)
        self.hard_near_distance = float(hard_near_distance)
        self.near_distance = float(near_distance)
        self.far_distance = float(far_distance)
        self.hard_far_distance = float(hard_far_distance)
        self._box_actions = (np.asarray(ACTIONS_DEG, dtype=np.float64) / self.max_steer_deg).astype(
            np.float32
        )

    @classmethod
    def for_lane(cls, r_minus: float, r_plus: float, **kwargs) -> WallFollowingReflex:
        """The reflex with its distances placed in the lane (r−, r+) [m] as the defaults sit in the paper's
        (0.5, 1.1): hard/near at 13 % / 30 % of the lane's width inside r−, far/hard at 30 % / 13 % inside
        r+, avoid-obstacle at 17 % inside r+."""
        w = r_plus - r_minus  # [m] lane width
        if not w > 0:
            raise ValueError(f"the lane needs r_minus < r_plus, got {r_minus} and {r_plus}")
        return cls(
            avoid_distance=round(r_plus - w / 6.0, 9),
            hard_near_distance=round(r_minus + w * 0.08 / 0.6, 9),
            near_distance=round(r_minus + w * 0.3, 9),
            far_distance=round(r_plus - w * 0.3, 9),
            hard_far_distance=round(r_plus - w * 0.08 / 0.6, 9),
            **kwargs,
        )

    def get_params(self) -> dict:
        """The constructor arguments as plain JSON values."""
        return {
            "continuous": self.continuous,
            "follow_side": self.follow_side,
            "max_steer_deg": self.max_steer_deg,
            "avoid_distance": self.avoid_distance,
            "hard_near_distance": self.hard_near_distance,
            "near_distance": self.near_distance,
            "far_distance": self.far_distance,
            "hard_far_distance": self.hard_far_distance,
        }

    def kernel_args(self) -> tuple:
        """The arguments of ``reflex_index`` after the observation."""
        return (
            FOLLOW_SIDES[self.follow_side],
            self.avoid_distance,
            self.hard_near_distance,
            self.near_distance,
            self.far_distance,
            self.hard_far_distance,
        )

    def box_actions(self) -> np.ndarray:
        """The Box action (float32) of each of the 5 discrete actions."""
        return self._box_actions.copy()

    def index(self, observation: np.ndarray) -> int:
        """The discrete action index (0..4) for one observation (16,)."""
        return int(reflex_index(np.ascontiguousarray(observation, dtype=np.float32), *self.kernel_args()))

    def __call__(self, observation: np.ndarray) -> np.ndarray | int:
        # float32, the observation space's dtype (one compiled specialisation for the env and for users)
        obs = np.ascontiguousarray(observation, dtype=np.float32)
        if obs.ndim == 1 and obs.shape[0] == N_SECTORS:
            idx = reflex_index(obs, *self.kernel_args())
            if self.continuous:
                return self._box_actions[idx : idx + 1].copy()
            return int(idx)
        if obs.ndim == 2 and obs.shape[1] == N_SECTORS:
            idxs = reflex_indices(obs, *self.kernel_args())
            if self.continuous:
                return self._box_actions[idxs].reshape(-1, 1)
            return idxs
        raise ValueError(
            f"the reflex expects an observation of shape (16,) or a batch (n, 16), got {obs.shape}"
        )

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other.get_params() == self.get_params()  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return hash(tuple(sorted(self.get_params().items())))

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"{type(self).__name__}({args})"

    def __getstate__(self) -> dict:
        return self.get_params()

    def __setstate__(self, state: dict) -> None:
        self.__init__(**state)  # type: ignore[misc]
