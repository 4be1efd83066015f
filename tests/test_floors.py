"""The house rules, enforced: floors one way, no import cycle, zenoh only in the bus and shells.

The packages are floors (docs/ARCHITECTURE.md): ``broadcaster`` (1) <- ``uav_agent``,
``traffic_gen`` (2) <- ``scenarios`` (3). A module may import its own floor's package and
the floors below, never a floor above or a sibling package of the same floor. No two
modules may import each other, directly or through a chain. Only ``broadcaster/bus/`` and
the process shells import ``zenoh``: everything else stays testable without a network.

Every import counts, also one inside a function (a deferred import is still a
dependency). The checker is tested on planted violations, so it cannot pass by finding
nothing.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable, Mapping
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FLOORS = {"broadcaster": 1, "uav_agent": 2, "traffic_gen": 2, "scenarios": 3}
# Modules that may import zenoh besides broadcaster.bus.*: the process shells, which
# parse arguments, open a session and loop (each named here with what it runs).
ZENOH_SHELLS = {
    "uav_agent.process": "the agent process",
    "traffic_gen.process": "the traffic-generator process",
    "scenarios.runner": "the runner: the run's Zenoh router, recorder and launcher",
    "scenarios.feed": "the feed server process (`uavsim feed`, `uavsim run --feed`)",
    "scenarios.ingest": "`uavsim ingest`: a receiver or a recording onto a run's keys",
    "scenarios.replay": "`uavsim replay`: a finished run back onto the air",
}
ZENOH_PACKAGES = ("broadcaster.bus",)


def module_name(root: Path, path: Path) -> str:
    parts = path.relative_to(root).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(tree: ast.AST, module: str, *, is_package: bool) -> set[str]:
    """Every module name this module imports (absolute; relative imports resolved)."""
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")
                base = base if is_package else base[:-1]
                base = base[: len(base) - (node.level - 1)]
                prefix = ".".join(base)
                target = f"{prefix}.{node.module}" if node.module else prefix
            else:
                target = node.module or ""
            found.add(target)
            found |= {f"{target}.{a.name}" for a in node.names}
    return found


def module_graph(root: Path, packages: Iterable[str]) -> dict[str, set[str]]:
    """module -> the modules of `packages` it imports (names that are not modules dropped)."""
    raw: dict[str, set[str]] = {}
    for package in packages:
        for path in sorted((root / package).rglob("*.py")):
            name = module_name(root, path)
            tree = ast.parse(path.read_text(), filename=str(path))
            raw[name] = imports_of(tree, name, is_package=path.name == "__init__.py")
    graph = {}
    for name, targets in raw.items():
        graph[name] = {t for t in targets if t in raw and t != name}
    return graph


def all_imports(root: Path, packages: Iterable[str]) -> dict[str, set[str]]:
    out = {}
    for package in packages:
        for path in sorted((root / package).rglob("*.py")):
            name = module_name(root, path)
            tree = ast.parse(path.read_text(), filename=str(path))
            out[name] = imports_of(tree, name, is_package=path.name == "__init__.py")
    return out


def upward_imports(graph: Mapping[str, set[str]]) -> list[str]:
    bad = []
    for name, targets in sorted(graph.items()):
        own = name.split(".")[0]
        for target in sorted(targets):
            other = target.split(".")[0]
            if other != own and FLOORS[other] >= FLOORS[own]:
                bad.append(f"{name} -> {target} (floor {FLOORS[own]} -> {FLOORS[other]})")
    return bad


def cycles(graph: Mapping[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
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


def without_package_reexports(graph: Mapping[str, set[str]]) -> dict[str, set[str]]:
    """Drop a package's edges to its own submodules (an ``__init__`` that re-exports)."""
    out = {}
    for name, targets in graph.items():
        out[name] = {t for t in targets if not t.startswith(name + ".")}
    return out


def zenoh_outside_bus(imports: Mapping[str, set[str]]) -> list[str]:
    return sorted(
        name
        for name, targets in imports.items()
        if any(t == "zenoh" or t.startswith("zenoh.") for t in targets)
        and name not in ZENOH_SHELLS
        and not any(name == p or name.startswith(p + ".") for p in ZENOH_PACKAGES)
    )


# ------------------------------------------------------------------------- the house


def test_no_import_goes_up_a_floor() -> None:
    assert upward_imports(module_graph(ROOT, FLOORS)) == []


def test_no_import_cycle() -> None:
    assert cycles(without_package_reexports(module_graph(ROOT, FLOORS))) == []


def test_zenoh_only_in_the_bus_and_the_process_shells() -> None:
    assert zenoh_outside_bus(all_imports(ROOT, FLOORS)) == []


def test_the_zenoh_shells_named_exist() -> None:
    graph = module_graph(ROOT, FLOORS)
    assert set(ZENOH_SHELLS) <= set(graph)


# ------------------------------------------------------------ the checker can fail


@pytest.fixture
def planted(tmp_path: Path) -> Path:
    files = {
        "broadcaster/__init__.py": "",
        "broadcaster/air.py": "from uav_agent.mind import think\n",  # upward
        "broadcaster/bus/__init__.py": "",
        "broadcaster/bus/node.py": "import zenoh\n",  # allowed
        "uav_agent/__init__.py": "",
        "uav_agent/mind.py": "def think():\n    from uav_agent import body\n",  # cycle, deferred
        "uav_agent/body.py": "from uav_agent.mind import think\nimport zenoh.handlers\n",
        "uav_agent/process.py": "import zenoh\n",  # a shell: allowed
        "traffic_gen/__init__.py": "",
        "traffic_gen/core.py": "from uav_agent.body import x\n",  # sibling on the same floor
        "scenarios/__init__.py": "",
        "scenarios/runner.py": "from . import metrics\nimport zenoh\n",
        "scenarios/metrics.py": "from broadcaster.air import y\n",  # downward: fine
    }
    for rel, text in files.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    return tmp_path


def test_the_checker_finds_planted_violations(planted: Path) -> None:
    graph = module_graph(planted, FLOORS)
    assert upward_imports(graph) == [
        "broadcaster.air -> uav_agent.mind (floor 1 -> 2)",
        "traffic_gen.core -> uav_agent.body (floor 2 -> 2)",
    ]
    assert cycles(without_package_reexports(graph)) == [["uav_agent.body", "uav_agent.mind"]]
    assert zenoh_outside_bus(all_imports(planted, FLOORS)) == ["uav_agent.body"]
    assert "scenarios.metrics" in graph["scenarios.runner"]  # a relative import resolved


def test_every_package_is_installed() -> None:
    """pyproject lists every package: a missing one installs without its modules."""
    import tomllib

    listed = set(
        tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    )
    found = {
        module_name(ROOT, p) for package in FLOORS for p in (ROOT / package).rglob("__init__.py")
    }
    assert found == listed
