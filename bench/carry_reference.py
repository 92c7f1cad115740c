#!/usr/bin/python3
"""How a derived document should reference the [T][N][3] data it carries: an HDF5
external link, a virtual dataset (VDS), or a plain copy (what io::copy_contents does).

Writes a source document with /particles/all/position/{value,step,time} in the layout of
docs/file-format.md (value chunked frames x particles x 3 by io::default_chunking:
particles = ceil(N / ceil(N / 4096)), frames = clamp(1 MiB / (particles * 24 B), 1, 256),
that is 15 x 2875 x 3 for N = 8623; extendible in T; fill time never) and a few small members
(id, species, diameter, mass, box edges, strain, an observable). Then, for each way,
builds a referencing document that copies the small members and references the position
element:

  ext link   /particles/all/position = ExternalLink(src, /particles/all/position)
  VDS        group /particles/all/position with step and time copied and value a
             virtual dataset mapping the whole source value (its unit attribute copied:
             a VDS does not carry attributes)
  copy       h5py Group.copy of the element (H5Ocopy), as today
  ... x K    the same, chained through K documents (each references the previous one,
             as a chain of tools would if each linked to its input)

and times, in rounds (best of --repeat): creating the document (no fsync, as the tools
do); its fsync, apart (the writeback it leaves behind, kept out of the reads' way);
reading every frame one at a time; and reading all frames in blocks of --block particles
(default 1078; msd-tensor reads blocks of clamp(--memory / (T * 24 B), 1, N) particles:
with its default 512M, all 8623 at T = 2001 and 1118 at T = 20001). Reads open the value
with the library's access (io::TrajectoryReader: dataset chunk cache 0, so slabs go
straight into the buffer) and also with h5py's default (1 MiB cache). The page cache is
warm: everything was just written (and fsynced; the source before the rounds).
Then moves the source away and reports what each way does; then moves the documents
and their source together into another directory and opens them from another cwd; then
shortens the source by one frame (as if it were replaced by another run).

Usage: bench/carry_reference.py [--frames 2001] [--particles 8623] [--dir DIR]
         [--repeat 3] [--chain 8] [--block 1078]
At full size it writes ~415 MB (source) + ~415 MB (copy) under DIR (default: a temp dir,
removed afterwards).
"""
import argparse
import os
import shutil
import sys
import tempfile
import time

import h5py
import numpy as np

EL = "/particles/all/position"


