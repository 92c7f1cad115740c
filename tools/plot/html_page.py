"""One self-contained HTML page: inline CSS, figures as inline SVG, no script, nothing
fetched from the network."""
import html
import re

CSS = """
body { font-family: "DejaVu Sans", Verdana, sans-serif; margin: 1.5em auto; max-width: 1100px; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.25em; border-bottom: 1px solid #ccc; } h3 { font-size: 1.05em; }
pre { background: #f6f6f6; padding: 0.6em; overflow-x: auto; font-size: 0.8em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0; }
td, th { border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }
td.num { text-align: right; font-family: monospace; white-space: nowrap; }
.wide { overflow-x: auto; }
.figures { display: flex; flex-wrap: wrap; gap: 0.5em; }
figure.plot { margin: 0; border: 1px solid #ddd; width: 520px; }
figure.plot svg { width: 100%; height: auto; display: block; }
figcaption { font-size: 0.8em; text-align: center; padding: 0.2em; }
.warning { color: #8a4b00; } .note { color: #555; font-size: 0.9em; }
details > summary { cursor: pointer; font-weight: bold; font-size: 1.1em; margin: 0.5em 0; }
"""


def esc(s):
    return html.escape(str(s), quote=True)


def inline_svg(svg, prefix):
    """matplotlib's SVG as an element of the page: no XML prolog or doctype, and its ids
    (glyphs, clip paths) prefixed so that two figures never share one."""
    svg = svg[svg.index("<svg"):]
    svg = re.sub(r'\bid="([^"]+)"', lambda m: f'id="{prefix}-{m.group(1)}"', svg)
    svg = re.sub(r'url\(#([^)]+)\)', lambda m: f"url(#{prefix}-{m.group(1)})", svg)
    return re.sub(r'href="#([^"]+)"', lambda m: f'href="#{prefix}-{m.group(1)}"', svg)


def figure_block(name, svg, prefix):
    return (f'<figure class="plot" data-figure="{esc(name)}">{inline_svg(svg, prefix)}'
            f"<figcaption>{esc(name)}</figcaption></figure>")


def table(header, rows, numeric=()):
    """rows: lists of cells (text); columns in `numeric` right-aligned."""
    out = ["<table><tr>" + "".join(f"<th>{esc(h)}</th>" for h in header) + "</tr>"]
    for r in rows:
        out.append("<tr>" + "".join(f'<td class="num">{esc(c)}</td>' if i in numeric else f"<td>{esc(c)}</td>"
                                    for i, c in enumerate(r)) + "</tr>")
    return "\n".join(out) + "</table>"


def page(title, body):
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{esc(title)}</title><style>{CSS}</style></head>\n<body>\n<h1>{esc(title)}</h1>\n"
            + "\n".join(body) + "\n</body></html>\n")
