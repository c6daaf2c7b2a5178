"""The public API: `__all__` names exist, and packages import only along the design's arrows."""
import ast
import importlib
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
PACKAGES = ["specc", "specc.lang", "specc.lang.slugs", "specc.compiler", "specc.synth",
            "specc.codegen", "specc.testing", "specc.runtime", "specc.planners",
            "specc.planners.sea"]
# the stage folders at the top of the tree and the package each is installed as
FOLDERS = {"lang": "specc.lang", "compiler": "specc.compiler", "synth": "specc.synth",
           "codegen": "specc.codegen", "testing": "specc.testing",
           "runtime": "specc.runtime", "planners": "specc.planners", "specc": "specc"}
# which of our packages each stage may import (docs/architecture.md): a straight line
# lang -> compiler -> synth -> codegen / testing, and runtime and planners beside it
ALLOWED = {
    "specc.lang": set(),
    "specc.compiler": {"specc.lang"},
    "specc.synth": {"specc.compiler", "specc.lang"},
    "specc.codegen": {"specc.synth", "specc.compiler", "specc.lang"},
    # trace tests read the spec's game (compiler) and may use the verifier (synth)
    "specc.testing": {"specc.synth", "specc.compiler", "specc.lang"},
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


def _module_name(path: pathlib.Path) -> str:
    """The dotted name `path` is installed as (`synth/gr1.py` -> `specc.synth.gr1`)."""
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join([FOLDERS[parts[0]]] + parts[1:])


def imports(path: pathlib.Path, module: str | None = None) -> set[str]:
    """Every module of ours `path` (installed as `module`) imports, absolute or relative."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module or _module_name(path)
    if path.name != "__init__.py":
        package = package.rpartition(".")[0]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
                if node.module:
                    out.add(mod)
                else:  # `from . import x`: x may be a module; count each name as one
                    out.update(f"{mod}.{a.name}" for a in node.names)
            elif node.module:
                out.add(node.module)
    return {n for n in out if n.split(".")[0] in ("specc",) + tuple(FOLDERS)}


def _stage(module: str) -> str:
    """The stage a module belongs to: `specc.synth.gr1` -> `specc.synth`; `specc.cli` -> `specc`."""
    parts = module.split(".")
    return ".".join(parts[:2]) if len(parts) > 1 and parts[1] in \
        {p.split(".")[1] for p in ALLOWED} else "specc"


@pytest.mark.parametrize("folder", sorted(f for f in FOLDERS if f != "specc"))
def test_import_arrows(folder):
    for path in sorted((ROOT / folder).rglob("*.py")):
        stage = FOLDERS[folder]
        for imp in imports(path):
            assert imp.split(".")[0] == "specc", f"{path}: imports top-level {imp!r}"
            target = _stage(imp)
            if target == stage:
                continue
            assert target in ALLOWED[stage], (
                f"{path.relative_to(ROOT)} imports {imp} "
                f"({stage} may import {sorted(ALLOWED[stage]) or 'nothing of ours'})")


def test_arrow_reader_sees_relative_imports(tmp_path):
    # the arrow test must not be blind to `from ..synth import x` (a relative import
    # that leaves the package): it reads it as `specc.synth`
    path = tmp_path / "fake.py"
    path.write_text("from ..synth.contract import value_code\nfrom .c import c_fields\n"
                    "from . import dot\nimport numpy\n")
    assert imports(path, "specc.codegen.fake") == {
        "specc.synth.contract", "specc.codegen.c", "specc.codegen.dot"}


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