def chunking(n):
    """io::default_chunking (libgrantraj/src/io/h5md.cpp)."""
    slices = (max(n, 1) + 4095) // 4096
    p = max(1, -(-n // slices))
    return max(1, min((1 << 20) // (p * 3 * 8), 256)), p


def make_source(path, t, n):
    cf, cp = chunking(n)
    with h5py.File(path, "w", track_order=False) as f:
        a = f.require_group("/particles/all")
        a["id"] = np.arange(1, n + 1, dtype=np.int64)
        a["species"] = np.ones(n, dtype=np.int32)
        a["diameter"] = np.linspace(0.9, 1.1, n)
        a["mass"] = a["diameter"][:] ** 3
        g = f.create_group(EL)
        dcpl = h5py.h5p.create(h5py.h5p.DATASET_CREATE)
        dcpl.set_chunk((cf, cp, 3))
        dcpl.set_fill_time(h5py.h5d.FILL_TIME_NEVER)
        space = h5py.h5s.create_simple((t, n, 3), (h5py.h5s.UNLIMITED, n, 3))
        v = h5py.Dataset(h5py.h5d.create(g.id, b"value", h5py.h5t.NATIVE_DOUBLE, space, dcpl=dcpl))
        v.attrs["unit"] = "d"
        base = np.random.default_rng(1).uniform(0, 20, (n, 3))
        for k0 in range(0, t, cf):  # chunk-aligned slabs of frames
            k1 = min(t, k0 + cf)
            v[k0:k1] = base[None] + 1e-3 * np.arange(k0, k1, dtype=float)[:, None, None]
        g["step"] = np.arange(t, dtype=np.int64) * 100
        g["time"] = g["step"][:] * 0.02
        f["/particles/all/box/edges/value"] = np.tile(np.eye(3) * 20, (t, 1, 1))
        f["/particles/all/lees_edwards/strain/value"] = np.arange(t) * 0.01
        f["/observables/pressure_virial/value"] = np.zeros((t, 3, 3))
        f["/parameters/scene/shear_rate"] = 5e-3
    return (cf, cp)


def copy_small(src, dst):
    """The members every way copies: everything except the position element."""
    for name in ("id", "species", "diameter", "mass", "box", "lees_edwards"):
        src.copy(src["/particles/all/" + name], dst.require_group("/particles/all"), name)
    for name in ("observables", "parameters"):
        src.copy(src[name], dst, name)


def make_ref(way, src_path, path, t, n):
    """The referencing document; src_path is stored as given (relative names resolve
    against the referencing file's directory for links, see the move test)."""
    with h5py.File(src_path, "r") as s, h5py.File(path, "w") as f:
        copy_small(s, f)
        if way == "ext link":
            f[EL] = h5py.ExternalLink(os.path.basename(src_path), EL)
        elif way == "VDS":
            g = f.create_group(EL)
            s.copy(s[EL + "/step"], g, "step")
            s.copy(s[EL + "/time"], g, "time")
            lay = h5py.VirtualLayout(shape=(t, n, 3), dtype="f8")
            lay[...] = h5py.VirtualSource(os.path.basename(src_path), EL + "/value", shape=(t, n, 3))
            v = g.create_virtual_dataset("value", lay, fillvalue=0.0)
            for k, val in s[EL + "/value"].attrs.items():
                v.attrs[k] = val
        else:
            s.copy(s[EL], f.require_group("/particles/all"), "position")


def open_value(f, cache0):
    """The value dataset, opened as io::TrajectoryReader does (chunk cache 0) or with
    h5py's default access."""
    if not cache0:
        return f[EL + "/value"]
    dapl = h5py.h5p.create(h5py.h5p.DATASET_ACCESS)
    dapl.set_chunk_cache(0, 0, 1.0)
    return h5py.Dataset(h5py.h5d.open(f.id, (EL + "/value").encode(), dapl=dapl))


def read_frames(path, cache0):
    with h5py.File(path, "r") as f:
        v = open_value(f, cache0)
        t, n, _ = v.shape
        buf = np.empty((1, n, 3))
        s = 0.0
        for k in range(t):
            v.read_direct(buf, np.s_[k : k + 1], np.s_[0:1])
            s += float(buf[0, 0, 0])
        return s


def read_blocks(path, cache0, block):
    with h5py.File(path, "r") as f:
        v = open_value(f, cache0)
        t, n, _ = v.shape
        buf = np.empty((t, block, 3))
        s = 0.0
        for p0 in range(0, n, block):
            p1 = min(n, p0 + block)
            out = buf[:, : p1 - p0] if p1 - p0 < block else buf
            out = np.ascontiguousarray(out)
            v.read_direct(out, np.s_[:, p0:p1], np.s_[:, 0 : p1 - p0])
            s += float(out[-1, -1, -1])
        return s


def timed(fn, *a):
    t0 = time.perf_counter()
    r = fn(*a)
    return time.perf_counter() - t0, r


def probe(path):
    """What reading the value gives now: 'ok', 'fill values' or the exception."""
    try:
        with h5py.File(path, "r") as f:
            v = f[EL + "/value"]
            x = v[0, :4]
            y = v[-1, -4:]
        if not np.any(x) and not np.any(y):
            return "no error: reads return the fill value (0.0) for every element"
        return "ok: data read"
    except Exception as e:  # noqa: BLE001 - the point is to see which
        msg = str(e).replace("\n", " ")
        return "%s: %s" % (type(e).__name__, msg)


def probe_short(path, t):
    """After the source lost its last frame: what the document's value looks like."""
    with h5py.File(path, "r") as f:
        try:
            v = f[EL + "/value"]
        except Exception as e:  # noqa: BLE001
            return "%s: %s" % (type(e).__name__, str(e).replace("\n", " "))
        shape = v.shape
        head = "shape [%d][%d][3] (box has %d frames), frame 0 %s" % (
            shape[0], shape[1], f["/particles/all/box/edges/value"].shape[0], "ok" if np.any(v[0]) else "fill")
        try:
            last = v[shape[0] - 1]
            return head + ", frame %d %s" % (shape[0] - 1, "ok" if np.any(last) else "all fill values")
        except Exception as e:  # noqa: BLE001
            return head + ", frame %d: %s: %s" % (shape[0] - 1, type(e).__name__, str(e).replace("\n", " "))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=2001)
    ap.add_argument("--particles", type=int, default=8623)
    ap.add_argument("--dir", default=None, help="work dir (kept); default a temp dir, removed")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--chain", type=int, default=8, help="length of the chained cases (0: none)")
    ap.add_argument("--block", type=int, default=1078, help="particles per block read")
    a = ap.parse_args()
    t, n = a.frames, a.particles
    work = a.dir or tempfile.mkdtemp(prefix="carry_reference.")
    os.makedirs(work, exist_ok=True)
    try:
        src = os.path.join(work, "src.h5")
        t0 = time.perf_counter()
        cf, cp = make_source(src, t, n)
        fd = os.open(src, os.O_RDONLY)
        os.fsync(fd)
        os.close(fd)
        print("source: %s, value [%d][%d][3] f8 chunks %dx%dx3, %d bytes, written in %.1f s"
              % (src, t, n, cf, cp, os.path.getsize(src), time.perf_counter() - t0), file=sys.stderr)

        ways = ["ext link", "VDS", "copy"]
        cases = [(w, 1) for w in ways] + ([(w, a.chain) for w in ("ext link", "VDS")] if a.chain > 1 else [])
        files = {}
        for w, k in cases:
            files[w, k] = [os.path.join(work, "%s-%d-%d.h5" % (w.replace(" ", "_"), k, i)) for i in range(k)]
        best, sums, errors = {}, {}, {}
        for r in range(a.repeat):
            for w, k in cases:
                fs = files[w, k]
                for p in fs:
                    if os.path.exists(p):
                        os.remove(p)
                t0 = time.perf_counter()
                prev = src
                for p in fs:
                    make_ref(w, prev, p, t, n)
                    prev = p
                m = {"create": time.perf_counter() - t0}
                t0 = time.perf_counter()  # the writeback a tool leaves behind, out of the reads' way
                for p in fs:
                    fd = os.open(p, os.O_RDONLY)
                    os.fsync(fd)
                    os.close(fd)
                m["fsync"] = time.perf_counter() - t0
                for label, fn, c0 in (("frames0", read_frames, True), ("blocks0", read_blocks, True),
                                      ("frames", read_frames, False), ("blocks", read_blocks, False)):
                    try:
                        m[label], sums[w, k, label] = timed(fn, fs[-1], c0, *([a.block] if fn is read_blocks else []))
                    except Exception as e:  # noqa: BLE001 - e.g. a chain deeper than HDF5's link limit
                        m[label], sums[w, k, label] = float("nan"), None
                        errors[w, k] = "%s: %s" % (type(e).__name__, e)
                b = best.setdefault((w, k), m)
                for key, val in m.items():
                    b[key] = min(b[key], val) if val == val else val
            print("round %d done" % (r + 1), file=sys.stderr)

        ref = {lab: sums["copy", 1, lab] for lab in ("frames0", "blocks0", "frames", "blocks")}
        for (w, k, lab), s in sums.items():  # every way reads the same values
            if s is not None and s != ref[lab]:
                print("WARNING: %s x%d %s read a different checksum" % (w, k, lab), file=sys.stderr)

        # Source moved away: every document still names src.h5.
        gone = src + ".gone"
        os.rename(src, gone)
        lost = {c: probe(files[c][-1]) for c in cases}
        os.rename(gone, src)
        # Documents and source moved together into another directory, opened from another cwd
        # (the names stored are relative: src.h5, ext_link-8-0.h5, ...).
        moved = os.path.join(work, "moved")
        os.makedirs(moved)
        for p in [src] + [p for c in cases for p in files[c]]:
            os.rename(p, os.path.join(moved, os.path.basename(p)))
        cwd = os.getcwd()
        os.chdir("/")
        together = {c: probe(os.path.join(moved, os.path.basename(files[c][-1]))) for c in cases}
        os.chdir(cwd)
        with h5py.File(os.path.join(moved, "src.h5"), "r+") as f:  # now the source loses a frame
            f[EL + "/value"].resize(t - 1, axis=0)
        short = {c: probe_short(os.path.join(moved, os.path.basename(files[c][-1])), t) for c in cases}
        sizes = {c: os.path.getsize(os.path.join(moved, os.path.basename(files[c][-1]))) for c in cases}

        print("\n`bench/carry_reference.py --frames %d --particles %d --block %d` (h5py %s, HDF5 %s; source %d"
              " bytes; best of %d; reads of the last document of each case; load %s)\n"
              % (t, n, a.block, h5py.__version__, h5py.version.hdf5_version, os.path.getsize(os.path.join(moved, "src.h5")),
                 a.repeat, " ".join(open("/proc/loadavg").read().split()[:3])))
        print("| way | create s | fsync s | size bytes | frames s (cache 0) | blocks s (cache 0) | frames s (1 MiB cache)"
              " | blocks s (1 MiB cache) |")
        print("|---|---:|---:|---:|---:|---:|---:|---:|")
        for c in cases:
            b = best[c]
            name = c[0] if c[1] == 1 else "%s, chain of %d" % c
            print("| %s | %.3f | %.3f | %d | %.3f | %.3f | %.3f | %.3f |"
                  % (name, b["create"], b["fsync"], sizes[c], b["frames0"], b["blocks0"], b["frames"], b["blocks"]))
        for (w, k), e in errors.items():
            print("\n%s, chain of %d: reads fail: %s" % (w, k, e))
        print("\n| way | source moved away | documents and source moved together, opened from /"
              " | source then shortened by one frame |")
        print("|---|---|---|---|")
        for c in cases:
            name = c[0] if c[1] == 1 else "%s, chain of %d" % c
            print("| %s | %s | %s | %s |" % (name, lost[c], together[c], short[c]))
    finally:
        if a.dir is None:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
