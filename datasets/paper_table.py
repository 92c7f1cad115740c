"""The campaign's table: one row per state point, every measured quantity with its error.

usage: /usr/bin/python3 paper_table.py RUNS OUT_DIR SCENE...
Reads RUNS/SCENE/{kt,v_measured,msd_moving,spectrum,spectrum_paper,spectrum_mode,length,length_pairs,q6}.h5 (datasets/paper.mk)
and writes OUT_DIR/results.tsv (all columns, units in docs/results.md) and
OUT_DIR/results.md (the main columns as a Markdown table) and OUT_DIR/checks.md (the
paper's findings, point by point, with the σ of each difference).
"""
import math
import os
import sys

import h5py
import numpy as np

AX = "xyz"
PAIRS = [(0, 0), (1, 1), (2, 2), (0, 2)]


def power_law_slope(x, y, lo, hi):
    """Least-squares slope of log y against log x over lo <= x <= hi."""
    m = (x >= lo) & (x <= hi) & (y > 0)
    return float(np.polyfit(np.log(x[m]), np.log(y[m]), 1)[0]) if m.sum() >= 2 else math.nan


def spectrum_peak(g):
    """k of the largest E over the trusted shells, and E there over E(2 pi/L)."""
    k, e, trusted = g["k"][()], g["E_normalised"][()], g["trusted"][()].astype(bool)
    i = int(np.argmax(np.where(trusted, e, -np.inf)))
    return float(k[i]), float(e[i])


# The per-frame series whose steady state the campaign checks (docs/physics.md m).
STEADY_SERIES = (("p", "pressure"), ("KE", "kinetic_energy"), ("Z", "coordination"))


def steady_state(f, strain):
    """Per series, the production strain from which it is steady (Chodera's t0, through the
    module: the rule `show` prints) and its effective sample count."""
    import grantraj  # the installed module (cmake/install-python.sh)
    out = {}
    for key, name in STEADY_SERIES:
        t0, _, n_eff = grantraj.detect_equilibration(np.ascontiguousarray(f[f"observables/{name}/value"][()], dtype=float))
        out[f"steady_strain_{key}"] = float(strain[t0] - strain[0])
        out[f"N_eff_{key}"] = float(n_eff)
    return out


def strain_for_accuracy(dif, targets):
    """The production strain each target needs by the run's own block errors (msd-tensor's
    /analysis/diffusion/run_length; docs/physics.md e), NaN where the document has none."""
    out = {f"strain_for_{n}_{round(100 * a)}pc": math.nan for n, a in targets.items()}
    if "run_length" not in dif:
        return out
    rl = dif["run_length"]
    names = [n.decode() if isinstance(n, bytes) else n for n in rl.attrs["results"]]
    acc = list(rl["accuracy"][()])
    for n, a in targets.items():
        if n in names and a in acc:
            out[f"strain_for_{n}_{round(100 * a)}pc"] = float(rl["needed"][names.index(n), acc.index(a)])
    return out


def time_record_cpu(path):
    """User + system seconds of a GNU time record ("%e %U %S %M", datasets/paper.mk), None if absent."""
    if not os.path.exists(path):
        return None
    user, sys_ = (float(x) for x in open(path).read().split()[-3:-1])
    return user + sys_


def accuracy_cost(runs, rows, prep=5, budget=200):
    """Core-hours of ACCURACY="D_yy=2% D_xx=5%" predicted from each run's block errors and its
    generation CPU per strain: converge starts at the fixed strain and stops at the second
    check that holds, at least 1.25 times the first (docs/tradeoffs.md), so a point needs
    max(strain, 1.25 x predicted), and at most the budget (MAX_STRAIN), where it stops unmet.
    Returns (CPU seconds, [(scene, predicted strain)] of the points the budget cuts short)."""
    total, short = 0.0, []
    for r in rows:
        cpu = time_record_cpu(os.path.join(runs, r["scene"], "run.h5.time"))
        if cpu is None:
            return math.nan, []
        need = max(r["strain_for_D_yy_2pc"], r["strain_for_D_xx_5pc"])
        if 1.25 * need > budget:
            short.append((r["scene"], need))
        total += cpu / (prep + r["strain"]) * (prep + min(budget, max(r["strain"], 1.25 * need)))
    return total, short


