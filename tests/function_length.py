#!/usr/bin/python3
"""No function over 150 lines outside the kernels ARCHITECTURE.md lists.

usage: function_length.py SOURCE_DIR [--list]

Scans the C++ of libgrantraj/, tools/, generator/ and python/ (not tests/ or bench/),
finds each function body (a brace block whose header has a parameter list and that
sits directly in a namespace or a class), and counts its lines from the header to the
closing brace. Lambdas and local classes count toward the function around them. A
function may exceed the limit only if ARCHITECTURE.md's list "Functions kept over 150
lines" names it as `path:name`. --list prints every function over 100 lines.
"""
import bisect
import os
import re
import sys

LIMIT = 150
DIRS = ["libgrantraj", "tools", "generator", "python"]


def strip(text):
    """Comments and string/char literals blanked, line structure kept."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i)
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append('""' + "\n" * text.count("\n", i, j))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    """(name, first line, line count) of every function defined in the file."""
    text = strip(open(path, encoding="utf-8").read())
    newlines = [i for i, c in enumerate(text) if c == "\n"]
    line_of = lambda pos: bisect.bisect_left(newlines, pos) + 1
    stack, header_start, found = [], 0, []
    for i, c in enumerate(text):
        in_fn = any(k == "fn" for k, _, _ in stack)
        if c == ";" and not in_fn:
            header_start = i + 1
        elif c == "{":
            header = text[header_start:i]
            if in_fn:
                kind = "block"
            elif re.search(r"\bnamespace\b|\bextern\b", header):
                kind = "ns"
            elif re.search(r"\b(class|struct|union|enum)\b[^()]*$", header):
                kind = "type"
            elif "(" in header and not re.search(r"=\s*$", header):
                kind = "fn"
            else:
                kind = "block"
            offset = len(header) - len(header.lstrip())
            names = re.findall(r"([A-Za-z_~][\w:~]*)\s*(?:<[^()]*>)?\s*\(", header)
            stack.append((kind, line_of(header_start + offset), names[0] if names else "?"))
            header_start = i + 1
        elif c == "}" and stack:
            kind, first, name = stack.pop()
            if kind == "fn":
                found.append((name, first, line_of(i) - first + 1))
            header_start = i + 1
    return found


def allowed(src):
    text = open(os.path.join(src, "ARCHITECTURE.md"), encoding="utf-8").read()
    m = re.search(r"Functions kept over 150 lines(.*?)(\n\*\*|\n#|\Z)", text, re.S)
    return set(re.findall(r"`([\w/.]+:[\w:~]+)`", m.group(1))) if m else set()


def main():
    src = sys.argv[1]
    listing = "--list" in sys.argv
    keep = allowed(src)
    bad = []
    for d in DIRS:
        for root, _, files in os.walk(os.path.join(src, d)):
            for f in sorted(files):
                if not f.endswith((".cpp", ".hpp")):
                    continue
                path = os.path.join(root, f)
                rel = os.path.relpath(path, src)
                for name, first, count in functions(path):
                    tag = f"{rel}:{name}"
                    if listing and count > 100:
                        print(f"{count:5d}  {tag} (line {first})")
                    if count > LIMIT and tag not in keep:
                        bad.append(f"{tag} (line {first}): {count} lines")
    for b in bad:
        print("over", LIMIT, "lines:", b)
    print(f"{len(bad)} functions over {LIMIT} lines outside ARCHITECTURE.md's list ({len(keep)} listed)")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
