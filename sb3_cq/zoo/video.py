"""``python -m sb3_cq.zoo record_video``: RL Zoo's own record_video script, on CAQ runs too.

The script is ``rl_zoo3/record_video.py`` run as ``python -m rl_zoo3.record_video`` runs it (its flags, its
``logs/<algo>/<env>_<id>/videos/`` folder, its ``final-model-<algo>-<env>-step-0-to-step-<n>.mp4`` file
names), after :func:`sb3_cq.zoo.register`. It loads with the zoo's placeholder ``custom_objects``, which
``ContinuousActionQ.load`` ignores (``sb3_cq.caq.persistence``), and encodes with SB3's
``VecVideoRecorder``, which needs moviepy.
"""

from __future__ import annotations

import importlib.util
import runpy

__all__ = ["record_video"]


def require_moviepy() -> None:
    """Fail with the extra to install when moviepy (the zoo's and SB3's video encoder) is missing.

    :raises ImportError: naming the ``zoo`` extra, which brings moviepy through rl-zoo3
    """
    if importlib.util.find_spec("moviepy") is None:
        from sb3_cq.zoo.extras import install_hint

        raise ImportError(f"recording a video needs moviepy (SB3's video encoder): {install_hint('zoo')}")


def record_video() -> None:
    """Run ``rl_zoo3.record_video`` on ``sys.argv`` (set by :func:`sb3_cq.zoo.main`)."""
    require_moviepy()
    runpy.run_module("rl_zoo3.record_video", run_name="__main__")
