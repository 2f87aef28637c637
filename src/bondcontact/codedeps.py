"""Which source files a module's results depend on: the transitive closure of its imports within the package.

The workflow's rules take these files as inputs, so editing a module reruns
exactly the rules whose code imports it (directly or not) and no others.  The
imports are read statically (:mod:`ast`), including those inside functions,
so the answer is conservative: a module that might be used is a dependency.
The same graph is what ``tests/test_layers.py`` checks the package's layering on.
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path

__all__ = ["PACKAGE", "module_path", "imported_modules", "closure", "module_files"]

PACKAGE = "bondcontact"


#: the package's source folder (found without importing the package's modules)
ROOT = Path(__file__).parent


@functools.cache
def module_path(name: str) -> Path:
    """The source file of ``bondcontact.<name>`` (``name`` may itself start with ``bondcontact.``).

    Found in the package's folder, not by :func:`importlib.util.find_spec`, which imports the parents of a
    dotted name: asked about ``bondcontact.fem.solid3d.solve`` (a function imported from a module), it
    imported the module and scikit-fem with it, at every workflow start.
    """
    full = name if name.startswith(PACKAGE + ".") or name == PACKAGE else f"{PACKAGE}.{name}"
    parts = full.split(".")[1:]
    base = ROOT.joinpath(*parts)
    for path in (base / "__init__.py", base.with_suffix(".py")):
        if path.is_file():  # subpackages may be namespace packages (no __init__.py)
            return path
    raise ModuleNotFoundError(f"no module {full}")


def _resolve(module: str, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    parts = module.split(".")
    is_package = module_path(module).name == "__init__.py"
    base = parts if is_package else parts[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


@functools.cache
def imported_modules(module: str) -> frozenset[str]:
    """The package's modules that ``module`` (a full dotted name) imports anywhere in its source."""
    tree = ast.parse(module_path(module).read_text(), filename=str(module_path(module)))
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(module, node)
            # "from . import x" names submodules; "from .m import f" names the module m
            names = [f"{target}.{a.name}" for a in node.names] + [target]
        else:
            continue
        for name in names:
            if name == PACKAGE or name.startswith(PACKAGE + "."):
                try:
                    module_path(name)
                except ModuleNotFoundError:
                    continue  # an attribute imported from a module, not a module
                found.add(name)
    found.discard(module)
    return frozenset(found)


def closure(module: str) -> list[str]:
    """``module`` and every package module it imports, transitively, sorted."""
    full = module if module.startswith(PACKAGE) else f"{PACKAGE}.{module}"
    seen, todo = set(), [full]
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        todo.extend(imported_modules(m) - seen)
    return sorted(seen)


def module_files(*modules: str) -> list[str]:
    """The source files of :func:`closure` of every module named, as strings, sorted (package ``__init__`` files omitted)."""
    files = {str(module_path(m)) for name in modules for m in closure(name)}
    return sorted(f for f in files if not f.endswith("__init__.py"))
