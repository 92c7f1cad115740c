"""Checks a report page as headless Chromium rendered it: the screenshot is not blank and
shows the figures (matplotlib's first colour, C0 = #1f77b4, is drawn only by them), the
DOM holds every figure as an inline SVG with a size, and the console logged no error.

usage: /usr/bin/python3 check_page.py SHOT.png DOM.html CHROMIUM_STDERR EXPECTED_FIGURES
EXPECTED_FIGURES: a file with one figure name a line (the data-figure attributes, in order).
Prints one line per failure; exit 1 if any."""
import re
import sys
from html.parser import HTMLParser

import matplotlib.image as mpimg
import numpy as np

shot, dom, log, expected = sys.argv[1:5]
bad = []

img = mpimg.imread(shot)[..., :3]  # PNG: floats in [0, 1]
if img.shape[0] < 500 or img.shape[1] < 500:
    bad.append(f"screenshot {img.shape[1]}x{img.shape[0]} px")
# A blank page is one colour: standard deviation 0. Text and figures on white give
# 0.1-0.3; 0.05 is a page with next to nothing drawn.
if not img.std() > 0.05:
    bad.append(f"screenshot pixel std {img.std():.4f} <= 0.05: blank?")
# Pixels of C0 (31, 119, 180) within 8/255: curves and markers of the figures. One figure's
# line is a few hundred; fewer than 1000 means the SVGs did not render.
c0 = np.array([31, 119, 180]) / 255
blue = int((np.abs(img - c0).max(axis=2) < 8 / 255).sum())
if blue < 1000:
    bad.append(f"{blue} pixels of the figures' colour C0: the figures did not render")


class Figures(HTMLParser):
    def __init__(self):
        super().__init__()
        self.names, self.svgs, self.open = [], [], None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "figure" and a.get("class") == "plot":
            self.open = a.get("data-figure")
            self.names.append(self.open)
        elif tag == "svg" and self.open is not None:
            self.svgs.append((self.open, a.get("width", ""), a.get("height", ""), a.get("viewbox", "")))
            self.open = None
        elif tag in ("img", "script", "link", "iframe"):
            src = a.get("src", a.get("href", ""))
            if tag != "img" or not src.startswith("data:"):
                bad.append(f"<{tag}> {src!r}: the page must need nothing outside itself")


p = Figures()
text = open(dom, encoding="utf-8").read()
p.feed(text)
want = [l.strip() for l in open(expected) if l.strip()]
if p.names != want:
    bad.append(f"figures in the DOM {p.names}, expected {want}")
if len(p.svgs) != len(p.names):
    bad.append(f"{len(p.svgs)} inline SVGs in {len(p.names)} figures")
for name, w, h, vb in p.svgs:
    if not (re.match(r"[0-9.]+pt", w) and re.match(r"[0-9.]+pt", h) and len(vb.split()) == 4):
        bad.append(f"figure {name}: svg width {w!r} height {h!r} viewBox {vb!r}")
ids = re.findall(r'\bid="([^"]+)"', text)
if len(ids) != len(set(ids)):
    bad.append(f"{len(ids) - len(set(ids))} duplicate ids: figures would share clip paths or glyphs")
# Chromium logs each console message as `...:CONSOLE(line)] "message", source: ...` on
# stderr with --enable-logging=stderr; an uncaught exception comes the same way.
console = [l for l in open(log, errors="replace") if "CONSOLE" in l]
if console:
    bad.append("console: " + " | ".join(l.strip() for l in console))
for b in bad:
    print(b)
sys.exit(1 if bad else 0)
