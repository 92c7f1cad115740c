#!/usr/bin/python3
"""Does the predicted run length of an imported LAMMPS dump hold? (issue: "how long must I run?")

The shipped deck (datasets/lammps/sheared_box/in.lammps: 362 grains, phi 0.55, e_n 0.7)
runs in LAMMPS (Debian's `lmp`, one rank) for a short production; its dump goes through
`import-lammps | unshear | msd-tensor --for ACC` and `show` prints the strain that ACC on
D_yy needs. The same deck is then run to that strain (the same seed, serial: the longer
run begins with the shorter one's frames) and analysed the same way; its measured
relative error on D_yy should be within a factor 1.5 of ACC.

usage: lammps_run_length.py GRANTRAJ [--workdir DIR] [--rate 0.01] [--strain 20] [--for 2%]
"""
import argparse
import math
import os
import re
import subprocess
import sys

import h5py

HERE = os.path.dirname(os.path.abspath(__file__))
DECK = os.path.join(os.path.dirname(HERE), "lammps", "sheared_box", "in.lammps")
DT = 0.02


def lammps_chain(g, work, rate, strain, acc):
    """Runs the deck to a production strain and the chain; returns (D_yy, error, needed strain, CPU s)."""
    d = os.path.join(work, f"strain{strain:g}")
    os.makedirs(d, exist_ok=True)
    out = os.path.join(d, "msd.h5")
    if not os.path.exists(out):
        nprod = int(round(strain / (rate * DT)))
        every = int(round(0.05 / (rate * DT)))  # a frame every strain 0.05
        nprod -= nprod % every
        r0 = os.times()
        subprocess.run(["lmp", "-in", DECK, "-var", "srate", str(rate), "-var", "nprep", str(int(2 / (rate * DT))),
                        "-var", "nprod", str(nprod), "-var", "ndump", str(every), "-var", "dumpfile",
                        os.path.join(d, "dump.txt"), "-log", "none", "-screen", "none"], check=True)
        r1 = os.times()
        open(os.path.join(d, "cpu_s"), "w").write(f"{r1.children_user - r0.children_user:.1f}\n")
        sh = (f"'{g}' import-lammps -q '{d}/dump.txt' | '{g}' unshear -q | '{g}' msd-tensor -q --for {acc} "
              f"-o '{out}.part' && mv '{out}.part' '{out}'")
        subprocess.run(["bash", "-o", "pipefail", "-c", sh], check=True)
        os.remove(os.path.join(d, "dump.txt"))
    with h5py.File(out, "r") as f:
        dif = f["analysis/diffusion"]
        D, E = dif["D"][1, 1], dif["D_error"][1, 1]
        rl = dif["run_length"]
        names = [n.decode() if isinstance(n, bytes) else n for n in rl.attrs["results"]]
        frac = float(acc.rstrip("%")) / 100
        need = rl["needed"][names.index("D_yy"), list(rl["accuracy"][()]).index(frac)]
        length = rl["length"][()]
    shown = subprocess.run([g, "show", out], check=True, capture_output=True, text=True).stdout
    line = next((l for l in shown.splitlines() if re.match(r"^\s+D_yy\s+now", l)), "(show prints no D_yy run length)")
    cpu = float(open(os.path.join(d, "cpu_s")).read())
    return D, E, need, length, cpu, line.strip()


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("grantraj")
    p.add_argument("--workdir", default="/var/tmp/grantraj/lammps_run_length")
    p.add_argument("--rate", type=float, default=0.01)
    p.add_argument("--strain", type=float, default=20)
    p.add_argument("--for", dest="acc", default="2%")
    a = p.parse_args()
    frac = float(a.acc.rstrip("%")) / 100
    D, E, need, length, cpu, line = lammps_chain(a.grantraj, a.workdir, a.rate, a.strain, a.acc)
    print(f"short run: strain {length:.4g}, D_yy = {D:.4g} +- {E:.3g} ({100 * E / D:.2f} %), LAMMPS {cpu:.0f} CPU s")
    print(f"  show: {line}")
    target = math.ceil(need)
    D2, E2, need2, length2, cpu2, line2 = lammps_chain(a.grantraj, a.workdir, a.rate, target, a.acc)
    ratio = (E2 / D2) / frac
    print(f"run to the predicted strain {need:.4g} (asked {target}): strain {length2:.4g}, D_yy = {D2:.4g} +- "
          f"{E2:.3g} ({100 * E2 / D2:.2f} %), LAMMPS {cpu2:.0f} CPU s")
    print(f"  show: {line2}")
    ok = 1 / 1.5 <= ratio <= 1.5
    print(f"measured relative error / {a.acc} = {ratio:.2f}: {'within' if ok else 'NOT within'} a factor 1.5")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