def recorded_warnings(f):
    """Every warning the chain recorded in its provenance (distinct tool and text)."""
    prov = f.get("parameters/provenance")
    found = set()
    for k in (prov if isinstance(prov, h5py.Group) else []):
        for w in np.ravel(prov[k].attrs.get("warnings", [])):
            found.add((str(prov[k].attrs.get("tool", "?")), w.decode() if isinstance(w, bytes) else str(w)))
    return sorted(found)


def scene_row(runs, scene):
    d = os.path.join(runs, scene)
    row = {"scene": scene}
    with h5py.File(os.path.join(d, "kt.h5")) as f:
        kt, dif, vel, msd = f["analysis/kinetic_theory"], f["analysis/diffusion"], f["analysis/velocity"], f["analysis/msd"]
        row["phi"] = float(kt["phi"][()])
        row["e_n"] = float(kt["restitution"][()])
        row["N"] = f["particles/all/position/value"].shape[1]
        row["frames"] = f["particles/all/position/value"].shape[0]
        strain = f["observables/strain/value"][()]
        row["strain"] = float(strain[-1] - strain[0])
        row["shear_rate"] = float(kt["shear_rate"][()])
        row["coordination"] = float(np.mean(f["observables/coordination/value"][()]))
        p = f["observables/pressure_virial/value"][()] + f["observables/pressure_kinetic/value"][()]
        row["pressure"] = float(np.mean(np.trace(p, axis1=-2, axis2=-1)) / 3)
        # The regime (docs/physics.md l), frame means; absent from runs made before it was recorded.
        for key, name in (("I", "inertial_number"), ("kappa", "stiffness_number"),
                          ("p/rhod2g2", "scaled_pressure"), ("overlap_mean", "mean_overlap")):
            path = f"observables/{name}/value"
            row[key] = float(np.mean(f[path][()])) if path in f else math.nan
        row["overlap_max"] = float(np.max(f["observables/max_overlap/value"][()]))
        row.update(steady_state(f, strain))
        row["warnings"] = len(recorded_warnings(f))
        D, De = dif["D"][()], dif["D_error"][()]
        Ds, Dse = kt["D_over_shear_scale"][()], kt["D_over_shear_scale_error"][()]
        Dt, Dte = kt["D_over_temperature_scale"][()], kt["D_over_temperature_scale_error"][()]
        for a, b in PAIRS:
            n = AX[a] + AX[b]
            row[f"D_{n}"], row[f"D_{n}_err"] = D[a, b], De[a, b]
            row[f"D_{n}/gd2"], row[f"D_{n}/gd2_err"] = Ds[a, b], Dse[a, b]
            row[f"D_{n}/dsqrtT"], row[f"D_{n}/dsqrtT_err"] = Dt[a, b], Dte[a, b]
        row.update(strain_for_accuracy(dif, {"D_yy": 0.02, "D_xx": 0.05}))
        row["anisotropy"], row["anisotropy_err"] = float(dif["anisotropy"][()]), float(dif["anisotropy_error"][()])
        lag, m = msd["lag_strain"][()], msd["value"][()]
        for i, c in enumerate(AX):
            row[f"alpha_{c}{c}_short"] = power_law_slope(lag, m[:, i, i], 0.01, 0.1)
            row[f"alpha_{c}{c}_long"] = power_law_slope(lag, m[:, i, i], 1.0, 5.0)
        for i, c in enumerate(AX):
            row[f"var_{c}/(gd)2"] = float(vel["variance_over_shear_scale"][i])
            row[f"var_{c}/(gd)2_err"] = float(vel["variance_error"][i] / vel["variance"][i] * vel["variance_over_shear_scale"][i])
        for i, c in enumerate(AX):
            row[f"kurtosis_{c}"], row[f"kurtosis_{c}_err"] = float(vel["excess_kurtosis"][i]), float(vel["excess_kurtosis_error"][i])
        for i, c in enumerate(AX):
            row[f"tail_slope_{c}"], row[f"tail_slope_{c}_err"] = float(vel["tail_slope"][i]), float(vel["tail_slope_error"][i])
        row["T"], row["T_err"] = float(vel["T"][()]), float(vel["T_error"][()])
        row["g0"] = float(kt["g0"][()])
        row["D_KT"], row["D_KT_err"] = float(kt["D_KT"][()]), float(kt["D_KT_error"][()])
        row["xi"], row["xi_err"] = float(kt["xi"][()]), float(kt["xi_error"][()])
        row["trD/3/(0.05gd2)"], row["trD/3/(0.05gd2)_err"] = float(kt["empirical_ratio"][()]), float(kt["empirical_ratio_error"][()])
    with h5py.File(os.path.join(d, "v_measured.h5")) as f:
        vel = f["analysis/velocity"]
        for i, c in enumerate(AX):
            row[f"kurtosis_{c}_measured"] = float(vel["excess_kurtosis"][i])
            row[f"kurtosis_{c}_measured_err"] = float(vel["excess_kurtosis_error"][i])
        row["T_measured"], row["T_measured_err"] = float(vel["T"][()]), float(vel["T_error"][()])
    with h5py.File(os.path.join(d, "msd_moving.h5")) as f:
        dif = f["analysis/diffusion"]
        row["D_yy_moving"], row["D_yy_moving_err"] = dif["D"][1, 1], dif["D_error"][1, 1]
        row["moving_fit_hi"] = float(dif["fit_strain"][1])
    for name, key in (("spectrum", ""), ("spectrum_paper", "_paper"), ("spectrum_mode", "_mode")):
        with h5py.File(os.path.join(d, name + ".h5")) as f:
            g = f["analysis/spectrum"]
            row[f"k_peak{key}"], row[f"E_peak{key}"] = spectrum_peak(g)
            row[f"E2{key}"], row[f"E2{key}_err"] = float(g["E_normalised"][1]), float(g["E_normalised_error"][1])
    with h5py.File(os.path.join(d, "length.h5")) as f:
        g = f["analysis/integral_length"]
        for i, c in enumerate(AX):
            row[f"L_{c}{c}"], row[f"L_{c}{c}_err"] = float(g["longitudinal"][i]), float(g["longitudinal_error"][i])
        row["L_iso"], row["L_iso_err"] = float(g["isotropic"][()]), float(g["isotropic_error"][()])
    with h5py.File(os.path.join(d, "length_pairs.h5")) as f:
        g = f["analysis/pair_correlation"]
        for key, name in (("L_pairs", "length"), ("L_pairs_long", "length_longitudinal"), ("L_pairs_trans", "length_transverse")):
            row[key], row[key + "_err"] = float(g[name][()]), float(g[name + "_error"][()])
    with h5py.File(os.path.join(d, "q6.h5")) as f:
        g = f["analysis/q6"]
        q, scale = g["Q6"][()], g["Q6_random"][()]
        row["Q6"], row["Q6/random"] = float(np.mean(q)), float(np.mean(q / scale))
        row["Q6/random_scale"] = float(np.mean(q / g["Q6_random_scale"][()]))
    return row


