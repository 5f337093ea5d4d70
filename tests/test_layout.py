"""The shape of the house: one namespace, layers that import only downwards, no import cycle,
no private names across modules, no function-level import of project code, and nothing in the
repository that points outside it."""

import ast
import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import ris_predictive_control.physics

PACKAGE = "ris_predictive_control"
ROOT = Path(ris_predictive_control.physics.__file__).parents[1]     # the installed namespace
REPO = Path(__file__).parents[1]
# who may import whom (besides itself): the data flow's layers
ALLOWED = {"physics": set(), "controller": {"physics"}, "plant": {"physics"},
           "cosim": {"physics", "controller", "plant"}}
# optional or heavy third-party packages that may be imported inside a function (filterpy and
# scipy: 0.5-0.7 s of start-up that a run without Kalman modes does not need, test_imports.py;
# libcosimpy: optional, only the ssp engine needs it)
LAZY_OK = {"distributed", "pythonfmu", "filterpy", "scipy", "libcosimpy"}


def modules():
    for path in sorted(ROOT.rglob("*.py")):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        if "peer" in parts:               # a pythonfmu script, built in its own process
            continue
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        yield name, path


MODULES = dict(modules())


def imports(name, path):
    """(imported module, imported names, level: 'module' | 'function', line) of a module."""
    tree = ast.parse(path.read_text())
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    functions = {id(n) for f in ast.walk(tree) if isinstance(f, (ast.FunctionDef,
                                                                ast.AsyncFunctionDef))
                 for n in ast.walk(f)}
    for node in ast.walk(tree):
        where = "function" if id(node) in functions else "module"
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, [], where, node.lineno
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[:len(anchor) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            names = [a.name for a in node.names]
            yield base, names, where, node.lineno
            for n in names:                     # "from . import constants" imports a module
                if f"{base}.{n}" in MODULES:
                    yield f"{base}.{n}", [], where, node.lineno


def project_edges():
    for name, path in MODULES.items():
        for target, names, where, line in imports(name, path):
            if target.startswith(PACKAGE + ".") and target in MODULES:
                yield name, target, names, where, line


def test_no_generic_top_level_modules_are_installed():
    code = ("import importlib.util, sys; sys.exit(any(importlib.util.find_spec(m) for m in "
            "('controller', 'plant', 'cosim', 'physics')))")
    result = subprocess.run([sys.executable, "-c", code], cwd=os.path.expanduser("~"))
    assert result.returncode == 0, "a top-level controller / plant / cosim / physics is importable"
    assert importlib.util.find_spec(f"{PACKAGE}.cosim.run") is not None


def test_layers_import_only_downwards():
    bad = []
    for source, target, _, _, line in project_edges():
        a, b = source.split(".")[1], target.split(".")[1]
        if a != b and b not in ALLOWED[a]:
            bad.append(f"{source}:{line} imports {target}")
    assert not bad, bad


def test_no_import_cycle():
    graph = {}
    for source, target, *_ in project_edges():
        if source != target and not source.startswith(target + "."):   # a package's own parent
            graph.setdefault(source, set()).add(target)
    state, stack = {}, []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for nxt in graph.get(node, ()):
            if state.get(nxt) == "open":
                raise AssertionError("import cycle: " + " -> ".join(stack[stack.index(nxt):]
                                                                    + [nxt]))
            if nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = "done"
    for node in list(graph):
        if node not in state:
            visit(node)


def test_no_private_names_across_modules():
    bad = [f"{s}:{line} imports {n} from {t}" for s, t, names, _, line in project_edges()
           for n in names if n.startswith("_") and s != t]
    assert not bad, bad


def test_no_function_level_imports_but_optional_packages():
    bad = []
    for name, path in MODULES.items():
        for target, _, where, line in imports(name, path):
            if where == "function" and target.split(".")[0] not in LAZY_OK:
                bad.append(f"{name}:{line} imports {target} inside a function")
    assert not bad, bad


def test_one_engine_dispatch():
    """Engine names map to engines in cosim/run.py only."""
    pattern = re.compile(r"""engine\s*==\s*["'](reference|batch|fmu|blocks)["']""")
    hits = [f"{n}" for n, p in MODULES.items() if pattern.search(p.read_text())]
    assert not hits, hits
    assert "ENGINES = {" in (ROOT / "cosim" / "run.py").read_text()


# the names of files outside the repository, spelled in pieces so this file does not name them
OUTSIDE = re.compile("|".join(re.escape(a + b) for a, b in (
    ("sha", "red/"), ("PHYS", "ICS.md"), ("FMI-", "NOTES.md"), ("paper", ".tex"))))


def test_nothing_points_outside_the_repository():
    if not (REPO / ".git").exists():
        pytest.skip("not a repository checkout")
    files = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True,
                           check=True).stdout.split()
    bad = []
    for f in files:
        if f.startswith("docs/results/"):
            continue
        try:
            text = (REPO / f).read_text()
        except (UnicodeDecodeError, FileNotFoundError):
            continue
        bad += [f"{f}: {m.group(0)}" for m in OUTSIDE.finditer(text)]
    assert not bad, bad[:10]
    assert "docs/physics.md" in (REPO / "docs" / "design.md").read_text()
