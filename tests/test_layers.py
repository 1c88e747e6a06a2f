"""The package's layering (docs/architecture.md): no import cycle, PyBullet only in
``safegrasp/sim/``, and learners that know nothing of the environment."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent / "safegrasp"


def _module(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module(p): p for p in sorted(ROOT.rglob("*.py"))}


def _type_checking(node: ast.If) -> bool:
    return isinstance(node.test, ast.Name | ast.Attribute) and "TYPE_CHECKING" in ast.unparse(
        node.test
    )


def _imports(path: Path, everywhere: bool = False) -> set[str]:
    """The modules ``path`` imports when it is imported (not under ``TYPE_CHECKING``, not
    inside functions), or anywhere in it with ``everywhere``."""
    tree = ast.parse(path.read_text())
    if everywhere:
        nodes = list(ast.walk(tree))
    else:
        nodes, todo = [], list(tree.body)
        while todo:
            node = todo.pop()
            if isinstance(node, ast.If) and not _type_checking(node):
                todo += node.body + node.orelse
            elif isinstance(node, ast.Try):
                todo += node.body + node.orelse + node.finalbody
            else:
                nodes.append(node)
    out = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            out |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            out.add(node.module)
            out |= {f"{node.module}.{a.name}" for a in node.names} & MODULES.keys()
    return out


def test_no_module_of_the_package_imports_itself_through_others():
    graph = {m: _imports(p) & MODULES.keys() for m, p in MODULES.items()}
    done, path = set(), []

    def visit(module: str) -> None:
        if module in path:
            cycle = path[path.index(module) :] + [module]
            pytest.fail("import cycle: " + " -> ".join(cycle))
        if module in done:
            return
        path.append(module)
        for other in sorted(graph[module]):
            visit(other)
        path.pop()
        done.add(module)

    for module in sorted(graph):
        visit(module)


def test_only_the_sim_layer_imports_pybullet():
    users = {
        m
        for m, p in MODULES.items()
        if any(i.split(".")[0] == "pybullet" for i in _imports(p, True))
    }
    assert users and all(m.startswith("safegrasp.sim") for m in users), sorted(users)


def test_the_learners_know_nothing_of_the_environment():
    for module, path in MODULES.items():
        if module.startswith("safegrasp.algos"):
            below = {i for i in _imports(path, True) if i.startswith("safegrasp.")}
            assert all(i.startswith("safegrasp.algos") for i in below), (module, below)
