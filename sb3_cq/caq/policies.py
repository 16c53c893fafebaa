"""ITPMPolicy: the map and the TD learner of Millán, Posenato & Dedieu (2002) as an SB3 policy."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, cast

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy

from sb3_cq.common.validation import NO_REFLEX, check_observation, reflex_to_index
from sb3_cq.learners.td import InvalidMapStateError, TDLearner
from sb3_cq.map.itpm import ITPM
from sb3_cq.serialization import CorruptModelFileError, check_tensor_storage

if TYPE_CHECKING:
    from stable_baselines3.common.type_aliases import PyTorchObs

__all__ = ["ITPMPolicy"]

# map/learner state entries stored as tensors in the policy's extra state (everything else is a scalar)
_ARRAY_KEYS = ("positions", "q_values", "traces", "edges", "active")


class ITPMPolicy(BasePolicy):
    """
    The policy of continuous-action Q-learning (Millán, Posenato & Dedieu, 2002): an incremental topology
    preserving map whose nearest unit selects the action (section 3), with the learner that grows it.

    It has no torch parameters: the whole map and learning state (positions, Q-values, traces, edges,
    ρ, β, the current pair and the RNG) is the module's extra state (``get_extra_state``), so SB3's
    ``state_dict``/``load_state_dict`` round-trip it exactly at any size. ``predict`` runs in numpy.

    :param observation_space: The observation space (a 1-D Box).
    :param action_space: A Box of shape (1,) or a Discrete space.
    :param lr_schedule: Unused (kept for SB3's policy signature); the algorithm sets the TD rate α.
    :param actions: The values of the M discrete actions, ordered.
    :param learner_kwargs: Keyword arguments of ``sb3_cq.learners.td.TDLearner`` (the hyperparameters).
    """

    def __init__(
        self,
        observation_space: spaces.Box,
        action_space: spaces.Space,
        lr_schedule: Callable[[float], float] | None = None,
        actions: list[float] | None = None,
        learner_kwargs: dict[str, Any] | None = None,
    ) -> None:
        super().__init__(observation_space, action_space)
        if actions is None:
            raise ValueError("ITPMPolicy needs the list of the M discrete action values (`actions`)")
        self.actions = [float(a) for a in actions]
        self.learner_kwargs = dict(learner_kwargs or {})
        self.learner = TDLearner(int(np.prod(observation_space.shape)), self.actions, **self.learner_kwargs)
        self.reflex: Any = None
        self._predict_rng = np.random.default_rng(self.learner_kwargs.get("seed"))

    @property
    def itpm(self) -> ITPM:
        """The map (docs/architecture.md: ``model.policy.itpm``)."""
        return self.learner.itpm

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(actions=self.actions, learner_kwargs=self.learner_kwargs)
        return data

    # ---------------------------------------------------------------- reflex
    def set_reflex(self, reflex: Any) -> None:
        """Use ``reflex`` (a callable observation → env action, or "none") outside every receptive field."""
        self.reflex = reflex
        self.learner.reflex_index = None if reflex is None or reflex == NO_REFLEX else self.reflex_index

    def reflex_index(self, obs: np.ndarray) -> int:
        """The reflex's action for one observation, as the index of the nearest discrete action."""
        try:
            output = self.reflex(obs)
        except Exception as error:
            raise ValueError(f"the reflex {self.reflex!r} raised on an observation: {error!r}") from error
        return reflex_to_index(output, self.action_space, self.actions)

    def _reflex_indices(self, obs: np.ndarray) -> np.ndarray:
        return np.array(
            [self.reflex_index(o.astype(self.observation_space.dtype)) for o in obs], dtype=np.int64
        )

    # --------------------------------------------------------------- predict
    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """
        The action of the nearest unit (section 3), in numpy; the model is never changed.

        Outside every receptive field (or with an empty map) the reflex acts, as in the paper
        (its action mapped to the nearest discrete action, as during learning). Without a reflex
        (``reflex="none"``) the nearest unit acts wherever x is, and the middle action with an empty map.
        Continuous mode is deterministic (the blend is the paper's exploration); in discrete mode
        ``deterministic=False`` explores with ε using a generator of its own, not the learner's.
        """
        obs, vectorized = check_observation(observation, self.observation_space)  # type: ignore[arg-type]
        learner = self.learner
        has_reflex = learner.reflex_index is not None
        values, best, inside = learner.greedy_actions(obs, require_inside=has_reflex)
        if not inside.all():
            outside = np.flatnonzero(~inside)
            best[outside] = self._reflex_indices(obs[outside]) if has_reflex else learner.n_actions // 2
            values[outside] = np.asarray(self.actions)[best[outside]]
        if not learner.continuous and not deterministic and learner.exploration_rate > 0.0:
            explore = self._predict_rng.random(len(obs)) < learner.exploration_rate
            if explore.any():
                best[explore] = self._predict_rng.integers(learner.n_actions, size=int(explore.sum()))
                values[explore] = np.asarray(self.actions)[best[explore]]
        if isinstance(self.action_space, spaces.Discrete):
            actions = best + int(self.action_space.start)
        else:
            low, high = self.action_space.low, self.action_space.high  # type: ignore[attr-defined]
            actions = np.clip(values.reshape(-1, 1), low, high).astype(self.action_space.dtype)
        if not vectorized:
            actions = actions[0]
        return actions, state

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        obs = cast(th.Tensor, observation)  # a 1-D Box observation space: a tensor, never a dict
        actions, _ = self.predict(obs.cpu().numpy(), deterministic=deterministic)
        return th.as_tensor(actions)

    def forward(self, obs: th.Tensor, deterministic: bool = False) -> th.Tensor:
        return self._predict(obs, deterministic)

    # ----------------------------------------------------------------- state
    def get_extra_state(self) -> dict[str, Any]:
        """The whole map and learner state as tensors and Python scalars (any map size loads strictly).

        :raises ValueError: when ``set_extra_state`` would refuse the state (so ``save()`` never writes a
            file that ``load()`` refuses), naming the entry
        """
        state = self.learner.get_state()
        try:
            self.learner.check_state(state)
        except InvalidMapStateError as error:
            raise ValueError(f"the model's map cannot be saved: load() would refuse it ({error})") from error
        return {
            key: th.as_tensor(value) if key in _ARRAY_KEYS or isinstance(value, np.ndarray) else value
            for key, value in state.items()
        }

    def set_extra_state(self, state: dict[str, Any]) -> None:
        """Restore the state written by ``get_extra_state``, after checking all of it.

        Every tensor must hold its own data (no stride-0 or overlapping views, checked before any copy) and
        every entry is checked by ``TDLearner.set_state`` (dtypes, shapes, finite values, every index in
        range) before anything changes, so a damaged or hostile state never reaches a compiled kernel.

        :raises CorruptModelFileError: naming the ``_extra_state`` entry and what was expected
        """
        if not isinstance(state, dict):
            raise CorruptModelFileError(
                f"policy.pth: _extra_state must be a dict of the map's entries, got {type(state).__name__}"
            )
        arrays: dict[str, Any] = {}
        for key, value in state.items():
            if isinstance(value, th.Tensor):
                check_tensor_storage(value, f"policy.pth: _extra_state[{key!r}]")
                value = value.detach().cpu().numpy()  # a view: no copy
            arrays[key] = value
        try:
            self.learner.set_state(arrays)
        except InvalidMapStateError as error:
            raise CorruptModelFileError(f"policy.pth: _extra_state: {error}") from error
