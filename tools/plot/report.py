#!/usr/bin/python3
"""grantraj report DOC... -o report.html: one self-contained HTML page of a run or a campaign.

For each run (the documents given that derive from one trajectory are one run: a
campaign's kt.h5, spectrum.h5, length.h5 and q6.h5 of a scene), the page has the table
`grantraj show --brief` prints for each document, every figure `grantraj plot` draws (as
inline SVG), the warnings the documents record, and the provenance chain of each document.
Given two or more runs, it starts with a comparison table of the main results (phi, e_n,
D_ii, D_xz, xi, T, kurtosis, integral length, Q6, Z, p, I) and a figure per quantity
against phi, one line per e_n. No script, no stylesheet or font fetched: the file alone is
the page. The same documents give the same bytes.

Each tool records what it warned of in its provenance record (`warnings`): the page lists
those of every document's chain, an interrupted or blown-up generator run's `incomplete`
attribute, and what `grantraj show` warns of now.

Example:
  grantraj report out/demo.h5 -o out/report.html
  grantraj report runs/*/kt.h5 runs/*/spectrum.h5 -o report.html
"""
import os
import subprocess
import sys

import cli
import html_page as H


def grantraj():
    return os.environ.get("GRANTRAJ", "grantraj")


def show_brief(path):
    """(stdout, stderr lines) of `grantraj show --brief PATH`."""
    try:
        r = subprocess.run([grantraj(), "show", "--brief", path], capture_output=True, text=True)
    except OSError as e:
        raise cli.DataError(f"cannot run {grantraj()} show ({e.strerror})", path)
    if r.returncode != 0:
        raise cli.DataError("grantraj show failed: " + r.stderr.strip(), path)
    return r.stdout, [l for l in r.stderr.splitlines() if l.strip()]


def group_runs(paths):
    """[(trajectory, [paths])] in the order given: documents of one trajectory together."""
    from document import open_document, trajectory_file

    runs = {}
    for p in paths:
        f = open_document(p)
        key = trajectory_file(f, p)
        f.close()
        runs.setdefault(key, []).append(p)
    return list(runs.items())


def display_name(path):
    rel = os.path.relpath(path)
    return rel if not rel.startswith("../..") else path


def provenance_block(path, f):
    from document import provenance

    recs = provenance(f)
    if not recs:
        return f'<p class="note">{H.esc(path)}: no provenance records.</p>'
    rows = [[i, r.get("tool", ""), r.get("version", "") + " " + r.get("git_revision", ""), r.get("command_line", ""),
             r.get("input", ""), ", ".join(r["references"])] for i, r in enumerate(recs)]
    return (f"<p>{H.esc(path)}</p>" +
            H.table(["#", "tool", "version", "command line", "input", "refers to"], rows, numeric=(0,)))


def warnings_block(doc, shown):
    from document import recorded_warnings

    found = recorded_warnings(doc) + shown
    note = ('<p class="note">What each tool of the chain warned of (its provenance record), and what '
            "grantraj show warns of now.</p>")
    if not found:
        return note + "<p>None.</p>"
    return note + "<ul>" + "".join(f'<li class="warning">{H.esc(w)}</li>' for w in found) + "</ul>"


def run_section(n, trajectory, paths, single):
    from document import Doc
    from plot import draw_all
    from style import svg_text

    doc = Doc(paths)
    body = [f"<p>trajectory: {H.esc(display_name(trajectory))}; documents: "
            + ", ".join(H.esc(p) for p in paths) + "</p>", "<h3>Summary</h3>"]
    shown = []
    for p in paths:
        out, err = show_brief(p)
        shown += [f"{p}: {line}" for line in err]
        body.append(f"<pre>{H.esc(out)}</pre>")
    figs = draw_all(doc)
    body.append("<h3>Figures</h3>")
    if figs:
        body.append('<div class="figures">' + "".join(
            H.figure_block(name, svg_text(fig), f"r{n}-{name}") for name, fig in figs) + "</div>")
    else:
        body.append('<p class="note">Nothing to plot.</p>')
    body += ["<h3>Warnings</h3>", warnings_block(doc, shown), "<h3>Provenance</h3>"]
    body += [provenance_block(p, f) for p, f in zip(doc.paths, doc.files)]
    from compare import main_results

    results = main_results(doc)
    doc.close()
    title = f"Run {n + 1}: {display_name(trajectory)}"
    if single:
        return [f"<h2>{H.esc(title)}</h2>"] + body, results
    return [f"<details open><summary>{H.esc(title)}</summary>"] + body + ["</details>"], results


def fmt(v):
    value, err, _unit = v
    return f"{value:.4g} ± {err:.2g}" if err is not None and err == err else f"{value:.4g}"


def comparison(names, results):
    from compare import QUANTITIES, against_phi
    from style import svg_text

    keys = [(k, plain) for k, _lab, plain, _ in QUANTITIES if any(k in r for r in results)]
    header = ["run"] + [f"{plain} [{next(r[k][2] for r in results if k in r)}]" for k, plain in keys]
    rows = [[name] + [fmt(r[k]) if k in r else "" for k, _ in keys] for name, r in zip(names, results)]
    body = ["<h2>Comparison</h2>", '<div class="wide">' + H.table(header, rows, numeric=tuple(range(1, len(header))))
            + "</div>"]
    figs = against_phi(results)
    if figs:
        body.append('<div class="figures">' + "".join(
            H.figure_block(name, svg_text(fig), f"c-{name}") for name, fig in figs) + "</div>")
    return body


def version():
    try:
        return subprocess.run([grantraj(), "--version"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "grantraj"


def main():
    p = cli.Parser("report", description=__doc__.split("\n", 1)[1])
    p.add_argument("inputs", metavar="DOC", nargs="+", help="grantraj documents")
    p.add_argument("-o", "--output", default="report.html", help="the HTML page (default report.html; - = stdout)")
    p.add_argument("--title", default="grantraj report", help="the page's title")
    a = p.parse_args()
    runs = group_runs(a.inputs)
    sections, results = [], []
    for n, (trajectory, paths) in enumerate(runs):
        s, r = run_section(n, trajectory, paths, len(runs) == 1)
        sections += s
        results.append(r)
    head = [f'<p class="note">Written by {H.esc(version())} (grantraj report).</p>']
    if len(runs) > 1:
        head += comparison([display_name(t) for t, _ in runs], results)
    text = H.page(a.title, head + sections)
    if a.output == "-":
        sys.stdout.write(text)
        return
    tmp = os.path.join(os.path.dirname(a.output) or ".", f".{os.path.basename(a.output)}.tmp-{os.getpid()}")
    try:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, a.output)
    except OSError as e:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise cli.DataError(f"cannot write ({e.strerror})", a.output)


if __name__ == "__main__":
    cli.run("report", main)
