"""The bounds a model file must respect to be read, and the age of a stale temporary file.

They are read at call time, so a caller may raise one (``sb3_cq.serialization.MAX_UNCOMPRESSED_BYTES = ...``
for a huge map): setting the name on the package sets it here.
"""

from __future__ import annotations

__all__ = [
    "MAX_DATA_VALUES",
    "MAX_ENTRY_BYTES",
    "MAX_NESTING",
    "MAX_OTHER_ENTRY_BYTES",
    "MAX_UNCOMPRESSED_BYTES",
    "STALE_TEMPORARY_SECONDS",
]

# [s] a save removes the temporary files of the same target older than this (left by a killed save)
STALE_TEMPORARY_SECONDS = 60.0
MAX_UNCOMPRESSED_BYTES = 8 * 2**30  # [bytes] refuse files that would inflate to more (raise it for huge maps)
# [bytes] the most each small entry may inflate to (the map's tensors, in policy.pth, have only the total
# limit above): the JSON ``data`` of a model is a few KB, its parsed form a few times more
MAX_ENTRY_BYTES: dict[str, int] = {
    "data": 4 * 2**20,
    "sb3_cq_format.json": 2**20,
    "_stable_baselines3_version": 2**10,
    "system_info.txt": 2**20,
    "pytorch_variables.pth": 2**20,
}
MAX_OTHER_ENTRY_BYTES = 2**20  # [bytes] any other entry that is not a .pth tensor entry
MAX_NESTING = 32  # levels of JSON arrays/objects in ``data`` (a model's own are at most 6 deep)
MAX_DATA_VALUES = 2**17  # JSON values in ``data`` (a model's own: ~10 per episode of the stats window)
