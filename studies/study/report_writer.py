"""Render a study as ``report.md``, self-contained ``report.html`` and ``results.json``.

The same :class:`~studies.study.report_model.SectionResult` blocks give both
documents; the HTML embeds each PNG as base64 so it opens with no server.
"""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path

from studies.jsonio import dumps, to_jsonable
from studies.study.report_model import FigureRef, Paragraph, SectionResult, Table

__all__ = ["write_report", "format_value"]

_CSS = """body{font-family:system-ui,-apple-system,Segoe UI,sans-serif;max-width:1150px;margin:2em auto;
padding:0 1em;line-height:1.45;color:#222}table{border-collapse:collapse;margin:1em 0;font-size:0.92em;
width:100%;table-layout:auto}.wide{display:block;max-width:100%;overflow-x:auto}
th,td{border:1px solid #bbb;padding:3px 8px;text-align:left;vertical-align:top;overflow-wrap:anywhere;min-width:5.5em}th{background:#eee}
@media (max-width:900px){body{font-size:0.9em}th,td{padding:2px 4px}}
.holds{color:#176f2c;font-weight:bold}.fails{color:#b00020;font-weight:bold}.skipped{color:#8a6100;font-weight:bold}
td.num{overflow-wrap:normal;white-space:nowrap}figure{margin:1.5em 0}
img{max-width:100%}figcaption{font-size:0.9em;color:#444}code{background:#f4f4f4;padding:0 3px}"""


def format_value(value) -> str:
    """Short human-readable rendering of a number or a small structure.

    Parameters
    ----------
    value : object
        A bool, float, list, tuple, dict or anything with ``str``.

    Returns
    -------
    str
    """
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return ", ".join(f"{k} = {{{format_value(v)}}}" if isinstance(v, dict) else f"{k} = {format_value(v)}"
                         for k, v in value.items())
    return str(value)


def write_report(out_dir: Path, *, title: str, preamble: list[Paragraph | Table], sections: list[SectionResult],
                 results: dict) -> dict[str, Path]:
    """Write report.md, report.html and results.json into ``out_dir``.

    The report opens with "N of M claims hold" and the claims that do not.

    Parameters
    ----------
    out_dir : Path
        The report directory.
    title : str
        The report's title.
    preamble : list of Paragraph or Table
        Blocks before the claims table.
    sections : list of SectionResult
        The sections, in order.
    results : dict
        The plain data written to results.json.

    Returns
    -------
    dict of str to Path
        The three files by kind.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    claims = [c for s in sections for c in s.claims]
    held = sum(c.holds is True for c in claims)
    failed = [c.id for c in claims if c.holds is False]
    skipped = [c.id for c in claims if c.holds is None]
    summary = Paragraph(f"**{held} of {len(claims)} claims hold**"
                        + (f"; not holding: {', '.join(failed)}" if failed else "")
                        + (f"; not evaluated: {', '.join(skipped)}" if skipped else "") + ".")
    broken = [s.name for s in sections if s.error]
    if broken:
        summary = Paragraph(summary.text + f" **Failed sections: {', '.join(broken)}** (marked below).")
    preamble = [summary, *preamble]
    claims_table = Table(headers=("claim", "paper", "the paper says", "verdict", "why, in numbers", "measured"),
                         rows=tuple((c.id, c.source, c.statement, _Verdict(c.verdict), c.reason,
                                     format_value(c.measured)) for c in claims),
                         caption="Every claim of the paper, judged on the numbers computed in this run, or not "
                                 "evaluated with the reason.")
    body = [("Claims", [claims_table])] + [(s.title, list(s.blocks)) for s in sections]
    paths = {"md": out_dir / "report.md", "html": out_dir / "report.html", "json": out_dir / "results.json"}
    paths["md"].write_text(_markdown(title, preamble, body), encoding="utf-8")
    paths["html"].write_text(_html(title, preamble, body, out_dir), encoding="utf-8")
    paths["json"].write_text(dumps(to_jsonable(results)) + "\n", encoding="utf-8")
    return paths


class _Verdict(str):
    """A claim's verdict in a table cell (coloured in HTML)."""


