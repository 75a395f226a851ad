"""Markdown to one self-contained HTML page (figures embedded as base64 data URIs)."""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

__all__ = ["markdown_to_html"]

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1250px;
margin:2em auto;padding:0 1em;line-height:1.45;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:12px}
th,td{border:1px solid #ccc;padding:3px 6px;text-align:left;vertical-align:top}
th{background:#f0f0f0}tr:nth-child(even) td{background:#fafafa}
img{max-width:100%;border:1px solid #ddd}code{background:#f4f4f4;padding:0 3px}
h1{border-bottom:2px solid #444}h2{border-bottom:1px solid #bbb;margin-top:2em}
"""


def markdown_to_html(md: str, base: Path, *, title: str = "lfckit reproduction") -> str:
    """Render Markdown to one self-contained HTML page: every ``<img src=file.png>`` becomes a
    ``data:image/png;base64,…`` URI read from ``base / file``; every ``##``/``###`` heading gets
    its :func:`lfckit.experiments.markdown.slug` as ``id`` (the table of contents links)."""
    from markdown_it import MarkdownIt

    from lfckit.experiments.markdown import slug

    mdit = MarkdownIt("commonmark", {"html": True}).enable("table")
    tokens = mdit.parse(md)
    seen: dict[str, int] = {}
    for i, tok in enumerate(tokens):
        if tok.type == "heading_open" and tok.tag in ("h2", "h3"):
            tok.attrSet("id", slug(tokens[i + 1].content, seen))
    body = mdit.renderer.render(tokens, mdit.options, {})

    def embed(m: re.Match[str]) -> str:
        src = html.unescape(m.group(1))
        data = base64.b64encode((base / src).read_bytes()).decode("ascii")
        return f'src="data:image/png;base64,{data}"'

    body = re.sub(r'src="([^"]+\.png)"', embed, body)
    return (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head>\n<body>\n"
        f"{body}</body></html>\n"
    )
