"""tools/linktree.py: the checkout laid out as the installed `specc` (docs/architecture.md)."""
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _linktree():
    spec = importlib.util.spec_from_file_location("linktree", ROOT / "tools" / "linktree.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_tree_follows_the_package_dir_mapping_and_a_second_run_changes_nothing(tmp_path):
    lt = _linktree()
    out = tmp_path / "tree"
    first = lt.build(out)
    assert first
    pkg = out / "specc"
    assert not pkg.is_symlink() and pkg.is_dir()
    assert (pkg / "lang").is_symlink() and not os.path.isabs(os.readlink(pkg / "lang"))
    for name, folder in lt.package_dirs(ROOT / "pyproject.toml").items():
        if name != "specc":  # the root is a real directory of links, checked above
            assert out.joinpath(*name.split(".")).resolve() == folder, name
    assert (pkg / "__init__.py").resolve() == ROOT / "specc" / "__init__.py"
    assert lt.build(out) == []
    (pkg / "stale.py").symlink_to(ROOT / "specc" / "__init__.py")
    assert lt.build(out) == ["removed stale specc/stale.py"]


def test_specc_imports_from_the_tree_alone(tmp_path):
    lt = _linktree()
    out = tmp_path / "tree"
    lt.build(out)
    code = ("import sys\n"
            "sys.meta_path[:] = [f for f in sys.meta_path if 'editable' not in repr(f).lower()]\n"
            "import specc.cli, specc.planners.sea, specc.lang\n"
            "specc.lang.parse('env a : bool\\n', 'x.gr1')\n"  # grammar.lark, package data
            "print(specc.planners.sea.__file__)\n")
    env = {**os.environ, "PYTHONPATH": str(out), "PYTHONSAFEPATH": "1"}
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env,
                       capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    assert Path(r.stdout.strip()).is_relative_to(out)
