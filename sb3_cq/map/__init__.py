"""The incremental topology preserving map of section 2 (numpy and numba only: no SB3, no torch).

- ``sb3_cq.map.kernels``: the compiled kernels and the named structures they take (``MapArrays``, ``Pair``,
  ``MapRules``, ``TDRule``);
- ``sb3_cq.map.itpm``: ``ITPM``, the map that owns those arrays (units, edges, the self-organising rules);
- ``sb3_cq.map.limits``: the limits on a map's size and the check of a saved map state.

Nothing is imported here: import the module you need.
"""
