"""A fit of the spall strength sigma_s to a measured free-surface velocity trace, with scipy:
the "measurement" is synthetic, the free-surface case (cases/plate_impact_1d_free_surface.toml)
run with sigma_s = 1.25 GPa and 2 m/s of noise; the fit runs the case for each trial sigma_s
and minimises the RMS difference of the free-surface velocity from the release to the end of
the record (scipy.optimize.minimize_scalar, bounded). It prints the fitted sigma_s, the spall
strength read off the smoothed trace (tlsph.spall, acoustic and with Kanel's correction), and
draws the measured and fitted traces and the misfit of each trial.

    python examples/fit_spall.py                       # at dx = 10 um
    python examples/fit_spall.py --spacing 2e-5        # coarse (seconds), as CI runs it
"""

import argparse
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.optimize import minimize_scalar  # noqa: E402

import tlsph  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
KEY = "material.copper.damage.spall_strength"
#: The spall strength of the synthetic measurement (Pa), and its noise (m/s).
TRUE_SIGMA, NOISE = 1.25e9, 2.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--spacing", type=float, default=1e-5, help="dx (m), default 1e-5")
    parser.add_argument("--figure", type=Path, default=Path("fit_spall.png"),
                        help="where to draw the figure (default fit_spall.png)")
    args = parser.parse_args()
    case = tlsph.Case.load(ROOT / "cases" / "plate_impact_1d_free_surface.toml").with_set(
        {"discretisation.spacing": args.spacing})

    def free_surface(sigma: float) -> tlsph.Run:
        return tlsph.run(case.with_set({KEY: sigma}), progress=False)

    # The measurement: the run at the true sigma_s, with seeded noise; the scab is what lies
    # beyond its first cut.
    truth = free_surface(TRUE_SIGMA)
    time_s = truth.gauges["time"]
    measured = truth.gauges["free_surface"] + np.random.default_rng(7).normal(
        0.0, NOISE, time_s.size)
    scab = 5.0e-3 - truth.cuts()["X"][0]
    # The spall strength read off the trace, smoothed first (a 20 ns moving average: on the raw
    # samples the noise would pass for the pullback).
    samples = max(1, int(round(20e-9 / (time_s[1] - time_s[0]))))
    smoothed = np.convolve(measured, np.ones(samples) / samples, mode="same")
    read = tlsph.spall(time_s, smoothed, material="copper_ofhc", scab_thickness=scab,
                       label="synthetic")
    # The misfit from the release of the plateau (below 90 % of the peak, after it) to the
    # end of the record.
    peak = int(np.argmax(measured))
    after = np.arange(peak, measured.size)
    start = int(after[measured[after] < 0.9 * measured[peak]][0])
    trials = []

    def misfit(sigma: float) -> float:
        run = free_surface(sigma)
        model = np.interp(time_s[start:], run.gauges["time"], run.gauges["free_surface"])
        rms = float(np.sqrt(np.mean((model - measured[start:]) ** 2)))
        trials.append((sigma, rms))
        print(f"  sigma_s = {sigma * 1e-9:.4f} GPa: RMS misfit {rms:.3f} m/s")
        return rms

    started = time.perf_counter()
    fit = minimize_scalar(misfit, bounds=(0.9e9, 1.8e9), method="bounded",
                          options={"xatol": 2e6})
    wall = time.perf_counter() - started
    sigma = float(fit.x)
    print(f"dx = {args.spacing:g} m: fitted sigma_s = {sigma * 1e-9:.4f} GPa "
          f"(true {TRUE_SIGMA * 1e-9:.3f}), RMS misfit {fit.fun:.3f} m/s, "
          f"{len(trials)} runs in {wall:.1f} s")
    print(f"read off the smoothed trace (tlsph.spall, scab {scab * 1e3:.3f} mm): "
          f"{read['spall_strength'] * 1e-9:.3f} GPa acoustic, "
          f"{read['spall_strength_kanel'] * 1e-9:.3f} GPa with Kanel's correction")

    fitted = free_surface(sigma)
    fig, (traces, trial) = plt.subplots(1, 2, figsize=(11, 4.2), width_ratios=[3, 2])
    traces.plot(time_s * 1e6, measured, ".", ms=2, color="0.5", label="measured (synthetic)")
    traces.plot(fitted.gauges["time"] * 1e6, fitted.gauges["free_surface"], lw=1.2, color="C3",
                label=f"fit: sigma_s = {sigma * 1e-9:.3f} GPa")
    traces.axvline(time_s[start] * 1e6, color="0.7", lw=0.8, ls="--")
    traces.set(xlabel="time (us)", ylabel="free-surface velocity (m/s)",
               title=f"free surface, dx = {args.spacing * 1e6:g} um")
    traces.legend(fontsize=8)
    s, r = np.array(trials).T
    trial.plot(s * 1e-9, r, "o", color="C0")
    trial.axvline(TRUE_SIGMA * 1e-9, color="0.5", lw=0.8, ls="--", label="true sigma_s")
    trial.set(xlabel="trial sigma_s (GPa)", ylabel="RMS misfit (m/s)",
              title="misfit of each trial run")
    trial.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.figure, dpi=110)
    print(f"figure: {args.figure}")


if __name__ == "__main__":
    main()
