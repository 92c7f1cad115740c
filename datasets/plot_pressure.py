"""The two series of the paper side by side: D_ii/(rate d^2) and T/(rate d)^2 against phi
at the fixed rate 1e-3 (the campaign, e_n = 0.7) and with the pressure held
(datasets/regime.mk `pressure`).

usage: /usr/bin/python3 plot_pressure.py PAPER_RESULTS.tsv PRESSURE.tsv OUT.png  (and OUT.pdf)
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from plot_regime import num, read  # noqa: E402


def paper_rows(path):
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    head = lines[0].rstrip("\n").split("\t")
    rows = [dict(zip(head, line.rstrip("\n").split("\t"))) for line in lines[1:] if line.strip()]
    return [r for r in rows if abs(float(r["e_n"]) - 0.7) < 1e-9]


def main(paper_tsv, pressure_tsv, out):
    fixed = paper_rows(paper_tsv)
    held = read(pressure_tsv)
    fig, axes = plt.subplots(1, 4, figsize=(14, 3.6), constrained_layout=True)
    for ax, comp in zip(axes[:3], ("xx", "zz", "yy")):
        col = f"D_{comp}/gd2"
        for rows, label, mk in ((fixed, "rate 1e-3 (campaign)", "o"), (held, "pressure held", "s")):
            x = [num(r, "phi") for r in rows]
            ax.errorbar(x, [num(r, col) for r in rows], yerr=[num(r, col + "_err") for r in rows], marker=mk,
                        capsize=2, ls="-", label=label)
        ax.set_xlabel("φ")
        ax.set_ylabel(rf"$D_{{{comp}}}/\dot\gamma d^2$")
    ax = axes[3]
    x = [num(r, "phi") for r in fixed]
    t_fixed = [sum(num(r, f"var_{c}/(gd)2") for c in "xyz") / 3 for r in fixed]
    ax.plot(x, t_fixed, "o-", label="rate 1e-3 (campaign)")
    ax.errorbar([num(r, "phi") for r in held], [num(r, "T/(gd)2") for r in held],
                yerr=[num(r, "T/(gd)2_err") for r in held], marker="s", capsize=2, label="pressure held")
    ax.set_xlabel("φ")
    ax.set_ylabel(r"$T/(\dot\gamma d)^2$")
    axes[0].legend(fontsize=8)
    fig.suptitle("Fixed rate against fixed pressure (e_n = 0.7, L = 20; datasets/regime.mk pressure)", fontsize=10)
    fig.savefig(out, dpi=110)
    fig.savefig(out.rsplit(".", 1)[0] + ".pdf")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], sys.argv[3])
