"""What ``ContinuousActionQ.learn`` logs: the episodes' metrics, the map's size, the TD error, ρ, α and the
speed (SB3's logger keys, namespaced: ``rollout/``, ``itpm/``, ``train/``, ``time/``), and the warning for a
map too small to tell situations apart."""

from __future__ import annotations

import sys
import time
import warnings
from collections import deque
from typing import TYPE_CHECKING, Any

from stable_baselines3.common.utils import safe_mean

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm

    from sb3_cq.caq.policies import ITPMPolicy

    # for the type checker the mixin is the BaseAlgorithm it is mixed into (ContinuousActionQ's bases)
    _MixinBase = BaseAlgorithm
else:
    _MixinBase = object

__all__ = ["EPISODE_METRICS", "TINY_MAP_STEPS", "TINY_MAP_UNITS", "LogsMixin"]

TINY_MAP_STEPS = 1_000  # [steps] a map still under TINY_MAP_UNITS units after this many warns
TINY_MAP_UNITS = 10

# episode metrics read from the last info of an episode (Monitor's info keywords or the env's running
# totals, docs/architecture.md) -> logger key
EPISODE_METRICS = {
    "failures": "rollout/ep_failures_mean",
    "steer_total_deg": "rollout/ep_steer_mean",
    "collisions": "rollout/ep_collisions_mean",
}


class LogsMixin(_MixinBase):
    """The logging part of ``sb3_cq.caq.caq.ContinuousActionQ`` (which sets the attributes below)."""

    if TYPE_CHECKING:
        policy: ITPMPolicy
        receptive_field: float
        _ep_metric_buffers: dict[str, deque]
        _tiny_map_warned: bool
        _n_units_at_dump: int
        _td_abs_sum: float
        _td_count: int

    def _record_episode(self, info: dict[str, Any]) -> None:
        episode = info.get("episode") or {}
        for key in EPISODE_METRICS:
            value = episode.get(key, info.get(key))
            if value is not None:
                buffer = self._ep_metric_buffers.setdefault(key, deque(maxlen=self._stats_window_size))
                buffer.append(float(value))

    def _end_episodes(self, ended: list[dict[str, Any]], log_interval: int) -> bool:
        # the episodes that ended in the last step (their envs' last infos): counted, their metrics recorded,
        # the logs written every log_interval episodes; returns whether the logs were written
        dumped = False
        for info in ended:
            self._episode_num += 1
            self._record_episode(info)
            if log_interval is not None and log_interval > 0 and self._episode_num % log_interval == 0:
                self.dump_logs()
                dumped = True
        return dumped

    def _warn_if_tiny_map(self) -> None:
        n_units = self.policy.itpm.n_units
        if self.num_timesteps >= TINY_MAP_STEPS and n_units < TINY_MAP_UNITS and not self._tiny_map_warned:
            self._tiny_map_warned = True
            warnings.warn(
                f"the map has only {n_units} units after {self.num_timesteps} steps: with receptive_field="
                f"{self.receptive_field} nearly every situation falls into the same few receptive fields, so "
                "the map cannot tell situations apart. Measure it in comparable units "
                "(observation_scale='bounds') or use a smaller receptive_field",
                UserWarning,
                stacklevel=3,
            )

    def dump_logs(self) -> None:
        """Write the logs: episode statistics, the map's size, the TD error, ρ, α and the speed."""
        time_elapsed = max((time.time_ns() - self.start_time) / 1e9, sys.float_info.epsilon)
        fps = int((self.num_timesteps - self._num_timesteps_at_start) / time_elapsed)
        itpm = self.policy.itpm
        self.logger.record("time/episodes", self._episode_num, exclude="tensorboard")
        if self.ep_info_buffer:
            self.logger.record("rollout/ep_rew_mean", safe_mean([ep["r"] for ep in self.ep_info_buffer]))
            self.logger.record("rollout/ep_len_mean", safe_mean([ep["l"] for ep in self.ep_info_buffer]))
        for key, name in EPISODE_METRICS.items():
            if self._ep_metric_buffers.get(key):
                self.logger.record(name, safe_mean(list(self._ep_metric_buffers[key])))
        self.logger.record("itpm/n_units", itpm.n_units)
        self.logger.record("itpm/n_edges", itpm.n_edges)
        self.logger.record("itpm/mean_degree", itpm.mean_degree)
        self.logger.record("itpm/units_created", itpm.n_units - self._n_units_at_dump)
        self._n_units_at_dump = itpm.n_units
        if self._td_count:
            self.logger.record("train/td_error", self._td_abs_sum / self._td_count)
        self._td_abs_sum, self._td_count = 0.0, 0
        self.logger.record("train/avg_reward", self.policy.learner.rho)
        self.logger.record("train/learning_rate", self.lr_schedule(self._current_progress_remaining))
        self.logger.record("time/fps", fps)
        self.logger.record("time/time_elapsed", int(time_elapsed), exclude="tensorboard")
        self.logger.record("time/total_timesteps", self.num_timesteps, exclude="tensorboard")
        self.logger.dump(step=self.num_timesteps)
