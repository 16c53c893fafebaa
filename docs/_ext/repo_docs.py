"""Sphinx glue for this repository's docs: the docstrings' plain-text habits and the guide pages' links.

Two small rewrites, so that ``sphinx-build -W`` (warnings as errors) passes on text written to be read
in ``help()`` and on GitHub:

- Docstrings (``autodoc-process-docstring``): they are reST fields (``:param name:``, SB3's style), with
  Gymnasium's Markdown section headings (``## Action Space``) and pipe tables in the env's class
  docstring, and ``|x|`` meaning an absolute value. :func:`normalize_docstring` turns headings into
  rubrics, pipe tables into ``list-table`` directives, escapes the ``|`` of ``|x|`` (reST would read a
  substitution), and ends a field list with a blank line before a following paragraph.
- Guide pages (``source-read``): docs/*.md link files of the repository outside docs/ (benchmark
  reports, source files) by relative path, which work on GitHub but are no pages of the site.
  :func:`rewrite_outside_links` makes a link to such a file a download link (MyST's ``path:``: the
  site carries a copy of the file) and a link to a folder its path in code.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

__all__ = ["normalize_docstring", "rewrite_outside_links", "setup"]

_HEADING = re.compile(r"^(#{1,6})\s+(.+?)\s*#*\s*$")
_TABLE_ROW = re.compile(r"^\|.*\|\s*$")
_TABLE_RULE = re.compile(r"^\|(\s*:?-+:?\s*\|)+\s*$")
# |text| as reST's substitution reference would read it: no space just inside the bars.
_BARS = re.compile(r"(?<![\w\\|])\|(?=\S)([^|`]*?\S)?\|(?![\w|])")
_LITERAL = re.compile(r"(``.*?``)")
_FIELD = re.compile(r"^:[^:]+:")
# [text](target) with a relative target (no scheme, no anchor-only link).
_LINK = re.compile(r"\[([^\]]+)\]\((?![a-z][a-z0-9+.-]*:|#)([^)\s]+)\)")


def _cells(row: str) -> list[str]:
    return [cell.strip() for cell in row.strip().strip("|").split("|")]


def _list_table(rows: list[str]) -> list[str]:
    header, body = _cells(rows[0]), [_cells(row) for row in rows[2:]]
    lines = [".. list-table::", "   :header-rows: 1", ""]
    for cells in (header, *body):
        for index, cell in enumerate(cells):
            lines.append(f"   {'*' if index == 0 else ' '} - {_escape_bars(cell)}")
    return [*lines, ""]


def _escape_bars(line: str) -> str:
    """``|x|`` outside inline literals written as ``\\|x\\|``: text, not a substitution reference."""
    parts = _LITERAL.split(line)
    for index in range(0, len(parts), 2):  # the even parts lie outside ``...``
        parts[index] = _BARS.sub(lambda match: match.group(0).replace("|", r"\|"), parts[index])
    return "".join(parts)


def _indent(line: str) -> int:
    return len(line) - len(line.lstrip())


def normalize_docstring(lines: list[str]) -> list[str]:
    """A docstring's lines (as autodoc hands them: dedented) in the reST that renders what they mean.

    :param lines: the docstring's lines
    :return: the rewritten lines: Markdown headings as rubrics, Markdown pipe tables as list-tables,
        ``|x|`` escaped outside literals and literal blocks, a blank line after a field list that a
        paragraph follows directly
    """
    out: list[str] = []
    literal_indent: int | None = None  # inside a literal block (after ``::``): its introducing indent
    in_field = False
    index = 0
    while index < len(lines):
        line = lines[index]
        stripped = line.strip()
        if literal_indent is not None:
            if stripped and _indent(line) <= literal_indent:
                literal_indent = None
            else:
                out.append(line)
                index += 1
                continue
        if (
            _TABLE_ROW.match(stripped)
            and index + 1 < len(lines)
            and _TABLE_RULE.match(lines[index + 1].strip())
        ):
            end = index
            while end < len(lines) and _TABLE_ROW.match(lines[end].strip()):
                end += 1
            out.extend(["", *_list_table([row.strip() for row in lines[index:end]])])
            index, in_field = end, False
            continue
        heading = _HEADING.match(line)
        if heading:
            out.extend(["", f".. rubric:: {heading.group(2)}", ""])
            index, in_field = index + 1, False
            continue
        if in_field and stripped and _indent(line) == 0 and not _FIELD.match(line):
            out.append("")  # the field list ends here: reST needs the blank line
        if stripped:
            in_field = bool(_FIELD.match(line)) or (in_field and _indent(line) > 0)
        if stripped.endswith("::") or stripped.startswith(".. code-block::"):
            literal_indent = _indent(line)
        out.append(line if stripped.startswith(">>>") else _escape_bars(line))
        index += 1
    return out


def _process_docstring(app: Any, what: str, name: str, obj: Any, options: Any, lines: list[str]) -> None:
    lines[:] = normalize_docstring(lines)


def rewrite_outside_links(text: str, page: Path, docs_root: Path) -> str:
    """The Markdown of a guide page with its links to repository files outside ``docs_root`` rewritten.

    :param text: the page's Markdown
    :param page: the page's file (relative links are resolved from its folder)
    :param docs_root: the folder the site is built from
    :return: the text with ``[text](../file)`` as ``[text](path:../file)`` (a download link) and
        ``[text](../folder/)`` as ``text (`folder/`)``; links inside ``docs_root`` and external links
        are unchanged
    """
    root = docs_root.resolve()
    repository = root.parent

    def rewrite(match: re.Match[str]) -> str:
        label, target = match.group(1), match.group(2)
        path_part = target.split("#", 1)[0]
        resolved = (page.parent / path_part).resolve()
        if resolved.is_relative_to(root) or not resolved.exists():
            return match.group(0)
        if resolved.is_dir():
            inside = resolved.is_relative_to(repository)
            shown = resolved.relative_to(repository).as_posix() if inside else path_part
            return f"{label} (`{shown}/`)"
        return f"[{label}](path:{path_part})"

    return _LINK.sub(rewrite, text)


def _source_read(app: Any, docname: str, source: list[str]) -> None:
    page = Path(app.env.doc2path(docname))
    if page.suffix == ".md":
        source[0] = rewrite_outside_links(source[0], page, Path(app.srcdir))


def setup(app: Any) -> dict[str, Any]:
    app.connect("autodoc-process-docstring", _process_docstring)
    app.connect("source-read", _source_read)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
