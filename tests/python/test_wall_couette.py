"""A wall-driven flow from LIGGGHTS 3.8 (tests/liggghts/couette.in: plane Couette flow
between two rough walls, SI units), or the same flow from LAMMPS (tests/lammps/couette.in:
frozen rough walls moved by `fix move`, gran/hooke/history, a dump with ITEM: UNITS si and
ITEM: TIME), imported and analysed by grantraj, against an independent numpy analysis of
the same dump (wall_flow_reference.py).

Asserts: the z boundary recorded as "none"; unshear --mean-flow profile | vpdf --region
| msd-tensor --region give D_xx, D_yy, D_zz and the dv variances within 1e-3 of the
reference (measured: 1e-6 and 3e-5) and the bulk slope within 3 % (count-weighted against
an unweighted fit: 0.1 %); the default chain
(the imposed profile, here none) is flagged twice (the slope guard and msd-tensor's
advective alpha) while the profile chain is not; q6 refuses the walled box. Units: the
chain imported with --units si carries SI names in every dataset's `unit` (each the
reduced chain's with d -> m, tau -> s, m -> kg, none left with tau or d^2) and the same
numbers bit for bit as the chain imported without it; show and export say m^2/s;
--units against the dump's own ITEM: UNITS is refused (LAMMPS: the SI names come from
the dump's ITEM: UNITS, with no --units and no --dt). ktcompare: phi of the bulk slab
against numpy's (1e-9), the measured shear rate.
usage: test_wall_couette.py GRANTRAJ SOURCE_DIR [liggghts|lammps]
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wall_flow_reference import WallFlow  # noqa: E402

G, SRC = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
CODE = sys.argv[3] if len(sys.argv) > 3 else "liggghts"
# The program, its deck, and what import-lammps needs besides the dump: LIGGGHTS writes
# neither ITEM: UNITS nor ITEM: TIME; the LAMMPS deck dumps both.
PROGRAM, DECK, IMPORT = {"liggghts": ("liggghts", "tests/liggghts/couette.in", ["--units", "si", "--dt", "5e-06"]),
                         "lammps": ("lmp", "tests/lammps/couette.in", [])}[CODE]
DT = 5e-6
REGION = (0.00375, 0.00785)   # 3 d from the centres of the inner wall layers (0.775, 10.85 mm)
FIT_TIME = (0.0025, 0.01)     # lags 5..20 frames of 5e-4 s (lag strain ~0.3..1.1)
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def run(*args, expect=0):
    p = subprocess.run([G, *args], capture_output=True, text=True)
    if p.returncode != expect:
        sys.exit(f"grantraj {' '.join(args)}: exit {p.returncode}, expected {expect}\n{p.stderr}")
    return p.stderr


def numeric_datasets(path):
    """Every numeric dataset of one file (its own, not those it links to): name -> (values, unit)."""
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and obj.dtype.kind in "iuf":
                unit = obj.attrs.get("unit", obj.attrs.get("grantraj_unit"))
                out[name] = (obj[()], unit.decode() if isinstance(unit, bytes) else unit)
        f.visititems(visit)
    return out


def check_units_from_dump():
    """LAMMPS: the SI names from the dump's ITEM: UNITS; --units against it is refused."""
    units, left = 0, []
    for stage in ("run", "u", "v", "m", "k"):
        for name, (_, unit) in numeric_datasets(stage + ".h5").items():
            units += unit is not None
            if unit is not None and ("tau" in unit or "d^2" in unit or "d/" in unit or unit == "d"):
                left.append(f"{stage}.h5:{name} [{unit}]")
    with h5py.File("run.h5", "r") as f:
        names = [f[p].attrs["grantraj_unit" if p.endswith("value") else "unit"] for p in
                 ("particles/all/position/value", "particles/all/velocity/value", "particles/all/mass")]
    names = [n.decode() if isinstance(n, bytes) else n for n in names]
    check(units > 40 and not left and names == ["m", "m/s", "kg"],
          f"ITEM: UNITS si: {units} unit attributes, none reduced {left[:3]}; position, velocity, mass {names}")
    err = run("import-lammps", "dump.couette", "--units", "lj", "-o", "lj.h5", expect=1)
    check("ITEM: UNITS is 'si'" in err and "--units" in err and not os.path.exists("lj.h5"),
          "--units lj against ITEM: UNITS si: refused, no output")


