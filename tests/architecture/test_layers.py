"""The layer rules of docs/architecture.md, checked on the source: every import statement of every
module (top-level or inside a function) is read with ``ast`` and matched against what its layer may
import. A move that breaks a rule fails here, not in a robot without a simulator."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def imported_modules(path: Path, root: Path = ROOT) -> set[str]:
    """Absolute module names imported anywhere in one file (relative imports resolved)."""
    package = ".".join(path.relative_to(root).with_suffix("").parts[:-1])
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            names.add(module)
            names.update(f"{module}.{alias.name}" for alias in node.names)
    return names


EDGE = "cml/edge"
"""The one exception: the edge runtime runs the app's controller (``nlswarm_mj.control``) on numpy."""


def violations(folder: str, forbidden: tuple[str, ...], root: Path = ROOT, skip: str | None = None) -> list[str]:
    """'file: module' for each import in ``folder`` (less the subfolder ``skip``) of a module under one of ``forbidden``."""
    found = []
    target = root / folder
    for path in sorted(target.rglob("*.py")) if target.is_dir() else [target]:
        if skip is not None and path.is_relative_to(root / skip):
            continue
        for name in sorted(imported_modules(path, root)):
            if any(name == f or name.startswith(f + ".") for f in forbidden):
                found.append(f"{path.relative_to(root)}: {name}")
    return found


@pytest.mark.parametrize(
    ("folder", "forbidden"),
    [
        ("nlswarm_mj/control", ("nlswarm_mj.sim", "nlswarm_mj.app", "mujoco", "pettingzoo", "dm_control")),
        ("nlswarm_mj/sim", ("nlswarm_mj.control", "nlswarm_mj.app", "cml", "torch")),
        ("nlswarm_mj/agents.py", ("nlswarm_mj.sim", "nlswarm_mj.control", "nlswarm_mj.app")),
        ("tasks", ("nlswarm_mj", "cml", "nlp", "mujoco", "torch")),
        ("nlp", ("nlswarm_mj", "cml", "mujoco")),
        (EDGE, ("nlswarm_mj.sim", "nlswarm_mj.app", "tasks", "nlp", "mujoco", "pettingzoo", "torch", "cml.model",
                "cml.planner", "cml.checkpoint", "cml.train")),
    ],
)
def test_layer_imports_only_what_it_may(folder: str, forbidden: tuple[str, ...]) -> None:
    assert violations(folder, forbidden) == []


def test_cml_imports_no_nlswarm_mj_but_the_edge_runtime_takes_only_the_controller() -> None:
    """``cml`` never imports ``nlswarm_mj``, except ``cml/edge``, which may import ``nlswarm_mj.control``
    and ``nlswarm_mj.agents`` (the controller and the robot specs it reads), nothing else of it."""
    assert violations("cml", ("nlswarm_mj", "tasks", "nlp", "mujoco"), skip=EDGE) == []
    edge = [v for v in violations(EDGE, ("nlswarm_mj",)) if not v.split(": ")[1].startswith(
        ("nlswarm_mj.control", "nlswarm_mj.agents"))]
    assert edge == []


def test_the_checker_sees_a_forbidden_import(tmp_path: Path) -> None:
    """The rule test above can fail: a file importing the simulator is reported, function-local too."""
    control = tmp_path / "nlswarm_mj" / "control"
    control.mkdir(parents=True)
    (control / "probe.py").write_text("def f():\n    from nlswarm_mj.sim import env\n    from ..sim.gating import LidarGate\n")
    found = violations("nlswarm_mj/control", ("nlswarm_mj.sim",), root=tmp_path)
    assert "nlswarm_mj/control/probe.py: nlswarm_mj.sim" in found
    assert "nlswarm_mj/control/probe.py: nlswarm_mj.sim.gating" in found
