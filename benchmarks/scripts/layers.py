"""The layers of docs/architecture.md, read from the code's imports: ``python -m benchmarks.scripts.layers``.

Every ``.py`` file of ``sb3_cq/``, ``envs/wallfollow/`` and ``benchmarks/`` is parsed (``ast``: nothing is
imported or run) for its imports of those three packages, each import classed by where it stands: at module
level (run on import), inside a function (lazy: run when the function is called) or under ``if
TYPE_CHECKING:`` (for type checkers only). ``from P import name`` is an import of the submodule ``P.name``
when there is one, else of the module that ``P``'s ``_EXPORTS`` table names for ``name`` (``sb3_cq``'s
lazily loaded public names), else of ``P`` itself.

:data:`LAYERS` is the rule: each module belongs to the layer whose longest prefix names it, and a layer may
import its own modules and the layers in its ``may_import`` (and what those may import, transitively).
:func:`violations` lists every import that breaks the rule, :func:`missing` every import of a module of
these packages that does not exist; ``tests/test_layers.py`` requires the first empty and the committed
edge list equal to a fresh one.

Written, into ``docs/images/`` (``--out``): ``layers.txt`` (the layers with their floor, modules and
third-party imports, the arrows between layers and every import between modules: the picture's source
data, compared by the test), ``layers.mmd`` (the same layers as a Mermaid flowchart) and ``layers.png``
(matplotlib). A layer's floor is one more than the highest floor it imports (floor 1 imports no other
layer); the picture draws each arrow between layers once, leaving out an arrow that a path of other arrows
already implies (the full list is in ``layers.txt``). ``--check`` writes nothing and exits 1 when the
committed ``layers.txt`` or ``layers.mmd`` differ from the code's.
"""

from __future__ import annotations

import argparse
import ast
import sys
import textwrap
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

__all__ = [
    "LAYERS",
    "Graph",
    "Import",
    "Layer",
    "build_graph",
    "main",
    "mermaid_text",
    "missing",
    "text",
    "violations",
]

ROOT = Path(__file__).resolve().parents[2]
#: Where each package's files are: its import name -> its folder under the repository's root.
SOURCES = {"sb3_cq": Path("sb3_cq"), "wallfollow": Path("envs/wallfollow"), "benchmarks": Path("benchmarks")}
OUT = Path("docs/images")
KINDS = ("module", "lazy", "typing")  # where an import stands: module level, inside a function, TYPE_CHECKING


@dataclass(frozen=True)
class Layer:
    """One layer: its modules (by prefix: a module, or a package and everything under it) and the layers
    directly below it that it may import."""

    key: str
    title: str
    prefixes: tuple[str, ...]
    may_import: tuple[str, ...] = ()
    exact: bool = False  # the prefixes name those modules only, not what lies under them


