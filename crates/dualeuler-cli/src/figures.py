"""Figs. 5 and 6 of Ying & Kim (2002) from the ankle-study CSV written by dualeuler.

Usage: python figures.py TABLE.csv FIG5.png FIG6.png SUMMARY.tsv

The CSV has the columns trial, time_s, theta_z_deg, theta_y_deg, theta_x_deg, d_z_mm, d_y_mm,
d_x_mm, fit_rms_mm. Fig. 5: the six dual Euler components against time, the trials overlaid.
Fig. 6: the other five against the rotation about z, (a) rotations, (b) translations.
SUMMARY.tsv records what each panel shows, read back from the drawn axes, so that tests can
check the plotted data; tab-separated lines
  axes  FIGURE PANEL XLO XHI YLO YHI XLABEL YLABEL TITLE
  line  FIGURE PANEL N XMIN XMAX YMIN YMAX LABEL Exit status 3: matplotlib is missing.
"""

import csv
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:  # the caller maps status 3 to a typed error
    print(f"matplotlib is not available: {e}", file=sys.stderr)
    sys.exit(3)

COLUMNS = ["theta_z_deg", "theta_y_deg", "theta_x_deg", "d_z_mm", "d_y_mm", "d_x_mm"]
# (column, y label) of Fig. 5, in panel order
FIG5 = [
    ("theta_z_deg", "rotation about z (deg)\ndorsiflexion +"),
    ("theta_y_deg", "rotation about y′ (deg)\ninversion +"),
    ("theta_x_deg", "rotation about x″ (deg)\nexternal rotation +"),
    ("d_z_mm", "translation along z (mm)\nlateral shift +"),
    ("d_y_mm", "translation along y′ (mm)\nanterior drawer +"),
    ("d_x_mm", "translation along x″ (mm)\ndistraction +"),
]
FIG6 = [
    ("(a) kinematic coupling of rotations", "rotation (deg)",
     [("theta_y_deg", "about y′ (inversion +)"), ("theta_x_deg", "about x″ (external +)")]),
    ("(b) kinematic coupling of translations", "translation (mm)",
     [("d_z_mm", "along z (lateral +)"), ("d_y_mm", "along y′ (anterior +)"),
      ("d_x_mm", "along x″ (distraction +)")]),
]
STYLES = ["-", "--", ":", "-."]
COLOURS = ["tab:blue", "tab:orange", "tab:green"]


def read(path):
    trials = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            t = trials.setdefault(row["trial"], {c: [] for c in ["time_s"] + COLUMNS})
            for c in t:
                t[c].append(float(row[c]))
    return trials


def clean(text):
    return " ".join(text.split())


def describe(figure, panel, ax):
    (xlo, xhi), (ylo, yhi) = ax.get_xlim(), ax.get_ylim()
    rows = [["axes", figure, panel, xlo, xhi, ylo, yhi,
             clean(ax.get_xlabel()), clean(ax.get_ylabel()), clean(ax.get_title())]]
    for line in ax.get_lines():
        x, y = line.get_xdata(), line.get_ydata()
        if line.get_label().startswith("_"):  # unlabelled reference lines (axhline)
            continue
        rows.append(["line", figure, panel, len(x), min(x), max(x), min(y), max(y),
                     clean(line.get_label())])
    return rows


def fig5(trials, out):
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5), sharex=True, constrained_layout=True)
    for ax, (col, label) in zip(axes.flat, FIG5):
        for i, (name, t) in enumerate(trials.items()):
            ax.plot(t["time_s"], t[col], STYLES[i % len(STYLES)], color="k", lw=1.2,
                    label=name.replace("trial", "trial "))
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time (s)")
    axes[0, 0].legend(loc="best", fontsize=8)
    fig.suptitle("Fig. 5. Dual Euler angles of the foot relative to the shank during "
                 "dorsiflexion–plantarflexion (z, y′, x″)")
    fig.savefig(out, dpi=110)
    summary = [r for i, ax in enumerate(axes.flat) for r in describe("fig5", i, ax)]
    plt.close(fig)
    return summary


def fig6(trials, out):
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.6), constrained_layout=True)
    for ax, (title, ylabel, series) in zip(axes, FIG6):
        for k, (col, label) in enumerate(series):
            for i, (name, t) in enumerate(trials.items()):
                ax.plot(t["theta_z_deg"], t[col], STYLES[i % len(STYLES)], color=COLOURS[k],
                        lw=1.2, label=f"{label}, {name.replace('trial', 'trial ')}")
        ax.set_title(title)
        ax.set_xlabel("rotation about z (deg): plantarflexion − / dorsiflexion +")
        ax.set_ylabel(ylabel)
        ax.axhline(0.0, color="0.6", lw=0.6, zorder=0)
        ax.grid(alpha=0.3)
        # below the panel: the curves fill the whole axes
        ax.legend(fontsize=7, ncol=len(series), loc="upper center",
                  bbox_to_anchor=(0.5, -0.13), frameon=False)
    fig.suptitle("Fig. 6. Coupling with dorsiflexion–plantarflexion: the other five components "
                 "against the rotation about z")
    fig.savefig(out, dpi=110)
    summary = [r for i, ax in enumerate(axes) for r in describe("fig6", i, ax)]
    plt.close(fig)
    return summary


def main(argv):
    if len(argv) != 5:
        print(__doc__, file=sys.stderr)
        return 2
    trials = read(argv[1])
    if not trials:
        print("the table has no rows", file=sys.stderr)
        return 2
    rows = fig5(trials, argv[2]) + fig6(trials, argv[3])
    with open(argv[4], "w") as f:
        for r in rows:
            f.write("\t".join(repr(float(v)) if isinstance(v, float) or hasattr(v, "dtype")
                               else str(v) for v in r) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
