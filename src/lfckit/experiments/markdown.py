"""Markdown pieces the report sections share: figures, heading anchors, the table of contents.

:func:`slug` is the anchor of a heading; :func:`toc` links every ``##``/``###`` heading of a
page to it, and :func:`lfckit.experiments.html.markdown_to_html` gives each heading that
anchor as its ``id``, so the contents work in ``report.html`` as in ``report.md`` (GitHub-style
anchors).
"""

from __future__ import annotations

import re

from lfckit.experiments.facts import Facts, paper_facts
from lfckit.experiments.model import Reproduction

__all__ = ["facts_of", "fig_md", "slug", "toc"]

_HEADING = re.compile(r"^(#{2,3})\s(.+?)\s*$")


def facts_of(rep: Reproduction) -> Facts:
    """The facts of a reproduction (computed when it has none)."""
    return rep.facts if rep.facts is not None else paper_facts()


def fig_md(figs: dict[str, str], name: str) -> list[str]:
    """A figure and its caption as Markdown lines (none if ``name`` was not drawn)."""
    if name not in figs:
        return []
    return [f"![{figs[name]}]({name})", "", f"*{figs[name]}*", ""]


def slug(text: str, seen: dict[str, int] | None = None) -> str:
    """The anchor of a heading: lower case, punctuation dropped, blanks as ``-``; a repeated
    anchor gets ``-1``, ``-2`` … (``seen`` counts the anchors of one page).

    Examples
    --------
    >>> slug("Case 2: step load (Tables 4, 5, Fig. 5)")
    'case-2-step-load-tables-4-5-fig-5'
    """
    s = re.sub(r"[^\w\- ]", "", text.strip().lower()).replace(" ", "-")
    if seen is None:
        return s
    k = seen.get(s, 0)
    seen[s] = k + 1
    return s if k == 0 else f"{s}-{k}"


def toc(md: str, *, title: str = "Contents") -> str:
    """A table of contents of the ``##`` and ``###`` headings of ``md`` (nested list of links).

    The anchors are counted over the whole page as :func:`lfckit.experiments.html.
    markdown_to_html` counts them, with the contents' own heading first.
    """
    seen: dict[str, int] = {}
    slug(title, seen)
    lines = [f"## {title}", ""]
    fence = False
    for line in md.splitlines():
        if line.startswith("```"):
            fence = not fence
        m = None if fence else _HEADING.match(line)
        if m:
            indent = "  " * (len(m.group(1)) - 2)
            lines.append(f"{indent}- [{m.group(2)}](#{slug(m.group(2), seen)})")
    return "\n".join(lines)
