#!/usr/bin/env python3
"""Build a tree of symlinks that lays out the checkout as the installed `specc`.

The stage folders at the top of the checkout (`lang/`, `compiler/`, ...) are
mapped onto the subpackages `specc.lang`, `specc.compiler`, ... by
`[tool.setuptools.package-dir]` in pyproject.toml.  An editable install resolves
that mapping with an import hook, which static tools (mypy, an editor's language
server) cannot follow.  This script reads the same mapping and builds

    build/linktree/specc/__init__.py -> ../../../specc/__init__.py   (one link per file of specc/)
    build/linktree/specc/lang        -> ../../../lang                 (one link per mapped folder)
    ...

so that `build/linktree` is an ordinary import root:

    python3 tools/linktree.py                          # build or refresh the tree
    PYTHONPATH=build/linktree python3 -m specc check examples/hsr_delivery.gr1
    python3 tools/typecheck.py                         # mypy -p specc over the tree

An editor points its extra import path at it (VS Code / Pylance:
`"python.analysis.extraPaths": ["build/linktree"]`).  Edits in the checkout are
seen through the links at once; run the script again only after adding or
removing a file of `specc/` itself or changing the mapping.  Running it again is
harmless: it makes the missing links, replaces wrong ones and removes stale ones,
and touches nothing that is not a symlink.  Standard library only.
"""
from __future__ import annotations

import argparse
import os
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_OUT = ROOT / "build" / "linktree"
SKIP = {"__pycache__"}


def package_dirs(pyproject: Path) -> dict[str, Path]:
    """The `[tool.setuptools.package-dir]` mapping: package name -> folder (absolute)."""
    with pyproject.open("rb") as f:
        data = tomllib.load(f)
    try:
        mapping = data["tool"]["setuptools"]["package-dir"]
    except KeyError:
        raise SystemExit(f"{pyproject}: no [tool.setuptools.package-dir] table") from None
    base = pyproject.parent
    return {name: (base / folder).resolve() for name, folder in mapping.items() if name}


def plan(mapping: dict[str, Path], out: Path) -> dict[Path, Path]:
    """The links to make: link path -> target (absolute).

    A top-level package is a real directory of the tree with one link per entry of
    its folder; a subpackage is one directory link, unless its folder is already
    the folder of its parent package's link plus its own name (`specc.planners.sea`
    is `planners/sea`, reached through the `planners` link)."""
    links: dict[Path, Path] = {}
    linked: dict[str, Path] = {}  # package -> the folder its tree directory shows
    for name in sorted(mapping, key=lambda n: n.count(".")):
        folder = mapping[name]
        if not folder.is_dir():
            raise SystemExit(f"package {name!r}: folder {folder} does not exist")
        parent, _, leaf = name.rpartition(".")
        if not parent:
            for entry in sorted(folder.iterdir()):
                if entry.name not in SKIP and not entry.name.startswith("."):
                    links[out / name / entry.name] = entry
            linked[name] = folder
            continue
        if parent not in linked:
            raise SystemExit(f"package {name!r}: its parent {parent!r} is not mapped")
        if linked[parent] / leaf == folder:  # nested: already inside the parent's link
            linked[name] = folder
            continue
        if "." in parent:
            raise SystemExit(f"package {name!r}: {folder} is not inside the folder of {parent!r};"
                             " a link there would write into the checkout")
        links[out / parent / leaf] = folder
        linked[name] = folder
    return links


def build(out: Path = DEFAULT_OUT, pyproject: Path = ROOT / "pyproject.toml") -> list[str]:
    """Make the tree under `out` match the mapping; returns what changed, one line each."""
    links = plan(package_dirs(pyproject), out)
    changes: list[str] = []
    for link, target in links.items():
        rel = os.path.relpath(target, link.parent)
        if link.is_symlink():
            if os.readlink(link) == rel:
                continue
            link.unlink()
        elif link.exists():
            raise SystemExit(f"{link} exists and is not a symlink; remove it by hand")
        link.parent.mkdir(parents=True, exist_ok=True)
        link.symlink_to(rel, target_is_directory=target.is_dir())
        changes.append(f"{link.relative_to(out)} -> {rel}")
    wanted = set(links)
    for directory in sorted({link.parent for link in links}):
        for entry in directory.iterdir():
            if entry.is_symlink() and entry not in wanted:
                entry.unlink()
                changes.append(f"removed stale {entry.relative_to(out)}")
    for entry in out.iterdir() if out.is_dir() else ():
        if entry.is_symlink() and entry not in wanted:
            entry.unlink()
            changes.append(f"removed stale {entry.relative_to(out)}")
    return changes


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT,
                    help="where to build the tree (default: build/linktree of the checkout)")
    ap.add_argument("-q", "--quiet", action="store_true", help="print nothing")
    args = ap.parse_args(argv)
    changes = build(args.out.resolve())
    if not args.quiet:
        for line in changes:
            print(line)
        print(f"{args.out}: {'up to date' if not changes else f'{len(changes)} change(s)'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