def check_units(region):
    """The SI chain (run, u, v, m, k) against the same chain imported with no unit style."""
    run("import-lammps", "-q", "dump.couette", "--dt", str(DT), "--type", "1", "-o", "run_r.h5")
    run("unshear", "-q", "--mean-flow", "profile", "--region", region, "run_r.h5", "-o", "u_r.h5")
    run("vpdf", "-q", "u_r.h5", "--region", region, "-o", "v_r.h5")
    run("msd-tensor", "-q", "v_r.h5", "--region", region, "--blocks", "4", "--fit-time", "%r,%r" % FIT_TIME,
        "-o", "m_r.h5")
    run("ktcompare", "-q", "--restitution", "0.7", "m_r.h5", "-o", "k_r.h5")
    si_name = {"d": "m", "tau": "s", "m": "kg"}
    units, same, mapped, left = 0, True, True, []
    for stage in ("run", "u", "v", "m", "k"):
        si, reduced = numeric_datasets(stage + ".h5"), numeric_datasets(stage + "_r.h5")
        same = same and si.keys() == reduced.keys()
        for name, (value, unit) in si.items():
            same = same and np.array_equal(value, reduced[name][0], equal_nan=True)
            if unit is None:
                continue
            units += 1
            if "tau" in unit or "d^2" in unit or "d/" in unit:
                left.append(f"{stage}.h5:{name} [{unit}]")
            expected = re.sub(r"[A-Za-z]+", lambda t: si_name.get(t.group(0), t.group(0)), reduced[name][1] or "")
            mapped = mapped and unit == expected
    check(units > 40 and not left, f"--units si: {units} unit attributes, none reduced {left[:3]}")
    check(mapped, "--units si: every unit is the reduced one with d -> m, tau -> s, m -> kg")
    check(same, "--units si: every number the same bits as without it")
    show = subprocess.run([G, "show", "m.h5"], capture_output=True, text=True, check=True).stdout
    check("self-diffusion tensor [m^2/s]" in show and "/analysis/diffusion/D " in show and "[m^2/s]" in show,
          "show says m^2/s")
    head = subprocess.run([G, "export", "m.h5", "diffusion/D"], capture_output=True, text=True,
                          check=True).stdout.split("\n")[1]
    check(head.startswith("D_x[m^2/s]"), f"export diffusion/D header {head[:40]}")
    with open("dump.couette") as src, open("dump.lj", "w") as dst:
        dst.write("ITEM: UNITS\nlj\n" + "".join(next(src) for _ in range(9 + 800)))
    err = run("import-lammps", "dump.lj", "--units", "si", "--dt", str(DT), "-o", "lj.h5", expect=1)
    check("ITEM: UNITS is 'lj'" in err and "dump.lj:" in err and "--units" in err and not os.path.exists("lj.h5"),
          "--units si against ITEM: UNITS lj: refused, no output")
    run("import-lammps", "dump.lj", "--units", "furlong", "-o", "lj.h5", expect=2)


