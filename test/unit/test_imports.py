"""The layering of src/farmbot_rosplan (issue 11, item 2), read from the source with ``ast``.

Every import counts, including those inside functions: no package but ``ros``
imports ``farmbot_rosplan.ros`` or ``farmbot_rosplan.cli``, ``ros`` does not
import ``cli``, and the graph of imports between subpackages has no cycle.
"""
import ast
from pathlib import Path
from typing import Dict, List, Set, Tuple

#: the source tree (the imported package may be catkin's devel-space shim)
ROOT = Path(__file__).resolve().parents[2] / "src" / "farmbot_rosplan"
#: (importing subpackage, imported subpackage) -> the files with such an import
Edges = Dict[Tuple[str, str], Set[str]]


def _modules():
    for path in sorted(ROOT.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        yield path, parts


def _imported(tree: ast.AST, package: Tuple[str, ...]):
    """The absolute dotted names a module's imports name (``from a import b`` gives a and a.b)."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:      # relative: level 1 is the module's own package
                base = package[:len(package) - node.level + 1]
                module = ".".join(base + ((node.module,) if node.module else ()))
            else:
                module = node.module or ""
            yield module
            yield from (f"{module}.{alias.name}" for alias in node.names)


def _subpackage(parts: Tuple[str, ...]) -> str:
    """``("ros", "common")`` -> "ros"; a top-level module (errors.py) is its own node."""
    return parts[0]


def import_edges() -> Edges:
    subpackages = {p.name for p in ROOT.iterdir() if p.is_dir() and (p / "__init__.py").is_file()}
    edges: Edges = {}
    for path, parts in _modules():
        package = ("farmbot_rosplan",) + parts[:-1]
        source = _subpackage(parts)
        for name in _imported(ast.parse(path.read_text(), str(path)), package):
            dotted = name.split(".")
            if dotted[0] != "farmbot_rosplan" or len(dotted) < 2 or dotted[1] not in subpackages:
                continue
            target = dotted[1]
            if target != source:
                edges.setdefault((source, target), set()).add(str(path.relative_to(ROOT)))
    return edges


def cycles(edges: Edges) -> List[List[str]]:
    """Every strongly connected component of more than one subpackage (Tarjan)."""
    graph: Dict[str, Set[str]] = {}
    for a, b in edges:
        graph.setdefault(a, set()).add(b)
        graph.setdefault(b, set())
    index: Dict[str, int] = {}
    low: Dict[str, int] = {}
    stack: List[str] = []
    on_stack: Set[str] = set()
    found: List[List[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def _describe(edges: Edges, pairs) -> str:
    return "\n".join(f"  {a} -> {b}: {', '.join(sorted(edges[(a, b)]))}" for a, b in sorted(pairs))


def test_the_source_tree_is_found():
    assert (ROOT / "ros" / "__init__.py").is_file() and len(list(ROOT.rglob("*.py"))) > 50


def test_the_walk_sees_imports_inside_functions_and_relative_ones():
    tree = ast.parse("def f():\n    from ..ros import common\n    import farmbot_rosplan.cli.plan\n")
    names = set(_imported(tree, ("farmbot_rosplan", "bench")))
    assert {"farmbot_rosplan.ros", "farmbot_rosplan.ros.common", "farmbot_rosplan.cli.plan"} <= names
    assert cycles({("a", "b"): {"x"}, ("b", "c"): {"y"}, ("c", "a"): {"z"}, ("c", "d"): {"w"}}) == [["a", "b", "c"]]


def test_no_core_package_imports_ros_or_cli():
    edges = import_edges()
    bad = [(a, b) for a, b in edges if b in ("ros", "cli") and a != "ros"]
    assert not bad, "packages other than ros import ros/ or cli/:\n" + _describe(edges, bad)


def test_the_ros_layer_does_not_import_the_command_lines():
    edges = import_edges()
    bad = [pair for pair in edges if pair == ("ros", "cli")]
    assert not bad, "ros/ imports cli/:\n" + _describe(edges, bad)


def test_no_import_cycles_between_subpackages():
    edges = import_edges()
    found = cycles(edges)
    graph = "\n".join(f"  {a} -> {b}" for a, b in sorted(edges))
    detail = "\n".join(f"cycle {' <-> '.join(c)}:\n" + _describe(edges, [(a, b) for a, b in edges if a in c and b in c])
                       for c in found)
    assert not found, f"import cycles between subpackages:\n{detail}\nthe whole graph:\n{graph}"
