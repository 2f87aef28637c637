"""The on-disk cache of the package's import graph (bondcontact.codedeps): the graph it gives is the parse's,
an edit or a new module changes the key, and a cache that cannot be read or written only costs the parse."""

import json

import pytest

from bondcontact import codedeps

MODULES = ["bondcontact.fem.loads", "bondcontact.studies.atlas", "bondcontact.cli", "bondcontact.output.dataset"]


@pytest.fixture
def fresh(monkeypatch, tmp_path):
    """codedeps with its in-process caches emptied and its file cache in ``tmp_path`` (restored after)."""
    monkeypatch.setenv("BONDCONTACT_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(codedeps, "_CACHE", {"entries": None, "used": set(), "dirty": False})
    codedeps.imported_modules.cache_clear()
    yield tmp_path
    codedeps.imported_modules.cache_clear()


def parsed(module):
    return codedeps._parse_imports(module, codedeps.module_path(module).read_text())


def test_the_cached_graph_is_the_parsed_one(fresh):
    first = {m: codedeps.imported_modules(m) for m in MODULES}
    codedeps.module_files(*MODULES)  # saves
    stored = json.loads((fresh / "codedeps.json").read_text())
    assert len(stored) >= len(MODULES)
    codedeps.imported_modules.cache_clear()
    codedeps._CACHE.update(entries=None, used=set(), dirty=False)
    again = {m: codedeps.imported_modules(m) for m in MODULES}  # from the file now
    assert not codedeps._CACHE["dirty"]
    assert first == again == {m: parsed(m) for m in MODULES}


def test_an_entry_is_used_only_under_its_own_source(fresh):
    module = "bondcontact.fem.loads"
    source = codedeps.module_path(module).read_text()
    key = codedeps.cache_key(module, source)
    assert codedeps.cache_key(module, source + "\n") != key
    assert codedeps.cache_key("bondcontact.fem.models", source) != key
    # a planted entry under the true key is what the cache answers (so the key is what selects it)
    (fresh / "codedeps.json").write_text(json.dumps({key: ["bondcontact.case"]}))
    assert codedeps.imported_modules(module) == frozenset({"bondcontact.case"})


def test_a_new_module_file_changes_every_key(fresh, monkeypatch):
    module = "bondcontact.fem.loads"
    source = codedeps.module_path(module).read_text()
    before = codedeps.cache_key(module, source)
    codedeps._context_hash.cache_clear()
    real = codedeps.ROOT.rglob
    monkeypatch.setattr(type(codedeps.ROOT), "rglob",
                        lambda self, pattern: [*real(pattern), codedeps.ROOT / "fem" / "new_module.py"])
    try:
        assert codedeps.cache_key(module, source) != before
    finally:
        monkeypatch.undo()
        codedeps._context_hash.cache_clear()


@pytest.mark.parametrize("content", ["not json", "[1, 2]", '{"x": 3}'])
def test_a_damaged_cache_is_parsed_around(fresh, content):
    (fresh / "codedeps.json").write_text(content)
    assert {m: codedeps.imported_modules(m) for m in MODULES} == {m: parsed(m) for m in MODULES}


def test_no_cache_folder_or_an_unwritable_one_costs_only_the_parse(monkeypatch, tmp_path):
    monkeypatch.setattr(codedeps, "_CACHE", {"entries": None, "used": set(), "dirty": False})
    codedeps.imported_modules.cache_clear()
    monkeypatch.setenv("BONDCONTACT_CACHE_DIR", "")
    assert codedeps.cache_file() is None
    files = codedeps.module_files(*MODULES)
    blocked = tmp_path / "file"
    blocked.write_text("")  # a file where the folder should be: mkdir fails
    monkeypatch.setenv("BONDCONTACT_CACHE_DIR", str(blocked / "sub"))
    codedeps.imported_modules.cache_clear()
    codedeps._CACHE.update(entries=None, used=set(), dirty=False)
    assert codedeps.module_files(*MODULES) == files
    codedeps.imported_modules.cache_clear()
