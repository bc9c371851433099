"""Render a report (a title and a list of sections) as self-contained HTML and as Markdown.

The HTML page embeds every figure as a base64 PNG, so it can be mailed or archived alone;
the Markdown page links to the PNG files written beside it.
"""

import base64
import html
import re

from .document import Figure, Paragraph, Table

__all__ = ["to_html", "to_markdown"]

_CSS = """
body { font-family: system-ui, sans-serif; max-width: 60rem; margin: 2rem auto; padding: 0 1rem; color: #222; }
h1 { border-bottom: 2px solid #333; } h2 { border-bottom: 1px solid #bbb; margin-top: 2.5rem; }
table { border-collapse: collapse; margin: 1rem 0; font-size: .92rem; }
th, td { border: 1px solid #ccc; padding: .25rem .6rem; text-align: left; vertical-align: top; }
th { background: #f0f0f0; } caption { caption-side: top; text-align: left; font-style: italic; padding: .3rem 0; }
figure { margin: 1.5rem 0; } figure img { max-width: 100%; } figcaption { font-size: .92rem; color: #444; }
.skipped { color: #8a4b00; background: #fff6e5; padding: .5rem; border-left: 4px solid #e0a030; }
nav li { margin: .1rem 0; }
"""


def _inline_html(text):
    out = html.escape(text, quote=False)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    return re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", out)


def _block_html(block, available):
    if isinstance(block, Paragraph):
        cls = "" if available else ' class="skipped"'
        return f"<p{cls}>{_inline_html(block.text)}</p>"
    if isinstance(block, Table):
        caption = f"<caption>{_inline_html(block.caption)}</caption>" if block.caption else ""
        head = "".join(f"<th>{_inline_html(h)}</th>" for h in block.header)
        body = "".join("<tr>" + "".join(f"<td>{_inline_html(c)}</td>" for c in row) + "</tr>" for row in block.rows)
        return f"<table>{caption}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
    if isinstance(block, Figure):
        data = base64.b64encode(block.png).decode("ascii")
        links = " ".join(f'<a href="{html.escape(f)}">{html.escape(f.split("/")[-1])}</a>' for f in block.files)
        return (f'<figure id="fig-{block.name}"><img alt="{html.escape(block.caption)}" '
                f'src="data:image/png;base64,{data}"><figcaption>{_inline_html(block.caption)}'
                f"<br>Files: {links}</figcaption></figure>")
    raise TypeError(f"cannot render a block of type {type(block).__name__}")


def to_html(title, sections):
    """The report as one self-contained HTML page (str)."""
    toc = "".join(f'<li><a href="#{s.key}">{html.escape(s.title)}</a></li>' for s in sections)
    parts = [f'<section id="{s.key}" data-available="{str(s.available).lower()}"><h2>{html.escape(s.title)}</h2>'
             + "\n".join(_block_html(b, s.available) for b in s.blocks) + "</section>" for s in sections]
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>'
            f"<style>{_CSS}</style></head><body><h1>{html.escape(title)}</h1><nav><ol>{toc}</ol></nav>\n"
            + "\n".join(parts) + "\n</body></html>\n")


def _cell_md(text):
    return text.replace("|", "\\|").replace("\n", " ")


def _block_md(block):
    if isinstance(block, Paragraph):
        return block.text
    if isinstance(block, Table):
        lines = [f"*{block.caption}*", ""] if block.caption else []
        lines.append("| " + " | ".join(_cell_md(h) for h in block.header) + " |")
        lines.append("|" + "---|" * len(block.header))
        lines += ["| " + " | ".join(_cell_md(c) for c in row) + " |" for row in block.rows]
        return "\n".join(lines)
    if isinstance(block, Figure):
        others = ", ".join(f"[{f.split('/')[-1]}]({f})" for f in block.files if f != block.png_path)
        return f"![{block.caption}]({block.png_path})\n\n*{block.caption}* Files: {others}"
    raise TypeError(f"cannot render a block of type {type(block).__name__}")


def to_markdown(title, sections):
    """The report as a Markdown page (str); figures are linked, not embedded."""
    parts = [f"# {title}", ""]
    for s in sections:
        parts += [f"## {s.title}", ""]
        for b in s.blocks:
            parts += [_block_md(b), ""]
    return "\n".join(parts)
