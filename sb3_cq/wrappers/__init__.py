"""Gymnasium wrappers that fit a task to the learner: ``residual`` (learn corrections of a reflex),
``action_grid`` (a product grid of discrete actions over a Box), ``action_repeat`` (one decision for k
steps), ``reward_scale`` (an affine reward), ``failures`` (terminations read as the paper's failures).
Nothing is imported here: import the module you need, or the public names from ``sb3_cq``."""