def check_bulk(ref, err, slope):
    """ktcompare's phi and shear rate: the bulk's (REGION, the measured slope), not the box's."""
    with h5py.File("k.h5", "r") as f:
        k = f["analysis/kinetic_theory"]
        phi, rate, source = k["phi"][()], k["shear_rate"][()], k["phi_source"][()].decode()
    lo, hi = REGION
    r, z = ref.diameter / 2, ref.x[:, :, 2]                     # [N], [T][N]
    t_hi, t_lo = np.clip(hi - z, -r, r), np.clip(lo - z, -r, r)  # sphere parts below hi and lo
    cap = np.pi / 3 * ((r + t_hi) ** 2 * (2 * r - t_hi) - (r + t_lo) ** 2 * (2 * r - t_lo))
    area = np.prod(ref.bounds[:2, 1] - ref.bounds[:2, 0])
    phi_ref = np.mean(cap.sum(axis=1)) / (area * (hi - lo))
    inside = (z >= lo) & (z <= hi)
    phi_centres = np.mean((inside * np.pi / 6 * ref.diameter ** 3).sum(axis=1)) / (area * (hi - lo))
    phi_box = np.sum(np.pi / 6 * ref.diameter ** 3) / (area * (ref.bounds[2, 1] - ref.bounds[2, 0]))
    print(f"phi grantraj {phi:.6g}, numpy caps {phi_ref:.6g}, centres {phi_centres:.6g}, whole box {phi_box:.6g}")
    # The same sum in another order: 1e-9. The centres' count differs by the edge grains only.
    check(abs(phi / phi_ref - 1) < 1e-9, f"ktcompare phi {phi:.6g} = the bulk's {phi_ref:.6g} (numpy)")
    check(abs(phi / phi_centres - 1) < 0.05 and phi - phi_box > 0.1,
          f"bulk phi near the centres' count {phi_centres:.4g}, far above the box's {phi_box:.4g}")
    check(rate == slope and "shear rate %.4g 1/s measured" % slope in err, f"ktcompare shear rate {rate:.6g} measured")
    check("phi %.4g from the bulk z in [%.6g, %.6g] m (%.0f grains)" % (phi, lo, hi, inside.sum(axis=1).mean()) in err
          and "msd/region_z" in source, "ktcompare says phi's bulk on stderr: " + err.split("\n")[0])


def permuted_dump(src, dst, new_of):
    """The dump with its axes renamed: old axis a becomes new_of[a] (columns relabelled in
    ITEM: ATOMS, the BOX BOUNDS lines and flags reordered): the same grains in another
    LAMMPS convention, walls in y or flow along y."""
    old_of = [new_of.index(b) for b in range(3)]
    rename = {f"{p}{'xyz'[a]}{s}": f"{p}{'xyz'[new_of[a]]}{s}" for a in range(3) for p, s in
              (("", ""), ("i", ""), ("v", ""))}
    with open(src) as f:
        lines = f.read().split("\n")
    k = 0
    while k < len(lines):
        if lines[k].startswith("ITEM: BOX BOUNDS"):
            words = lines[k].split()
            flags = words[3:6]
            lines[k] = " ".join(words[:3] + [flags[old_of[b]] for b in range(3)] + words[6:])
            lines[k + 1:k + 4] = [lines[k + 1 + old_of[b]] for b in range(3)]
            k += 4
        elif lines[k].startswith("ITEM: ATOMS"):
            lines[k] = " ".join(rename.get(w, w) for w in lines[k].split())
            k += 1
        else:
            k += 1
    with open(dst, "w") as f:
        f.write("\n".join(lines))


