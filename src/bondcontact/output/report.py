"""The reproduction report: reStructuredText with Jinja2 placeholders, rendered to one self-contained HTML file.

The sources are in ``paper/``: a frame (``reproduction.rst.j2``) and one
section per paper artefact (``sections/<key>.rst.j2``).  A section starts with
YAML front matter between ``---`` lines, which registers the artefact::

    ---
    title: "Fig. 6: the two analytical bond models"
    order: 60                      # position in the report
    paper: Fig. 6                  # the paper's artefact this section regenerates
    figures: [fig6]                # results/figures/<name>.<png|svg|jpg>
    tables: {claims: results/tables/claims.csv}
    datasets: {analytical: results/datasets/analytical.nc}
    statement: >-                  # what the paper showed, in its words
      ...
    ---
    body: reStructuredText; Jinja2 sees data.<name> (xarray Datasets),
    tables.<name> (Table), figure(), table(), num(), pct() and config.

The workflow includes a section when every file it names can be produced
(``workflow/rules/report.smk``), so a section appears as soon as its artefact
is in the workflow.  Numbers in the text are read from those files at render
time; the Jinja environment is strict, so a missing value stops the render.
docutils embeds every image as a ``data:`` URI and the stylesheets inline: the
HTML file stands alone.
"""

from __future__ import annotations

import csv
import math
import os
import platform
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import yaml

from .report_tables import Link, Table, human, indent, num, pct, read_table, table
from .report_verdicts import Verdict, joint_sentence, verdict_sentence, verdict_table, verdicts

__all__ = ["EMBEDDABLE", "Section", "Table", "Link", "Verdict", "read_section", "read_sections", "figure_file",
           "required_files", "read_table", "read_benchmarks", "machine", "human", "table", "alt_text", "verdicts",
           "verdict_sentence", "joint_sentence", "verdict_table", "relative_href", "render", "external_references"]

#: figure formats an HTML page can show inline, in order of preference.
EMBEDDABLE = ("png", "svg", "jpg", "jpeg")

_FRONT_MATTER = re.compile(r"\A---\s*\n(.*?)\n---\s*\n", re.DOTALL)


@dataclass(frozen=True)
class Section:
    """One report section, read from ``paper/sections/<key>.rst.j2``."""

    path: Path
    key: str
    title: str
    order: float
    paper: str
    statement: str
    figures: tuple[str, ...] = ()
    tables: Mapping[str, str] = field(default_factory=dict)
    datasets: Mapping[str, str] = field(default_factory=dict)
    body: str = ""


def read_section(path: str | os.PathLike) -> Section:
    """Parse a section file: YAML front matter, then the Jinja2/reST body."""
    path = Path(path)
    text = path.read_text()
    match = _FRONT_MATTER.match(text)
    if not match:
        raise ValueError(f"{path}: a report section must start with YAML front matter between '---' lines")
    meta = yaml.safe_load(match.group(1)) or {}
    unknown = set(meta) - {"title", "order", "paper", "statement", "figures", "tables", "datasets"}
    if unknown or "title" not in meta:
        raise ValueError(f"{path}: front matter needs 'title'; unknown keys {sorted(unknown)}")
    return Section(
        path=path, key=path.name.split(".")[0], title=str(meta["title"]), order=float(meta.get("order", 50)),
        paper=str(meta.get("paper", "")), statement=str(meta.get("statement", "")).strip(),
        figures=tuple(meta.get("figures") or ()), tables=dict(meta.get("tables") or {}),
        datasets=dict(meta.get("datasets") or {}), body=text[match.end():],
    )


def read_sections(directory: str | os.PathLike) -> list[Section]:
    """Every ``*.rst.j2`` section in ``directory``, in report order (``order``, then file name)."""
    sections = [read_section(p) for p in sorted(Path(directory).glob("*.rst.j2"))]
    return sorted(sections, key=lambda s: (s.order, s.key))


