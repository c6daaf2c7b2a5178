"""Start-up: what `specc check` imports, the lazy package exports, dd without
networkx and the parser's cache (issue 13: the whole check process at or under
Slugs' time).  No timing here: what a process imports is deterministic, its
time is not (`bench/startup.py` measures that)."""
import ast
import json
import os
import pathlib
import pickle
import pkgutil
import subprocess
import sys
import textwrap

import pytest

from conftest import EXAMPLES, ROOT
from specc.lang import lazy

THESIS = (ROOT / "tests" / "corpus" / "slugs" / "rschloss123-reactive_syntheis"
          / "hri_reactive_synthesis" / "delivery.structuredslugs")
# libraries `specc check` has no use for, each a noticeable share of its start-up
HEAVY = ("networkx", "numpy", "scipy", "matplotlib", "cvxpy", "hypothesis", "PIL", "pydot",
         "regex")  # lark loads regex when installed, unused by our parser (lang/parser.py)
# our modules `check` does not run: verifier, strategies, cores, code generation
NOT_FOR_CHECK = ("specc.synth.verify", "specc.synth.verify_explicit", "specc.synth.strategy",
                 "specc.synth.machine", "specc.synth.contract", "specc.synth.core",
                 "specc.synth.counter", "specc.synth.minimize", "specc.synth.interpret",
                 "specc.codegen.c", "specc.codegen.python", "specc.codegen.model",
                 "specc.compiler.monitor", "specc.testing", "specc.runtime")
LAZY_PACKAGES = ("specc.lang", "specc.compiler", "specc.synth", "specc.codegen")


def _modules_after(code: str, tmp_path: pathlib.Path, env: dict | None = None) -> set[str]:
    """The modules loaded by a fresh interpreter after running `code`."""
    out = tmp_path / "modules.json"
    script = textwrap.dedent(code) + textwrap.dedent(f"""
        import json, sys
        with open({str(out)!r}, "w") as f:
            json.dump(sorted(sys.modules), f)
        """)
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                       env={**os.environ, **(env or {})}, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    return set(json.loads(out.read_text()))


def _loaded(modules: set[str], names) -> list[str]:
    return sorted(m for m in modules if any(m == n or m.startswith(n + ".") for n in names))


@pytest.mark.parametrize("spec", [EXAMPLES / "hsr_delivery.gr1", THESIS], ids=["gr1", "thesis"])
def test_check_imports_nothing_it_does_not_use(spec, tmp_path):
    modules = _modules_after(f"""
        from specc.cli import main
        assert main(["check", {str(spec)!r}]) == 0
        """, tmp_path)
    assert _loaded(modules, HEAVY) == []
    assert _loaded(modules, NOT_FOR_CHECK) == []
    # the modules check does use were loaded: the test would notice a broken probe
    assert {"specc.synth.gr1", "dd.cudd", "lark"} <= modules


def test_the_cli_names_the_runtimes_policies():
    from specc import cli_run, runtime
    assert cli_run.POLICIES == runtime.POLICIES


def test_version_loads_no_bdd_manager(tmp_path):
    modules = _modules_after("""
        from specc.cli import main
        try:
            main(["--version"])
        except SystemExit as e:
            assert e.code == 0
        """, tmp_path)
    assert _loaded(modules, HEAVY + ("dd",)) == []


def test_importing_a_stage_is_light(tmp_path):
    modules = _modules_after("import specc.synth, specc.codegen", tmp_path)
    assert _loaded(modules, HEAVY + NOT_FOR_CHECK) == []


@pytest.mark.parametrize("package", LAZY_PACKAGES)
def test_lazy_exports_resolve_to_the_defining_module(package):
    import importlib
    pkg = importlib.import_module(package)
    table = lazy.lazy_names(package)
    assert table, f"{package} declares no lazy exports"
    assert set(table) <= set(pkg.__all__)
    for name, module in table.items():
        if module is None:
            assert getattr(pkg, name) is importlib.import_module(f"{package}.{name}")
        else:
            where = module if module.startswith("specc.") else f"{package}.{module}"
            assert getattr(pkg, name) is getattr(importlib.import_module(where), name)
    assert set(pkg.__all__) <= set(dir(pkg))


