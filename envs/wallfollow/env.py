"""The wall-following environment of Millán, Posenato & Dedieu (2002), section 4."""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from wallfollow.options import RENDER_MODES, build_arena, check_env_kwargs
from wallfollow.reflex import ACTIONS_DEG, REFLEXES
from wallfollow.task import (
    LANE_REWARD,
    OUT_OF_LANE_REWARD,
    R_MINUS,
    R_PLUS,
    STRAIGHT_DEG,
    RobotState,
    TaskParams,
    control_step,
    perceive,
    typed_once,
)
from wallfollow.world.arena import Arena
from wallfollow.world.geometry import nearest_distance
from wallfollow.world.grid import N_SECTORS, GridSpec
from wallfollow.world.robot import N_TACTILE, RobotSpec
from wallfollow.world.sensors import N_RING, Readings, SensorSpec

if TYPE_CHECKING:
    from wallfollow.rendering import TopView

NOISE_BLOCK = 256  # control steps of sensor noise drawn from np_random at once


class WallFollowingEnv(gym.Env):
    """The simulated wall-following robot of Millán, Posenato & Dedieu, "Continuous-Action Q-Learning",
    Machine Learning 49 (2002), section 4: a Nomad-200-like robot that must follow the walls of a room.

    ## Description

    A disc-shaped synchro-drive robot moves at constant speed; each control step the agent picks a
    steering angle. Its input is derived from a robot-centred local occupancy grid (33 × 33 cells of
    15 cm) integrated over time from 16 sonars and 16 infrared sensors, split into 16 sectors. It must
    move as straight as possible while staying in the lane r− = 0.5 m < r < r+ = 1.1 m, r being the
    perceived distance to the nearest obstacle. Following the paper, the robot runs clockwise around
    the room (the wall on its left). Choices the paper leaves open follow ``environment.md`` and are
    stated with every argument below.

    ## Arenas

    ``"room"``: 8 × 6 m (environment.md, note 14), a 1.6 × 1.6 m pillar jutting out of the north wall and
    the south-east corner cut away, so the walls have concave and convex corners. ``"furnished"``: the
    same room with shelves along three walls, a free-standing table and a corner desk (the paper's
    figure 8). Tables are solid blocks, for the body and the sensors: the Nomad 200 (76 cm tall) cannot
    pass under a 72–75 cm table top. Any JSON file of polygons can be passed instead.

    ## Action Space

    ``continuous=True``: ``Box(-1, 1, (1,), float32)``, mapped linearly to
    −``max_steer_deg``..+``max_steer_deg`` (−30°..+30°); + is a right (clockwise) turn.
    ``continuous=False``: ``Discrete(5)``, the paper's actions −30°, −15°, 0°, +15°, +30° (index 0 =
    totally left … 4 = totally right). An action outside the space, of the wrong shape or NaN raises
    ``ValueError``: nothing is clipped.

    ## Observation Space

    ``Box(0, 1, (16,), float32)``: d_i = 1 / (1 + dist_i) for the 16 sectors of 22.5°, sector 0 centred
    straight ahead, numbered counter-clockwise (4 = left, 8 = behind, 12 = right). dist_i [m] is the
    distance from the robot's centre to the nearest occupied grid cell of sector i, or, with none, to
    the grid's edge in the sector's direction (so d_i lies in about [0.22, 0.8]). With ``sensing="ideal"``
    dist_i is the exact distance to the nearest wall point in the sector, capped at the grid's half
    width (2.475 m), without sensors or grid.

    | index | sector centre (from heading, counter-clockwise) | unit |
    |-------|---------------------------------------------------|------|
    | i     | i × 22.5°                                         | d_i = 1/(1 + dist_i), dist_i [m] |

    ## Rewards

    The paper's z, after each action a, from a and the next situation: +0.1 if r− < r < r+ and
    |a| ≤ 5°; −3.0 if r ≤ r− or r ≥ r+ (a failure); 0 otherwise, with r = min_i dist_i (the perceived
    distance).

    ## Failures, collisions, back-off

    When an action takes the robot out of the lane (paper: "it stops, moves back to return inside,
    receives the punishment, and invokes the reflexes"), the step is a failure: the robot backs up to
    its position before the move and senses again there. It keeps the heading it turned to (a
    synchro-drive robot backs up along its track; restoring the old heading too would give the reflex
    the same observation again, and the same failing action). Backing up returns the robot inside only
    if it was inside before the move; from a situation already out of the lane (which the grid can
    show after a back-off, as it integrates new readings) the robot moves on and each such step is a
    failure, so that the reflexes bring it back instead of failing at one spot for ever.

    **Recovery** (``reflex_recovery=True``, the default): the paper's robot, after a failure, "invokes
    the reflexes", so the step after a failure executes the reflex's action for the observation the
    failure returned (``info["reflex_action"]``), whatever the agent sent (the agent's action is still
    checked; ``info["recovery"]`` is True on that step and ``steer_deg`` is what was executed). The
    recovery is the robot's, not the learner's, for two reasons: every algorithm (CAQ, DQN, SAC, a
    scripted controller) then meets the same robot; and a stock deployment loop
    (``action, _ = model.predict(obs); env.step(action)``, or SB3's ``evaluate_policy``) gets exactly
    what ``ContinuousActionQ.learn()`` does at a failure (section 2.3, step 4: the reflexes compute the
    next action) with no failure flag passed by hand, which an observation alone cannot carry (after
    the back-off the robot is inside the lane again). ``reflex_recovery=False`` (the ``-v0`` ids) lets
    the agent act after a failure too.

    A move that would make the body overlap
    an obstacle stops at contact, fires the tactile sensor facing it (``env.tactile``, 20 switches of
    18°), marks the contact in the grid, and counts as a collision.

    ## Sensing (``sensing="grid"``, the default)

    Each step both rings are read at the new pose (``wallfollow.world.sensors``): a sonar returns the
    nearest surface in its 25° cone (5 rays), with 1 % Gaussian range noise, and loses echoes off
    surfaces hit more than 60° from their normal with probability 0.5 (a max-range reading); an
    infrared sensor is one ray up to 0.6 m with 1 cm noise. The grid (``wallfollow.world.grid``)
    integrates them with a log-odds inverse sensor model (free before the return, occupied at it,
    weighted across the sonar cone after Elfes; max-range readings only clear; clamped at ±3.5 so that
    it forgets), world-aligned and shifted by whole cells as the robot moves. A bumper contact marks
    its cell occupied. ``reset`` integrates ``warmup_scans`` scans standing still.

    ## Starting State

    ``reset(seed=...)`` puts the robot at a random point along a random wall or obstacle edge, at a
    random distance in [r− + ``start_margin``, r+ − ``start_margin``] from it (and that far from
    everything else), heading along it with the wall on the followed side. Everything random (start,
    sensor noise) comes from the env's own ``np_random``. ``reset(options={"pose": (x, y, heading)})``
    starts from a given pose instead ([m], [m], [rad]; the body must be free).

    ## Episode End

    The task has no end: never terminated. The registered ids truncate after 250 steps (TimeLimit), the
    paper's episode length.

    ## Info

    At every step: ``failure`` (bool), ``collision`` (bool), ``recovery`` (bool: the reflex acted
    instead of the agent, see above), ``steer_deg`` (float, the commanded steering
    [deg]), ``distance`` (perceived r [m]) and ``true_distance`` (the geometric distance from the centre to
    the nearest obstacle [m]) of the situation the action led to, ``reflex_action`` (the reflex's action
    for the returned observation), the episode totals ``failures`` (int), ``collisions`` (int),
    ``steer_total_deg`` (float, sum of |a| [deg]), and ``pose`` (x [m], y [m], heading [rad]) after any
    back-off. ``reset`` returns the same keys with zero totals.

    ## Arguments

    Every argument is checked at construction, before anything is built (``wallfollow.options``, in
    microseconds): a value out of the bounds given below, not finite or not one of the choices raises a
    ``ValueError`` naming the argument, the bound and the value; a value of the wrong type (a string for
    a number, 1 for True, a list for a name) or an unknown argument raises
    ``wallfollow.options.OptionTypeError`` (a ``TypeError`` and a ``ValueError``). Numbers may be Python
    or numpy numbers (not bools); True/False arguments must be bools. The bounds keep every array small
    and every computation finite; the paper's values lie well inside them.

    :param arena: a shipped arena name (``"room"``, ``"furnished"``), a path to an arena JSON file, or a
        dict in that file's format, checked as a file's content is (``wallfollow.world.arena.parse_arena``;
        also through ``gym.make(id, arena={...})``)
    :param continuous: Box steering (True) or the paper's 5 discrete actions (False)
    :param sensing: ``"grid"`` (noisy sonar + infrared, occupancy grid; the paper) or ``"ideal"`` (exact
        sector distances by ray casting: for ablations, fast tests, and as an upper bound)
    :param follow_side: ``"left"`` (clockwise around the room, as in the paper) or ``"right"``
    :param max_steer_deg: the steering of Box action ±1 [deg]; the paper's largest action, 30°; in (0, 180]
    :param r_minus: r−, the lane's inner edge [m] (paper: 0.5); the reflex's distances follow the lane;
        in (0, 50] (``wallfollow.options.MAX_LANE_DISTANCE``, half the largest arena's side) and below r_plus
    :param r_plus: r+, the lane's outer edge [m] (paper: 1.1); in (0, 50]. A lane wider than the arena's
        free space is refused by the arena check (no room to start)
    :param lane_reward: z inside the lane with a straight action (paper: 0.1); finite, in [−1e6, 1e6]
        (``wallfollow.options.MAX_ABS_REWARD``)
    :param out_of_lane_reward: z out of the lane (paper: −3.0); finite, in [−1e6, 1e6]
    :param straight_deg: |a| up to this counts as straight [deg] (paper: 5); in (0, 180]
    :param robot_radius: body radius [m]; the Nomad 200 is 45–53 cm across; in (0, 2]
    :param speed: forward speed [m/s]; the Nomad 200 reaches 0.5–0.6 m/s, 0.25 m/s keeps one step
        (12.5 cm) small against the 60 cm lane; in (0, 10]
    :param control_period: one control step [s]; the Nomad 200 steers at 60°/s, so 30° needs 0.5 s;
        in (0, 10]
    :param sensor_noise: sonar/infrared noise and specular misses on (True) or exact readings (False)
    :param sonar_noise: σ of the sonar range noise, relative (1 %); in [0, 1]
    :param sonar_beam_width_deg: the sonar cone [deg] (Polaroid 6500: 25°); in (0, 90)
    :param sonar_max_range: sonar range from the rim [m] (Polaroid: 6.5 m; min 0.15 m); in (0.15, 100]
    :param sonar_specular_angle_deg: echoes off surfaces hit beyond this angle from their normal may be
        lost [deg]; in [0, 90]
    :param sonar_specular_prob: the probability that such an echo is lost (a max-range reading); in [0, 1]
    :param ir_max_range: infrared range from the rim [m] (Nomad 200: about 0.6 m); in (0, 100]
    :param ir_noise: σ of the infrared range noise [m]; in [0, 1]
    :param grid_size: cells per grid side (paper: 33); an odd int in [3, 501]
        (``wallfollow.options.MAX_GRID_SIZE``: 2 MiB per grid array)
    :param grid_cell: grid cell side [m] (paper: 0.15); in [0.001, 1]
    :param warmup_scans: scans integrated standing still at reset, so the first grid is not empty; an int
        in [0, 100] (``wallfollow.options.MAX_WARMUP_SCANS``)
    :param start_margin: start at least this far inside the lane's edges [m]; in [0, (r_plus − r_minus) / 2)
    :param reflex: the built-in reflex (``env.reflex``, which learners start from and recovery uses):
        ``"paper"`` (:class:`wallfollow.reflex.PaperReflex`, four rules calibrated to the paper's
        starting statistics: 7.6 failures and 1,572° per episode in the room over 100 episodes) or ``"safe"``
        (:class:`wallfollow.reflex.WallFollowingReflex`, about 0.1 failures and 2,900° per episode)
    :param reflex_recovery: after a failure, execute the reflex's action instead of the agent's (see
        Failures); the paper's robot does
    :param render_mode: None, ``"rgb_array"`` (top view, H × W × 3 uint8) or ``"human"`` (a window);
        both need the ``render`` extra (pygame)
    :param unknown: no other argument is taken: any other name is refused with the nearest valid one

    ## Version History

    * v1: the paper's regime: ``reflex="paper"`` (a reflex calibrated to the paper's starting failures
      and steering) and ``reflex_recovery=True`` (the reflexes act after a failure, as in section 4).
      Results on v1 are not comparable with v0's.
    * v0: initial version (``reflex="safe"``, ``reflex_recovery=False``). Still registered, unchanged,
      so that the first round's committed results can be reproduced; Gymnasium warns that it is out of
      date when it is made.
    """

    # gymnasium.Env annotates metadata without ClassVar, though it is a class attribute there too
    metadata: ClassVar[dict[str, Any]] = {  # type: ignore[misc]
        "render_modes": list(RENDER_MODES),
        "render_fps": 8,
    }

    def __init__(
        self,
        arena: str | Path | dict[str, Any] = "room",
        continuous: bool = True,
        sensing: str = "grid",
        follow_side: str = "left",
        max_steer_deg: float = 30.0,
        r_minus: float = R_MINUS,
        r_plus: float = R_PLUS,
        lane_reward: float = LANE_REWARD,
        out_of_lane_reward: float = OUT_OF_LANE_REWARD,
        straight_deg: float = STRAIGHT_DEG,
        robot_radius: float = 0.25,
        speed: float = 0.25,
        control_period: float = 0.5,
        sensor_noise: bool = True,
        sonar_noise: float = 0.01,
        sonar_beam_width_deg: float = 25.0,
        sonar_max_range: float = 6.5,
        sonar_specular_angle_deg: float = 60.0,
        sonar_specular_prob: float = 0.5,
        ir_max_range: float = 0.6,
        ir_noise: float = 0.01,
        grid_size: int = 33,
        grid_cell: float = 0.15,
        warmup_scans: int = 3,
        start_margin: float = 0.15,
        reflex: str = "paper",
        reflex_recovery: bool = True,
        render_mode: str | None = None,
        **unknown: Any,
    ) -> None:
        kw = check_env_kwargs(
            {name: value for name, value in locals().items() if name not in ("self", "unknown", "__class__")},
            unknown,
        )  # wallfollow.options: every argument's type and bounds (Arguments, above), before anything is built
        self.robot = RobotSpec(
            radius=kw["robot_radius"], speed=kw["speed"], control_period=kw["control_period"]
        )
        self.sensors = SensorSpec(
            noise=kw["sensor_noise"],
            sonar_noise=kw["sonar_noise"],
            sonar_beam_width_deg=kw["sonar_beam_width_deg"],
            sonar_max_range=kw["sonar_max_range"],
            sonar_specular_angle_deg=kw["sonar_specular_angle_deg"],
            sonar_specular_prob=kw["sonar_specular_prob"],
            ir_max_range=kw["ir_max_range"],
            ir_noise=kw["ir_noise"],
        )
        self.grid_spec = GridSpec(size=kw["grid_size"], cell=kw["grid_cell"])
        self.reflex_name = reflex
        self.reflex = REFLEXES[reflex].for_lane(
            kw["r_minus"], kw["r_plus"], continuous=kw["continuous"], follow_side=follow_side,
            max_steer_deg=kw["max_steer_deg"],
        )  # fmt: skip
        self.reflex_recovery = kw["reflex_recovery"]
        self._reflex_kernel = self.reflex._index_kernel
        self._reflex_args = self.reflex.kernel_args()
        self._reflex_box = self.reflex.box_actions()
        clearance = kw["r_minus"] + kw["start_margin"]
        self.arena: Arena = build_arena(arena, robot_radius=kw["robot_radius"], clearance=clearance)
        self.arena_name = "arena dict" if isinstance(arena, dict) else str(arena)
        self.continuous = kw["continuous"]
        self.sensing = sensing
        self.follow_side = follow_side
        self.max_steer_deg = kw["max_steer_deg"]
        self.r_minus = kw["r_minus"]
        self.r_plus = kw["r_plus"]
        self.straight_deg = kw["straight_deg"]
        self.lane_reward = kw["lane_reward"]
        self.out_of_lane_reward = kw["out_of_lane_reward"]
        self.warmup_scans = kw["warmup_scans"]
        self.start_margin = kw["start_margin"]
        self.render_mode = render_mode

        if self.continuous:
            self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        else:
            self.action_space = spaces.Discrete(len(ACTIONS_DEG))
        self.observation_space = spaces.Box(0.0, 1.0, shape=(N_SECTORS,), dtype=np.float32)

        # what the kernels read: the arena's walls, the lane and reward, and the robot (its arrays are
        # the env's state, updated in place by the kernels; the attributes below are views of them)
        self._segs = self.arena.segments
        self._task = TaskParams(
            self.r_minus, self.r_plus, self.lane_reward, self.out_of_lane_reward, self.straight_deg
        )
        self._use_grid = sensing == "grid"
        self._robot = RobotState(
            pose=np.zeros(3, dtype=np.float64),
            radius=float(self.robot.radius),
            step_length=float(self.robot.step_length),
            touch=np.zeros(N_TACTILE, dtype=np.bool_),
            sensors=self.sensors.kernel_params(self.robot.radius),
            readings=Readings.zeros(),
            use_grid=self._use_grid,
            ideal_range=float(self.grid_spec.half_extent),
            grid=self.grid_spec.kernel_arrays(),
            sectors=np.zeros(N_SECTORS, dtype=np.float64),
            observation=np.zeros(N_SECTORS, dtype=np.float32),
        )
        self._start_edges = self._start_edge_table()
        # state
        self.pose = self._robot.pose  # x [m], y [m], heading [rad]
        self.grid = self._robot.grid.log_odds  # log-odds, [i along x, j along y]
        self.grid_origin = self._robot.grid.origin  # world index of the centre cell
        self.sonar = self._robot.readings.sonar  # [m] from the centre
        self.infrared = self._robot.readings.infrared  # [m] from the centre
        self.sector_distances = self._robot.sectors  # dist_i [m]
        self.tactile = self._robot.touch
        self._normal = np.zeros((NOISE_BLOCK, 2, 2 * N_RING))
        self._uniform = np.zeros((NOISE_BLOCK, 2, N_RING))
        self._noise_i = NOISE_BLOCK
        self._control_step = self._typed_control_step()
        self.failures = 0
        self.collisions = 0
        self.steer_total_deg = 0.0
        self._failed = False  # the last step was a failure: the next one is the reflex's (recovery)
        self._recovery_action: np.ndarray | int = 0  # the reflex's action for the last observation
        self._renderer: TopView | None = None
        self._window = None
        self._clock = None

    # ---------------------------------------------------------------------------------------------------
    def _start_edge_table(self) -> np.ndarray:
        """Per edge: ax, ay, ex, ey (unit direction along which the followed wall is on the correct side),
        nx, ny (unit normal into free space), length."""
        rows = []
        side = 1.0 if self.follow_side == "left" else -1.0
        for k, poly in enumerate(self.arena.polygons):
            inward = 1.0 if k == 0 else -1.0  # walls (counter-clockwise): free space on the left of each edge
            for (ax, ay), (bx, by) in itertools.pairwise(poly):
                ex, ey = bx - ax, by - ay
                length = math.hypot(ex, ey)
                ux, uy = ex / length, ey / length
                nx, ny = -uy * inward, ux * inward
                # heading h with the wall (at −n) on the left: left of h = −n  →  h = (−ny, nx)
                hx, hy = -ny * side, nx * side
                rows.append((ax, ay, ux, uy, nx, ny, length, hx, hy))
        return np.asarray(rows, dtype=np.float64)

    def _sample_start(self) -> None:
        table = self._start_edges
        lengths = table[:, 6]
        lo = self.r_minus + self.start_margin
        hi = self.r_plus - self.start_margin
        for _ in range(10_000):
            k = int(self.np_random.choice(len(table), p=lengths / lengths.sum()))
            ax, ay, ux, uy, nx, ny, length, hx, hy = table[k]
            t = self.np_random.uniform(0.0, length)
            d = self.np_random.uniform(lo, hi)
            x, y = ax + t * ux + d * nx, ay + t * uy + d * ny
            clearance = nearest_distance(x, y, self._segs)
            if clearance >= lo - 1e-9 and abs(clearance - d) < 1e-6 and bool(self.arena.is_free(x, y)):
                self.pose[:] = (x, y, math.atan2(hy, hx))
                return
        raise RuntimeError(
            f"arena {self.arena.source}: found no start pose {lo:.2f}..{hi:.2f} m from a wall in 10000 tries"
        )

    def _set_pose(self, pose: Any) -> None:
        values = np.asarray(pose, dtype=np.float64)
        if values.shape != (3,) or not np.all(np.isfinite(values)):
            raise ValueError(
                f"reset option 'pose' must be (x [m], y [m], heading [rad]), finite, got {pose!r}"
            )
        x, y, heading = (float(v) for v in values)
        if not bool(self.arena.is_free(x, y)) or self.arena.clearance(x, y) < self.robot.radius:
            raise ValueError(
                f"reset option 'pose' ({x}, {y}) puts the robot's body (radius {self.robot.radius} m) "
                f"into a wall or obstacle of arena {self.arena.source}"
            )
        self.pose[:] = (x, y, heading)

    def _draw_noise(self) -> tuple[np.ndarray, np.ndarray]:
        if self._noise_i >= NOISE_BLOCK:
            self._normal = self.np_random.standard_normal(self._normal.shape)
            self._uniform = self.np_random.random(self._uniform.shape)
            self._noise_i = 0
        i = self._noise_i
        self._noise_i += 1
        return self._normal[i], self._uniform[i]

    def _typed_control_step(self) -> Any:
        """:func:`control_step` typed once for this env's structures (``wallfollow.task.typed_once``)."""
        return typed_once(
            control_step, self._robot, self._segs, self._task, 0.0, self._normal[0], self._uniform[0]
        )

    def _perceive(self) -> None:
        normal, uniform = self._draw_noise() if self._use_grid else (self._normal[0], self._uniform[0])
        perceive(self._robot, self._segs, normal[0], uniform[0])

    def _observation(self) -> np.ndarray:
        return self._robot.observation.copy()  # d_i, computed by the kernels with dist_i

    def _steer_deg(self, action: Any) -> float:
        """The commanded steering [deg] of a valid action; ValueError naming what was expected otherwise."""
        if self.continuous:
            if type(action) is np.ndarray and action.shape == (1,) and action.dtype == np.float32:
                v = float(action[0])  # the common case (SB3, Gymnasium): a float32 array (1,)
                if -1.0 <= v <= 1.0:  # False for NaN
                    return v * self.max_steer_deg
            a = np.asarray(action)
            if a.shape != (1,):
                raise ValueError(
                    f"expected an action of shape (1,) in Box(-1, 1, (1,), float32), "
                    f"got shape {a.shape}: {action!r}"
                )
            if a.dtype.kind not in "fiu":
                raise ValueError(f"expected a numeric action in [-1, 1], got dtype {a.dtype}: {action!r}")
            v = float(a[0])
            if math.isnan(v):
                raise ValueError("expected an action in [-1, 1], got NaN")
            if not -1.0 <= v <= 1.0:
                raise ValueError(
                    f"expected an action in [-1, 1] (the Box action space), got {v!r}; it is not clipped"
                )
            return v * self.max_steer_deg
        a = np.asarray(action)
        if a.shape != () or a.dtype.kind not in "iu":
            raise ValueError(
                f"expected an integer action in Discrete(5) (0..4 = -30, -15, 0, +15, +30 deg), "
                f"got {action!r}"
            )
        idx = int(a)
        if not 0 <= idx < len(ACTIONS_DEG):
            raise ValueError(f"expected an action in Discrete(5), i.e. 0..4, got {idx}")
        return ACTIONS_DEG[idx]

    def _reflex_action(self, obs: np.ndarray) -> np.ndarray | int:
        """``self.reflex(obs)`` for one observation, without the batch handling."""
        idx = self._reflex_kernel(obs, *self._reflex_args)
        if self.continuous:
            return self._reflex_box[idx : idx + 1].copy()
        return int(idx)

    def _info(
        self,
        failure: bool,
        collision: bool,
        steer: float,
        r: float,
        true_d: float,
        obs: np.ndarray,
        recovery: bool = False,
    ) -> dict:
        self._recovery_action = self._reflex_action(obs)
        return {
            "failure": failure,
            "collision": collision,
            "recovery": recovery,
            "steer_deg": steer,
            "distance": r,
            "true_distance": true_d,
            "reflex_action": (
                self._recovery_action.copy()  # continuous: a Box action (an int otherwise)
                if isinstance(self._recovery_action, np.ndarray)
                else self._recovery_action
            ),
            "failures": self.failures,
            "collisions": self.collisions,
            "steer_total_deg": self.steer_total_deg,
            "pose": (float(self.pose[0]), float(self.pose[1]), float(self.pose[2])),
        }

    # ---------------------------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self._noise_i = NOISE_BLOCK  # fresh noise from the (re)seeded generator
        options = options or {}
        unknown = sorted(set(options) - {"pose"})
        if unknown:
            raise ValueError(f"unknown reset options {unknown}; the only option is 'pose'")
        if "pose" in options:
            self._set_pose(options["pose"])
        else:
            self._sample_start()
        self.grid[:] = 0.0
        h = self.grid_spec.cell
        self.grid_origin[:] = (math.floor(self.pose[0] / h), math.floor(self.pose[1] / h))
        self.tactile[:] = False
        for _ in range(max(1, self.warmup_scans) if self._use_grid else 1):
            self._perceive()
        self.failures = 0
        self.collisions = 0
        self.steer_total_deg = 0.0
        self._failed = False
        obs = self._observation()
        r = float(self.sector_distances.min())
        true_d = float(nearest_distance(self.pose[0], self.pose[1], self._segs))
        if self.render_mode == "human":
            self.render()
        return obs, self._info(False, False, 0.0, r, true_d, obs)

    def step(self, action: Any):
        steer = self._steer_deg(action)  # the agent's action is checked even when recovery overrides it
        recovery = self.reflex_recovery and self._failed
        if recovery:  # the robot's recovery (section 4): after a failure the reflexes act
            steer = self._steer_deg(self._recovery_action)
        if self._use_grid:
            normal, uniform = self._draw_noise()
        else:
            normal, uniform = self._normal[0], self._uniform[0]
        steer = float(steer)  # [deg] the type control_step was compiled for
        result = self._control_step(self._robot, self._segs, self._task, steer, normal, uniform)
        failure = bool(result.failure)
        collided = bool(result.collided)
        self._failed = failure
        self.failures += failure
        self.collisions += collided
        self.steer_total_deg += abs(steer)
        obs = self._observation()
        info = self._info(failure, collided, steer, result.distance, result.true_distance, obs, recovery)
        if self.render_mode == "human":
            self.render()
        return obs, float(result.reward), False, False, info

    # ---------------------------------------------------------------------------------------------------
    def draw(
        self,
        paths: list[np.ndarray] | None = None,
        points: list | None = None,
        failures: np.ndarray | None = None,
        title: str | None = None,
    ) -> np.ndarray:
        """The top view (walls, obstacles, lane band, robot, sonar and infrared returns, grid inset, legend,
        1 m scale bar) as (H, W, 3) uint8. Needs the ``render`` extra (pygame).

        :param paths: extra polylines, (N, 2) arrays [m]
        :param points: coloured point sets, list of ((N, 2) array [m], (r, g, b)) (the map's units)
        :param failures: (K, 2) failure points [m] (``info["pose"][:2]`` of the failure steps: where the
            robot backed off to), drawn as rings with their own legend entry
        :param title: a title line above the picture (what it shows, when); None: none
        """
        from wallfollow.rendering import TopView

        if self._renderer is None:
            self._renderer = TopView(self.arena, r_minus=self.r_minus, r_plus=self.r_plus)
        return self._renderer.draw(self, paths=paths, points=points, failures=failures, title=title)

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        frame = self.draw()
        if self.render_mode == "rgb_array":
            return frame
        from wallfollow.rendering import show_frame

        self._window, self._clock = show_frame(frame, self._window, self._clock, self.metadata["render_fps"])
        return None

    def close(self) -> None:
        if self._window is not None:
            from wallfollow.rendering import close_window

            close_window()
            self._window = None
            self._clock = None

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_renderer"] = None
        state["_window"] = None
        state["_clock"] = None
        del state["_control_step"]  # compiled code: typed again on loading
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._control_step = self._typed_control_step()
