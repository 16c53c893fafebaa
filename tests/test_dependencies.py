"""The declared dependency set: stock RL Zoo, its plots and rliable import in the environment we install."""

from __future__ import annotations

import importlib.metadata
import subprocess
import sys
import tomllib
from pathlib import Path

from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[1]


def _extra(name: str) -> list[Requirement]:
    with open(ROOT / "pyproject.toml", "rb") as file:
        project = tomllib.load(file)["project"]
    return [Requirement(text) for text in project["optional-dependencies"][name]]


def test_the_zoo_extra_takes_rl_zoo3s_own_plots_extra():
    zoo = {req.name: req for req in _extra("zoo")}
    assert "plots" in zoo["rl-zoo3"].extras


def test_installed_packages_meet_rl_zoo3s_plots_extra():
    # rl-zoo3's METADATA: seaborn, rliable~=1.2.0, scipy~=1.10, pandas>=2.2,<3 (pandas 3 breaks arch 7)
    plots = [
        Requirement(text)
        for text in importlib.metadata.requires("rl_zoo3") or []
        if Requirement(text).marker is not None and Requirement(text).marker.evaluate({"extra": "plots"})
    ]
    assert {req.name for req in plots} >= {"pandas", "rliable"}
    for req in plots:
        installed = importlib.metadata.version(req.name)
        assert req.specifier.contains(installed, prereleases=True), f"{req.name} {installed} is not {req}"


def test_the_benchmarks_extra_bounds_pandas_as_the_zoo_does():
    (pandas,) = (req for req in _extra("benchmarks") if req.name == "pandas")
    assert not pandas.specifier.contains("3.0") and pandas.specifier.contains("2.3.3")


def test_rliable_and_the_stock_zoo_commands_import_without_a_warning():
    # rl_zoo3.cli imports train, enjoy and the plots (which import rliable when it is installed)
    code = "import sys, rliable.library, rl_zoo3.cli; assert sys.modules['rl_zoo3.plots.plot_from_file'].rly"
    done = subprocess.run(
        [sys.executable, "-W", "error::UserWarning", "-c", code], capture_output=True, text=True, timeout=1800
    )
    assert done.returncode == 0, done.stderr
