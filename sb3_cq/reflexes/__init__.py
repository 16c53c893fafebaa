"""Reflexes, the contract between an environment and the learner (section 2.1: units start from them).

- ``sb3_cq.reflexes.protocol``: ``ReflexParams``, the value-object protocol every reflex follows (equality,
  hashing, ``repr`` and saving through ``get_params``); the wall-following package imports it, and it imports
  nothing of sb3-cq, so that ``sb3_cq`` never imports an environment;
- ``sb3_cq.reflexes.gym_tasks``: reflexes for Gymnasium's classic tasks (Pendulum, MountainCarContinuous,
  LunarLanderContinuous, CartPole) and ``reflex_for`` / ``shipped_reflex``.

Nothing is imported here, so that importing the protocol stays light: import the module you need, or the
public names from ``sb3_cq``.
"""
