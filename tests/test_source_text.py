"""The project's own text files are clean UTF-8 text: no ASCII control character but the newline (and the tab,
which only a Makefile needs). A TeX docstring once went through a non-raw string and left form feeds and
backspaces where \\frac and \\beta belonged; this finds such damage anywhere in the sources, tests, workflow and docs."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SUFFIXES = {".py", ".md", ".yaml", ".yml", ".smk", ".toml", ".rst", ".cfg", ".txt", ".json", ".sh"}
CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f]")  # everything below space but \t (09) and \n (0a)


def text_files():
    for top in ("src", "tests", "workflow", "docs", "config", "benchmarks", "ci", "profiles", "paper"):
        for path in sorted((ROOT / top).rglob("*")):
            if path.is_file() and path.suffix in SUFFIXES and "__pycache__" not in path.parts:
                yield path
    yield from sorted(p for p in ROOT.glob("*.md"))
    yield ROOT / "Snakefile"


def test_text_files_have_no_control_characters():
    bad = []
    for path in text_files():
        text = path.read_text(encoding="utf-8")  # raises on invalid UTF-8
        for n, line in enumerate(text.splitlines(), 1):
            if CONTROL.search(line) or (path.suffix != ".md" and "\t" in line and path.name != "Makefile"):
                bad.append(f"{path.relative_to(ROOT)}:{n}")
    assert not bad, "control characters (or tabs) in: " + ", ".join(bad[:20])


# a backslash that is not itself escaped, before a TeX word
TEX = re.compile(r"(?<!\\)(?:\\\\)*\\(nu|ne|beta|frac|tfrac|to|tau|theta|alpha|lambda|rho|sigma|epsilon|varphi|phi|xi|kappa|psi|"
                 r"chi|eta|zeta|omega|delta|Delta|gamma|partial|sqrt|cdot|bar|hat|approx|le|ge|infty)(?![a-zA-Z])")


def test_tex_in_python_strings_is_raw():
    # TeX in a plain string is read as escapes: "\nu" a newline and "u", "\beta" a backspace and "eta"
    import io
    import tokenize

    bad = []
    for path in (p for p in text_files() if p.suffix == ".py"):
        for tok in tokenize.generate_tokens(io.StringIO(path.read_text(encoding="utf-8")).readline):
            if tok.type != tokenize.STRING:
                continue
            prefix = tok.string[:tok.string.index(tok.string.lstrip("rRbBuUfF")[0])].lower()
            if "r" not in prefix and TEX.search(tok.string):
                bad.append(f"{path.relative_to(ROOT)}:{tok.start[0]}")
    assert not bad, "TeX in a string that is not raw: " + ", ".join(bad[:20])
