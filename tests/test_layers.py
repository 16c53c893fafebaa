"""The layers of docs/architecture.md: the algorithm never imports the environment."""

import ast
import pathlib
import subprocess
import sys

import pytest

CORE_MODULES = [
    "sb3_cq",
    "sb3_cq.kernels",
    "sb3_cq.itpm",
    "sb3_cq.selection",
    "sb3_cq.learner_state",
    "sb3_cq.learners",
    "sb3_cq.validation",
    "sb3_cq.caq",
    "sb3_cq.reflex_protocol",
    "sb3_cq.reflexes",
    "sb3_cq.residual",
    "sb3_cq.action_grid",
]


@pytest.mark.parametrize("module", CORE_MODULES)
def test_core_does_not_import_wallfollow(module):
    # nor Box2D, the physics of LunarLander (a reflex or a wrapper for it is numpy and gymnasium only)
    code = (
        "import importlib, sys\n"
        f"importlib.import_module({module!r})\n"
        "raise SystemExit(1 if {'wallfollow', 'Box2D'} & set(sys.modules) else 0)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], check=False)
    assert result.returncode == 0, f"importing {module} imported wallfollow or Box2D"


@pytest.mark.parametrize(
    ("path", "allowed", "own"),
    [
        ("sb3_cq/kernels.py", {"numpy", "numba"}, set()),  # the compiled kernels: arrays in, numbers out
        ("sb3_cq/itpm.py", {"numpy", "sb3_cq"}, {"sb3_cq.kernels"}),  # the map runs its kernels
        ("sb3_cq/selection.py", {"numpy", "sb3_cq"}, {"sb3_cq.kernels"}),  # the 3.1/3.2 formulas, once
        ("sb3_cq/learner_state.py", {"numpy", "sb3_cq"}, {"sb3_cq.itpm"}),
        (  # the named structures (Pair, TDRule) and step 4's rule (needs_new_unit) come from the kernels
            "sb3_cq/learners.py",
            {"numpy", "sb3_cq"},
            {"sb3_cq.itpm", "sb3_cq.kernels", "sb3_cq.selection", "sb3_cq.learner_state"},
        ),
        # the reflexes' value-object protocol, shared with wallfollow.reflex: the standard library only
        ("sb3_cq/reflex_protocol.py", set(), set()),
        # never an environment package (gymnasium envs, Box2D)
        ("sb3_cq/reflexes.py", {"numpy", "sb3_cq"}, {"sb3_cq.reflex_protocol"}),
        # the reflex is passed in, or the numpy-only one sb3_cq.reflexes ships for the id: no wallfollow
        ("sb3_cq/residual.py", {"numpy", "gymnasium", "sb3_cq"}, {"sb3_cq.reflexes"}),
        # the grid wrapper takes the reflex as residual.py does, names its class under the model file's
        # import policy, and caps the grid at CAQ's limit on M
        (
            "sb3_cq/action_grid.py",
            {"numpy", "gymnasium", "sb3_cq"},
            {"sb3_cq.residual", "sb3_cq.serialization.trust", "sb3_cq.validation"},
        ),
    ],
)
def test_map_and_learners_use_only_numpy_and_numba(path, allowed, own):
    root = pathlib.Path(__file__).resolve().parents[1]
    tree = ast.parse((root / path).read_text())
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imported.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            imported.add(node.module.split(".")[0])
    third_party = imported - set(sys.stdlib_module_names) - {"__future__"}
    assert third_party <= allowed, f"{path} imports {sorted(third_party - allowed)}"
    ours = {
        node.module
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("sb3_cq")
    }
    assert ours <= own, f"{path} imports {sorted(ours - own)} (only {sorted(own)} lie below it)"


def test_only_the_map_touches_its_private_state():
    # the map owns its arrays: no other module reads or writes ``itpm._<anything>``
    root = pathlib.Path(__file__).resolve().parents[1]
    for path in sorted((root / "sb3_cq").rglob("*.py")):
        if path.name in ("itpm.py", "kernels.py"):
            continue
        text = path.read_text()
        assert "itpm._" not in text, f"{path.relative_to(root)} reaches into the map's private state"


def test_the_environment_imports_no_torch_nor_sb3():
    # wallfollow imports sb3_cq.reflex_protocol: ``import sb3_cq`` must load the algorithm lazily
    code = (
        "import sys, wallfollow\n"
        "raise SystemExit(1 if {'torch', 'stable_baselines3', 'sb3_cq.caq'} & set(sys.modules) else 0)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], check=False)
    assert result.returncode == 0, "importing wallfollow imported torch, SB3 or the algorithm"


def test_the_reflex_protocol_is_written_once():
    from wallfollow.reflex import REFLEXES

    from sb3_cq.reflex_protocol import ReflexParams
    from sb3_cq.reflexes import GymReflex

    protocol = ("__eq__", "__hash__", "__repr__", "__getstate__", "__setstate__")
    for base in (GymReflex, *REFLEXES.values()):
        assert issubclass(base, ReflexParams), base
        for cls in base.__mro__[: base.__mro__.index(ReflexParams)]:
            assert not set(protocol) & set(vars(cls)), f"{cls.__name__} writes the protocol again"
