"""The layering of src/farmbot_rosplan (issue 11, item 2), read from the source with ``ast``.

Every import counts, including those inside functions: no package but ``ros``
imports ``farmbot_rosplan.ros`` or ``farmbot_rosplan.cli``, ``ros`` does not
import ``cli``, and the graph of imports between subpackages has no cycle.
Item 5: every file in scripts/ is a shim that calls ``main()`` of
``farmbot_rosplan.ros.<script>`` or ``farmbot_rosplan.cli.<script>`` (no other code).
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


# --- scripts/ (issue 11, item 5): one command-line module per script, with the same name ---------------

SCRIPTS = ROOT.parents[1] / "scripts"


def _is_main_call(node: ast.AST) -> bool:
    """``main()`` or ``sys.exit(main())``."""
    if not isinstance(node, ast.Expr) or not isinstance(node.value, ast.Call):
        return False
    call = node.value
    if isinstance(call.func, ast.Name) and call.func.id == "main":
        return not call.args
    return (isinstance(call.func, ast.Attribute) and call.func.attr == "exit" and len(call.args) == 1
            and _is_main_call(ast.Expr(call.args[0])))


def _shim_problems(path: Path) -> List[str]:
    """Why ``path`` is not a shim calling main() of farmbot_rosplan.ros.<name> or .cli.<name> ([] if it is)."""
    name = path.name
    tree = ast.parse(path.read_text(), str(path))
    wanted = {f"farmbot_rosplan.ros.{name}", f"farmbot_rosplan.cli.{name}"}
    sources, problems = [], []
    for i, node in enumerate(tree.body):
        if i == 0 and isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
            continue            # the docstring
        if isinstance(node, ast.Import) and [a.name for a in node.names] == ["sys"]:
            continue
        if isinstance(node, ast.ImportFrom) and [(a.name, a.asname) for a in node.names] == [("main", None)]:
            sources.append(node.module)
            continue
        if _is_main_call(node):
            continue
        if (isinstance(node, ast.If) and ast.unparse(node.test) in ('__name__ == "__main__"', "__name__ == '__main__'")
                and not node.orelse and all(_is_main_call(n) for n in node.body)):
            continue
        problems.append(f"line {node.lineno}: {ast.unparse(node).splitlines()[0]!r} is more than a shim")
    if len(sources) != 1 or sources[0] not in wanted:
        problems.append(f"imports main from {sources or 'nowhere'}, not from {' or '.join(sorted(wanted))}")
        return problems
    module = ROOT.joinpath(*sources[0].split(".")[1:]).with_suffix(".py")
    if not module.is_file():
        problems.append(f"{module.relative_to(ROOT.parents[1])} does not exist")
    elif not any(isinstance(n, ast.FunctionDef) and n.name == "main" for n in ast.parse(module.read_text()).body):
        problems.append(f"{module.relative_to(ROOT.parents[1])} has no top-level main()")
    return problems


def test_every_script_is_a_shim_over_the_module_of_its_name():
    scripts = sorted(p for p in SCRIPTS.iterdir() if p.is_file())
    assert len(scripts) > 20
    bad = {p.name: why for p in scripts for why in [_shim_problems(p)] if why}
    assert not bad, "scripts that are not shims over farmbot_rosplan.{ros,cli}.<script name>:\n" + "\n".join(
        f"  scripts/{name}: {'; '.join(why)}" for name, why in sorted(bad.items()))


def test_the_shim_check_refuses_a_mismatched_name_and_extra_code(tmp_path):
    script = tmp_path / "plan"
    script.write_text('"""x"""\nfrom farmbot_rosplan.cli.generate_app import main\n\nmain()\n')
    assert any("not from farmbot_rosplan.cli.plan" in p for p in _shim_problems(script))
    script.write_text('"""x"""\nimport sys\n\nfrom farmbot_rosplan.cli.plan import main\n\nprint(1)\nsys.exit(main())\n')
    assert _shim_problems(script) == ["line 6: 'print(1)' is more than a shim"]
    script.write_text('"""x"""\nfrom farmbot_rosplan.cli.plan import main\n\nif __name__ == "__main__":\n    main()\n')
    assert _shim_problems(script) == []
    missing = tmp_path / "no_such_tool"
    missing.write_text('from farmbot_rosplan.cli.no_such_tool import main\nmain()\n')
    assert _shim_problems(missing) == ["src/farmbot_rosplan/cli/no_such_tool.py does not exist"]
