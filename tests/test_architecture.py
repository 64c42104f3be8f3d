"""The house's shape: imports flow one way, no cycle, no private name crosses a module, small rooms.

Read from the source with ``ast`` (nothing is imported), function-level imports included.
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("ifc", "envs", "eval", "benchmarks", "assets")
NAMESPACE = "ifc_bench."
"""Installed, the packages are ifc_bench.ifc, ifc_bench.envs, …; here they are named by folder."""

EVAL_LAYERS = {
    "eval.__main__": 6,
    "eval.cli": 5,
    "eval.options": 5,
    "eval.report": 4,
    "eval.lasa": 4,
    "eval.beyond": 3,
    "eval.sweep": 3,
    "eval.pipeline": 2,
    "eval.paper": 1,
}
"""eval's floors: a module imports only from its own floor or below; the rest of eval is 0."""


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules():
    """Module name → (path, is a package)."""
    found = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            found[_module_name(path)] = (path, path.name == "__init__.py")
    return found


MODULES = _modules()


def _imports(name):
    """(imported module, imported names, line) for every import in module ``name``."""
    path, is_package = MODULES[name]
    tree = ast.parse(path.read_text(), str(path))
    here = name.split(".") if is_package else name.split(".")[:-1]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(alias.name.removeprefix(NAMESPACE), (), node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[: len(here) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            elif node.module == NAMESPACE.rstrip("."):  # from ifc_bench import envs
                out += [(alias.name, (), node.lineno) for alias in node.names]
                continue
            else:
                target = node.module.removeprefix(NAMESPACE)
            names = tuple(alias.name for alias in node.names)
            out.append((target, names, node.lineno))
    return out


def _edges(name):
    """Project modules that ``name`` imports: (target module, imported name or None, line)."""
    edges = []
    for target, names, line in _imports(name):
        if target.split(".")[0] not in PACKAGES:
            continue
        submodules = [n for n in names if f"{target}.{n}" in MODULES]
        edges += [(f"{target}.{n}", None, line) for n in submodules]
        others = [n for n in names if n not in submodules]
        if others or not names:
            edges += [(target, n, line) for n in others] or [(target, None, line)]
    return edges


def _floor(name):
    for prefix, floor in EVAL_LAYERS.items():
        if name == prefix or name.startswith(prefix + "."):
            return floor
    return 0


def test_the_source_tree_is_found():
    assert {"ifc.dictionary", "envs.slider", "eval.cli", "eval.paper"} <= set(MODULES)


def test_no_import_cycle():
    graph = {name: sorted({t for t, _, _ in _edges(name) if t in MODULES}) for name in MODULES}
    state, cycles = {}, []

    def visit(node, stack):
        state[node] = "open"
        for nxt in graph[node]:
            if state.get(nxt) == "open":
                cycles.append(stack[stack.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, stack + [nxt])
        state[node] = "done"

    for name in graph:
        if name not in state:
            visit(name, [name])
    assert not cycles, [" → ".join(c) for c in cycles]


def _bare_imports(path):
    """Absolute imports of a project package that skip the ifc_bench namespace, in ``path``."""
    tree = ast.parse(path.read_text(), str(path))
    return [f"{path.relative_to(ROOT)}:{node.lineno} imports {name}" for node in ast.walk(tree)
            for name in ([a.name for a in node.names] if isinstance(node, ast.Import)
                         else [node.module] if isinstance(node, ast.ImportFrom) and not node.level
                         else [])
            if name and name.split(".")[0] in PACKAGES[:3] + ("assets",)]


def test_every_import_of_ours_goes_through_the_namespace():
    """Installed, ``envs`` or ``eval`` may be someone else's package; ours is ``ifc_bench.envs``."""
    paths = [p for p, _ in MODULES.values()] + sorted((ROOT / "tests").glob("*.py"))
    assert not [hit for path in paths for hit in _bare_imports(path)]


def test_no_private_name_crosses_a_module():
    crossings = [f"{name}:{line} imports {target}.{imported}"
                 for name in MODULES for target, imported, line in _edges(name)
                 if imported and imported.startswith("_") and not imported.startswith("__")]
    assert not crossings


@pytest.mark.parametrize("package, allowed", [
    ("ifc", {"ifc"}),
    ("envs", {"envs", "ifc", "assets"}),
    ("eval", {"eval", "envs", "ifc"}),
])
def test_packages_import_only_downwards(package, allowed):
    wrong = [f"{name}:{line} imports {target}" for name in MODULES
             if name.split(".")[0] == package
             for target, _, line in _edges(name) if target.split(".")[0] not in allowed]
    assert not wrong


def test_ifc_never_imports_mujoco_or_gymnasium():
    wrong = [f"{name}:{line} imports {target}" for name in MODULES if name.startswith("ifc")
             for target, _, line in _imports(name)
             if target.split(".")[0] in ("mujoco", "gymnasium", "envs", "eval")]
    assert not wrong


def test_eval_imports_run_down_its_floors():
    upward = [f"{name} (floor {_floor(name)}):{line} imports {target} (floor {_floor(target)})"
              for name in MODULES if name.startswith("eval")
              for target, _, line in _edges(name)
              if target.startswith("eval") and _floor(target) > _floor(name)]
    assert not upward


def test_only_the_sweep_engine_imports_dask():
    """``ifc-bench reproduce`` needs no Dask: of the command's modules, eval.sweep.engine alone
    imports dask, and only inside functions (so that importing the engine costs nothing)."""
    wrong = [f"{name}:{line} imports {target}" for name in MODULES if name.startswith("eval")
             for target, _, line in _imports(name)
             if target.split(".")[0] in ("dask", "distributed") and name != "eval.sweep.engine"]
    assert not wrong
    tree = ast.parse(MODULES["eval.sweep.engine"][0].read_text())
    top = [node for node in tree.body if isinstance(node, (ast.Import, ast.ImportFrom))]
    assert not [n.lineno for n in top
                if any(a.name.split(".")[0] in ("dask", "distributed") for a in n.names)
                or (isinstance(n, ast.ImportFrom) and (n.module or "").split(".")[0]
                    in ("dask", "distributed"))]


def test_every_module_is_small_and_says_what_it_holds():
    for name, (path, _) in MODULES.items():
        source = path.read_text()
        tree = ast.parse(source)
        doc = ast.get_docstring(tree)
        assert doc and doc.splitlines()[0].strip(), f"{name}: no one-line module docstring"
        assert len(source.splitlines()) <= 320, f"{name}: {len(source.splitlines())} lines"
