"""The package's shape: no import cycles between its modules, imports inside functions included."""
import ast
import os

import pytest

ROOT = os.path.join(os.path.dirname(__file__), "..", "nsmbs_jax")


def modules():
    """{module name: path} of every module of the package."""
    out = {}
    for folder, _, files in os.walk(ROOT):
        for f in files:
            if f.endswith(".py"):
                rel = os.path.relpath(os.path.join(folder, f), os.path.dirname(ROOT))[:-3].replace(os.sep, ".")
                out[rel[:-len(".__init__")] if rel.endswith(".__init__") else rel] = os.path.join(folder, f)
    return out


def imports(mods):
    """{module: modules it imports anywhere in its text}; a package's imports of its own submodules
    are not edges (``pkg/__init__`` re-exporting ``pkg.x`` is not a cycle with ``pkg.x``'s imports of
    ``pkg``'s siblings)."""
    edges = {}
    for m, path in mods.items():
        pkg = m if path.endswith("__init__.py") else m.rpartition(".")[0]
        found = set()
        for node in ast.walk(ast.parse(open(path).read())):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    parts = pkg.split(".")
                    base = ".".join(parts[:len(parts) - node.level + 1])
                    target = f"{base}.{node.module}" if node.module else base
                else:
                    target = node.module or ""
                for alias in node.names:
                    sub = f"{target}.{alias.name}"
                    found.add(sub if sub in mods else target)
            elif isinstance(node, ast.Import):
                found.update(a.name for a in node.names)
        edges[m] = {t for t in found if t in mods and t != m and not t.startswith(m + ".")}
    return edges


def cycle(edges):
    """One import cycle as a list of modules, or None."""
    state = {}

    def visit(m, path):
        state[m] = "open"
        for t in sorted(edges[m]):
            if state.get(t) == "open":
                return path[path.index(t):] + [t]
            if t not in state:
                found = visit(t, path + [t])
                if found:
                    return found
        state[m] = "done"
        return None

    for m in sorted(edges):
        if m not in state:
            found = visit(m, [m])
            if found:
                return found
    return None


def test_the_package_has_no_import_cycles():
    c = cycle(imports(modules()))
    assert c is None, " -> ".join(c)


@pytest.mark.parametrize("edges, expect", [
    ({"a": {"b"}, "b": {"a"}}, ["a", "b", "a"]),
    ({"a": {"b"}, "b": {"c"}, "c": {"b"}}, ["b", "c", "b"]),
    ({"a": {"b", "c"}, "b": {"c"}, "c": set()}, None),
])
def test_cycle_finds_what_it_must(edges, expect):
    assert cycle(edges) == expect
