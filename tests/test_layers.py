"""The layers of docs/architecture.md: the algorithm never imports the environment."""

import ast
import pathlib
import subprocess
import sys

import pytest

CORE_MODULES = [
    "sb3_cq",
    "sb3_cq.map.kernels",
    "sb3_cq.map.itpm",
    "sb3_cq.learners.selection",
    "sb3_cq.learners.replay",
    "sb3_cq.learners.state",
    "sb3_cq.learners.td",
    "sb3_cq.common.validation",
    "sb3_cq.caq",
    "sb3_cq.reflexes.protocol",
    "sb3_cq.reflexes.gym_tasks",
    "sb3_cq.wrappers.residual",
    "sb3_cq.wrappers.action_grid",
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


def _runtime_nodes(tree: ast.AST):
    # every node but those under ``if TYPE_CHECKING:`` (imports for the type checker, never run)
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
            continue
        yield node
        yield from _runtime_nodes(node)


@pytest.mark.parametrize(
    ("path", "allowed", "own"),
    [
        ("sb3_cq/map/kernels.py", {"numpy", "numba"}, set()),  # the compiled kernels: arrays in, numbers out
        # the map runs its kernels within its limits (``from sb3_cq.map import limits``: the package, then it)
        (
            "sb3_cq/map/itpm.py",
            {"numpy", "numba", "sb3_cq"},  # numba: the compiled step typed once (numba.typeof)
            {"sb3_cq.map", "sb3_cq.map.kernels", "sb3_cq.map.limits"},
        ),
        ("sb3_cq/map/limits.py", {"numpy", "sb3_cq"}, {"sb3_cq.map.kernels"}),  # the arrays it checks
        (
            "sb3_cq/learners/selection.py",
            {"numpy", "sb3_cq"},
            {"sb3_cq.map.kernels"},
        ),  # the 3.1/3.2 formulas, once
        # replay (Lin 1992): a kernel of its own on the map's arrays
        ("sb3_cq/learners/replay.py", {"numpy", "numba", "sb3_cq"}, {"sb3_cq.map.kernels"}),
        (  # neighbor_smoothing's calls: the blends' formulas are the map's kernels
            "sb3_cq/learners/smoothing.py",
            {"numpy", "sb3_cq"},
            {"sb3_cq.map.kernels", "sb3_cq.learners.selection"},
        ),
        (  # reflex_advice's calls: selection on Q + Φ with the 3.1/3.2 formulas
            "sb3_cq/learners/advice.py",
            {"numpy", "sb3_cq"},
            {"sb3_cq.map.kernels", "sb3_cq.learners.parts", "sb3_cq.learners.selection"},
        ),
        ("sb3_cq/learners/parts.py", set(), set()),  # the mixins' annotations: nothing at run time
        (  # reflex_as_action's selection over the M actions and R, with the 3.1/3.2 formulas
            "sb3_cq/learners/reflex_column.py",
            {"numpy", "sb3_cq"},
            {"sb3_cq.map.kernels", "sb3_cq.learners.parts", "sb3_cq.learners.selection"},
        ),
        (  # the plain step 5 (and with the count bonus): the 3.1/3.2 formulas and the bonus's kernel
            "sb3_cq/learners/unit_selection.py",
            {"numpy", "sb3_cq"},
            {"sb3_cq.map.kernels", "sb3_cq.learners.parts", "sb3_cq.learners.selection"},
        ),
        (  # predict's greedy actions: the 3.1/3.2 formulas and the fields' radii
            "sb3_cq/learners/greedy.py",
            {"numpy", "sb3_cq"},
            {"sb3_cq.learners.fields", "sb3_cq.learners.selection"},
        ),
        ("sb3_cq/learners/fields.py", {"numpy"}, set()),  # failure_field's radii: numpy alone
        (
            "sb3_cq/learners/state.py",
            {"numpy", "sb3_cq"},
            {"sb3_cq.map.kernels", "sb3_cq.map.limits", "sb3_cq.learners.replay"},
        ),
        (  # the named structures (Pair, TDRule) and step 4's rule (needs_new_unit) come from the kernels
            "sb3_cq/learners/td.py",
            {"numpy", "sb3_cq"},
            {
                "sb3_cq.map.itpm",
                "sb3_cq.map.kernels",
                "sb3_cq.map.limits",
                "sb3_cq.learners.advice",
                "sb3_cq.learners.fields",
                "sb3_cq.learners.greedy",
                "sb3_cq.learners.reflex_column",
                "sb3_cq.learners.replay",
                "sb3_cq.learners.robot",
                "sb3_cq.learners.selection",
                "sb3_cq.learners.smoothing",
                "sb3_cq.learners.state",
                "sb3_cq.learners.unit_selection",
            },
        ),
        # the reflexes' value-object protocol, shared with wallfollow.reflex: the standard library only
        ("sb3_cq/reflexes/protocol.py", set(), set()),
        # never an environment package (gymnasium envs, Box2D)
        ("sb3_cq/reflexes/gym_tasks.py", {"numpy", "sb3_cq"}, {"sb3_cq.reflexes.protocol"}),
        # the reflex is passed in, or the numpy-only one reflexes.gym_tasks ships for the id: no wallfollow
        ("sb3_cq/wrappers/residual.py", {"numpy", "gymnasium", "sb3_cq"}, {"sb3_cq.reflexes.gym_tasks"}),
        # the grid wrapper takes the reflex as residual.py does, names its class under the model file's
        # import policy, and caps the grid at CAQ's limit on M
        (
            "sb3_cq/wrappers/action_grid.py",
            {"numpy", "gymnasium", "sb3_cq"},
            {"sb3_cq.wrappers.residual", "sb3_cq.serialization.trust", "sb3_cq.common.validation"},
        ),
    ],
)
def test_map_and_learners_use_only_numpy_and_numba(path, allowed, own):
    root = pathlib.Path(__file__).resolve().parents[1]
    tree = ast.parse((root / path).read_text())
    imported = set()
    for node in _runtime_nodes(tree):
        if isinstance(node, ast.Import):
            imported.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            imported.add(node.module.split(".")[0])
    third_party = imported - set(sys.stdlib_module_names) - {"__future__"}
    assert third_party <= allowed, f"{path} imports {sorted(third_party - allowed)}"
    ours = {
        node.module
        for node in _runtime_nodes(tree)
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
    # wallfollow imports sb3_cq.reflexes.protocol: ``import sb3_cq`` must load the algorithm lazily
    code = (
        "import sys, wallfollow\n"
        "raise SystemExit(1 if {'torch', 'stable_baselines3', 'sb3_cq.caq'} & set(sys.modules) else 0)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], check=False)
    assert result.returncode == 0, "importing wallfollow imported torch, SB3 or the algorithm"


def test_the_reflex_protocol_is_written_once():
    from wallfollow.reflex import REFLEXES

    from sb3_cq.reflexes.gym_tasks import GymReflex
    from sb3_cq.reflexes.protocol import ReflexParams

    protocol = ("__eq__", "__hash__", "__repr__", "__getstate__", "__setstate__")
    for base in (GymReflex, *REFLEXES.values()):
        assert issubclass(base, ReflexParams), base
        for cls in base.__mro__[: base.__mro__.index(ReflexParams)]:
            assert not set(protocol) & set(vars(cls)), f"{cls.__name__} writes the protocol again"


# ------------------------------------------------------------------ the layers picture (docs/images/)
# benchmarks/scripts/layers.py reads every import of sb3_cq/, envs/wallfollow/ and benchmarks/ with ast and
# holds them against its LAYERS; docs/architecture.md embeds the picture it draws.


def _layers():
    from benchmarks.scripts import layers

    return layers


def test_no_import_runs_from_a_layer_to_one_it_may_not_import():
    layers = _layers()
    broken = layers.violations(layers.build_graph())
    assert broken == [], "\n".join(f"{i.source} -> {i.target} ({i.kind}, line {i.line})" for i in broken)


def test_the_layer_rule_catches_an_upward_import_and_the_stacks_meeting():
    layers = _layers()
    graph = layers.build_graph()
    graph.imports = [
        layers.Import(
            "sb3_cq.map.kernels", "sb3_cq.caq.caq", "lazy", 1
        ),  # the ground importing the algorithm
        layers.Import("sb3_cq.learners.td", "wallfollow.env", "typing", 1),  # the algorithm importing the env
        layers.Import("wallfollow.env", "sb3_cq.map.itpm", "module", 1),  # the env importing the map
        layers.Import("sb3_cq.zoo", "wallfollow.env", "lazy", 1),  # allowed: the top glue registers the ids
    ]
    assert [(i.source, i.target) for i in layers.violations(graph)] == [
        ("sb3_cq.map.kernels", "sb3_cq.caq.caq"),
        ("sb3_cq.learners.td", "wallfollow.env"),
        ("wallfollow.env", "sb3_cq.map.itpm"),
    ]


def test_every_module_is_in_a_layer_and_the_layers_form_no_circle():
    layers = _layers()
    graph = layers.build_graph()
    for module in graph.modules:
        layers.layer_of(module)  # raises, naming the module, for one no layer holds
    declared = [(layer.key, below) for layer in layers.LAYERS for below in layer.may_import]
    assert set(layers.floors(declared)) == {layer.key for layer in layers.LAYERS}  # raises on a circle
    with pytest.raises(LookupError):
        layers.layer_of("sb3_cq.a_module_no_layer_holds")  # the face is sb3_cq/__init__ only


def test_every_import_of_ours_names_a_module_that_exists():
    layers = _layers()
    assert layers.missing(layers.build_graph()) == []


def test_the_committed_picture_data_is_the_codes():
    # the PNG is drawn from exactly this data: python -m benchmarks.scripts.layers rewrites all three files
    layers = _layers()
    graph = layers.build_graph()
    images = pathlib.Path(__file__).resolve().parents[1] / "docs" / "images"
    assert (images / "layers.txt").read_text() == layers.text(graph), (
        "run python -m benchmarks.scripts.layers"
    )
    assert (images / "layers.mmd").read_text() == layers.mermaid_text(graph)
    assert (images / "layers.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_imports_are_read_with_where_they_stand(tmp_path):
    layers = _layers()
    files = {
        "sb3_cq/__init__.py": '_EXPORTS = {"ContinuousActionQ": "sb3_cq.caq.caq"}\n',
        "sb3_cq/map/kernels.py": "import numpy as np\n",
        "sb3_cq/map/__init__.py": "",
        "sb3_cq/map/itpm.py": "from sb3_cq.map import kernels\n",
        "sb3_cq/caq/__init__.py": "",
        "sb3_cq/caq/caq.py": (
            "from typing import TYPE_CHECKING\nimport sb3_cq.map.itpm\n"
            "if TYPE_CHECKING:\n    from sb3_cq.caq.policies import X\n"
            "def f():\n    from sb3_cq.reflexes.gym_tasks import R\n    import torch\n"
        ),
        "envs/wallfollow/__init__.py": "",
        "benchmarks/__init__.py": "",
        "benchmarks/run.py": "from sb3_cq import ContinuousActionQ\nfrom benchmarks.gone import x\n",
    }
    for name, body in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(body)
    graph = layers.build_graph(tmp_path)
    assert {(i.source, i.target, i.kind) for i in graph.imports} == {
        ("sb3_cq.map.itpm", "sb3_cq.map.kernels", "module"),  # from a package, a submodule
        ("sb3_cq.caq.caq", "sb3_cq.map.itpm", "module"),
        ("benchmarks.run", "sb3_cq.caq.caq", "module"),  # a lazy public name, through _EXPORTS
    }
    assert {(i.source, i.target, i.kind) for i in graph.unresolved} == {
        ("sb3_cq.caq.caq", "sb3_cq.caq.policies", "typing"),
        ("sb3_cq.caq.caq", "sb3_cq.reflexes.gym_tasks", "lazy"),
        ("benchmarks.run", "benchmarks.gone", "module"),
    }
    assert graph.third_party == {
        "sb3_cq.map.kernels": {"numpy": "module"},
        "sb3_cq.caq.caq": {"torch": "lazy"},
    }


def test_the_architecture_page_shows_the_picture_and_names_every_layer():
    layers = _layers()
    page = (pathlib.Path(__file__).resolve().parents[1] / "docs" / "architecture.md").read_text()
    assert "images/layers.png" in page
    for layer in layers.LAYERS:
        assert layer.title in page, f"docs/architecture.md does not name the layer {layer.title!r}"


def test_the_architecture_page_gives_the_constructors_signature():
    # every argument of ContinuousActionQ.__init__, in order, with its default, as the code has it (ast)
    root = pathlib.Path(__file__).resolve().parents[1]
    tree = ast.parse((root / "sb3_cq" / "caq" / "caq.py").read_text())
    cls = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "ContinuousActionQ")
    init = next(n for n in cls.body if isinstance(n, ast.FunctionDef) and n.name == "__init__")
    names = [a.arg for a in init.args.args[1:]]
    defaults = [ast.unparse(d).replace("'", '"') for d in init.args.defaults]
    code = ", ".join(f"{name}={default}" for name, default in zip(names, defaults, strict=True))
    page = (root / "docs" / "architecture.md").read_text()
    written = page.split("- `ContinuousActionQ(", 1)[1].split(")`.", 1)[0]
    assert " ".join(written.split()) == code
