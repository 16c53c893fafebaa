"""The run machinery: what a run is (:mod:`~benchmarks.runner.specs`), its settings
(:mod:`~benchmarks.runner.zoo`), its agent (:mod:`~benchmarks.runner.agents`,
:mod:`~benchmarks.runner.gym_agents`, with :mod:`~benchmarks.runner.safety`'s counts on a Gymnasium task),
what it records while learning (:mod:`~benchmarks.runner.recorder`), its evaluation
(:mod:`~benchmarks.runner.evaluation`), one run end to end (:mod:`~benchmarks.runner.execution`), many
over a process pool or Ray (:mod:`~benchmarks.runner.pool`), and what a suite writes
(:mod:`~benchmarks.runner.store`, :mod:`~benchmarks.runner.machine`). It knows no suite and no report.
"""
