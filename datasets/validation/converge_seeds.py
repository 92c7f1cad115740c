#!/usr/bin/python3
"""Is `grantraj converge`'s stopping honest? (docs/tradeoffs.md, "Running to an accuracy")

SEEDS seeds of one state point (L = 10) run with `converge --target TARGET`, and one long
reference run of the same scene (seed 1000) analysed with msd-tensor: the table gives,
per seed, the strain converge stopped at, the final value, its stated sigma and its
deviation from the reference in stated sigmas; then the fraction within 2 stated sigma
(alone, and combined with the reference's own), and the seed-to-seed spread against the
rms stated sigma. Resumable: finished runs are kept in WORK and reused, an interrupted
converge or generate continues (run the same command again).

usage: converge_seeds.py [--phi 0.57] [--target D_yy=3%] [--seeds 10] [--ref-strain 200] [--ref-seeds 1]
                         [--work /var/tmp/grantraj-extend] [--jobs 2] [--out TABLE.tsv]
"""
import argparse
import concurrent.futures as cf
import math
import os
import resource
import subprocess
import sys

import h5py

FIT = "1,2"  # D's window in lag strain, fixed for every length (converge's default)
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def scene_args(phi, seed):
    # The regime sweep's L = 10 runs (datasets/regime.mk): preparation strain 3; a frame
    # every strain 0.03 (1500 steps at dt 0.02, rate 1e-3), a third of the paper's
    # frames: the fit window (lag strain 1 .. half a block) needs no finer.
    return [os.path.join(ROOT, "datasets", "scenes", f"phi{phi}_en0.7.toml"), "--set", "box.L=10",
            "--set", "run.prep_strain=3", "--set", "run.snapshot_every=1500",
            "--set", "run.checkpoint_every=200000", "--set", f"run.seed={seed}"]


def run(cmd, log):
    with open(log, "a") as f:
        subprocess.run(["nice", "-n", "19"] + cmd, check=True, stdout=f, stderr=f)


def converge_seed(g, a, seed):
    d = os.path.join(a.work, f"phi{a.phi}", f"seed{seed}")
    os.makedirs(d, exist_ok=True)
    out = os.path.join(d, "run.h5")
    done = os.path.join(d, "done")
    if not os.path.exists(done):
        cmd = [g, "converge"] + scene_args(a.phi, seed) + ["-o", out, "--target", a.target, "--fit-strain", FIT,
                                                           "--start-strain", str(a.start), "--max-strain", str(a.max_strain)]
        rc = subprocess.run(["nice", "-n", "19"] + cmd, stdout=open(os.path.join(d, "log"), "a"),
                            stderr=subprocess.STDOUT).returncode
        # 1 with "not every target held": the budget reached, a result too; else a failure
        # or an interruption: run again.
        budget = rc == 1 and "not every target held" in open(os.path.join(d, "log")).read().splitlines()[-1]
        if rc != 0 and not budget:
            sys.exit(f"converge_seeds.py: seed {seed}: converge exited {rc} (see {d}/log); run the same command again")
        open(done, "w").close()
    rows = [l.rstrip("\n").split("\t") for l in open(out + ".converge/checks.tsv")][1:]
    last = rows[-1]
    return {"seed": seed, "strain": float(last[1]), "value": float(last[3]), "sigma": float(last[4]),
            "checks": int(last[0]), "held": last[6] == "1"}