def cpu_seconds(runs, scenes):
    """(generation, analyses) CPU seconds from the GNU time records beside the outputs, and
    how many analysis outputs had none (written before timing was added)."""
    gen = ana = 0.0
    untimed = 0
    for s in scenes:
        d = os.path.join(runs, s)
        for name in os.listdir(d):
            if not name.endswith(".h5"):
                continue
            cpu = time_record_cpu(os.path.join(d, name + ".time"))
            if cpu is None:
                untimed += name != "run.h5"
            elif name == "run.h5":
                gen += cpu
            else:
                ana += cpu
    return gen, ana, untimed


def fmt(v):
    if isinstance(v, str):
        return v
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return f"{float(v):.6g}"


def pm(r, key, digits=3):
    v, e = r[key], r.get(key + "_err")
    return f"{v:.{digits}g} ± {e:.2g}" if e is not None else f"{v:.{digits}g}"


def weighted_slope(x, y, e):
    """Slope of y against x by weighted least squares (weights 1/e^2) and its standard error."""
    w = 1 / np.asarray(e) ** 2
    x, y = np.asarray(x), np.asarray(y)
    xm, ym = np.sum(w * x) / np.sum(w), np.sum(w * y) / np.sum(w)
    sxx = np.sum(w * (x - xm) ** 2)
    return float(np.sum(w * (x - xm) * (y - ym)) / sxx), float(1 / np.sqrt(sxx))


