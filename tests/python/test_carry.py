"""Documents carried by reference: every tool reads a linked document as it reads a
self-contained one, h5py follows the links, and the observables of the chain are the
same bits by reference, by copy (--carry copy) and through pipes. A moved pair of
directories still reads; a deleted source is an error naming both files; `pack`
makes a self-contained copy.

usage: /usr/bin/python3 test_carry.py GRANTRAJ SOURCE_DIR
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np
from harness import check, finish  # tests/python/harness.py

grantraj, src = sys.argv[1], sys.argv[2]


def run(args, cwd, rc=0, shell=False):
    p = subprocess.run(args if shell else [grantraj] + args, cwd=cwd, capture_output=True, text=True, shell=shell)
    check(p.returncode == rc, f"{args}: exit {p.returncode}, expected {rc}: {p.stderr.strip()}")
    return p


def datasets(group, prefix=""):
    """Every dataset under group, following soft and external links (h5py's visit does not)."""
    out = {}
    for name in group:
        obj = group[name]
        path = prefix + "/" + name
        if isinstance(obj, h5py.Group):
            out.update(datasets(obj, path))
        else:
            out[path] = obj[()]
    return out


def external_links(group, prefix=""):
    out = []
    for name in group:
        link = group.get(name, getlink=True)
        if isinstance(link, h5py.ExternalLink):
            out.append(prefix + "/" + name)
        elif isinstance(link, h5py.HardLink) and isinstance(group[name], h5py.Group):
            out += external_links(group[name], prefix + "/" + name)
    return out


def same(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    if a.dtype.kind == "f":
        return bool(np.array_equal(a, b, equal_nan=True))
    return bool(np.array_equal(a, b))


def chain(cwd, first_input, tag, carry):
    """unshear -> vpdf -> msd-tensor -> ktcompare -> spectrum -> integral-length -> q6 via files."""
    steps = [["unshear"], ["vpdf"], ["msd-tensor", "--blocks", "2"], ["ktcompare"], ["spectrum"],
             ["integral-length"], ["q6", "--every", "20"]]
    prev = first_input
    for k, step in enumerate(steps):
        out = f"{tag}{k}.h5"
        run(step + ["-q", "--carry", carry, prev, "-o", out], cwd)
        prev = out
    return [f"{tag}{k}.h5" for k in range(len(steps))]


with tempfile.TemporaryDirectory() as tmp:
    srcdir, ana = os.path.join(tmp, "src"), os.path.join(tmp, "ana")
    os.makedirs(srcdir)
    os.makedirs(ana)
    scene = open(os.path.join(src, "datasets/scenes/demo.toml")).read()
    scene = re.sub(r"prep_strain = [0-9.]+", "prep_strain = 0.5", scene)
    scene = re.sub(r"prod_strain = [0-9.]+", "prod_strain = 6.0", scene)
    open(os.path.join(srcdir, "scene.toml"), "w").write(scene)
    run(["generate", "-q", "scene.toml", "-o", "run.h5"], srcdir)
    run_h5 = os.path.join(srcdir, "run.h5")

    ref = chain(ana, "../src/run.h5", "r", "reference")
    cop = chain(ana, "../src/run.h5", "c", "copy")
    run(f"{grantraj} unshear -q ../src/run.h5 | {grantraj} vpdf -q | {grantraj} msd-tensor -q --blocks 2 | "
        f"{grantraj} ktcompare -q | {grantraj} spectrum -q | {grantraj} integral-length -q | "
        f"{grantraj} q6 -q --every 20 -o p.h5", ana, shell=True)

    size = lambda name: os.path.getsize(os.path.join(ana, name))
    check(size(ref[0]) < 0.8 * size(cop[0]), f"unshear by reference holds only u and dv ({size(ref[0])} vs {size(cop[0])} B)")
    for name in ref[1:]:
        check(size(name) < 300_000, f"{name} by reference is small ({size(name)} B)")

    with h5py.File(run_h5, "r") as f0, h5py.File(os.path.join(ana, ref[-1]), "r") as fr, \
            h5py.File(os.path.join(ana, cop[-1]), "r") as fc, h5py.File(os.path.join(ana, "p.h5"), "r") as fp, \
            h5py.File(os.path.join(ana, ref[0]), "r") as fu:
        check("/particles/all/position" in external_links(fr), "the last document links the positions")
        check(external_links(fc) == [], "--carry copy is self-contained")
        plink = fp["particles/all"].get("position", getlink=True)
        check(isinstance(plink, h5py.ExternalLink) and plink.filename == "../src/run.h5",
              f"a piped document landing in a file refers relative to it: {getattr(plink, 'filename', plink)}")
        check(same(fr["particles/all/position/value"][()], f0["particles/all/position/value"][()]),
              "h5py reads the positions through the links")
        check(same(fr["particles/all/nonaffine_displacement/value"][()], fu["particles/all/nonaffine_displacement/value"][()]),
              "h5py reads u two links away")
        check(same(fr["particles/all/nonaffine_displacement/step"][()], f0["particles/all/position/step"][()]),
              "the new element shares step with position (soft link through the reference)")
        obs_r, obs_c, obs_p = (datasets(f["analysis"], "analysis") | datasets(f["observables"], "observables")
                               for f in (fr, fc, fp))
        check(len(obs_r) > 40 and sorted(obs_r) == sorted(obs_c) == sorted(obs_p),
              f"the same observables ({len(obs_r)}, {len(obs_c)}, {len(obs_p)})")
        diff = [k for k in obs_r if k in obs_c and k in obs_p and not (same(obs_r[k], obs_c[k]) and same(obs_r[k], obs_p[k]))]
        check(not diff, f"observables identical by reference, copy and pipe: {diff[:5]}")
        refs = fr[f"parameters/provenance/{len(fr['parameters/provenance']) - 1}"].attrs.get("references")
        check(refs is not None and any("run.h5" in str(r) for r in refs), f"provenance records the references: {refs}")

    shown = run(["show", ref[-1]], ana).stdout
    check("/particles/all/position/value" in shown and "refers to" in shown, "show lists linked datasets and references")
    exported = run(["export", ref[-1], "velocity/pdf"], ana).stdout
    check(exported.count("\n") > 50, "export reads a linked document")

    # Replacing the input in place falls back to a copy (a link to itself would dangle).
    shutil.copy(os.path.join(ana, ref[1]), os.path.join(ana, "again.h5"))
    run(["vpdf", "-q", "again.h5", "-o", "again.h5"], ana)
    run(["show", "--brief", "again.h5"], ana)

    # Moved together, relative links still resolve.
    moved = os.path.join(tmp, "moved")
    os.makedirs(moved)
    shutil.copytree(srcdir, os.path.join(moved, "src"))
    shutil.copytree(ana, os.path.join(moved, "ana"))
    run(["pack", "-q", ref[-1], "-o", "packed.h5"], ana)
    os.rename(run_h5, run_h5 + ".gone")
    with h5py.File(os.path.join(moved, "ana", ref[-1]), "r") as f:
        check(f["particles/all/position/value"].shape[0] > 100, "a moved pair of directories still reads")
    run(["vpdf", "-q", ref[-1], "-o", "moved-v.h5"], os.path.join(moved, "ana"))

    # A deleted source: exit 1 naming the missing file and the document; nothing written.
    p = run(["vpdf", "-q", ref[1], "-o", "x.h5"], ana, rc=1)
    check("run.h5" in p.stderr and ref[1] in p.stderr and "missing" in p.stderr and p.stderr.count("\n") == 1,
          f"the message names both files: {p.stderr.strip()}")
    check(not os.path.exists(os.path.join(ana, "x.h5")), "no output after a missing source")
    run(["show", ref[-1]], ana, rc=1)
    with h5py.File(os.path.join(ana, ref[-1]), "r") as f:
        try:
            f["particles/all/position/value"][()]
            check(False, "h5py raises on a dangling link")
        except KeyError:
            check(True, "")
    # The packed copy stands alone.
    with h5py.File(os.path.join(ana, "packed.h5"), "r") as fk, h5py.File(os.path.join(ana, cop[-1]), "r") as fc:
        check(external_links(fk) == [], "pack leaves no links")
        obs_k, obs_c = (datasets(f["analysis"], "analysis") | datasets(f["observables"], "observables") for f in (fk, fc))
        check(all(same(obs_k[k], obs_c[k]) for k in obs_c) and len(obs_k) == len(obs_c), "pack keeps the observables")
        check(fk["particles/all/position/value"].shape[0] > 100, "pack holds the positions")

finish()