def figure_file(name: str, formats: Sequence[str]) -> str:
    """``results/figures/<name>.<ext>`` for the first of ``formats`` that HTML can embed."""
    for ext in formats:
        if ext.lower() in EMBEDDABLE:
            return f"results/figures/{name}.{ext}"
    raise ValueError(f"the report embeds figures as one of {EMBEDDABLE}; config plot/formats is {list(formats)}: "
                     "add png")


def required_files(section: Section, formats: Sequence[str]) -> list[str]:
    """The result files a section reads (workdir-relative): its figures, tables and datasets."""
    return [*(figure_file(f, formats) for f in section.figures), *section.tables.values(),
            *section.datasets.values()]


def read_benchmarks(paths: Iterable[str | os.PathLike]) -> list[dict]:
    """Snakemake ``benchmark:`` files as ``{job, s, cpu_time, max_rss}`` (MB, s); the last line of each file."""
    out = []
    for path in sorted(map(Path, paths)):
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f, delimiter="\t"))
        if not rows:
            continue
        row = rows[-1]
        out.append({"job": str(path.with_suffix("")).replace(os.sep, "/").split("benchmarks/", 1)[-1],
                    **{k: _float(row.get(k)) for k in ("s", "cpu_time", "max_rss")}})
    return out


def _float(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def machine() -> dict[str, str]:
    """Where the report was rendered: OS, Python, CPU model and count, memory."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    info = {"platform": platform.platform(), "python": platform.python_version(), "cpu": cpu,
            "logical CPUs": str(os.cpu_count())}
    try:
        kb = int(Path("/proc/meminfo").read_text().split("MemTotal:")[1].split()[0])
        info["memory"] = f"{kb / 2**20:.1f} GiB"
    except (OSError, IndexError, ValueError):
        pass
    return info


# --- helpers the templates call ------------------------------------------------------------------------------


def nearest(coord, x: float) -> float:
    """The value of the 1-D coordinate ``coord`` nearest to ``x``."""
    values = [float(v) for v in coord.values]
    return min(values, key=lambda v: abs(v - x))


def alt_text(caption: str) -> str:
    """A figure's alt text: its whole caption on one line (not cut at the first full stop, which is often "Fig.")."""
    return " ".join(str(caption).split())


def _figure(path: str, caption: str, alt: str = "") -> str:
    alt = alt_text(alt or caption)
    return (f".. figure:: {Path(path).resolve()}\n   :alt: {alt}\n   :width: 100%\n\n"
            f"{indent(caption)}\n")


def literal(text: str) -> str:
    """``text`` as a reST literal block."""
    return "::\n\n" + indent(text) + "\n"


# --- rendering ----------------------------------------------------------------------------------------------


def relative_href(path: str | os.PathLike, report_dir: str | os.PathLike) -> str:
    """The href of the result file ``path`` (working-directory relative) from a page in ``report_dir``."""
    return Path(os.path.relpath(path, report_dir)).as_posix()


def _environment(loader_dir: Path, report_dir: str | os.PathLike = "."):
    import jinja2

    def table_linked(rows, *args, link=None, **kwargs):
        """table(), where ``link=True`` links the shown CSV file (a :class:`Table`) from the report."""
        if link is True:
            link = relative_href(rows.path, report_dir)
        return table(rows, *args, link=link, **kwargs)

    def link(text, target):
        """A link to a section (``#key``) or to a result file (working-directory relative)."""
        href = target if str(target).startswith(("#", "http")) else relative_href(target, report_dir)
        return Link(str(text), href)

    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(loader_dir)), undefined=jinja2.StrictUndefined,
                             keep_trailing_newline=True, autoescape=False)
    env.filters.update(num=num, pct=pct, indent_rst=indent)
    env.globals.update(num=num, pct=pct, table=table_linked, literal=literal, nearest=nearest, link=link, zip=zip,
                       len=len, sorted=sorted, min=min, max=max, abs=abs, float=float, round=round)
    return env