def checks(rows):
    """The paper's findings, point by point, as measured here (Markdown)."""
    out = ["Checks of the paper's findings on the campaign (paper_table.py; z = difference / its σ).\n"]
    z = lambda r, a, b: (r[a] - r[b]) / np.hypot(r[a + "_err"], r[b + "_err"])  # noqa: E731
    zs = [(r["scene"], z(r, "D_xx", "D_zz"), z(r, "D_zz", "D_yy"),
           (r["D_yy"] - abs(r["D_xz"])) / np.hypot(r["D_yy_err"], r["D_xz_err"])) for r in rows]
    held = sum(1 for _, a, b, c in zs if min(a, b, c) > 2)
    steady = max((r[f"steady_strain_{k}"], r["scene"], k) for r in rows for k, _ in STEADY_SERIES)
    n_eff = min((r[f"N_eff_{k}"], r["scene"], k) for r in rows for k, _ in STEADY_SERIES)
    out.append(f"- Steady state (Chodera's t0 of p, KE and Z, docs/physics.md m): the latest start is strain "
               f"{steady[0]:.2f} into the production ({steady[1]}, {steady[2]}); the fewest effective samples "
               f"{n_eff[0]:.0f} ({n_eff[1]}, {n_eff[2]}).")
    warned = [r["scene"] for r in rows if r["warnings"]]
    out.append(f"- Warnings recorded by the chain: {len(warned)} of {len(rows)} state points"
               + (f" ({', '.join(warned)}; `grantraj show kt.h5` lists them)." if warned else "."))
    steps = ("D_xx > D_zz", "D_zz > D_yy", "D_yy > |D_xz|")
    weak = [f"{s}: {steps[int(np.argmin((a, b, c)))]} by {min(a, b, c):.1f}σ" for s, a, b, c in zs if min(a, b, c) <= 2]
    neg = sum(1 for r in rows if r["D_xz"] < 0)
    neg2 = sum(1 for r in rows if r["D_xz"] < -2 * r["D_xz_err"])
    out.append(f"- Hierarchy D_xx > D_zz > D_yy > |D_xz| (the paper ends it \"> D_xz\"; D_xz < 0 at {neg} of {len(rows)} "
               f"points, by more than 2σ at {neg2}): by more than 2σ at every step in {held} of {len(rows)} "
               "state points; smallest z per point: " + ", ".join(f"{s} {min(a, b, c):.1f}" for s, a, b, c in zs) + "."
               + (f" Within 2σ: {'; '.join(weak)}." if weak else ""))
    for key, want in (("alpha_yy_short", 1.8), ("alpha_yy_long", 1.0)):
        v = np.array([r[key] for r in rows])
        out.append(f"- {key} (paper ≈ {want}): mean {v.mean():.3f}, range {v.min():.3f}–{v.max():.3f}.")
    for e in sorted({r["e_n"] for r in rows}):
        sel = sorted((r for r in rows if r["e_n"] == e), key=lambda r: r["phi"])
        b, be = weighted_slope([r["phi"] for r in sel], [r["xi"] for r in sel], [r["xi_err"] for r in sel])
        seq = " → ".join(f"{r['xi']:.2f}" for r in sel)
        out.append(f"- ξ = D_yy/D_KT at e_n = {e:g} against φ: {seq}; slope dξ/dφ = {b:.1f} ± {be:.1f} ({b / be:.1f}σ).")
    tr = np.array([3 * r["trD/3/(0.05gd2)"] for r in rows])
    out.append(f"- tr D/(0.05 γ̇ d²) = {tr.min():.2f}–{tr.max():.2f} (tr D/3 over it: {tr.min() / 3:.2f}–{tr.max() / 3:.2f}).")
    ts = np.array([r["tail_slope_z"] for r in rows])
    out.append(f"- Exponential tails of δv_z: slope {ts.min():.2f}–{ts.max():.2f} per σ over |δv_z| > 2σ (there a Gaussian gives 2.68, "
               "a Laplace law √2 = 1.41).")
    for e in sorted({r["e_n"] for r in rows}):
        sel = sorted((r for r in rows if r["e_n"] == e), key=lambda r: r["phi"])
        out.append(f"  - e_n = {e:g}: tail slope z " + " → ".join(f"{r['tail_slope_z']:.3f}" for r in sel)
                   + "; k of the largest E " + " → ".join(f"{r['k_peak']:.2f}" for r in sel)
                   + "; L_pairs " + " → ".join(f"{r['L_pairs']:.2f}" for r in sel) + " d.")
    for key in ("L_pairs", "L_iso", "L_xx", "L_yy", "L_zz"):
        v = np.array([r[key] for r in rows])
        out.append(f"- {key}: {v.min():.2f}–{v.max():.2f} d.")
    order = lambda r: "".join(sorted("xyz", key=lambda c: r[f"var_{c}/(gd)2"]))  # noqa: E731
    out.append("- Variance order (smallest first) per point: " + ", ".join(f"{r['scene']} {order(r)}" for r in rows) + ".")
    kmax = lambda r, suf: max("xyz", key=lambda c: r[f"kurtosis_{c}{suf}"])  # noqa: E731
    out.append("- Largest excess kurtosis, imposed / measured mean field: "
               + ", ".join(f"{r['scene']} {kmax(r, '')}/{kmax(r, '_measured')}" for r in rows) + ".")
    out += estimator_checks(rows)
    return "\n".join(out) + "\n"


