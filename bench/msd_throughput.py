#!/usr/bin/python3
"""MSD throughput: `grantraj msd-tensor` (FFT and --direct) against MDAnalysis EinsteinMSD
and against just reading the positions.

Setup (untimed, cached under --workdir): for each trajectory length T it writes a
synthetic LAMMPS dump of Brownian grains in a sheared, flipping triclinic box
(make_lammps_dump.py, N = --atoms, seed 1), then `grantraj import-lammps --dt 0.02` and
`grantraj unshear`, keeping only u-T<T>-N<N>.h5 (the dump and the import are deleted
unless --keep-dump) plus u32-..., the same document with the non-affine displacements
rounded to float32 (MDAnalysis stores float32 coordinates; the MDAnalysis check runs
grantraj on these so that both see the same numbers).

Cases, timed round by round (each case once per round, so load falls on all alike),
best of --repeat; MDAnalysis at the large T runs --mda-repeat times:
  fft      grantraj msd-tensor u.h5 -q --fit-strain LO,HI -o m.h5   (default threads)
  fft t1   the same with --threads 1
  direct   the same with --direct, at --direct-frames (default: the small T only);
           at the large T only with --direct-full, else extrapolated as T^2
  read     bench_read_positions u.h5: the whole nonaffine_displacement dataset through
           TrajectoryReader::read_particles in msd-tensor's blocks (a process, like fft)
  h5py     h5py ds[()] of the same dataset (timed inside the Python process)
  read huge  the same read into a 2 MiB-page buffer (--alloc huge): the floor without
           4 KiB page faults
  phases   bench_read_positions --msd --carry: msd::compute as msd-tensor runs it, split into
           open, alloc (the zeroed block buffer), read, compute, and the carry-forward copy
           of the input into the output document, and its commit
  mda      MDAnalysis 2.4.2 EinsteinMSD(select='all', msd_type='xyz', fft=False).run() on
           an in-memory Universe (Universe.empty + load_new(MemoryReader)); its load (h5py
           read, float32 conversion, Universe) is timed separately
  mda dump (--mda-dump, small T) the same, loaded from an `xu yu zu` LAMMPS dump
Process cases report wall time around the process and user+sys CPU from wait4; Python
cases report the times measured inside the process (imports excluded).

After the rounds, bench_msd_fft prints the FFT compute alone (one thread, no I/O):
msd::compute, msd::TensorFFT summing the spectra of all particles before the inverse
transforms (as msd::compute does), and TensorFFT::add transforming back per particle.

Checks: FFT against --direct on /analysis/msd/value (target 1e-10 relative) at every
T where both ran; MDAnalysis' scalar MSD against the trace of grantraj's tensor on the
float32-rounded copy at a few lags (target 1e-8 relative); the read benchmark's sum of
squares against h5py's.

Usage: bench/msd_throughput.py [--frames 5000] [--atoms 1078] [--small-frames 1000]
         [--repeat 3] [--mda-repeat 1] [--direct-frames 1000] [--direct-full]
         [--fit-strain LO,HI] [--workdir /tmp/grantraj-bench] [--grantraj BIN]
         [--read-bin BIN] [--compare BIN] [--mda-dump] [--no-mdanalysis] [--regen] [--keep-dump]
"""
import argparse
import hashlib
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
PYTHON = "/usr/bin/python3"
RATE, FRAME_TIME = 0.01, 2.0  # make_lammps_dump.py defaults: shear rate, 100 steps x dt 0.02
BLOCKS = 8                     # msd-tensor's default --blocks


def run_timed(cmd, capture=False):
    """Runs cmd; returns (wall seconds, cpu seconds of the child, stdout text or None)."""
    w0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE if capture else subprocess.DEVNULL, stderr=subprocess.PIPE)
    out = p.stdout.read() if capture else None
    err = p.stderr.read()
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - w0
    rc = os.waitstatus_to_exitcode(status)
    if rc != 0:
        sys.exit("bench: command failed (%d): %s\n%s" % (rc, " ".join(cmd), err.decode(errors="replace")))
    return wall, ru.ru_utime + ru.ru_stime, (out.decode() if out is not None else None)


