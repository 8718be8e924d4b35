"""Draws the crack that runs from a notch of a 2D run: its cut faces at given times with a
reference line from the notch's tip, its tip speed against time, and the energy balance, to a
PNG, from the run's `faces.csv`, `crack_tips.csv`, `energy.csv` and `case.toml` (matplotlib and
numpy).

    python examples/crack_path.py OUT_DIR [--times 30e-6 60e-6 90e-6] [--angle 70]
        [--notch 0] [--rayleigh 2800] [--png FILE]

Each cut face is drawn as its segment of one spacing (the cell face between its two sites),
coloured by the time it was cut; the notch's own faces (cut at t = 0) are grey. `--angle`
(degrees from the notch's direction, towards the side the crack runs to) draws the line of the
experiment from the notch's tip; `--rayleigh` (m/s) draws the Rayleigh speed on the speed panel.
The energy panel shows the kinetic and internal energies (the opening work is in the internal
energy, as heat), the work of the velocity boundaries and the balance `K + U - W` (`energy.csv`).
"""

import argparse
import csv
import math
import os
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def faces(out):
    """The cut faces of `faces.csv`: centre, normal N_f and cut time, as arrays."""
    rows = [r for r in csv.DictReader(open(os.path.join(out, "faces.csv"))) if r["cut"] == "1"]
    centre = np.array([[float(r["X"]), float(r["Y"])] for r in rows])
    normal = np.array([[float(r["Nx"]), float(r["Ny"])] for r in rows])
    time = np.array([float(r["cut_time"]) for r in rows])
    return centre, normal, time


def tips(out, notch):
    """Time, length and speed of the crack of notch `notch` (`crack_tips.csv`)."""
    rows = [
        r
        for r in csv.DictReader(open(os.path.join(out, "crack_tips.csv")))
        if int(r["crack"]) == notch
    ]
    return (
        np.array([float(r["time"]) for r in rows]),
        np.array([float(r["length"]) for r in rows]),
        np.array([float(r["speed"]) for r in rows]),
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="a 2D run's output directory")
    parser.add_argument("--times", type=float, nargs="+", default=[30e-6, 60e-6, 90e-6])
    parser.add_argument("--angle", type=float, default=70.0, help="reference line (degrees)")
    parser.add_argument("--notch", type=int, default=0, help="which [[crack]] (from 0)")
    parser.add_argument("--rayleigh", type=float, default=None, help="Rayleigh speed (m/s)")
    parser.add_argument("--png", default=None, help="output (default OUT/crack_path.png)")
    a = parser.parse_args()

    case = tomllib.load(open(os.path.join(a.out, "case.toml"), "rb"))
    dx = case["discretisation"]["spacing"]
    notch = case["crack"][a.notch]
    start, tip = np.array(notch["from"]), np.array(notch["to"])
    along = (tip - start) / np.linalg.norm(tip - start)
    centre, normal, time = faces(a.out)
    # The face's segment runs across its normal, one spacing long.
    across = np.stack([-normal[:, 1], normal[:, 0]], axis=1) * dx / 2
    t, length, speed = tips(a.out, a.notch)
    # The side the crack runs to: where its faces lie from the notch's line (the faces nearer
    # this notch's tip than any other's).
    others = [np.array(c["to"]) for k, c in enumerate(case["crack"]) if k != a.notch]
    grown = time > 0
    for other in others:
        grown &= np.linalg.norm(centre - tip, axis=1) < np.linalg.norm(centre - other, axis=1)
    side = np.sign(np.mean((centre[grown] - tip) @ np.array([-along[1], along[0]]))) or 1.0
    theta = math.radians(a.angle) * side
    line = np.array([math.cos(theta) * along[0] - math.sin(theta) * along[1],
                     math.sin(theta) * along[0] + math.cos(theta) * along[1]])

    panels = len(a.times) + 2
    fig, axes = plt.subplots(1, panels, figsize=(4.2 * panels, 4.4))
    for ax, when in zip(axes, a.times):
        shown = time <= when
        for c, d, tc in zip(centre[shown], across[shown], time[shown]):
            colour = "0.6" if tc == 0 else plt.cm.viridis(tc / max(a.times))
            ax.plot([c[0] - d[0], c[0] + d[0]], [c[1] - d[1], c[1] + d[1]], color=colour, lw=1.2)
        reach = 60e-3
        ax.plot([tip[0], tip[0] + reach * line[0]], [tip[1], tip[1] + reach * line[1]], "r--",
                lw=0.8, label=f"{a.angle:g} degrees from the tip")
        ax.set_xlim(tip[0] - 20e-3, tip[0] + 40e-3)
        lo, hi = sorted([tip[1] - 10e-3 * side, tip[1] + 60e-3 * side])
        ax.set_ylim(lo, hi)
        ax.set_aspect("equal")
        ax.set_title(f"cut faces at {when * 1e6:g} us")
        ax.set_xlabel("X (m)")
        ax.set_ylabel("Y (m)")
        ax.legend(loc="lower right", fontsize=8)
    ax = axes[-2]
    ax.plot(t * 1e6, speed, label="tip speed")
    if a.rayleigh:
        ax.axhline(a.rayleigh, color="r", ls="--", lw=0.8, label="Rayleigh speed")
    ax.set_xlabel("time (us)")
    ax.set_ylabel("speed (m/s)")
    ax2 = ax.twinx()
    ax2.plot(t * 1e6, length * 1e3, color="0.5", lw=0.8)
    ax2.set_ylabel("length (mm, grey)")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("the crack's tip")
    energy = list(csv.DictReader(open(os.path.join(a.out, "energy.csv"))))
    ax = axes[-1]
    te = np.array([float(r["time"]) for r in energy]) * 1e6
    for key, label in [("kinetic", "K"), ("internal", "U"), ("boundary_work", "W")]:
        if key in energy[0]:
            ax.plot(te, [float(r[key]) for r in energy], label=label)
    ax.plot(te, [float(r["total"]) for r in energy], "k", lw=0.8, label="K + U - W")
    ax.set_xlabel("time (us)")
    ax.set_ylabel("energy (J per m of thickness)")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("energy")
    fig.tight_layout()
    png = a.png or os.path.join(a.out, "crack_path.png")
    fig.savefig(png, dpi=110)
    print(png)


if __name__ == "__main__":
    main()
