"""The public API: `__all__` names exist, and packages import only along the design's arrows."""
import ast
import importlib
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
PACKAGES = ["specc", "specc.lang", "specc.compiler", "specc.compiler.codegen", "specc.synth",
            "specc.testing", "specc.runtime", "specc.planners", "specc.planners.sea"]
FOLDERS = {"lang": "specc.lang", "compiler": "specc.compiler", "synth": "specc.synth",
           "testing": "specc.testing", "runtime": "specc.runtime", "planners": "specc.planners"}
# code generation lives in compiler/codegen/ but is the stage after synth (docs/design.md)
CODEGEN = "specc.compiler.codegen"
# which of our packages each stage may import (docs/design.md, docs/architecture.md)
ALLOWED = {
    "specc.lang": set(),
    "specc.compiler": {"specc.lang"},
    CODEGEN: {"specc.lang", "specc.compiler", "specc.synth"},
    "specc.synth": {"specc.compiler", "specc.lang"},
    # trace tests read the spec's game (compiler) and may use the verifier (synth)
    "specc.testing": {"specc.lang", "specc.compiler", "specc.synth"},
    # the runtime and the planners import nothing of ours but the root exception
    # (`from specc import SpeccError`): controllers and monitors reach the runtime as
    # objects with the documented API, built by the CLI (docs/architecture.md)
    "specc.runtime": {"specc"},
    "specc.planners": {"specc"},
}


@pytest.mark.parametrize("name", PACKAGES)
def test_all_names_exist(name):
    mod = importlib.import_module(name)
    assert isinstance(mod.__all__, (list, tuple))
    for n in mod.__all__:
        assert hasattr(mod, n), f"{name}.__all__ lists {n!r}, which does not exist"


def _imports(path: pathlib.Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module)
    return {n for n in out if n.split(".")[0] in ("specc",) + tuple(FOLDERS)}


@pytest.mark.parametrize("folder", sorted(FOLDERS))
def test_import_arrows(folder):
    for path in sorted((ROOT / folder).rglob("*.py")):
        pkg = CODEGEN if "codegen" in path.relative_to(ROOT).parts else FOLDERS[folder]
        for imp in _imports(path):
            assert imp.split(".")[0] == "specc", f"{path}: imports top-level {imp!r}"
            target = ".".join(imp.split(".")[:3 if imp.startswith(CODEGEN) else 2])
            if target == pkg or (pkg == CODEGEN and target == "specc.compiler"):
                continue
            assert target in ALLOWED[pkg], f"{path.relative_to(ROOT)} imports {imp} ({pkg} may import {sorted(ALLOWED[pkg]) or 'nothing of ours'})"


def test_one_import_root_installed():
    import importlib.metadata
    top = importlib.metadata.distribution("specc").read_text("top_level.txt").split()
    assert top == ["specc"]


def test_root_exception():
    from specc import SpeccError
    from specc.lang import errors
    for n in errors.__all__:
        obj = getattr(errors, n)
        if isinstance(obj, type) and issubclass(obj, Exception):
            assert issubclass(obj, SpeccError)
