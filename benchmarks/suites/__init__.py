"""The suites: what runs. ``paper`` (:mod:`~benchmarks.suites.paper`), ``baselines``
(:mod:`~benchmarks.suites.baselines`), ``gym-tasks`` (:mod:`~benchmarks.suites.gym_tasks`), and their
miniatures ``quick`` and ``gym-quick``; :mod:`~benchmarks.suites.run` runs one by name
(``python -m benchmarks.suites SUITE``), :mod:`~benchmarks.suites.frozen` from an exported commit.
"""
