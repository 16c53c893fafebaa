"""The learners of section 3 over the map (``sb3_cq.map``): TD(λ) and R-learning over M discrete actions.

- ``sb3_cq.learners.td``: ``TDLearner``, the four variants (continuous / discrete actions x discounted /
  average reward), one per-robot state per environment;
- ``sb3_cq.learners.selection``: the action-selection formulas of sections 3.1 and 3.2;
- ``sb3_cq.learners.state``: the check of a saved learner state.

Nothing is imported here: import the module you need.
"""
