#!/usr/bin/env python3
"""Type-check specc with mypy: `python3 tools/typecheck.py [mypy options]`.

Builds or refreshes build/linktree (tools/linktree.py) and runs `mypy` with the
`[tool.mypy]` configuration of pyproject.toml, which checks `-p specc` with the
link tree as its search path.  mypy's paths (build/linktree/specc/lang/ast.py)
are printed as the checkout's files (lang/ast.py), so an editor or a terminal
jumps to the file to edit.  Exits with mypy's status: 0 clean, 1 errors, 2 usage.
Needs mypy (in the `test` extra: `python3 -m pip install -e ".[test]"`).
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import linktree  # noqa: E402  (the sibling script)

LOCATION = re.compile(r"^(?P<path>[^\s:][^:]*\.pyi?)(?P<rest>:.*)$")


def checkout_path(path: str, cwd: Path) -> str:
    """A path mypy printed, relative to the checkout if it is a file of it."""
    real = Path(os.path.realpath(cwd / path))
    try:
        return str(real.relative_to(linktree.ROOT))
    except ValueError:
        return path


def main(argv: list[str]) -> int:
    linktree.build()
    cwd = linktree.ROOT
    cmd = [sys.executable, "-m", "mypy", "--config-file", str(cwd / "pyproject.toml"), *argv]
    try:
        proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, check=False)
    except OSError as e:
        print(f"typecheck: cannot run mypy: {e}", file=sys.stderr)
        return 2
    if proc.returncode != 0 and "No module named mypy" in proc.stderr:
        print('typecheck: mypy is not installed (python3 -m pip install -e ".[test]")',
              file=sys.stderr)
        return 2
    for line in proc.stdout.splitlines():
        m = LOCATION.match(line)
        print(checkout_path(m["path"], cwd) + m["rest"] if m else line)
    sys.stderr.write(proc.stderr)
    return proc.returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