def check_axes(region, D, var, slope, phi):
    """The chain on the same flow with walls in y (boundary p f p, flow x: the gradient
    detected from box@boundary) and with flow along y (walls in z: the flow detected from
    the profile's spread): D, the variances, the slope and the bulk phi those of the
    original, permuted, to 1e-9 (the same sums on the same numbers)."""
    for tag, new_of, grad, flow in (("walls_y", [0, 2, 1], "y", "x"), ("flow_y", [1, 0, 2], "z", "y")):
        permuted_dump("dump.couette", f"dump.{tag}", new_of)
        h5 = {s: f"{s}_{tag}.h5" for s in "ruvmk"}
        run("import-lammps", "-q", f"dump.{tag}", *IMPORT, "--type", "1", "-o", h5["r"])
        err = run("unshear", "--mean-flow", "profile", "--region", region, h5["r"], "-o", h5["u"])
        said = f"gradient along {grad}: the one direction with walls"
        check(said in err and f"flow along {flow}: the mean velocity component that varies most" in err,
              f"{tag}: unshear says the detected axes ({grad} gradient, {flow} flow)")
        run("vpdf", "-q", h5["u"], "--region", region, "-o", h5["v"])
        run("msd-tensor", "-q", h5["v"], "--region", region, "--blocks", "4", "--fit-time", "%r,%r" % FIT_TIME,
            "-o", h5["m"])
        run("ktcompare", "-q", "--restitution", "0.7", h5["m"], "-o", h5["k"])
        with h5py.File(h5["k"], "r") as f:
            Dp = np.diag(f["analysis/diffusion/D"][()])
            varp = f["analysis/velocity/variance"][()]
            u = f["analysis/unshear"]
            slopep, axes = u["measured_shear_rate"][()], (u.attrs["flow_axis"], u.attrs["gradient_axis"])
            phip = f["analysis/kinetic_theory/phi"][()]
            regions = [f"analysis/{g}/region_{grad}" in f for g in ("msd", "velocity", "kinetic_theory")]
        axes = tuple(a.decode() if isinstance(a, bytes) else a for a in axes)
        close = lambda a, b: np.all(np.abs(np.asarray(a) / np.asarray(b) - 1) < 1e-9)  # noqa: E731
        check(axes == (flow, grad) and all(regions), f"{tag}: axes {axes} stored, region_{grad} recorded")
        check(close(Dp[new_of], D) and close(varp[new_of], var),
              f"{tag}: D {Dp} and variances the original's permuted to 1e-9")
        check(close(slopep, slope) and close(phip, phi), f"{tag}: slope {slopep:.8g}, bulk phi {phip:.8g} to 1e-9")
    err = run("unshear", "--mean-flow", "profile", "--region", region, "--flow-axis", "y", "--gradient-axis", "z",
              h5["r"], "-o", "given.h5")
    with h5py.File("given.h5", "r") as f:
        given = f["analysis/unshear/measured_shear_rate"][()]
    check(given == slopep and "along" not in err, f"--flow-axis y --gradient-axis z: slope {given:.8g}, nothing detected")
    err = run("unshear", "--mean-flow", "profile", "--flow-axis", "z", h5["r"], "-o", "bad.h5", expect=2)
    check("gradient axis" in err and not os.path.exists("bad.h5"), "--flow-axis along the gradient: refused")