def _open_datasets(paths: Mapping[str, str]) -> dict:
    import xarray as xr

    out = {}
    for name, path in paths.items():
        with xr.open_dataset(path) as ds:
            out[name] = ds.load()
    return out


def render_section(env, section: Section, formats: Sequence[str], context: Mapping, data: Mapping) -> str:
    """The section's reST: title, the paper's statement, then its rendered body."""
    tables = {name: read_table(path) for name, path in section.tables.items()}
    figures = {name: figure_file(name, formats) for name in section.figures}

    def figure(name: str, caption: str, alt: str = "") -> str:
        return _figure(figures[name], caption, alt)

    body = env.from_string(section.body).render(
        **context, section=section, data={k: data[k] for k in section.datasets}, tables=tables, figure=figure,
        figures=figures)
    title = section.title
    head = f".. _{section.key}:\n\n{title}\n{'=' * len(title)}\n\n"
    if section.statement:
        head += (f".. admonition:: What the paper shows ({section.paper or 'the paper'})\n\n"
                 f"{indent(section.statement)}\n\n")
    return head + body


def to_html(rst: str, stylesheets: Sequence[str | os.PathLike] = (), source_path: str = "reproduction.rst") -> str:
    """reST -> one HTML5 page with images as ``data:`` URIs and stylesheets inline; warnings are errors."""
    from docutils.core import publish_string
    from docutils.utils import SystemMessage

    try:
        return _publish(publish_string, rst, source_path, stylesheets)
    except SystemMessage as exc:
        match = re.search(r":(\d+): \(", str(exc))
        if not match:
            raise
        line = int(match.group(1))
        lines = rst.splitlines()
        excerpt = "\n".join(f"{i + 1:5d}| {lines[i]}" for i in range(max(0, line - 4), min(len(lines), line + 3)))
        raise ValueError(f"reStructuredText error in the rendered report: {exc}\n{excerpt}") from None


def _publish(publish_string, rst, source_path, stylesheets):
    return publish_string(
        rst, source_path=source_path, writer="html5",
        settings_overrides={
            "image_loading": "embed", "embed_stylesheet": True,
            "stylesheet_path": ["minimal.css", "plain.css", *map(str, stylesheets)],
            "math_output": "MathML", "report_level": 2, "halt_level": 2, "output_encoding": "unicode",
            "section_self_link": True, "input_encoding": "utf-8",
        },
    )


def render(frame: str | os.PathLike, sections: Sequence[Section], output: str | os.PathLike, *,
           formats: Sequence[str], context: Mapping | None = None, registry: Sequence[Section] = (),
           stylesheets: Sequence[str | os.PathLike] = ()) -> Path:
    """Render ``frame`` with ``sections`` into the self-contained HTML file ``output`` (atomically).

    The frame sees ``sections`` (pairs of :class:`Section` and its rendered
    reST), ``registry`` (every known section, also those not in this run),
    ``active`` (the keys of ``sections``), ``data`` (every section's datasets),
    ``verdicts`` (:func:`verdicts` of every table with a ``reproduced``
    column) and ``verdict_table`` (their summary, :func:`verdict_table`), and
    ``context``.  Links to result files are relative to ``output``'s folder.
    """
    frame = Path(frame)
    report_dir = Path(output).parent
    env = _environment(frame.parent, report_dir)
    context = dict(context or {})
    context.setdefault("rendered", datetime.now(timezone.utc).isoformat(timespec="seconds"))
    context.setdefault("machine", machine())
    paths = {}
    for s in sections:
        for name, path in s.datasets.items():
            if paths.setdefault(name, path) != path:
                raise ValueError(f"dataset name {name!r} means both {paths[name]} and {path} ({s.path})")
    data = _open_datasets(paths)
    rendered = [(s, render_section(env, s, formats, context, data)) for s in sections]
    found, joint = [], []
    for s in sections:
        for path in s.tables.values():
            t = read_table(path)
            if "reproduced" in t.header:
                found += verdicts(t, (Link("in this report", f"#{s.key}"),
                                      Link(Path(path).name, relative_href(path, report_dir))))
            if "primary_reproduced" in t.header:
                joint.append(joint_sentence(t) + f" ({Path(path).name})")
    rst = env.get_template(frame.name).render(**context, sections=rendered, registry=registry, data=data,
                                               active={s.key for s in sections}, verdicts=found,
                                               verdict_sentence=" ".join([verdict_sentence(found), *joint]),
                                               verdict_table=verdict_table(found) if found else "")
    page = to_html(rst, stylesheets, source_path=str(frame))
    from .dataset import write_text

    return write_text(page, output)