#: The layers, package by package and from the ground up (docs/architecture.md's table, in its order).
LAYERS = (
    # the environment: the simulator world, and the wall-following task on it
    Layer("world", "simulator world", ("wallfollow.world",)),
    Layer("task", "wall-following task and envs", ("wallfollow",), ("world", "protocol")),
    # the library, from the compiled kernels up
    Layer("protocol", "reflex protocol", ("sb3_cq.reflexes.protocol",)),
    Layer("kernels", "compiled kernels", ("sb3_cq.map.kernels",)),
    Layer("map", "map (ITPM)", ("sb3_cq.map",), ("kernels",)),
    Layer("learners", "learners", ("sb3_cq.learners",), ("map",)),
    Layer("checks", "input checks", ("sb3_cq.common",), ("learners",)),
    Layer("serialization", "model files", ("sb3_cq.serialization",), ("learners",)),
    Layer("reflexes", "Gymnasium reflexes", ("sb3_cq.reflexes",), ("protocol",)),
    Layer(
        "wrappers",
        "Gymnasium wrappers",
        ("sb3_cq.wrappers",),
        ("reflexes", "checks", "serialization"),
    ),
    Layer("vec_workers", "VecEnv worker guard", ("sb3_cq.caq.vec_workers",)),
    Layer(
        "algorithm",
        "SB3 algorithm and policy",
        ("sb3_cq.caq",),
        ("checks", "serialization", "reflexes", "vec_workers"),
    ),
    Layer("face", "public names (sb3_cq)", ("sb3_cq",), ("algorithm", "wrappers"), exact=True),
    Layer("callbacks", "callbacks", ("sb3_cq.tools.callbacks",)),
    Layer(
        "tools",
        "zoo glue, demo, watch",
        ("sb3_cq.zoo", "sb3_cq.tools"),
        ("face", "callbacks", "task"),
    ),
    # the benchmarks, on top of everything
    Layer(
        "bench_base",
        "benchmark paths and statistics",
        ("benchmarks", "benchmarks.paths", "benchmarks.stats"),
        exact=True,
    ),
    Layer("runner", "run machinery", ("benchmarks.runner",), ("bench_base", "tools")),
    Layer("suites", "suites", ("benchmarks.suites",), ("runner",)),
    Layer("reports", "reports", ("benchmarks.report",), ("suites",)),
    Layer(
        "suite_cli",
        "suite runner (CLI)",
        ("benchmarks.suites.run", "benchmarks.suites.__main__"),
        ("reports",),
    ),
    Layer("scripts", "one-off scripts", ("benchmarks.scripts", "benchmarks.fingerprint"), ("runner",)),
)
PACKAGE_COLOURS = {"wallfollow": "#dcefd9", "sb3_cq": "#dbe7f6", "benchmarks": "#ececec"}  # box fill
EDGE_STYLES = {"module": "-", "lazy": "--", "typing": ":"}


@dataclass(frozen=True)
class Import:
    """One import between modules of these packages: ``source`` imports ``target`` (``kind``: KINDS)."""

    source: str
    target: str
    kind: str
    line: int


@dataclass
class Graph:
    """The modules (name -> path), their imports of each other and their third-party imports (module ->
    top-level package -> the strongest kind)."""

    modules: dict[str, Path]
    imports: list[Import] = field(default_factory=list)
    unresolved: list[Import] = field(default_factory=list)
    third_party: dict[str, dict[str, str]] = field(default_factory=dict)