def main():
    if shutil.which(PROGRAM) is None:
        sys.exit(f"no {PROGRAM} on PATH (Debian: apt-get install {'liggghts' if CODE == 'liggghts' else 'lammps'})")
    tmp = tempfile.mkdtemp(prefix="grantraj_couette_")
    os.chdir(tmp)
    subprocess.run([PROGRAM, "-log", "none", "-screen", "none", "-in", os.path.join(SRC, DECK)], check=True)
    run("import-lammps", "-q", "dump.couette", *IMPORT, "--type", "1", "-o", "run.h5")
    with h5py.File("run.h5", "r") as f:
        boundary = [b.decode() if isinstance(b, bytes) else b for b in f["particles/all/box"].attrs["boundary"]]
    check(boundary == ["periodic", "periodic", "none"], f"box boundary {boundary}")

    region = "%r,%r" % REGION
    err = run("unshear", "--mean-flow", "profile", "--region", region, "run.h5", "-o", "u.h5")
    check("not simple shear" not in err and "imposes none" not in err, "profile path: no slope warning")
    run("vpdf", "-q", "u.h5", "--region", region, "-o", "v.h5")
    err = run("msd-tensor", "v.h5", "--region", region, "--blocks", "4", "--fit-time", "%r,%r" % FIT_TIME,
              "-o", "m.h5")
    check("advective" not in err, "profile path: no advective-alpha warning")
    with h5py.File("m.h5", "r") as f:
        D = np.diag(f["analysis/diffusion/D"][()])
        var = f["analysis/velocity/variance"][()]
        slope = f["analysis/unshear/measured_shear_rate"][()]

    # export DOC msd: the lag columns first, as the README says.
    table = subprocess.run([G, "export", "m.h5", "msd"], capture_output=True, text=True, check=True).stdout.split("\n")
    header = table[1].split("\t")
    rows = np.loadtxt(table[2:], ndmin=2)
    check(header[:4] == ["lag_step", "lag_time[s]", "lag_strain[1]", "msd_xx[m^2]"],
          f"export msd columns {header[:4]}")
    check(rows.shape[0] == 161 and np.allclose(rows[:, 1], rows[:, 0] * DT) and rows[20, 0] == 2000,
          "export msd: lag_time = lag_step dt over 161 lags")

    err = run("ktcompare", "--restitution", "0.7", "m.h5", "-o", "k.h5")
    check_units(region) if CODE == "liggghts" else check_units_from_dump()

    ref = WallFlow("dump.couette", DT, [1])
    width = ref.diameter.mean() / 2
    lags = (int(round(FIT_TIME[0] / 5e-4)), int(round(FIT_TIME[1] / 5e-4)))
    D_ref, n_bulk = ref.diffusion(width, REGION, lags)
    var_ref = ref.variances(width, REGION)
    print(f"bulk grains {n_bulk}; D grantraj {D}, numpy {D_ref}; variance grantraj {var}, numpy {var_ref}")
    # The same estimators on the same numbers: only the order of sums differs, so 1e-3 is
    # loose; the issue asks 10 % (D_xx) and 3 % (D_yy, D_zz, variances).
    for i, c in enumerate("xyz"):
        check(abs(D[i] / D_ref[i] - 1) < 1e-3, f"D_{c}{c} {D[i]:.6g} vs numpy {D_ref[i]:.6g} within 1e-3")
        check(abs(var[i] / var_ref[i] - 1) < 1e-3, f"var dv_{c} {var[i]:.6g} vs numpy {var_ref[i]:.6g} within 1e-3")
    slope_ref = ref.bulk_slope(width, REGION)
    check(abs(slope / slope_ref - 1) < 0.03, f"measured shear rate {slope:.5g} vs numpy {slope_ref:.5g}")
    check_bulk(ref, err, slope)
    with h5py.File("k.h5", "r") as f:
        check_axes(region, D, var, slope, f["analysis/kinetic_theory/phi"][()])
    # Advection left in: D_xx of the default chain is tens of times larger.
    check(D[0] < 5 * D[2], f"D_xx/D_zz = {D[0] / D[2]:.3g} < 5 (no advection left)")

    # The default chain: the imposed profile (none: no tilt) leaves the mean flow in.
    err = run("unshear", "run.h5", "-o", "u0.h5")
    check("imposes none" in err, "imposed path on a wall-driven flow: the slope guard warns")
    err = run("msd-tensor", "u0.h5", "--region", region, "--blocks", "4", "--fit-time", "%r,%r" % FIT_TIME,
              "-o", "m0.h5")
    check("advective, not diffusive" in err, "imposed path: msd-tensor warns of advective alpha")
    err = run("import-lammps", "dump.couette", "--dt", str(DT), "--type", "1", "-o", "r50.h5")
    check("does not tilt" not in err, "import without --shear-rate: no rate warning")
    err = run("import-lammps", "dump.couette", "--dt", str(DT), "--type", "1", "--shear-rate", "50", "-o", "r50.h5")
    check("--shear-rate 50" in err and "does not tilt" in err, "--shear-rate for a box with no tilt: warned")
    err = run("q6", "u.h5", "-o", "q.h5", expect=1)
    check("z is not periodic" in err and not os.path.exists("q.h5"), "q6 refuses the walled box")
    shutil.rmtree(tmp)
    if failures:
        sys.exit(f"{len(failures)} failed")


main()