def by_en(rows):
    for e in sorted({r["e_n"] for r in rows}):
        yield e, sorted((r for r in rows if r["e_n"] == e), key=lambda r: r["phi"])


def estimator_checks(rows):
    """Trends the paper describes and the estimator choices it leaves open."""
    out = ["", "Trends against φ, per e_n (values at φ = 0.49 … 0.586):"]
    seq = lambda sel, key, f="{:.3g}": " → ".join(f.format(r[key]) for r in sel)  # noqa: E731
    for e, sel in by_en(rows):
        out.append(f"- e_n = {e:g}: D_xx/γ̇d² {seq(sel, 'D_xx/gd2')}; −D_xz/γ̇d² "
                   + " → ".join(f"{-r['D_xz/gd2']:.3g}" for r in sel)
                   + f"; anisotropy {seq(sel, 'anisotropy', '{:.2f}')}; D_yy/(d√T) {seq(sel, 'D_yy/dsqrtT')}; "
                   f"T/(γ̇d)² " + " → ".join(f"{r['T'] / r['shear_rate'] ** 2:.3g}" for r in sel) + ".")
    spread = []
    for phi in sorted({r["phi"] for r in rows}):
        v = [r["D_yy/gd2"] for r in rows if r["phi"] == phi]
        spread.append(f"{phi:.3g}: {100 * (max(v) - min(v)) / np.mean(v):.0f} %")
    out.append("- D_yy/γ̇d² across the three e_n at each φ (max − min over the mean): " + ", ".join(spread) + ".")
    ratio = lambda a, b: np.array([r[a] / r[b] for r in rows])  # noqa: E731
    zmov = np.array([(r["D_yy_moving"] - r["D_yy"]) / r["D_yy_err"] for r in rows])
    m = ratio("D_yy_moving", "D_yy")
    out += ["", "Estimator choices:",
            f"- D_yy with the window moving with the blocks (lag strain 1–{rows[0]['moving_fit_hi']:g}) over the fixed "
            f"1–2: {m.min():.3f}–{m.max():.3f} (z {zmov.min():+.1f} to {zmov.max():+.1f} in units of the fixed one's σ)."]
    for c in "xyz":
        d = np.array([r[f"kurtosis_{c}_measured"] - r[f"kurtosis_{c}"] for r in rows])
        out.append(f"- G2_{c} about the measured mean field minus about the imposed one: {d.min():+.3f} to {d.max():+.3f}.")
    t = ratio("T_measured", "T")
    out.append(f"- T about the measured mean field over T about the imposed one: {t.min():.3f}–{t.max():.3f}.")
    default_peaks = ", ".join(sorted({f"{r['k_peak']:.2f}" for r in rows}))
    for key, name in (("_mode", "shells per mode (--shells mode-mean)"), ("_paper", "the paper's way (noise kept, no deconvolution)")):
        e2 = ratio("E2" + key, "E2")
        kp = sorted({f"{r['k_peak' + key]:.2f}" for r in rows})
        out.append(f"- E(2·2π/L)/E(2π/L) with {name} over the default's: {e2.min():.3f}–{e2.max():.3f}; "
                   f"k of its largest trusted E: {', '.join(kp)} 1/d (default: "
                   f"{default_peaks}).")
    lp = ratio("L_iso", "L_pairs")
    out.append(f"- L_iso (grid, cells of d, CIC) over L_pairs (grid-free): {lp.min():.2f}–{lp.max():.2f}; "
               f"L_pairs_long {min(r['L_pairs_long'] for r in rows):.2f}–{max(r['L_pairs_long'] for r in rows):.2f} d, "
               f"L_pairs_trans {min(r['L_pairs_trans'] for r in rows):.2f}–{max(r['L_pairs_trans'] for r in rows):.2f} d.")
    q = np.array([r["Q6/random"] for r in rows])
    qs = np.array([r["Q6/random_scale"] for r in rows])
    out.append(f"- Q6 over Q6_random: {q.min():.1f}–{q.max():.1f}; over 1/√(N N_b): {qs.min():.1f}–{qs.max():.1f}; "
               f"Q6 {min(r['Q6'] for r in rows):.3f}–{max(r['Q6'] for r in rows):.3f} (fcc 0.5745).")
    return out