# --------------------------------------------------------------------------------------------- reading
def _module_name(package: str, folder: Path, path: Path) -> str:
    parts = [package, *path.relative_to(folder).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _discover(root: Path) -> dict[str, Path]:
    modules = {}
    for package, folder in SOURCES.items():
        for path in sorted((root / folder).rglob("*.py")):
            modules[_module_name(package, root / folder, path)] = path.relative_to(root)
    return modules


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _walk(node: ast.AST, kind: str = "module") -> Iterator[tuple[ast.Import | ast.ImportFrom, str]]:
    # every import statement under node with the kind of the place it stands in
    for child in ast.iter_child_nodes(node):
        if isinstance(child, ast.Import | ast.ImportFrom):
            yield child, kind
        elif isinstance(child, ast.If) and _is_type_checking(child.test):
            for part in child.body:
                yield from _walk(ast.Module(body=[part], type_ignores=[]), "typing")
            for part in child.orelse:
                yield from _walk(ast.Module(body=[part], type_ignores=[]), kind)
        elif isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
            yield from _walk(child, "typing" if kind == "typing" else "lazy")
        else:
            yield from _walk(child, kind)


def _exports(path: Path) -> dict[str, str]:
    # a package's literal ``_EXPORTS = {"Name": "module", ...}`` (PEP 562 lazy public names), if any
    for node in ast.parse(path.read_text()).body:
        target = node.target if isinstance(node, ast.AnnAssign) else None
        if isinstance(node, ast.Assign) and len(node.targets) == 1:
            target = node.targets[0]
        if isinstance(target, ast.Name) and target.id == "_EXPORTS" and isinstance(node.value, ast.Dict):
            return ast.literal_eval(node.value)
    return {}


def _absolute(module: str, node: ast.ImportFrom, package: str) -> str:
    if not node.level:
        return node.module or ""
    base = package.split(".")[: len(package.split(".")) - node.level + 1]
    return ".".join([*base, *([node.module] if node.module else [])])


def _targets(node: ast.Import | ast.ImportFrom, module: str, graph: Graph, exports: dict) -> Iterator[str]:
    # the names of what one import statement imports: a module of ours (or an unresolvable name of ours,
    # for missing()), or a third-party top-level package
    is_package = graph.modules[module].name == "__init__.py"
    if isinstance(node, ast.Import):
        for alias in node.names:
            name = alias.name
            while name not in graph.modules and "." in name and name.split(".")[0] in SOURCES:
                name = name.rsplit(".", 1)[0]  # import a.b.c of a package a.b that has no module c: a.b
            yield name if name in graph.modules else alias.name
        return
    parent = _absolute(module, node, module if is_package else module.rpartition(".")[0])
    for alias in node.names:
        child = f"{parent}.{alias.name}"
        if child in graph.modules:
            yield child
        elif alias.name in exports.get(parent, {}):
            yield exports[parent][alias.name]
        else:
            yield parent


def build_graph(root: Path = ROOT) -> Graph:
    """The import graph of the three packages' modules under ``root``."""
    graph = Graph(_discover(root))
    exports = {
        name: _exports(root / path) for name, path in graph.modules.items() if path.name == "__init__.py"
    }
    stdlib = set(sys.stdlib_module_names) | {"__future__"}
    for module, path in graph.modules.items():
        for node, kind in _walk(ast.parse((root / path).read_text(), str(path))):
            for target in _targets(node, module, graph, exports):
                top = target.split(".")[0]
                if top in stdlib or not top:
                    continue
                if top not in SOURCES:
                    held = graph.third_party.setdefault(module, {})
                    held[top] = min(held.get(top, kind), kind, key=KINDS.index)
                    continue
                found = Import(module, target, kind, node.lineno)
                if target not in graph.modules:
                    graph.unresolved.append(found)
                elif target != module:
                    graph.imports.append(found)
    graph.imports = sorted(
        set(graph.imports), key=lambda i: (i.source, i.target, KINDS.index(i.kind), i.line)
    )
    return graph


# ---------------------------------------------------------------------------------------------- the rule
LAYER_BY_KEY = {layer.key: layer for layer in LAYERS}


def layer_of(module: str) -> Layer:
    """The layer whose longest prefix names ``module``."""
    best: tuple[int, Layer] | None = None
    for layer in LAYERS:
        for prefix in layer.prefixes:
            if module == prefix or (not layer.exact and module.startswith(prefix + ".")):
                if best is None or len(prefix) > best[0]:
                    best = (len(prefix), layer)
    if best is None:
        raise LookupError(f"{module} is in no layer of benchmarks/scripts/layers.py: add it to LAYERS")
    return best[1]


def allowed(key: str) -> set[str]:
    """The layers that layer ``key`` may import: its ``may_import``, transitively."""
    seen: set[str] = set()
    todo = list(LAYER_BY_KEY[key].may_import)
    while todo:
        below = todo.pop()
        if below not in seen:
            seen.add(below)
            todo.extend(LAYER_BY_KEY[below].may_import)
    return seen


def violations(graph: Graph) -> list[Import]:
    """The imports from a layer to one it may not import (a lower layer importing a higher one, or two
    stacks that must not meet), of every kind."""
    return [
        i
        for i in graph.imports
        if layer_of(i.target) is not layer_of(i.source)
        and layer_of(i.target).key not in allowed(layer_of(i.source).key)
    ]


def missing(graph: Graph) -> list[Import]:
    """The imports of a module of these packages that does not exist."""
    return list(graph.unresolved)


def layer_edges(graph: Graph) -> dict[tuple[str, str], str]:
    """(importing layer, imported layer) -> the strongest kind of import between their modules."""
    edges: dict[tuple[str, str], str] = {}
    for i in graph.imports:
        pair = (layer_of(i.source).key, layer_of(i.target).key)
        if pair[0] != pair[1]:
            edges[pair] = min(edges.get(pair, i.kind), i.kind, key=KINDS.index)
    return edges


def floors(edges: Iterable[tuple[str, str]]) -> dict[str, int]:
    """Each layer's floor: 1 for a layer that imports no other, else one more than the highest it imports."""
    below: dict[str, set[str]] = {layer.key: set() for layer in LAYERS}
    for source, target in edges:
        below[source].add(target)
    floor: dict[str, int] = {}

    def visit(key: str, path: tuple[str, ...]) -> int:
        if key in path:
            raise ValueError(f"the layers import each other in a circle: {' -> '.join((*path, key))}")
        if key not in floor:
            floor[key] = 1 + max((visit(b, (*path, key)) for b in below[key]), default=0)
        return floor[key]

    for layer in LAYERS:
        visit(layer.key, ())
    return floor


def drawn_edges(edges: dict[tuple[str, str], str]) -> dict[tuple[str, str], str]:
    """The arrows to draw: every edge but those that a path of two or more other edges already implies."""
    below: dict[str, set[str]] = {}
    for source, target in edges:
        below.setdefault(source, set()).add(target)

    def reaches(start: str, goal: str, skip: tuple[str, str]) -> bool:
        todo, seen = [start], set()
        while todo:
            key = todo.pop()
            for nxt in below.get(key, ()):
                if (key, nxt) == skip or nxt in seen:
                    continue
                if nxt == goal:
                    return True
                seen.add(nxt)
                todo.append(nxt)
        return False

    return {pair: kind for pair, kind in edges.items() if not reaches(pair[0], pair[1], pair)}


# ---------------------------------------------------------------------------------------------- writing
def _package(layer: Layer) -> str:
    return layer.prefixes[0].split(".")[0]


def members(graph: Graph) -> dict[str, list[str]]:
    """Each layer's modules, in name order."""
    found: dict[str, list[str]] = {layer.key: [] for layer in LAYERS}
    for module in sorted(graph.modules):
        found[layer_of(module).key].append(module)
    return found


def text(graph: Graph) -> str:
    """The picture's source data as text (``docs/images/layers.txt``)."""
    edges = layer_edges(graph)
    floor = floors(edges)
    held = members(graph)
    lines = [
        "# The layers of docs/architecture.md, from the code's imports: python -m benchmarks.scripts.layers",
        "# (kinds: module = at module level, lazy = inside a function, typing = under TYPE_CHECKING)",
        "",
        "## layers (floor, key, title; may import; its modules with their third-party imports)",
    ]
    for layer in sorted(LAYERS, key=lambda item: (floor[item.key], LAYERS.index(item))):
        lines.append(
            f"{floor[layer.key]} {layer.key}: {layer.title}; may import: {', '.join(layer.may_import) or '-'}"
        )
        for module in held[layer.key]:
            third = graph.third_party.get(module, {})
            names = ", ".join(
                f"{top}" if kind == "module" else f"{top} ({kind})" for top, kind in sorted(third.items())
            )
            lines.append(f"    {module} [{graph.modules[module].as_posix()}]{': ' + names if names else ''}")
    lines += ["", "## arrows between layers (importing -> imported: the strongest kind)"]
    lines += [f"{a} -> {b}: {kind}" for (a, b), kind in sorted(edges.items())]
    lines += ["", "## imports between modules (importing -> imported: kind, line)"]
    lines += [f"{i.source} -> {i.target}: {i.kind}, line {i.line}" for i in graph.imports]
    lines += ["", "## imports of modules that do not exist"]
    lines += [f"{i.source} -> {i.target}: {i.kind}, line {i.line}" for i in missing(graph)] or ["(none)"]
    return "\n".join(lines) + "\n"


def mermaid_text(graph: Graph) -> str:
    """The layers as a Mermaid flowchart (``docs/images/layers.mmd``): a subgraph per package, the drawn
    arrows (dashed: lazy or TYPE_CHECKING imports only)."""
    edges = drawn_edges(layer_edges(graph))
    lines = [
        "%% The layers of docs/architecture.md: python -m benchmarks.scripts.layers writes this file",
        "flowchart BT",
    ]
    for package in SOURCES:
        lines.append(f"    subgraph {package}")
        for layer in LAYERS:
            if _package(layer) == package:
                lines.append(f'        {layer.key}["{layer.title}"]')
        lines.append("    end")
    for (a, b), kind in sorted(edges.items()):
        lines.append(f"    {a} {'-->' if kind == 'module' else '-.->'} {b}")
    return "\n".join(lines) + "\n"


def box_lines(graph: Graph, modules: list[str], width: int = 38) -> list[str]:
    """A layer's files as its box lists them: one line per folder (``folder/: a, b, c``), wrapped."""
    folders: dict[str, list[str]] = {}
    for module in modules:
        path = graph.modules[module]
        folders.setdefault(f"{path.parent.as_posix()}/", []).append(path.stem)
    lines = []
    for folder, stems in folders.items():
        lines += textwrap.wrap(f"{folder}: {', '.join(stems)}", width, subsequent_indent="  ")
    return lines


def _x_positions(
    floor: dict[str, int], edges: Iterable[tuple[str, str]], widths: dict[str, float]
) -> dict[str, float]:
    # the centre of each layer's box: floor 1 side by side in the declared order; each higher floor's boxes
    # over the mean centre of what they import, in that order, pushed apart where they would overlap
    gap = 0.45
    below: dict[str, list[str]] = {}
    for source, target in edges:
        below.setdefault(source, []).append(target)
    centre: dict[str, float] = {}
    for level in range(1, max(floor.values()) + 1):
        keys = [layer.key for layer in LAYERS if floor[layer.key] == level]
        wish = {
            key: sum(centre[b] for b in below[key]) / len(below[key]) if below.get(key) else 0.0
            for key in keys
        }
        keys.sort(key=lambda key: (wish[key], LAYERS.index(LAYER_BY_KEY[key])) if level > 1 else 0)
        x, placed = 0.0, {}
        for key in keys:  # side by side, then shifted so that the row's centre is the mean wish
            placed[key] = x + widths[key] / 2
            x += widths[key] + gap
        shift = sum(wish.values()) / len(keys) - sum(placed.values()) / len(keys) if level > 1 else 0.0
        for k, key in enumerate(keys):  # keep each box as near its wish as its neighbours allow
            lo = placed[key] + shift
            if k and lo - widths[key] / 2 < centre[keys[k - 1]] + widths[keys[k - 1]] / 2 + gap:
                lo = centre[keys[k - 1]] + (widths[keys[k - 1]] + widths[key]) / 2 + gap
            centre[key] = max(lo, wish[key]) if level > 1 and k == 0 else lo
    return centre


def draw(graph: Graph, path: Path) -> None:
    """The layers as a picture (PNG): floors from the ground up, a box per layer listing its files, the arrows
    of ``drawn_edges`` (solid: a module-level import; dashed: in functions only; dotted: TYPE_CHECKING)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch, Patch

    edges = layer_edges(graph)
    arrows = drawn_edges(edges)
    floor = floors(edges)
    held = members(graph)
    text_of = {key: box_lines(graph, modules) for key, modules in held.items()}
    char_w, line_h, title_h, pad = 0.082, 0.15, 0.26, 0.12  # [inch] at the fonts below
    widths = {
        layer.key: 2 * pad
        + max(len(layer.title) * char_w * 1.25, *(len(t) * char_w for t in text_of[layer.key]))
        for layer in LAYERS
    }
    heights = {key: 2 * pad + title_h + line_h * len(lines) for key, lines in text_of.items()}
    centre = _x_positions(floor, arrows, widths)
    top = max(floor.values())
    row_h = {lvl: max(heights[k] for k in floor if floor[k] == lvl) for lvl in range(1, top + 1)}
    base, y = {}, 0.0
    for lvl in range(1, top + 1):
        base[lvl] = y
        y += row_h[lvl] + 0.55
    boxes = {
        key: (
            centre[key] - widths[key] / 2,
            base[floor[key]] + row_h[floor[key]] - heights[key],
            widths[key],
            heights[key],
        )
        for key in floor
    }
    left = min(b[0] for b in boxes.values()) - 0.9
    right = max(b[0] + b[2] for b in boxes.values()) + 0.2
    fig = plt.figure(figsize=(right - left, y + 0.5))
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_xlim(left, right)
    ax.set_ylim(-0.2, y + 0.3)
    ax.set_axis_off()
    for lvl in range(1, top + 1):
        ax.text(left + 0.1, base[lvl] + row_h[lvl] - pad, f"floor {lvl}", va="top", fontsize=8, color="#888")

    def ports(key: str, others: list[str]) -> dict[str, float]:
        # where each arrow meets the box: spread over its middle 70 %, in the order of the other ends
        x0, _, w, _ = boxes[key]
        order = sorted(others, key=lambda other: centre[other])
        return {
            other: x0 + w * (0.5 if len(order) == 1 else 0.15 + 0.7 * k / (len(order) - 1))
            for k, other in enumerate(order)
        }

    out_ports = {key: ports(key, [b for a, b in arrows if a == key]) for key in floor}
    in_ports = {key: ports(key, [a for a, b in arrows if b == key]) for key in floor}
    for (a, b), kind in sorted(arrows.items()):
        _, ya, _, _ = boxes[a]
        _, yb, _, hb = boxes[b]
        ax.add_patch(
            FancyArrowPatch(
                (out_ports[a][b], ya), (in_ports[b][a], yb + hb), arrowstyle="-|>", mutation_scale=11,
                linestyle=EDGE_STYLES[kind], linewidth=1.0, color="#555", shrinkA=1, shrinkB=1, zorder=1,
            )
        )  # fmt: skip
    for layer in LAYERS:
        x0, y0, w, h = boxes[layer.key]
        ax.add_patch(
            FancyBboxPatch(
                (x0, y0), w, h, boxstyle="round,pad=0,rounding_size=0.08", linewidth=0.9,
                facecolor=PACKAGE_COLOURS[_package(layer)], edgecolor="#666", zorder=2,
            )
        )  # fmt: skip
        ax.text(x0 + pad, y0 + h - pad, layer.title, va="top", fontsize=9, weight="bold", zorder=3)
        for k, line in enumerate(text_of[layer.key]):
            ax.text(
                x0 + pad, y0 + h - pad - title_h - line_h * k, line, va="top", fontsize=7,
                family="monospace", color="#333", zorder=3,
            )  # fmt: skip
    legend = [Patch(facecolor=PACKAGE_COLOURS[p], edgecolor="#666", label=f"{p}") for p in SOURCES]
    legend += [
        Line2D([], [], color="#555", linestyle=EDGE_STYLES[kind], label=label)
        for kind, label in (
            ("module", "imports"),
            ("lazy", "imports in functions only"),
            ("typing", "TYPE_CHECKING"),
        )
    ]
    ax.legend(handles=legend, loc="upper right", fontsize=8, frameon=False)
    ax.text(
        left + 0.1, y + 0.2, "The layers (python -m benchmarks.scripts.layers): an arrow is an import;\n"
        "one that a path of other arrows implies is left out (docs/images/layers.txt lists all)",
        va="top", fontsize=9,
    )  # fmt: skip
    fig.savefig(path, dpi=100, metadata={"Software": None})
    plt.close(fig)


# -------------------------------------------------------------------------------------------------- CLI
def main(argv: list[str] | None = None) -> int:
    """Write ``layers.txt``, ``layers.mmd`` and ``layers.png`` (``--check``: compare the first two)."""
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.scripts.layers", description=__doc__.split("\n")[0]
    )
    parser.add_argument(
        "--out", type=Path, default=ROOT / OUT, help="folder of the three files (docs/images)"
    )
    parser.add_argument(
        "--check", action="store_true", help="write nothing; exit 1 if the committed text differs"
    )
    args = parser.parse_args(argv)
    graph = build_graph(ROOT)
    for bad in violations(graph):
        print(f"layer rule broken: {bad.source} ({layer_of(bad.source).key}) imports {bad.target} "
              f"({layer_of(bad.target).key}), {bad.kind}, line {bad.line}", file=sys.stderr)  # fmt: skip
    for bad in missing(graph):
        print(
            f"no such module: {bad.source} imports {bad.target}, {bad.kind}, line {bad.line}", file=sys.stderr
        )
    files = {"layers.txt": text(graph), "layers.mmd": mermaid_text(graph)}
    if args.check:
        stale = [
            name
            for name, body in files.items()
            if not (args.out / name).is_file() or (args.out / name).read_text() != body
        ]
        for name in stale:
            print(f"{args.out / name} is stale: run python -m benchmarks.scripts.layers", file=sys.stderr)
        return 1 if stale else 0
    args.out.mkdir(parents=True, exist_ok=True)
    for name, body in files.items():
        (args.out / name).write_text(body)
    draw(graph, args.out / "layers.png")
    for name in (*files, "layers.png"):
        print(args.out / name)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