def last_json(text):
    return json.loads(text.strip().splitlines()[-1])


def file_hash(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()[:12]


def ensure_traj(a, t, want_dump=False):
    """u.h5 (unshear output) and u32.h5 for T = t frames, rebuilt when the parameters or
    the generator change (or with --regen)."""
    os.makedirs(a.workdir, exist_ok=True)
    stem = os.path.join(a.workdir, "msd-T%d-N%d" % (t, a.atoms))
    u, u32, stamp, udump = stem + "-u.h5", stem + "-u32.h5", stem + ".stamp", stem + "-u.lammpstrj"
    gen = os.path.join(HERE, "make_lammps_dump.py")
    want = "%s frames=%d atoms=%d digits=17 seed=1 dt=0.02\n" % (file_hash(gen), t, a.atoms)
    have = open(stamp).read() if os.path.exists(stamp) else ""
    if a.regen_done.get(t) is None and (a.regen or have != want or not (os.path.exists(u) and os.path.exists(u32))):
        dump, imp = stem + ".lammpstrj", stem + "-import.h5"
        print("bench: building %s (dump, import-lammps, unshear) ..." % u, file=sys.stderr, flush=True)
        t0 = time.perf_counter()
        subprocess.run([PYTHON, gen, dump, "--frames", str(t), "--atoms", str(a.atoms), "--digits", "17",
                        "--seed", "1"], check=True)
        subprocess.run([a.grantraj, "import-lammps", dump, "--dt", "0.02", "-q", "-o", imp], check=True)
        subprocess.run([a.grantraj, "unshear", imp, "-q", "-o", u], check=True)
        if not a.keep_dump:
            os.remove(dump)
            os.remove(imp)
        import h5py
        import numpy as np
        shutil.copyfile(u, u32)
        with h5py.File(u32, "r+") as f:
            ds = f["particles/all/nonaffine_displacement/value"]
            ds[...] = ds[()].astype(np.float32).astype(np.float64)
        if os.path.exists(udump):
            os.remove(udump)
        with open(stamp, "w") as f:
            f.write(want)
        print("bench: built in %.1f s" % (time.perf_counter() - t0), file=sys.stderr, flush=True)
    a.regen_done[t] = True
    if want_dump and not os.path.exists(udump):
        print("bench: writing %s for --mda-dump ..." % udump, file=sys.stderr, flush=True)
        subprocess.run([PYTHON, os.path.join(HERE, "mda_msd.py"), "write-dump", u, udump], check=True)
    return {"u": u, "u32": u32, "dump": udump, "stem": stem}


def fit_window(t, given):
    """Lag-strain window of the D fit: --fit-strain for the large T, else 0.08..0.4 of a
    block (1..5 at T = 5000, 0.2..1 at T = 1000), which msd-tensor accepts for T >= 40."""
    if given:
        return given
    block_strain = (t // BLOCKS) * FRAME_TIME * RATE
    hi = round(0.4 * block_strain, 4)
    return "%g,%g" % (round(hi / 5, 4), hi)


def check_lags(t):
    return sorted({l for l in (1, 10, 100, t // 10, t // 2, t - 1) if 0 < l < t})


def loadavg():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def tree_state():
    try:
        rev = subprocess.run(["git", "-C", REPO, "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
        names = subprocess.run(["git", "-C", REPO, "diff", "HEAD", "--name-only", "--", "libgrantraj", "tools"],
                               capture_output=True, text=True).stdout.split()
        return rev + ("" if not names else " + uncommitted changes to " + ", ".join(n.split("/")[-1] for n in names))
    except OSError:
        return "?"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=5000, help="the large T")
    ap.add_argument("--atoms", type=int, default=1078)
    ap.add_argument("--small-frames", type=int, default=1000, help="the small T, measured for every method (0: none)")
    ap.add_argument("--repeat", type=int, default=3, help="rounds; the best run of each case is reported")
    ap.add_argument("--mda-repeat", type=int, default=1, help="runs of MDAnalysis at the large T (the first rounds)")
    ap.add_argument("--direct-frames", default=None, help="T values at which --direct is timed (default: the small T)")
    ap.add_argument("--direct-full", action="store_true", help="also time --direct at the large T (slow)")
    ap.add_argument("--fit-strain", default=None, help="LO,HI for the large T (default 0.08..0.4 of a block)")
    ap.add_argument("--workdir", default="/tmp/grantraj-bench")
    ap.add_argument("--grantraj", default=os.path.join(REPO, "build-bench", "tools", "grantraj"))
    ap.add_argument("--read-bin", default=os.path.join(REPO, "build-bench", "bench", "bench_read_positions"))
    ap.add_argument("--fft-bin", default=os.path.join(REPO, "build-bench", "bench", "bench_msd_fft"),
                    help="bench_msd_fft, run once after the rounds (pass '' to skip)")
    ap.add_argument("--keep-outputs", action="store_true", help="keep the msd-tensor outputs (each as big as u.h5)")
    ap.add_argument("--compare", metavar="BIN", help="also time the FFT cases with this second binary (B)")
    ap.add_argument("--mda-dump", action="store_true", help="also time MDAnalysis fed from an xu yu zu dump (small T)")
    ap.add_argument("--no-mdanalysis", action="store_true")
    ap.add_argument("--regen", action="store_true", help="rebuild the trajectories even if cached")
    ap.add_argument("--keep-dump", action="store_true", help="keep the LAMMPS dumps and imports in --workdir")
    a = ap.parse_args()
    a.regen_done = {}
    for b in (a.grantraj, a.read_bin) + ((a.compare,) if a.compare else ()):
        if not os.access(b, os.X_OK):
            sys.exit("bench: no executable at %s (ninja -C build-bench grantraj_cli bench_read_positions)" % b)

    tb, ts = a.frames, a.small_frames
    sizes = [tb] + ([ts] if ts and ts != tb else [])
    dframes = [int(x) for x in a.direct_frames.split(",")] if a.direct_frames else ([ts] if ts and ts != tb else [])
    if a.direct_full and tb not in dframes:
        dframes.append(tb)
    trajs = {t: ensure_traj(a, t, want_dump=(a.mda_dump and t == ts)) for t in sorted(set(sizes + dframes))}
    mda = [PYTHON, os.path.join(HERE, "mda_msd.py")]

    def out(t, tag):
        return os.path.join(a.workdir, "msd-T%d-m-%s.h5" % (t, tag))

    def msd_cmd(binary, t, extra, tag):
        return [binary, "msd-tensor", trajs[t]["u"], "-q", "--fit-strain",
                fit_window(t, a.fit_strain if t == tb else None), "-o", out(t, tag)] + extra

    # (key, label, T, kind, command, runs); kind: cmd | read | phases | py
    cases = []
    for t in sizes:
        cases.append(("fft", "grantraj msd-tensor (FFT, default threads)", t, "cmd", msd_cmd(a.grantraj, t, [], "fft"), a.repeat))
        cases.append(("fft1", "grantraj msd-tensor (FFT) --threads 1", t, "cmd",
                      msd_cmd(a.grantraj, t, ["--threads", "1"], "fft1"), a.repeat))
        if a.compare:
            cases.append(("Bfft", "B: msd-tensor (FFT, default threads)", t, "cmd", msd_cmd(a.compare, t, [], "Bfft"), a.repeat))
            cases.append(("Bfft1", "B: msd-tensor (FFT) --threads 1", t, "cmd",
                          msd_cmd(a.compare, t, ["--threads", "1"], "Bfft1"), a.repeat))
        if t in dframes:
            cases.append(("direct", "grantraj msd-tensor --direct (default threads)", t, "cmd",
                          msd_cmd(a.grantraj, t, ["--direct"], "direct"), a.repeat if t != tb else 1))
        cases.append(("read", "read positions: bench_read_positions (process)", t, "read", [a.read_bin, trajs[t]["u"]], a.repeat))
        cases.append(("readhuge", "read positions: same, --alloc huge (process)", t, "read",
                      [a.read_bin, trajs[t]["u"], "--alloc", "huge"], a.repeat))
        cases.append(("h5py", "read positions: h5py ds[()] (in process)", t, "py",
                      mda + ["h5py-read", trajs[t]["u"]], a.repeat))
        cases.append(("phases", "msd-tensor's phases: bench_read_positions --msd --carry", t, "phases",
                      [a.read_bin, trajs[t]["u"], "--msd", "--carry", out(t, "carry")], a.repeat))
        if not a.no_mdanalysis:
            cases.append(("mda", "MDAnalysis EinsteinMSD run, fft=False (in process)", t, "py",
                          mda + ["msd", trajs[t]["u"], "--lags", ",".join(map(str, check_lags(t)))],
                          a.mda_repeat if t == tb else a.repeat))
            if a.mda_dump and t == ts:
                cases.append(("mdadump", "MDAnalysis EinsteinMSD, loaded from xu yu zu dump", t, "py",
                              mda + ["msd-dump", trajs[t]["dump"], "--lags", ",".join(map(str, check_lags(t)))], 1))
    for t in dframes:
        if t not in sizes:
            cases.append(("direct", "grantraj msd-tensor --direct (default threads)", t, "cmd",
                          msd_cmd(a.grantraj, t, ["--direct"], "direct"), a.repeat))

    # Untimed: grantraj on the float32-rounded copies, for the MDAnalysis check.
    ref32 = {}
    if not a.no_mdanalysis:
        for t in sizes:
            cmd = [a.grantraj, "msd-tensor", trajs[t]["u32"], "-q", "--fit-strain",
                   fit_window(t, a.fit_strain if t == tb else None), "-o", out(t, "fft-u32")]
            subprocess.run(cmd, check=True)
            ref32[t] = out(t, "fft-u32")

    for t in trajs:  # warm the page cache
        with open(trajs[t]["u"], "rb") as f:
            while f.read(1 << 24):
                pass

    load0 = loadavg()
    w_start = time.perf_counter()
    times = {}  # (key, T) -> list of (wall, cpu, json or None)
    nrounds = max(c[5] for c in cases)
    for r in range(nrounds):
        for key, _, t, kind, cmd, runs in cases:
            if r >= runs:
                continue
            if kind == "cmd":
                wall, cpu, _ = run_timed(cmd)
                rec = (wall, cpu, None)
            elif kind == "read":
                wall, cpu, o = run_timed(cmd, capture=True)
                rec = (wall, cpu, last_json(o))
            elif kind == "phases":
                wall, cpu, o = run_timed(cmd, capture=True)
                j = last_json(o)
                rec = (wall, cpu, j)
            else:
                _, _, o = run_timed(cmd, capture=True)
                j = last_json(o)
                rec = (j["msd"], j["msd_cpu"], j) if key in ("mda", "mdadump") else (j["read"], j["cpu"], j)
            times.setdefault((key, t), []).append(rec)
            print("bench: round %d: %-6s T=%-5d %.3f s" % (r + 1, key, t, rec[0]), file=sys.stderr, flush=True)
    load1 = loadavg()
    elapsed = time.perf_counter() - w_start
    for t in trajs:
        p = out(t, "carry")
        if os.path.exists(p):
            os.remove(p)
    fft_table = None
    if a.fft_bin and os.access(a.fft_bin, os.X_OK):
        print("bench: bench_msd_fft --frames %d ..." % tb, file=sys.stderr, flush=True)
        _, _, fft_table = run_timed([a.fft_bin, "--frames", str(tb), "--particles", str(a.atoms),
                                     "--repeat", str(a.repeat)], capture=True)

    best = {k: min(v, key=lambda r: r[0]) for k, v in times.items()}

    def bw(key, t):
        return best[(key, t)][0] if (key, t) in best else None

    def extrapolate_direct(t):
        """Direct time at T = t from the largest measured smaller T: the part above the FFT
        run at that T (the O(T^2) sums) scaled by T^2, plus the FFT run at t (start-up,
        read, carry-forward copy); and the plain T^2 scaling of the whole time."""
        src = max(d for d in dframes if ("direct", d) in best)
        k = (t / src) ** 2
        plain = bw("direct", src) * k
        if ("fft", src) in best and ("fft", t) in best:
            ext = (bw("direct", src) - bw("fft", src)) * k + bw("fft", t)
            how = "(direct - FFT at T=%d) x %.0f + FFT at T=%d; plain T^2 of the whole: %.1f s" % (src, k, t, plain)
        else:
            ext, how = plain, "T^2 scaling of the T=%d best (%.3f s x %.0f)" % (src, bw("direct", src), k)
        return ext, plain, how

    print()
    print("msd throughput: N = %d atoms, T = %s frames; non-affine displacement %s"
          % (a.atoms, " and ".join(map(str, sorted(set(sizes + dframes), reverse=True))),
             ", ".join("%.1f MB at T=%d" % (a.atoms * t * 24 / 1e6, t) for t in sorted(set(sizes + dframes), reverse=True))))
    print("best of %d, interleaved (MDAnalysis at T=%d: %d run%s); cpu = user+sys of the best run"
          % (a.repeat, tb, a.mda_repeat, "" if a.mda_repeat == 1 else "s"))
    print("grantraj: %s   tree: %s" % (a.grantraj, tree_state()))
    print("cpu: %s, %d cores   load average before/after: %s / %s   rounds took %.0f s"
          % (cpu_model(), os.cpu_count(), load0, load1, elapsed))
    if a.compare:
        print("B: %s" % a.compare)
    print("fit windows (lag strain): %s" % ", ".join("T=%d: %s" % (t, fit_window(t, a.fit_strain if t == tb else None))
                                                     for t in sorted(set(sizes + dframes), reverse=True)))
    print()
    w = max(len(c[1]) for c in cases)
    print("%-*s  %5s  %4s  %9s  %9s  %9s  %s" % (w, "case", "T", "runs", "best s", "median s", "cpu s", "notes"))
    print("-" * (w + 60))
    for t in sorted(set(sizes + dframes), reverse=True):
        for key, lbl, tc, kind, _, _ in cases:
            if tc != t or (key, t) not in times:
                continue
            v = times[(key, t)]
            b = best[(key, t)]
            med = statistics.median(r[0] for r in v)
            note = ""
            if kind == "read":
                j = b[2]
                note = "in process: open %.3f, alloc %.3f, read %.3f s (%.0f MB/s incl. alloc), %d block(s) of %d" % (
                    j["open"], j["alloc"], j["read"], j["bytes"] / 1e6 / (j["alloc"] + j["read"]), j["blocks"], j["block"])
            elif kind == "phases":
                j = b[2]
                note = "open %.3f + alloc %.3f + read %.3f + compute %.3f (%d thr) + carry %.3f + commit %.3f" % (
                    j["open"], j["alloc"], j["read"], j["compute"], j["threads"], j["carry"], j["commit"])
            elif key == "h5py":
                note = "%.0f MB/s" % (b[2]["bytes"] / 1e6 / b[0])
            elif key in ("mda", "mdadump"):
                j = b[2]
                if key == "mda":
                    note = "load %.3f s = h5py %.3f + float32 %.3f + Universe %.3f" % (
                        j["load"], j["read"], j["convert"], j["universe"])
                else:
                    note = "load %.3f s = Universe(dump) %.3f + transfer_to_memory %.3f" % (
                        j["load"], j["read"], j["convert"])
            cpu = "%9.3f" % b[1] if b[1] == b[1] else "%9s" % "-"
            print("%-*s  %5d  %4d  %9.3f  %9.3f  %s  %s" % (w, lbl, t, len(v), b[0], med, cpu, note))
        if ("direct", t) not in times and t == tb and dframes:
            ext, plain, how = extrapolate_direct(t)
            print("%-*s  %5d  %4s  %9.2f  %9s  %9s  %s" % (w, "grantraj msd-tensor --direct: EXTRAPOLATED", t, "-", ext, "-", "-",
                                                            "NOT RUN: " + how))
        print()

    if fft_table:
        print("FFT compute alone, one thread, no I/O (bench_msd_fft; synthetic walks, same T and N):")
        for line in fft_table.strip().splitlines():
            print("  " + line)
        print()
    print("ratios (wall time of the best runs, measured side by side above)")

    def ratio(lbl, num, den, target=None, better=None, cpu=None):
        if num is None or den is None:
            return
        r = num / den
        tgt = ""
        if target is not None:
            ok = r <= target if better == "<=" else r >= target
            tgt = "(target %s %g: %s)" % (better, target, "met" if ok else "NOT met")
        print("  %-58s %8.2f  %s%s" % (lbl, r, tgt, ("   cpu-time ratio %.2f" % cpu) if cpu else ""))

    def cpu_of(key, t):
        return best[(key, t)][1] if (key, t) in best else None

    def cr(k1, k2, t):
        c1, c2 = cpu_of(k1, t), cpu_of(k2, t)
        return c1 / c2 if c1 and c2 and c1 == c1 and c2 == c2 else None

    for t in sizes:
        tt = " @T=%d" % t
        ratio("MDAnalysis msd / grantraj FFT" + tt, bw("mda", t), bw("fft", t), 100, ">=", cr("mda", "fft", t))
        ratio("MDAnalysis msd / grantraj FFT --threads 1" + tt, bw("mda", t), bw("fft1", t), 100, ">=", cr("mda", "fft1", t))
        if ("mda", t) in best:
            ratio("MDAnalysis (load + msd) / grantraj FFT" + tt, best[("mda", t)][2]["load"] + bw("mda", t), bw("fft", t))
        ratio("grantraj FFT / read positions (both processes)" + tt, bw("fft", t), bw("read", t), 2, "<=", cr("fft", "read", t))
        ratio("grantraj FFT --threads 1 / read positions" + tt, bw("fft1", t), bw("read", t), 2, "<=", cr("fft1", "read", t))
        ratio("grantraj FFT / read positions --alloc huge" + tt, bw("fft", t), bw("readhuge", t))
        ratio("grantraj FFT / h5py ds[()]" + tt, bw("fft", t), bw("h5py", t))
        ratio("grantraj FFT --threads 1 / FFT default" + tt, bw("fft1", t), bw("fft", t))
        if a.compare:
            ratio("B FFT / FFT" + tt, bw("Bfft", t), bw("fft", t), cpu=cr("Bfft", "fft", t))
            ratio("B FFT --threads 1 / FFT --threads 1" + tt, bw("Bfft1", t), bw("fft1", t), cpu=cr("Bfft1", "fft1", t))
            ratio("B FFT / read positions" + tt, bw("Bfft", t), bw("read", t), 2, "<=")
    for t in sorted(dframes):
        if ("fft", t) in best:
            ratio("direct / FFT (default threads) @T=%d, measured" % t, bw("direct", t), bw("fft", t), cpu=cr("direct", "fft", t))
    if dframes and ("direct", tb) not in best:
        ratio("direct / FFT @T=%d, direct EXTRAPOLATED (not run)" % tb, extrapolate_direct(tb)[0], bw("fft", tb))
    if len(sizes) == 2:
        k = (tb / ts)
        ratio("FFT time T=%d / T=%d (T ratio %.0f)" % (tb, ts, k), bw("fft", tb), bw("fft", ts))
        ratio("MDAnalysis time T=%d / T=%d (T^2 ratio %.0f)" % (tb, ts, k * k), bw("mda", tb), bw("mda", ts))
    d = sorted(x for x in dframes if ("direct", x) in best)
    for hi in d[1:]:
        ratio("direct time T=%d / T=%d (T^2 ratio %.2f)" % (hi, d[0], (hi / d[0]) ** 2), bw("direct", hi), bw("direct", d[0]))

    # ---- checks
    import h5py
    import numpy as np

    print()
    print("checks")
    fails = 0
    for t in sorted(dframes):
        if not (os.path.exists(out(t, "fft")) and os.path.exists(out(t, "direct"))):
            continue
        with h5py.File(out(t, "fft"), "r") as f, h5py.File(out(t, "direct"), "r") as g:
            A, B = f["analysis/msd/value"][()], g["analysis/msd/value"][()]
            Da, Db = f["analysis/diffusion/D"][()], g["analysis/diffusion/D"][()]
            ma, mb = f["analysis/msd"].attrs["method"], g["analysis/msd"].attrs["method"]
        diag = np.stack([B[:, i, i] for i in range(3)], axis=1)  # [T][3]
        scale = np.sqrt(np.abs(diag[:, :, None] * diag[:, None, :]))[1:]
        rel = np.abs(A - B)[1:] / scale
        reld = np.max(np.abs(A - B)[1:, range(3), range(3)] / np.abs(diag[1:]))
        relD = np.max(np.abs(Da - Db)) / np.max(np.abs(np.diag(Db)))
        ok = rel.max() <= 1e-10 and relD <= 1e-10
        fails += not ok
        print("  FFT (%s) vs --direct (%s), /analysis/msd/value, T=%d, lags 1..%d: max |d|/sqrt(M_aa M_bb) = %.2e,"
              " diagonal max rel %.2e, lag 0 max |FFT| = %.1e; D_ij max rel %.2e   (target 1e-10: %s)"
              % (ma, mb, t, t - 1, rel.max(), reld, np.abs(A[0]).max(), relD, "met" if ok else "NOT met"))
    for t in sizes:
        if ("mda", t) not in best:
            continue
        j = times[("mda", t)][0][2]
        with h5py.File(ref32[t], "r") as f:
            V32 = f["analysis/msd/value"][()]
        with h5py.File(out(t, "fft"), "r") as f:
            V64 = f["analysis/msd/value"][()]
        lags, m = np.array(j["lags"]), np.array(j["msd_at"])
        tr32 = np.trace(V32[lags], axis1=1, axis2=2)
        tr64 = np.trace(V64[lags], axis1=1, axis2=2)
        rel32 = np.abs(m - tr32) / np.abs(tr32)
        rel64 = np.abs(m - tr64) / np.abs(tr64)
        ok = rel32.max() <= 1e-8
        fails += not ok
        print("  MDAnalysis MSD vs trace of grantraj's tensor, T=%d, same float32-rounded data, lags %s:"
              % (t, ",".join(map(str, lags))))
        print("    rel diff %s   max %.2e (target 1e-8: %s)" % (" ".join("%.1e" % x for x in rel32), rel32.max(),
                                                               "met" if ok else "NOT met"))
        print("    (against grantraj on the float64 data: max rel %.1e, the float32 rounding of MemoryReader)" % rel64.max())
        if ("mdadump", t) in times:
            jd = times[("mdadump", t)][0][2]
            rd = np.max(np.abs(np.array(jd["msd_at"]) - tr32) / np.abs(tr32))
            print("    MDAnalysis fed from the xu yu zu dump: max rel %.1e against the same trace" % rd)
    for t in sizes:
        if ("read", t) in best and ("h5py", t) in best:
            s1, s2 = best[("read", t)][2]["sum"], best[("h5py", t)][2]["sum"]
            ok = abs(s1 - s2) <= 1e-12 * abs(s2)
            fails += not ok
            print("  sum of squares T=%d: bench_read_positions %.17g, h5py %.17g: %s" % (t, s1, s2, "equal" if ok else "DIFFER"))
    if not a.keep_outputs:
        for f in os.listdir(a.workdir):
            if "-m-" in f and f.startswith("msd-T") and f.endswith(".h5"):
                os.remove(os.path.join(a.workdir, f))
    if fails:
        print("bench: %d check(s) failed" % fails)
        sys.exit(1)


if __name__ == "__main__":
    main()