def main():
    runs, out, scenes = sys.argv[1], sys.argv[2], sys.argv[3:]
    rows = [scene_row(runs, s) for s in scenes]
    cols = list(rows[0].keys())
    with open(os.path.join(out, "results.tsv"), "w") as f:
        f.write(f"# {len(rows)} state points from datasets/paper.mk ({os.path.basename(os.path.normpath(runs))}); "
                "units and definitions: docs/results.md\n")
        f.write("\t".join(cols) + "\n")
        for r in rows:
            f.write("\t".join(fmt(r[c]) for c in cols) + "\n")
    main_cols = [("φ", lambda r: f"{r['phi']:.3f}"), ("e_n", lambda r: f"{r['e_n']:.1f}"),
                 ("D_xx/γ̇d²", lambda r: pm(r, "D_xx/gd2")), ("D_zz/γ̇d²", lambda r: pm(r, "D_zz/gd2")),
                 ("D_yy/γ̇d²", lambda r: pm(r, "D_yy/gd2")), ("D_xz/γ̇d²", lambda r: pm(r, "D_xz/gd2")),
                 ("α_yy short/long", lambda r: f"{r['alpha_yy_short']:.2f} / {r['alpha_yy_long']:.2f}"),
                 ("T/(γ̇d)²", lambda r: f"{r['T'] / (r['shear_rate']) ** 2:.3g}"),
                 ("G2 x/y/z", lambda r: f"{r['kurtosis_x']:.2f} / {r['kurtosis_y']:.2f} / {r['kurtosis_z']:.2f}"),
                 ("ξ", lambda r: pm(r, "xi")), ("trD/3 / 0.05γ̇d²", lambda r: pm(r, "trD/3/(0.05gd2)")),
                 ("L_iso [d]", lambda r: pm(r, "L_iso")), ("Z", lambda r: f"{r['coordination']:.2f}"),
                 ("I", lambda r: f"{r['I']:.3g}"), ("p d/k_n", lambda r: f"{r['kappa']:.2g}"),
                 ("steady from", lambda r: f"{max(r[f'steady_strain_{k}'] for k, _ in STEADY_SERIES):.2f}")]
    with open(os.path.join(out, "results.md"), "w") as f:
        f.write(f"The campaign's main columns ({len(rows)} state points, `make -C datasets paper`; every column "
                "with its error in results.tsv, definitions in docs/results.md).\n\n")
        f.write("| " + " | ".join(c for c, _ in main_cols) + " |\n")
        f.write("|" + "---|" * len(main_cols) + "\n")
        for r in rows:
            f.write("| " + " | ".join(fn(r) for _, fn in main_cols) + " |\n")
    gen, ana, untimed = cpu_seconds(runs, scenes)
    strain = rows[0]["strain"]
    with open(os.path.join(out, "checks.md"), "w") as f:
        f.write(checks(rows))
        f.write(f"\nCost (GNU time, user + system): generation {gen / 3600:.2f} core-hours, analyses "
                f"{ana / 3600:.2f} ({untimed} outputs untimed), {(gen + ana) / 3600:.2f} in all for strain "
                f"{strain:g}. Strain 200 would take about {(gen * 205 / (5 + strain) + ana * 200 / strain) / 3600:.1f} "
                "core-hours (generation pro rata of its steps, preparation 5 included; analyses pro rata of the frames).\n")
        acc, short = accuracy_cost(runs, rows)
        if math.isfinite(acc):
            cut = ", ".join(f"{sc} (needs {n:.0f})" for sc, n in short)
            f.write(f"By accuracy, `ACCURACY=\"D_yy=2% D_xx=5%\"` (predicted from these runs' block errors, the "
                    f"columns strain_for_D_yy_2pc and strain_for_D_xx_5pc; generation only, at least 1.25 x the "
                    f"predicted strain per point for converge's second check, at most MAX_STRAIN = 200): about "
                    f"{acc / 3600:.1f} core-hours; {len(short)} of {len(rows)} points would stop at the budget "
                    f"short of D_xx 5 %{': ' + cut if cut else ''}.\n")


if __name__ == "__main__":
    main()
