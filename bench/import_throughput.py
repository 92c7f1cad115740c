#!/usr/bin/python3
"""Import throughput of `grantraj import-lammps` against cat, zcat and MDAnalysis.

Builds (or reuses) a synthetic LAMMPS text dump of the held-out size (1001 frames x
1078 atoms, `id type x y z ix iy iz vx vy vz` at %.17g, tilting triclinic box) and its
`gzip -n -6` copy under --workdir, warms the page cache, then times every case
--repeat times, interleaved round by round so that load from other processes hits
all cases alike. Reports the best wall time, the CPU time (user+sys) of that run and
the throughput in MB/s (1 MB = 1e6 bytes) of *uncompressed* text, then the ratios
against the targets of bench/README.md section 1:

  grantraj on .gz (default threads) / zcat      target <= 1.5
  MDAnalysis on text / grantraj on text         target >= 10

Usage: bench/import_throughput.py [--frames 1001] [--atoms 1078] [--digits 17]
         [--repeat 3] [--workdir /tmp/grantraj-bench] [--grantraj build-bench/tools/grantraj]
         [--no-mdanalysis] [--mda-gzip] [--regen]
"""
import argparse
import hashlib
import json
import os
import shutil
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
PYTHON = "/usr/bin/python3"


def run_timed(cmd, stdout=subprocess.DEVNULL):
    """Runs cmd; returns (wall seconds, cpu seconds of the child, stdout text or None)."""
    w0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=stdout, stderr=subprocess.PIPE)
    out = p.stdout.read() if stdout == subprocess.PIPE else None
    err = p.stderr.read()
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - w0
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode != 0:
        sys.exit("bench: command failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), err.decode(errors="replace")))
    return wall, ru.ru_utime + ru.ru_stime, (out.decode() if out is not None else None)


def ensure_dump(a):
    """The plain and gzip dumps under the work dir, regenerated when the parameters or
    the generator change."""
    os.makedirs(a.workdir, exist_ok=True)
    gen = os.path.join(HERE, "make_lammps_dump.py")
    with open(gen, "rb") as f:
        gen_hash = hashlib.sha256(f.read()).hexdigest()[:12]
    stem = os.path.join(a.workdir, "dump-T%d-N%d-g%d" % (a.frames, a.atoms, a.digits))
    text, gz, stamp = stem + ".lammpstrj", stem + ".lammpstrj.gz", stem + ".stamp"
    want = "%s frames=%d atoms=%d digits=%d seed=1 gzip=-n-6\n" % (gen_hash, a.frames, a.atoms, a.digits)
    have = open(stamp).read() if os.path.exists(stamp) else ""
    if a.regen or have != want or not (os.path.exists(text) and os.path.exists(gz)):
        print("bench: generating %s ..." % text, file=sys.stderr, flush=True)
        t0 = time.perf_counter()
        subprocess.run([PYTHON, gen, text, "--frames", str(a.frames), "--atoms", str(a.atoms),
                        "--digits", str(a.digits), "--seed", "1"], check=True)
        with open(gz, "wb") as out:
            subprocess.run(["gzip", "-n", "-6", "-c", text], stdout=out, check=True)
        with open(stamp, "w") as f:
            f.write(want)
        print("bench: generated in %.1f s" % (time.perf_counter() - t0), file=sys.stderr, flush=True)
    return text, gz


SHORT = {"cat": "cat", "zcat": "zcat", "gt_text": "grantraj text", "gt_text_t1": "grantraj text --threads 1",
         "gt_gz": "grantraj gz", "gt_gz_t1": "grantraj gz --threads 1", "mda_text": "MDAnalysis text",
         "mda_gz": "MDAnalysis gz"}


def loadavg():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=1001)
    ap.add_argument("--atoms", type=int, default=1078)
    ap.add_argument("--digits", type=int, default=17, help="significant digits of the floats (11 gives ~106 MB)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per case; the best is reported")
    ap.add_argument("--workdir", default="/tmp/grantraj-bench", help="where the dumps and outputs go")
    ap.add_argument("--grantraj", default=os.path.join(REPO, "build-bench", "tools", "grantraj"))
    ap.add_argument("--compare", metavar="BIN", help="also time the grantraj cases with this second binary (B)")
    ap.add_argument("--no-mdanalysis", action="store_true", help="skip the MDAnalysis cases")
    ap.add_argument("--mda-gzip", action="store_true", help="also time MDAnalysis on the .gz")
    ap.add_argument("--regen", action="store_true", help="regenerate the dump even if it exists")
    a = ap.parse_args()
    if not os.access(a.grantraj, os.X_OK):
        sys.exit("bench: no grantraj binary at %s (build it, or pass --grantraj)" % a.grantraj)

    text, gz = ensure_dump(a)
    text_bytes = os.path.getsize(text)
    gz_bytes = os.path.getsize(gz)
    out_h5 = os.path.join(a.workdir, "import-out.h5")
    G = [a.grantraj, "import-lammps"]
    imp = ["--dt", "0.02", "-o", out_h5, "-q"]

    cases = [  # (key, label, command, kind)
        ("cat", "cat dump > /dev/null", ["cat", text], "cmd"),
        ("zcat", "zcat dump.gz > /dev/null", ["zcat", gz], "cmd"),
        ("gt_text", "grantraj import-lammps dump (default threads)", G + [text] + imp, "cmd"),
        ("gt_text_t1", "grantraj import-lammps dump --threads 1", G + [text] + imp + ["--threads", "1"], "cmd"),
        ("gt_gz", "grantraj import-lammps dump.gz (default: read-ahead)", G + [gz] + imp, "cmd"),
        ("gt_gz_t1", "grantraj import-lammps dump.gz --threads 1", G + [gz] + imp + ["--threads", "1"], "cmd"),
    ]
    if a.compare:
        if not os.access(a.compare, os.X_OK):
            sys.exit("bench: no binary at %s" % a.compare)
        B = [a.compare, "import-lammps"]
        cases += [
            ("B_gt_text", "B: import-lammps dump (default threads)", B + [text] + imp, "cmd"),
            ("B_gt_text_t1", "B: import-lammps dump --threads 1", B + [text] + imp + ["--threads", "1"], "cmd"),
            ("B_gt_gz", "B: import-lammps dump.gz (default)", B + [gz] + imp, "cmd"),
            ("B_gt_gz_t1", "B: import-lammps dump.gz --threads 1", B + [gz] + imp + ["--threads", "1"], "cmd"),
        ]
        for k in ("gt_text", "gt_text_t1", "gt_gz", "gt_gz_t1"):
            SHORT["B_" + k] = "B " + SHORT[k]
    mda = [PYTHON, os.path.join(HERE, "mda_read_dump.py")]
    if not a.no_mdanalysis:
        cases.append(("mda_text", "MDAnalysis 2.4 DumpReader, dump (all frames)", mda + [text], "mda"))
        if a.mda_gzip:
            cases.append(("mda_gz", "MDAnalysis 2.4 DumpReader, dump.gz", mda + [gz], "mda"))

    # Warm the page cache and check every command once (also gives the MDAnalysis frame count).
    for path in (text, gz):
        with open(path, "rb") as f:
            while f.read(1 << 24):
                pass
    print("bench: warm-up run of every case ...", file=sys.stderr, flush=True)
    for key, _, cmd, kind in cases:
        _, _, out = run_timed(cmd, subprocess.PIPE if kind == "mda" else subprocess.DEVNULL)
        if kind == "mda":
            r = json.loads(out.strip().splitlines()[-1])
            if r["frames"] != a.frames or r["atoms"] != a.atoms:
                sys.exit("bench: MDAnalysis read %d frames of %d atoms" % (r["frames"], r["atoms"]))
    try:  # the import really produced the whole trajectory
        import h5py
        with h5py.File(out_h5, "r") as f:
            shape = f["particles/all/position/value"].shape
        if shape != (a.frames, a.atoms, 3):
            sys.exit("bench: import wrote position %s, expected %s" % (shape, (a.frames, a.atoms, 3)))
    except ImportError:
        pass

    load0 = loadavg()
    times = {key: [] for key, *_ in cases}
    for r in range(a.repeat):
        for key, _, cmd, kind in cases:
            if kind == "mda":
                wall_outer, _, out = run_timed(cmd, subprocess.PIPE)
                res = json.loads(out.strip().splitlines()[-1])
                times[key].append((res["wall"], res["cpu"]))
            else:
                wall, cpu, _ = run_timed(cmd)
                times[key].append((wall, cpu))
        print("bench: round %d/%d done" % (r + 1, a.repeat), file=sys.stderr, flush=True)
    load1 = loadavg()

    best = {k: min(v) for k, v in times.items()}  # by wall time
    mb = text_bytes / 1e6
    print()
    print("import throughput: %d frames x %d atoms, text %.1f MB (%.1f B/line), gzip -6 %.1f MB (ratio %.2f)"
          % (a.frames, a.atoms, mb, text_bytes / (a.frames * a.atoms), gz_bytes / 1e6, text_bytes / gz_bytes))
    print("best of %d, interleaved; MB/s of uncompressed text; cpu = user+sys of the best run" % a.repeat)
    print("grantraj: %s   load average before/after: %s / %s   cores: %d"
          % (a.grantraj, load0, load1, os.cpu_count()))
    if a.compare:
        print("B: %s" % a.compare)
    print()
    w = max(len(lbl) for _, lbl, *_ in cases)
    print("%-*s  %8s  %8s  %8s  %9s" % (w, "case", "best s", "median s", "cpu s", "MB/s"))
    print("-" * (w + 42))
    for key, lbl, *_ in cases:
        bw, bc = best[key]
        med = statistics.median(t[0] for t in times[key])
        print("%-*s  %8.3f  %8.3f  %8.3f  %9.1f" % (w, lbl, bw, med, bc, mb / bw))
    print()
    print("ratios (wall time of the best runs, measured side by side above)")

    def ratio(num, den, target, better):
        if num not in best or den not in best:
            return
        r = best[num][0] / best[den][0]
        ok = (r <= target) if better == "<=" else (r >= target)
        lbl = "%s / %s" % (SHORT[num], SHORT[den])
        cpu = best[num][1] / best[den][1] if best[den][1] > 0 else float("nan")
        print("  %-44s %6.2f  (target %s %g: %s)   cpu-time ratio %.2f"
              % (lbl, r, better, target, "met" if ok else "NOT met", cpu))

    ratio("gt_gz", "zcat", 1.5, "<=")
    ratio("gt_gz_t1", "zcat", 1.5, "<=")
    ratio("mda_text", "gt_text", 10, ">=")
    ratio("mda_text", "gt_text_t1", 10, ">=")
    ratio("mda_gz", "gt_gz", 10, ">=")
    print("  %-44s %6.2f" % ("grantraj gz --threads 1 / grantraj gz",
                             best["gt_gz_t1"][0] / best["gt_gz"][0]))
    print("  %-44s %6.2f" % ("grantraj gz / grantraj text",
                             best["gt_gz"][0] / best["gt_text"][0]))
    if a.compare:
        for k in ("gt_text", "gt_text_t1", "gt_gz", "gt_gz_t1"):
            print("  %-44s %6.2f   cpu-time ratio %.2f" % ("%s / %s" % (SHORT["B_" + k], SHORT[k]),
                  best["B_" + k][0] / best[k][0], best["B_" + k][1] / best[k][1]))
        ratio("B_gt_gz", "zcat", 1.5, "<=")
        ratio("mda_text", "B_gt_text", 10, ">=")
    if os.path.exists(out_h5):
        os.remove(out_h5)


if __name__ == "__main__":
    main()
