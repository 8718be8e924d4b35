"""The 7-run ensemble of docs/validation.md section 2 from Python: the canonical 1D plate
impact (cases/plate_impact_1d.toml) nominal, with sigma_s = 1.38 and 1.42 GPa, v = 300 and
308 m/s, D_c = 4.8 and 5.2 um; for each run the cut spall planes (position, time) and the
pullback minimum and recompressed level of the window gauge (docs/validation.md's reading
rules), and a figure of the gauges and the cuts.

    python examples/ensemble.py                        # at dx = 5 um, as docs/cracks.md
    python examples/ensemble.py --spacing 2e-5         # coarse (seconds), as CI runs it

docs/python.md shows the figure and compares the wall time with the shell loop of
`tlsph run --set ...`.
"""

import argparse
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import tlsph  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

#: The runs of the ensemble: a name and the overrides of each.
RUNS = [
    ("nominal", {}),
    ("sigma_s = 1.38 GPa", {"material.copper.damage.spall_strength": 1.38e9}),
    ("sigma_s = 1.42 GPa", {"material.copper.damage.spall_strength": 1.42e9}),
    ("v = 300 m/s", {"body.flyer.velocity": [300.0]}),
    ("v = 308 m/s", {"body.flyer.velocity": [308.0]}),
    ("D_c = 4.8 um", {"material.copper.damage.critical_opening": 4.8e-6}),
    ("D_c = 5.2 um", {"material.copper.damage.critical_opening": 5.2e-6}),
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--spacing", type=float, default=5e-6, help="dx (m), default 5e-6")
    parser.add_argument("--workers", type=int, default=None,
                        help="runs at once (default: the cores)")
    parser.add_argument("--figure", type=Path, default=Path("ensemble.png"),
                        help="where to draw the figure (default ensemble.png)")
    args = parser.parse_args()

    case = tlsph.Case.load(ROOT / "cases" / "plate_impact_1d.toml").with_set(
        {"discretisation.spacing": args.spacing})
    started = time.perf_counter()
    runs = tlsph.ensemble(case, [overrides for _, overrides in RUNS], workers=args.workers)
    wall = time.perf_counter() - started

    print(f"dx = {args.spacing:g} m, {len(runs)} runs in {wall:.1f} s")
    print("| run | cuts: X (mm) at t (us) | pullback / recompressed (GPa) |")
    print("|---|---|---|")
    for (name, _), run in zip(RUNS, runs):
        cuts = run.cuts()
        where = ", ".join(f"{x * 1e3:.3f} at {t * 1e6:.3f}"
                          for x, t in zip(cuts["X"], cuts["cut_time"]))
        f = tlsph.gauge_features(run.gauges["time"], run.gauges["gauge"])
        status = "" if run.status == "completed" else f" ({run.status})"
        print(f"| {name}{status} | {len(cuts['X'])}: {where} | "
              f"{f['pullback_minimum'] * 1e-9:.3f} / {f['recompressed'] * 1e-9:.3f} |")

    fig, (gauges, cuts) = plt.subplots(1, 2, figsize=(11, 4.2), width_ratios=[3, 2])
    for (name, _), run in zip(RUNS, runs):
        line, = gauges.plot(run.gauges["time"] * 1e6, -run.gauges["gauge"] * 1e-9, lw=1,
                            label=name)
        c = run.cuts()
        cuts.plot(c["cut_time"] * 1e6, c["X"] * 1e3, "o", color=line.get_color(), label=name)
    gauges.set(xlim=(1.0, 4.0), xlabel="time (us)", ylabel="gauge stress (GPa, compression +)",
               title=f"window gauge, 7 runs, dx = {args.spacing * 1e6:g} um")
    gauges.legend(fontsize=8)
    cuts.set(xlabel="cut time (us)", ylabel="cut plane X (mm)", title="spall planes cut")
    cuts.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.figure, dpi=110)
    print(f"figure: {args.figure}")


if __name__ == "__main__":
    main()