def reference(g, a, name, seed=1000):
    d = os.path.join(a.work, f"phi{a.phi}", "reference" if seed == 1000 else f"reference{seed - 999}")
    os.makedirs(d, exist_ok=True)
    out, u, m = (os.path.join(d, f) for f in ("run.h5", "u.h5", "msd.h5"))
    log = os.path.join(d, "log")
    if not os.path.exists(m):
        if not os.path.exists(out):
            resume = ["--resume"] if os.path.exists(out + ".ckpt") else []
            run([g, "generate", "-q"] + scene_args(a.phi, seed) + ["--set", f"run.prod_strain={a.ref_strain}",
                                                                  "-o", out] + resume, log)
        run([g, "unshear", "-q", out, "-o", u], log)
        run([g, "msd-tensor", "-q", f"--fit-strain={FIT}", u, "-o", m], log)
    f = h5py.File(m, "r")["/analysis/diffusion"]
    i, j = ("xyz".index(name[2]), "xyz".index(name[3]))
    return f["D"][i, j], f["D_error"][i, j]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--phi", default="0.57")
    p.add_argument("--target", default="D_yy=3%")
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--start", type=float, default=20)
    p.add_argument("--max-strain", type=float, default=200)
    p.add_argument("--ref-strain", type=float, default=200)
    p.add_argument("--ref-seeds", type=int, default=1, help="long reference runs (seeds 1000, 1001, ...), averaged")
    p.add_argument("--work", default="/var/tmp/grantraj-extend")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--grantraj", default=os.path.join(ROOT, "build", "tools", "grantraj"))
    p.add_argument("--out", help="also write the table here (TSV)")
    a = p.parse_args()
    name = a.target.split("=")[0]
    if not (name.startswith("D_") and len(name) == 4):
        sys.exit(f"converge_seeds.py: --target {a.target}: a D_ij target (the reference is msd-tensor's)")
    g = a.grantraj
    with cf.ThreadPoolExecutor(a.jobs) as ex:
        ref_jobs = [ex.submit(reference, g, a, name, 1000 + k) for k in range(a.ref_seeds)]
        seeds = list(ex.map(lambda s: converge_seed(g, a, s), range(1, a.seeds + 1)))
        refs = [j.result() for j in ref_jobs]
    ref = sum(r for r, _ in refs) / len(refs)
    ref_sigma = math.sqrt(sum(e * e for _, e in refs)) / len(refs)
    lines = [f"# converge_seeds.py --phi {a.phi} --target {a.target} --seeds {a.seeds} --start {a.start:g} "
             f"--max-strain {a.max_strain:g} --ref-strain {a.ref_strain:g}",
             f"# reference (seeds 1000..{999 + a.ref_seeds}, strain {a.ref_strain:g} each, averaged): {name} = {ref:.6g} +- {ref_sigma:.3g}"
             + "".join(f"; seed {1000 + k}: {r:.6g} +- {e:.3g}" for k, (r, e) in enumerate(refs)),
             "seed\tchecks\tstrain\theld\tvalue\tsigma\tsigma_rel\tdev_sigma\tdev_combined"]
    inside = inside_c = 0
    for r in seeds:
        dev = (r["value"] - ref) / r["sigma"]
        devc = (r["value"] - ref) / math.hypot(r["sigma"], ref_sigma)
        inside += abs(dev) <= 2
        inside_c += abs(devc) <= 2
        lines.append(f"{r['seed']}\t{r['checks']}\t{r['strain']:g}\t{int(r['held'])}\t{r['value']:.6g}\t"
                     f"{r['sigma']:.3g}\t{r['sigma'] / abs(r['value']):.4f}\t{dev:+.2f}\t{devc:+.2f}")
    n = len(seeds)
    vals = [r["value"] for r in seeds]
    mean = sum(vals) / n
    spread = math.sqrt(sum((v - mean) ** 2 for v in vals) / (n - 1))
    rms_sigma = math.sqrt(sum(r["sigma"] ** 2 for r in seeds) / n)
    cpu = resource.getrusage(resource.RUSAGE_CHILDREN)
    lines += [f"# within 2 stated sigma of the reference: {inside}/{n} ({100 * inside / n:.0f} %); "
              f"with the reference's sigma combined: {inside_c}/{n} ({100 * inside_c / n:.0f} %)",
              f"# seed-to-seed spread {spread:.3g} against rms stated sigma {rms_sigma:.3g}: ratio {spread / rms_sigma:.2f}",
              f"# mean strain at the stop {sum(r['strain'] for r in seeds) / n:.3g}; "
              f"CPU of this invocation's children {cpu.ru_utime + cpu.ru_stime:.0f} s"]
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    if a.out:
        open(a.out, "w").write(text)


if __name__ == "__main__":
    main()