_EXTERNAL = re.compile(r"""<(?:img|script|link|iframe|source|video|audio)\b[^>]*?\b(?:src|href)\s*=\s*["']([^"']+)""",
                       re.IGNORECASE)


def external_references(page: str) -> list[str]:
    """URIs of images, scripts, stylesheets and frames the page would load (none, for a self-contained page)."""
    return [uri for uri in _EXTERNAL.findall(page) if not uri.startswith("data:")]


class _ConfigDumper(yaml.SafeDumper):
    """Mappings in block style, lists of scalars on one line: the layout of config/*.yaml."""


_ConfigDumper.add_representer(list, lambda d, v: d.represent_sequence("tag:yaml.org,2002:seq", v, flow_style=True))


def config_yaml(config: Mapping) -> str:
    """The resolved config as YAML, laid out like config/config.yaml."""
    return yaml.dump(_plain(config), Dumper=_ConfigDumper, sort_keys=False, default_flow_style=False, width=110)


def _plain(obj):
    if isinstance(obj, Mapping):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    return obj


def provenance_context(config: Mapping, *, configfiles: Sequence[str] = (), datasets: Sequence[str] = (),
                       benchmarks: Iterable[str | os.PathLike] = (), repo: str | os.PathLike | None = None) -> dict:
    """What the frame's provenance appendix shows: ``run``, ``datasets``, ``versions``, ``benchmarks``, ``config_yaml``.

    ``run`` is the checkout the report was rendered from (commit, dirty flag)
    and the SHA-256 of the whole resolved ``config``; ``datasets`` are each
    netCDF file's own provenance attributes (written when it was computed)
    with the file's SHA-256.
    """
    import xarray as xr

    from .provenance import config_sha256, file_sha256, git_state, package_versions

    commit, dirty = git_state(repo)
    versions = package_versions()
    rows = []
    for path in sorted(set(datasets)):
        with xr.open_dataset(path) as ds:
            attrs = dict(ds.attrs)
        differ = sorted(name for name, v in versions.items()
                        if attrs.get(f"version_{name.replace('-', '_')}", v) != v)
        rows.append({"path": path, "git_commit": attrs.get("git_commit", "n/a"),
                     "git_dirty": attrs.get("git_dirty", "n/a"), "config_sha256": attrs.get("config_sha256", "n/a"),
                     "date_created": attrs.get("date_created", "n/a"), "sha256": file_sha256(path),
                     "versions_differ": differ})
    jobs = read_benchmarks(benchmarks)
    return {
        "run": {"commit": commit, "dirty": dirty, "config_sha256": config_sha256(config),
                "configfiles": [str(p) for p in configfiles]},
        "datasets": rows,
        "versions": {"python": platform.python_version(), **versions},
        "benchmarks": jobs,
        "total_job_seconds": sum(j["s"] for j in jobs if not math.isnan(j["s"])),
        "config_yaml": config_yaml(config),
        "config": _plain(config),  # sections read their settings from it (e.g. config.claims.tolerance_pp)
    }
