"""Which source files a module's results depend on: the transitive closure of its imports within the package.

The workflow's rules take these files as inputs, so editing a module reruns
exactly the rules whose code imports it (directly or not) and no others.  The
imports are read statically (:mod:`ast`), including those inside functions,
so the answer is conservative: a module that might be used is a dependency.
The same graph is what ``tests/test_layers.py`` checks the package's layering on.

Parsing the package's ~80 modules took 0.8 s of every snakemake start (a no-op rerun's 4.4 s on the
slower 2-core machine), so each module's imports are kept in a small JSON file,
``$BONDCONTACT_CACHE_DIR/codedeps.json`` (default ``$XDG_CACHE_HOME/bondcontact``, else
``~/.cache/bondcontact``), keyed by a hash of the module's name and source, of this file's source and of
the package's list of module files: an edited module, an edited parser or a new module means a parse anew,
so a stale entry is never used.  Set
``BONDCONTACT_CACHE_DIR`` to an empty string to switch the cache off; an unwritable folder only costs the
parse.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import json
import os
import tempfile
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


def cache_file() -> Path | None:
    """Where the parsed imports are kept (None: no cache)."""
    folder = os.environ.get("BONDCONTACT_CACHE_DIR")
    if folder is None:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        folder = os.path.join(base, "bondcontact")
    return Path(folder, "codedeps.json") if folder else None


@functools.cache
def _context_hash() -> str:
    """What a module's parsed imports depend on besides its source: this parser, and which modules exist (an
    imported name that is a module today, and not an attribute, may be a new file)."""
    files = sorted(str(p.relative_to(ROOT)) for p in ROOT.rglob("*.py"))
    return hashlib.blake2b(Path(__file__).read_bytes() + "\0".join(files).encode(), digest_size=8).hexdigest()


#: the cache file's entries read so far, the keys this process used, and whether new ones are to be written
_CACHE: dict = {"entries": None, "used": set(), "dirty": False}
#: beyond this many entries, a save keeps only the ones this process used (edits leave stale keys behind)
CACHE_MAX_ENTRIES = 1000


def _cached() -> dict:
    if _CACHE["entries"] is None:
        path, entries = cache_file(), {}
        if path is not None:
            try:
                entries = json.loads(path.read_text())
            except (OSError, ValueError):
                entries = {}
        _CACHE["entries"] = entries if isinstance(entries, dict) else {}
    return _CACHE["entries"]


def _save() -> None:
    """Write the cache if it gained entries (atomically: a concurrent reader sees the old file or the new)."""
    path = cache_file()
    if not _CACHE["dirty"] or path is None:
        return
    try:
        if len(_CACHE["entries"]) > CACHE_MAX_ENTRIES:
            _CACHE["entries"] = {k: v for k, v in _CACHE["entries"].items() if k in _CACHE["used"]}
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".codedeps-", suffix=".json")
        with os.fdopen(fd, "w") as f:
            json.dump(_CACHE["entries"], f, sort_keys=True)
        os.replace(tmp, path)
        _CACHE["dirty"] = False
    except OSError:
        pass  # no cache: the next start parses again


def cache_key(module: str, source: str) -> str:
    """The cache's key of ``module``'s imports: its name and source, this parser and the package's file list."""
    return hashlib.blake2b(f"{_context_hash()}\0{module}\0{source}".encode(), digest_size=16).hexdigest()


@functools.cache
def imported_modules(module: str) -> frozenset[str]:
    """The package's modules that ``module`` (a full dotted name) imports anywhere in its source."""
    source = module_path(module).read_text()
    key = cache_key(module, source)
    entries = _cached()
    _CACHE["used"].add(key)
    if isinstance(entries.get(key), list):
        return frozenset(entries[key])
    found = _parse_imports(module, source)
    entries[key] = sorted(found)
    _CACHE["dirty"] = True
    return found


def _parse_imports(module: str, source: str) -> frozenset[str]:
    tree = ast.parse(source, filename=str(module_path(module)))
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
    _save()
    return sorted(f for f in files if not f.endswith("__init__.py"))