@pytest.mark.parametrize("package", LAZY_PACKAGES)
def test_no_lazy_name_is_a_submodule(package):
    # importing submodule m binds the module as `package.m`: a lazy function of that
    # name would then never be looked up (lazy.py)
    import importlib
    pkg = importlib.import_module(package)
    submodules = {m.name for m in pkgutil.iter_modules(pkg.__path__)}
    clashes = [n for n, m in lazy.lazy_names(package).items() if m is not None and n in submodules]
    assert clashes == []


@pytest.mark.parametrize("package", LAZY_PACKAGES)
def test_type_checking_imports_agree_with_the_table(package):
    """mypy reads the imports under TYPE_CHECKING, the interpreter the table: every
    exported name is imported (eagerly or for the type checker) from where the
    table says, so the two cannot drift apart."""
    import importlib
    pkg = importlib.import_module(package)
    tree = ast.parse(pathlib.Path(pkg.__file__).read_text(encoding="utf-8"))
    imported: dict[str, str | None] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module != "__future__":
            module = ("." * node.level + (node.module or "")).lstrip(".") if node.level else \
                node.module
            for a in node.names:
                imported[a.asname or a.name] = module or None
    defined = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))} | \
        {t.id for n in tree.body if isinstance(n, ast.Assign) for t in n.targets
         if isinstance(t, ast.Name)}
    for name in pkg.__all__:
        assert name in imported or name in defined, f"{package}.{name} is imported nowhere"
    for name, module in lazy.lazy_names(package).items():
        assert imported.get(name, "?") == module, (
            f"{package}.{name}: the table says {module!r}, the imports {imported.get(name)!r}")


def test_dd_without_networkx_keeps_to_nx(tmp_path):
    modules = _modules_after("""
        from specc.compiler import make_backend
        make_backend("cudd").declare("x")
        import sys
        assert "networkx" not in sys.modules, "dd imported networkx"
        import dd.autoref, dd.bdd
        bdd = dd.autoref.BDD()
        bdd.declare("x")
        graph = dd.bdd.to_nx(bdd._bdd, [bdd.var("x").node])  # networkx is imported now
        assert graph.number_of_nodes() == 2
        """, tmp_path)
    assert "networkx" in modules


def _whole(path: pathlib.Path) -> bool:
    """Lark's cache file is complete: its hash line, then two pickles (the files the
    grammar used, the parser), then nothing (a pickle's bytes differ between builds)."""
    with open(path, "rb") as f:
        f.readline()
        pickle.load(f)
        pickle.load(f)
        return f.read() == b""


def test_parser_cache_is_the_users_and_survives_a_bad_file(tmp_path):
    code = """
        from specc.lang import parse
        from specc.lang.parser import _cache_file, grammar_text
        spec = parse("env a : bool\\nsys b : bool\\nguarantee always b' = a\\n", "t.gr1")
        assert len(spec.items) == 3
        print(_cache_file(grammar_text()))
        """
    cache = tmp_path / "cache"
    env = {"XDG_CACHE_HOME": str(cache)}
    _modules_after(code, tmp_path, env)
    (file,) = (cache / "specc").iterdir()
    assert file.name.endswith(".pickle") and "lark" in file.name
    assert (cache / "specc").stat().st_mode & 0o077 == 0  # no one else reads or plants it
    good = file.read_bytes()
    file.write_bytes(good[:len(good) // 2])  # a torn write: Lark rebuilds and rewrites it
    _modules_after(code, tmp_path, env)
    assert _whole(file) and file.read_bytes().split(b"\n")[0] == good.split(b"\n")[0]
    # no cache directory can be made (the path is a file): parsed without a cache
    blocked = tmp_path / "not-a-folder"
    blocked.write_text("")
    _modules_after(code + "assert _cache_file(grammar_text()) is False\n", tmp_path,
                   {"XDG_CACHE_HOME": str(blocked)})
