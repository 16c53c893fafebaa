"""One-off benchmark scripts, each ``python -m benchmarks.scripts.<name>``, each writing (or printing) the
figures it measured, most of them into ``benchmarks/results/``: the reflexes' calibration
(``reflex_calibration``, ``reflex_baseline``, ``gym_reflexes``), the tuning (``regime``, ``tune_caq``,
``tune_gym``, ``learning_check``, ``sensitivity``), the speed (``env_speed``, ``learn_speed``,
``multi_env``, ``long_run``) and the action-repeat evidence (``action_gap``).
"""