def _markdown(title: str, preamble, body) -> str:
    lines = [f"# {_md_text(title)}", ""]
    for block in preamble:
        lines += _md_block(block)
    for heading, blocks in body:
        lines += [f"## {heading}", ""]
        for block in blocks:
            lines += _md_block(block)
    return "\n".join(lines).rstrip() + "\n"


def _md_block(block) -> list[str]:
    if isinstance(block, Paragraph):
        return [_md_text(block.text), ""]
    if isinstance(block, Table):
        out = [f"*{_md_text(block.caption)}*", ""] if block.caption else []
        out.append("| " + " | ".join(_md_cell(h) for h in block.headers) + " |")
        out.append("|" + "---|" * len(block.headers))
        for row in block.rows:
            out.append("| " + " | ".join(_md_cell(format_value(v)) for v in row) + " |")
        return out + [""]
    if isinstance(block, FigureRef):
        caption = _md_text(block.caption)
        return [f"![{caption}]({block.png})", "", f"*{caption}* (data: `{block.csv}`)", ""]
    raise TypeError(type(block).__name__)


def _md_cell(text: str) -> str:
    """A table cell for Markdown: pipes escaped, line breaks as spaces, HTML inert."""
    return _md_text(" ".join(str(text).split())).replace("|", "\\|")


def _md_text(text: str) -> str:
    """Text for Markdown with its HTML inert: ``&``, ``<`` and ``>`` as entities (a title ``<script>`` stays text,
    as in the HTML report)."""
    return str(text).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _html(title: str, preamble, body, out_dir: Path) -> str:
    parts = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
             f"<style>{_CSS}</style></head><body><h1>{html.escape(title)}</h1>"]
    for block in preamble:
        parts.append(_html_block(block, out_dir))
    for heading, blocks in body:
        parts.append(f"<h2>{html.escape(heading)}</h2>")
        parts.extend(_html_block(b, out_dir) for b in blocks)
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def _html_block(block, out_dir: Path) -> str:
    if isinstance(block, Paragraph):
        return f"<p>{_inline(block.text)}</p>"
    if isinstance(block, Table):
        head = "".join(f"<th>{html.escape(h)}</th>" for h in block.headers)
        rows = "".join("<tr>" + "".join(_html_cell(v) for v in row) + "</tr>" for row in block.rows)
        caption = f"<caption>{html.escape(block.caption)}</caption>" if block.caption else ""
        return f"<div class='wide'><table>{caption}<tr>{head}</tr>{rows}</table></div>"
    if isinstance(block, FigureRef):
        data = base64.b64encode((out_dir / block.png).read_bytes()).decode("ascii")
        return (f"<figure><img alt='{html.escape(block.caption)}' src='data:image/png;base64,{data}'>"
                f"<figcaption>{html.escape(block.caption)} (data: <code>{html.escape(block.csv)}</code>)"
                f"</figcaption></figure>")
    raise TypeError(type(block).__name__)


def _html_cell(value) -> str:
    if isinstance(value, _Verdict):
        kind = {"holds": "holds", "does not hold": "fails"}.get(str(value), "skipped")
        return f"<td class='{kind}'>{html.escape(value)}</td>"
    if isinstance(value, bool):
        return f"<td class='{'holds' if value else 'fails'}'>{'holds' if value else 'does not hold'}</td>"
    text = format_value(value)
    # Numbers are never broken mid-digit; long text wraps at any character.
    wrap = " class='num'" if isinstance(value, (int, float)) else ""
    return f"<td{wrap}>{html.escape(text)}</td>"


def _inline(text: str) -> str:
    """Markdown's inline code and bold in HTML."""
    escaped = html.escape(text)
    pieces = escaped.split("`")
    out = "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(pieces))
    bold = out.split("**")
    return "".join(f"<strong>{p}</strong>" if i % 2 else p for i, p in enumerate(bold))
