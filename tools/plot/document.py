"""What a grantraj document holds, read with h5py (docs/file-format.md): results in
/analysis/NAME (or /observables/NAME in the earlier layout), the generator's per-frame
series in /observables/NAME/value (or /observables/generator/NAME), units from each
dataset's `unit` attribute, the provenance chain, and where the run becomes steady.
A Doc may join several documents of one run (a campaign's kt.h5, spectrum.h5, ...):
a result is taken from the first that has it."""
import os
import re

import h5py
import numpy as np

from cli import DataError

# Where a steady-state start may be recorded, first found wins: (group, names of a dataset
# or attribute holding the strain), per series (GROUP/SERIES/NAME) before the whole run's
# (GROUP/NAME). Nothing found: no marker. Add a place here when a tool records one.
STEADY_STATE = [
    ("analysis/steady_state", ("start_strain", "strain_start", "steady_strain", "strain")),
    ("analysis/equilibration", ("start_strain", "strain_start", "t0_strain", "strain")),
]
# The groups whose members may be external links to other files (io/carry).
LINKED_GROUPS = ["/", "/particles", "/particles/all", "/parameters", "/parameters/provenance", "/observables",
                 "/analysis"]


def text(v):
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace")
    if isinstance(v, np.ndarray) and v.dtype.kind in "SO":
        return [text(x) for x in v.tolist()]
    return v if isinstance(v, str) else str(v)


def unit(ds):
    """The dataset's unit (`unit`, else `grantraj_unit`); '' when it has none."""
    u = ds.attrs.get("unit", ds.attrs.get("grantraj_unit", ""))
    return text(u)


def label(name, u):
    return f"{name} [{u}]" if u else name


def check_links(f, path):
    """A source that was moved or deleted is an error naming both files, as the C++ tools say."""
    base = os.path.dirname(os.path.abspath(path))
    for gname in LINKED_GROUPS:
        g = f.get(gname, getlink=True) if gname != "/" else None
        if gname != "/" and not isinstance(g, h5py.HardLink):
            continue
        group = f[gname]
        for name in group:
            link = group.get(name, getlink=True)
            if isinstance(link, h5py.ExternalLink):
                src = link.filename if os.path.isabs(link.filename) else os.path.join(base, link.filename)
                if not os.path.exists(src):
                    member = gname.rstrip("/") + "/" + name
                    raise DataError(f"the document refers to {link.filename} for {member}, and that file is "
                                    "missing (moved or deleted?)", path)


def open_document(path):
    if not os.path.exists(path):
        raise DataError("no such file", path)
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise DataError(f"cannot open as HDF5 ({e})", path)
    check_links(f, path)
    return f


def trajectory_file(f, path):
    """The file holding the trajectory a document derives from (itself when it holds it)."""
    g = f.get("particles/all")
    if g is not None:
        link = g.get("position", getlink=True)
        if isinstance(link, h5py.ExternalLink):
            base = os.path.dirname(os.path.abspath(path))
            return os.path.realpath(os.path.join(base, link.filename))
    return os.path.realpath(path)


class Doc:
    """One run's documents; results and series looked up in order."""

    def __init__(self, paths):
        self.paths = list(paths)
        self.files = [open_document(p) for p in self.paths]
        self.trajectory = trajectory_file(self.files[0], self.paths[0])

    def close(self):
        for f in self.files:
            f.close()

    def result(self, name):
        """The group of result NAME (msd, diffusion, velocity, spectrum, ...), or None."""
        # Result names (msd, velocity, ...) and the generator's series names (strain,
        # pressure, ...) never meet, so /observables/NAME is a result of the earlier layout.
        for f in self.files:
            for where in ("analysis/", "observables/"):
                g = f.get(where + name)
                if isinstance(g, h5py.Group):
                    return g
        return None

    def q_results(self):
        """The bond-order groups (q6, or qL for --l L), by name."""
        names = []
        for f in self.files:
            for where in ("analysis", "observables"):
                g = f.get(where)
                if isinstance(g, h5py.Group):
                    names += [n for n in g if re.fullmatch(r"q\d+", n) and n not in names]
        return sorted(names, key=lambda n: int(n[1:]))

    def series(self, name):
        """The generator's per-frame dataset NAME, or None."""
        for f in self.files:
            for p in (f"observables/{name}/value", f"observables/generator/{name}"):
                if p in f:
                    return f[p]
        return None

    def series_axis(self):
        """(values, label) of the per-frame axis: the strain, else the time."""
        s = self.series("strain")
        if s is not None:
            return s[()], label("strain", unit(s))
        for f in self.files:
            for p in ("observables/pressure/time", "observables/coordination/time", "observables/generator/time"):
                if p in f:
                    return f[p][()], label("time", unit(f[p]))
        return None, ""

    def steady_start(self, series=None):
        """The strain where the run (or SERIES) becomes steady, if a document records it."""
        for f in self.files:
            for group, keys in STEADY_STATE:
                g = f.get(group)
                if not isinstance(g, h5py.Group):
                    continue
                for where in ([g[series]] if series and isinstance(g.get(series), h5py.Group) else []) + [g]:
                    for k in keys:
                        v = where.get(k) if isinstance(where.get(k), h5py.Dataset) else None
                        v = v[()] if v is not None else where.attrs.get(k)
                        if v is not None and np.size(v) == 1 and np.isfinite(float(np.ravel(v)[0])):
                            return float(np.ravel(v)[0])
        return None

    def scalar(self, group, name):
        g = self.result(group)
        if g is None or name not in g:
            return None
        v = np.ravel(g[name][()])
        return float(v[0]) if v.size == 1 else v

    def parameter(self, *names):
        """The first of /parameters/scene/NAME that a document has (phi, restitution, ...)."""
        for f in self.files:
            for n in names:
                p = f"parameters/scene/{n}"
                if p in f and isinstance(f[p], h5py.Dataset):
                    return float(np.ravel(f[p][()])[0])
        return None


def provenance(f):
    """The records of /parameters/provenance/0, 1, ... in order, as dicts."""
    g = f.get("parameters/provenance")
    if not isinstance(g, h5py.Group):
        return []
    keys = sorted((k for k in g if k.isdigit()), key=int)
    out = []
    for k in keys:
        a = g[k].attrs
        rec = {n: text(a[n]) for n in ("tool", "version", "git_revision", "command_line", "input") if n in a}
        refs = a.get("references")
        rec["references"] = text(refs) if refs is not None else []
        if isinstance(rec["references"], str):
            rec["references"] = [rec["references"]]
        out.append(rec)
    return out


def recorded_warnings(doc):
    """What the documents record of their troubles: each provenance record's warnings (what
    that tool warned of while writing), and an unfinished generator run's `incomplete`."""
    found, seen = [], set()
    for path, f in zip(doc.paths, doc.files):
        g = f.get("observables/generator")
        if isinstance(g, h5py.Group) and "incomplete" in g.attrs:
            found.append(f"{path}: /observables/generator: incomplete: {text(g.attrs['incomplete'])}")
        prov = f.get("parameters/provenance")
        if not isinstance(prov, h5py.Group):
            continue
        for k in sorted((k for k in prov if k.isdigit()), key=int):
            w = prov[k].attrs.get("warnings")
            tool = text(prov[k].attrs.get("tool", "?"))
            for line in ([] if w is None else [text(x) for x in np.ravel(w)]):
                if (tool, line) not in seen:  # a chain's documents repeat their inputs' records
                    seen.add((tool, line))
                    found.append(f"grantraj {tool}: {line}")
    return found
