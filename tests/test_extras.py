"""A missing optional dependency is named by the extra that installs it, where it is needed."""

from __future__ import annotations

import sys

import pytest

import sb3_cq.zoo
from sb3_cq.tools import demo
from sb3_cq.zoo import extras, main, video


def test_a_box2d_env_without_box2d_names_the_box2d_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "Box2D", None)  # import Box2D now raises ImportError
    with pytest.raises(SystemExit, match=r"LunarLanderContinuous-v3 needs Box2D: install the 'box2d' extra"):
        main(["train", "--algo", "caq", "--env", "LunarLanderContinuous-v3", "-n", "10"])


def test_other_env_ids_do_not_need_box2d(monkeypatch):
    monkeypatch.setitem(sys.modules, "Box2D", None)
    extras.check_box2d(["--algo", "caq", "--env", "Pendulum-v1"])
    extras.check_box2d(["--algo", "caq"])  # the zoo's default env


def test_the_zoo_route_without_rl_zoo3_names_the_zoo_extra(monkeypatch):
    monkeypatch.setattr(sb3_cq.zoo, "_registered", False)
    monkeypatch.setitem(sys.modules, "rl_zoo3", None)
    with pytest.raises(ImportError, match=r"install the 'zoo' extra"):
        sb3_cq.zoo.register()


def test_record_video_without_moviepy_names_the_zoo_extra(monkeypatch):
    monkeypatch.setattr(video.importlib.util, "find_spec", lambda name: None)
    with pytest.raises(ImportError, match=r"moviepy .*install the 'zoo' extra"):
        video.record_video()


def test_the_demo_without_imageio_names_the_render_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio", None)
    monkeypatch.setitem(sys.modules, "imageio.v3", None)
    with pytest.raises(SystemExit, match=r"install the 'render' extra"):
        demo.main(["--steps", "10", "--no-progress"])
