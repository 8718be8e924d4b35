//! Spall strength from a gauge record: the pullback analysis of plate-impact traces, the same
//! formulas for a run's gauges (`summary.json`'s `spall` block) and for a measured trace
//! (`tlsph spall TRACE.csv`).
//!
//! **The pullback of a velocity trace** ([`pullback`]). `u_max` is the peak of the trace (its
//! largest sample); the pullback minimum `u_min` is the lowest sample after the peak before the
//! trace rises again (the recompression, the spall signal) by a quarter of the drop
//! `u_max - u_min` and by at least [`SIGNAL_FRACTION`] of `u_max`, with the drop also at least
//! that fraction of `u_max` (smaller wiggles of the release, and noise, are not a pullback).
//! Whether the body can spall at all is the caller's to say (a run's analysis,
//! `output::analysis`, reads none where nothing can fail or nothing was damaged). The release slope
//! `du/dt|_1` is the secant over the second half of the drop, from the last crossing of
//! `u_min + delta_u/2` before the minimum to the minimum (the part of the release wave that
//! loaded the spall plane); the slope of the spall pulse front `du/dt|_2` is the secant from the
//! minimum to the first crossing of `u_min + delta_u/2` after it.
//!
//! **Free surface** (Novikov, Divnov & Ivanov, Fiz. Met. Metalloved. 21 (1966) 608; Kanel,
//! Razorenov & Fortov, *Shock-Wave Phenomena and the Properties of Condensed Matter*, Springer
//! 2004, ch. 8; Kanel, Int. J. Fract. 163 (2010) 173), acoustic:
//!
//! ```text
//! sigma_sp = 1/2 rho0 c_b delta_u,        delta_u = u_max - u_min
//! eps_dot  = -(du/dt|_1) / (2 c_b)        (strain rate in the release ahead of the spall pulse)
//! ```
//!
//! with `c_b` the bulk sound speed. **Kanel's correction** for the elastic-plastic velocity
//! difference (same sources): the front of the spall pulse is elastic and runs at `c_l`, faster
//! than the plastic release ahead of it at `c_b`, and so cuts the pullback short; over the scab
//! thickness `h` it adds
//!
//! ```text
//! delta = h (1/c_b - 1/c_l) |du/dt|_1 du/dt|_2| / (|du/dt|_1| + |du/dt|_2|)
//! sigma_sp = 1/2 rho0 c_b (delta_u + delta)
//! ```
//!
//! **Window-backed records** (a stress gauge in the window at the sample/window interface, or
//! the interface velocity), by acoustic characteristics across the interface with sample and
//! window impedances `Z_s = rho0 c_b` and `Z_w`: `T = 2 Z_w/(Z_s + Z_w)`,
//! `R = (Z_w - Z_s)/(Z_s + Z_w)`,
//!
//! ```text
//! sigma_sp = |R| sigma_0 - sigma_min / T
//! ```
//!
//! with `sigma_min` the pullback minimum of the window stress and `sigma_0` the peak stress in
//! the sample. This is the form measured from the peak; it reduces to `1/2 rho0 c_b delta_u` for
//! `Z_w -> 0`. The form `(sigma_rc - sigma_min)/T` measured from the recompressed level reads
//! 30 % low in non-linear runs (the window stiffens and the release is elastic-plastic), so it is
//! not used. `sigma_0` and `Z_w` are taken non-linearly ([`WindowImpedance`]): from the gauge
//! plateau `sigma_T`, the interface velocity `u_i` solves the window's Hugoniot
//! `sigma_T = rho_w (c_w + s_w u_i) u_i`, `Z_w = rho_w (c_w + s_w u_i)` is its shock impedance,
//! and the sample's state follows from its release approximated by the mirror image of its
//! Hugoniot about the shocked state: `u_0 = (u_i + u_H(sigma_T))/2`, `sigma_0 = sigma_H(u_0)`,
//! with `u_H` the inverse of the sample's Hugoniot `sigma_H(u) = rho0 (c0 + s u) u`. The
//! window's stress follows its Hugoniot also for a velocity record (`sigma = sigma_w(u)`).

use serde::Serialize;

/// The peak, the pullback minimum and the slopes around it of a trace.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pullback {
    /// Peak value `u_max` (the trace's unit, m/s or Pa).
    pub u_max: f64,
    /// Time of the peak (s).
    pub t_max: f64,
    /// Pullback minimum `u_min`.
    pub u_min: f64,
    /// Time of the minimum (s).
    pub t_min: f64,
    /// Release slope ahead of the minimum (unit/s, negative).
    pub release_slope: f64,
    /// Slope of the spall pulse front after the minimum (unit/s, positive); `None` where the
    /// trace never rises back by half the drop.
    pub rebound_slope: Option<f64>,
}

/// The noise threshold of a spall signal, as a fraction of the peak: the drop to the pullback
/// minimum and the recompression after it must each reach it.
pub const SIGNAL_FRACTION: f64 = 0.02;

/// When (by linear interpolation of `(t, u)` between samples `k - 1` and `k`) the
/// trace crosses `level`.
fn crossing(t: &[f64], u: &[f64], k: usize, level: f64) -> f64 {
    let (u0, u1) = (u[k - 1], u[k]);
    if u1 == u0 {
        t[k]
    } else {
        t[k - 1] + (level - u0) / (u1 - u0) * (t[k] - t[k - 1])
    }
}

/// The pullback of a trace `u(t)` (definitions in the module documentation). Non-finite
/// samples are skipped. Errors say why there is none.
pub fn pullback(time: &[f64], value: &[f64]) -> Result<Pullback, String> {
    let (t, u): (Vec<f64>, Vec<f64>) = time
        .iter()
        .zip(value)
        .filter(|(t, u)| t.is_finite() && u.is_finite())
        .map(|(t, u)| (*t, *u))
        .unzip();
    if t.len() < 3 {
        return Err(format!("needs at least 3 samples, got {}", t.len()));
    }
    let i_max = (0..u.len()).fold(0, |best, k| if u[k] > u[best] { k } else { best });
    let u_max = u[i_max];
    if !(u_max > 0.0) {
        return Err(format!("the trace never rises above zero (peak {u_max:e})"));
    }
    let mut k_min = i_max;
    let mut rebound = false;
    for k in i_max + 1..u.len() {
        if u[k] < u[k_min] {
            k_min = k;
        }
        let (drop, rise) = (u_max - u[k_min], u[k] - u[k_min]);
        let noise = SIGNAL_FRACTION * u_max;
        if drop >= noise && rise > 0.25 * drop && rise >= noise {
            rebound = true;
            break;
        }
    }
    if !rebound {
        return Err(String::from(
            "no pullback: after its peak the trace does not rise again by a quarter of its \
             drop and by 2 % of its peak (no spall signal)",
        ));
    }
    let u_min = u[k_min];
    let half = u_min + 0.5 * (u_max - u_min);
    let k_half = (i_max + 1..=k_min)
        .rev()
        .find(|&k| u[k - 1] >= half)
        .unwrap_or(i_max + 1);
    let t_half = crossing(&t, &u, k_half, half);
    let release_slope = if t[k_min] > t_half {
        (u_min - half) / (t[k_min] - t_half)
    } else {
        (u_min - u_max) / (t[k_min] - t[i_max])
    };
    let rebound_slope = (k_min + 1..u.len())
        .find(|&k| u[k] >= half)
        .map(|k| (half - u_min) / (crossing(&t, &u, k, half) - t[k_min]))
        .filter(|s| s.is_finite() && *s > 0.0);
    Ok(Pullback {
        u_max,
        t_max: t[i_max],
        u_min,
        t_min: t[k_min],
        release_slope,
        rebound_slope,
    })
}

/// Kanel's correction `delta = h (1/c_b - 1/c_l) |u1 u2| / (|u1| + |u2|)` (m/s) of the
/// pullback for the elastic front of the spall pulse (module documentation), from the scab
/// thickness `h` (m), the bulk and longitudinal sound speeds (m/s) and the slopes of the
/// release `u1` and of the spall pulse front `u2` (m/s^2).
pub fn kanel_delta(h: f64, c_b: f64, c_l: f64, u1: f64, u2: f64) -> f64 {
    let (a, b) = (u1.abs(), u2.abs());
    h * (1.0 / c_b - 1.0 / c_l) * a * b / (a + b)
}

/// The spall analysis of one gauge, as in `summary.json`'s `spall` block and printed by
/// `tlsph spall` (SI units: m/s, Pa, 1/s, s, m).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpallAnalysis {
    /// The gauge analysed (or the trace file).
    pub gauge: String,
    /// `free_surface_velocity`, `interface_velocity` or `window_stress`.
    pub method: String,
    /// The formula of `spall_strength`.
    pub formula: String,
    /// Reference density of the sample `rho0` (kg/m^3).
    pub density: f64,
    /// Bulk sound speed of the sample `c_b` (m/s).
    pub bulk_sound_speed: f64,
    /// Peak of the trace (m/s for velocity records, Pa compression positive for stress).
    pub peak: f64,
    /// Pullback minimum (same unit).
    pub pullback_minimum: f64,
    /// Time of the peak (s).
    pub peak_time: f64,
    /// Time of the pullback minimum (s).
    pub minimum_time: f64,
    /// Velocity records: `u_max - u_min` (m/s).
    pub delta_u: Option<f64>,
    /// Strain rate at spall `-(du/dt)/(2 c_b)` from the release slope (1/s); velocity records.
    pub strain_rate: Option<f64>,
    /// The spall strength (Pa).
    pub spall_strength: f64,
    /// Free surface: Kanel's correction `delta` (m/s), where `c_l` and the scab thickness are
    /// known and the spall pulse front rises back by half the drop.
    pub kanel_delta: Option<f64>,
    /// Free surface: `1/2 rho0 c_b (delta_u + delta)` (Pa).
    pub spall_strength_kanel: Option<f64>,
    /// Longitudinal sound speed `c_l` of Kanel's correction (m/s).
    pub longitudinal_sound_speed: Option<f64>,
    /// Scab thickness `h` of Kanel's correction (m).
    pub scab_thickness: Option<f64>,
    /// Window records: the window's shock impedance `Z_w` and the sample's `Z_s` (kg/(m^2 s)),
    /// the peak stress of the sample `sigma_0` (Pa) and `T`, `R`.
    pub window: Option<WindowImpedance>,
}

/// A linear Us-up Hugoniot `sigma_H(u) = rho0 (c0 + s u) u` (Pa, m/s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Hugoniot {
    /// Reference density (kg/m^3).
    pub density: f64,
    /// Intercept `c0` of `Us = c0 + s u_p` (m/s).
    pub c0: f64,
    /// Slope `s` (-).
    pub s: f64,
}

impl Hugoniot {
    /// `sigma_H(u)` (Pa).
    pub fn stress(&self, u: f64) -> f64 {
        self.density * (self.c0 + self.s * u) * u
    }

    /// The particle velocity of the shock of stress `sigma` (m/s), the positive root of
    /// `rho0 s u^2 + rho0 c0 u - sigma = 0`.
    pub fn velocity(&self, sigma: f64) -> f64 {
        if self.s == 0.0 {
            return sigma / (self.density * self.c0);
        }
        let (a, b) = (self.density * self.s, self.density * self.c0);
        2.0 * sigma / (b + (b * b + 4.0 * a * sigma).sqrt())
    }
}

/// The impedances and transmission of a window-backed record (module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WindowImpedance {
    /// Sample impedance `Z_s = rho0 c_b` (kg/(m^2 s)).
    pub sample: f64,
    /// Window shock impedance `Z_w = rho_w (c_w + s_w u_i)` at the plateau (kg/(m^2 s)).
    pub window: f64,
    /// Interface velocity of the plateau `u_i` (m/s).
    pub interface_velocity: f64,
    /// Peak stress in the sample `sigma_0` (Pa), from the mirror-Hugoniot impedance match.
    pub sample_stress: f64,
    /// `T = 2 Z_w/(Z_s + Z_w)`.
    pub transmission: f64,
    /// `R = (Z_w - Z_s)/(Z_s + Z_w)`.
    pub reflection: f64,
}

impl WindowImpedance {
    /// From the window-stress plateau `sigma_t` (Pa) and the two Hugoniots.
    pub fn at_plateau(sigma_t: f64, sample: &Hugoniot, window: &Hugoniot) -> Self {
        let u_i = window.velocity(sigma_t);
        let z_w = window.density * (window.c0 + window.s * u_i);
        let z_s = sample.density * sample.c0;
        let u_0 = 0.5 * (u_i + sample.velocity(sigma_t));
        WindowImpedance {
            sample: z_s,
            window: z_w,
            interface_velocity: u_i,
            sample_stress: sample.stress(u_0),
            transmission: 2.0 * z_w / (z_s + z_w),
            reflection: (z_w - z_s) / (z_s + z_w),
        }
    }

    /// `sigma_sp = |R| sigma_0 - sigma_min / T` (Pa).
    pub fn spall_strength(&self, sigma_min: f64) -> f64 {
        self.reflection.abs() * self.sample_stress - sigma_min / self.transmission
    }
}

/// The optional inputs of Kanel's correction of a free-surface record.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KanelInputs {
    /// Longitudinal sound speed `c_l` (m/s).
    pub longitudinal_sound_speed: Option<f64>,
    /// Scab thickness `h` (m).
    pub scab_thickness: Option<f64>,
}

/// The spall analysis of a free-surface velocity record `u(t)` (s, m/s) of a sample of
/// density `rho0` and bulk sound speed `c_b`.
pub fn free_surface(
    name: &str,
    time: &[f64],
    u: &[f64],
    rho0: f64,
    c_b: f64,
    kanel: KanelInputs,
) -> Result<SpallAnalysis, String> {
    let p = pullback(time, u)?;
    let delta_u = p.u_max - p.u_min;
    let delta = match (
        kanel.longitudinal_sound_speed,
        kanel.scab_thickness,
        p.rebound_slope,
    ) {
        (Some(c_l), Some(h), Some(u2)) => Some(kanel_delta(h, c_b, c_l, p.release_slope, u2)),
        _ => None,
    };
    Ok(SpallAnalysis {
        gauge: name.to_string(),
        method: "free_surface_velocity".into(),
        formula: "1/2 rho0 c_b (u_max - u_min)".into(),
        density: rho0,
        bulk_sound_speed: c_b,
        peak: p.u_max,
        pullback_minimum: p.u_min,
        peak_time: p.t_max,
        minimum_time: p.t_min,
        delta_u: Some(delta_u),
        strain_rate: Some(-p.release_slope / (2.0 * c_b)),
        spall_strength: 0.5 * rho0 * c_b * delta_u,
        kanel_delta: delta,
        spall_strength_kanel: delta.map(|d| 0.5 * rho0 * c_b * (delta_u + d)),
        longitudinal_sound_speed: kanel.longitudinal_sound_speed,
        scab_thickness: kanel.scab_thickness,
        window: None,
    })
}

/// The spall analysis of a window-backed record: the window stress `sigma(t)` (Pa,
/// compression positive) of a gauge at the interface, or with `velocity = true` the
/// interface velocity (m/s), converted to window stress on the window's Hugoniot.
pub fn window_backed(
    name: &str,
    time: &[f64],
    record: &[f64],
    velocity: bool,
    sample: &Hugoniot,
    window: &Hugoniot,
) -> Result<SpallAnalysis, String> {
    // The window's stress rises with the interface velocity along its Hugoniot, so a
    // velocity record has its peak and minimum at the same samples as its stress.
    let p = pullback(time, record)?;
    let stress = |v: f64| if velocity { window.stress(v) } else { v };
    let w = WindowImpedance::at_plateau(stress(p.u_max), sample, window);
    // Acoustically the interface sees 2 Z_s/(Z_s + Z_w) of the free surface's velocity change.
    let free_surface_equivalent = 1.0 + w.window / w.sample;
    let (delta_u, strain_rate) = if velocity {
        (
            Some(p.u_max - p.u_min),
            Some(-p.release_slope * free_surface_equivalent / (2.0 * sample.c0)),
        )
    } else {
        (None, None)
    };
    Ok(SpallAnalysis {
        gauge: name.to_string(),
        method: if velocity {
            "interface_velocity".into()
        } else {
            "window_stress".into()
        },
        formula: "|R| sigma_0 - sigma_min / T".into(),
        density: sample.density,
        bulk_sound_speed: sample.c0,
        peak: p.u_max,
        pullback_minimum: p.u_min,
        peak_time: p.t_max,
        minimum_time: p.t_min,
        delta_u,
        strain_rate,
        spall_strength: w.spall_strength(stress(p.u_min)),
        kanel_delta: None,
        spall_strength_kanel: None,
        longitudinal_sound_speed: None,
        scab_thickness: None,
        window: Some(w),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic free-surface record: rise to 300 m/s at 1 us, plateau, a linear release at
    /// -200 m/s per us from 2 us to the minimum 240 m/s at 2.3 us, a spall pulse front at +400
    /// m/s per us back to 280 m/s, then flat; sampled every 1 ns.
    fn synthetic() -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..4000).map(|k| k as f64 * 1e-9).collect();
        let u = t
            .iter()
            .map(|&t| {
                let us = t * 1e6;
                if us < 1.0 {
                    0.0
                } else if us < 2.0 {
                    300.0
                } else if us < 2.3 {
                    300.0 - 200.0 * (us - 2.0)
                } else if us < 2.4 {
                    240.0 + 400.0 * (us - 2.3)
                } else {
                    280.0
                }
            })
            .collect();
        (t, u)
    }

    #[test]
    fn a_synthetic_free_surface_trace_gives_its_known_answer() {
        let (t, u) = synthetic();
        let kanel = KanelInputs {
            longitudinal_sound_speed: Some(4759.0),
            scab_thickness: Some(2.5e-3),
        };
        let a = free_surface("synthetic", &t, &u, 8930.0, 3940.0, kanel).unwrap();
        assert_eq!((a.peak, a.pullback_minimum), (300.0, 240.0));
        assert!(
            (a.minimum_time - 2.3e-6).abs() < 1.5e-9,
            "{}",
            a.minimum_time
        );
        // 1/2 rho0 c_b delta_u = 0.5 * 8930 * 3940 * 60 = 1.055526 GPa.
        assert!((a.spall_strength / 1.055526e9 - 1.0).abs() < 1e-9, "{a:?}");
        // eps_dot = 2e8 / (2 * 3940) = 2.538e4 /s.
        let rate = 2.0e8 / (2.0 * 3940.0);
        assert!((a.strain_rate.unwrap() / rate - 1.0).abs() < 1e-6, "{a:?}");
        // delta = h (1/c_b - 1/c_l) * 2e8 * 4e8 / 6e8.
        let delta = 2.5e-3 * (1.0 / 3940.0 - 1.0 / 4759.0) * 2.0e8 * 4.0e8 / 6.0e8;
        assert!((a.kanel_delta.unwrap() / delta - 1.0).abs() < 1e-6, "{a:?}");
        let kanel_strength = 0.5 * 8930.0 * 3940.0 * (60.0 + delta);
        assert!((a.spall_strength_kanel.unwrap() / kanel_strength - 1.0).abs() < 1e-6);
    }

    #[test]
    fn a_trace_without_a_spall_signal_has_no_pullback() {
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 1e-8).collect();
        let u: Vec<f64> = t
            .iter()
            .map(|&t| 300.0 * (1.0 - t / 1e-6).max(0.0))
            .collect();
        let e = pullback(&t, &u).unwrap_err();
        assert!(e.contains("no pullback"), "{e}");
        assert!(pullback(&t[..2], &u[..2])
            .unwrap_err()
            .contains("3 samples"));
        // A 10 m/s dip of a 300 m/s record (3.3 % of the peak) that comes back by `rise`.
        let dip = |rise: f64| -> Vec<f64> {
            t.iter()
                .map(|&t| match t * 1e6 {
                    us if us < 0.2 => 300.0,
                    us if us < 0.3 => 300.0 - 100.0 * (us - 0.2),
                    us => 290.0 + (100.0 * (us - 0.3)).min(rise),
                })
                .collect()
        };
        // Back by 3 m/s: more than a quarter of the dip, but 1 % of the peak, under the noise
        // threshold.
        let e = pullback(&t, &dip(3.0)).unwrap_err();
        assert!(e.contains("no pullback"), "{e}");
        // Back by 7 m/s (2.3 % of the peak): a pullback.
        let p = pullback(&t, &dip(7.0)).unwrap();
        assert_eq!(p.u_max, 300.0);
        assert!((p.u_min - 290.0).abs() < 1e-9, "{p:?}");
    }

    #[test]
    fn the_window_relation_is_the_acoustic_free_surface_one_for_a_soft_window() {
        // Acoustic sample, a window 1e4 times softer: |R| sigma_0 - sigma_min/T -> Z_s du/2.
        let sample = Hugoniot {
            density: 8930.0,
            c0: 3940.0,
            s: 0.0,
        };
        let window = Hugoniot {
            density: 0.893,
            c0: 3940.0,
            s: 0.0,
        };
        let (t, u) = synthetic();
        let a = window_backed("soft", &t, &u, true, &sample, &window).unwrap();
        let acoustic = 0.5 * 8930.0 * 3940.0 * 60.0;
        assert!((a.spall_strength / acoustic - 1.0).abs() < 2e-3, "{a:?}");
    }

    #[test]
    fn the_plateau_impedance_match_gives_the_copper_pmma_state() {
        // Cu at 304 m/s into PMMA (LASL fit): u_i = 276.2 m/s, sigma = 0.988 GPa, and the
        // copper's shocked state u_0 = 152 m/s, sigma_0 = 5.655 GPa; T = 0.185 with the
        // shock impedance of PMMA (3.58 MRayl) and rho0 c0 of copper (35.2 MRayl).
        let cu = Hugoniot {
            density: 8930.0,
            c0: 3940.0,
            s: 1.49,
        };
        let pmma = Hugoniot {
            density: 1186.0,
            c0: 2598.0,
            s: 1.516,
        };
        let w = WindowImpedance::at_plateau(0.988e9, &cu, &pmma);
        assert!((w.interface_velocity - 276.2).abs() < 0.5, "{w:?}");
        assert!((w.sample_stress / 5.655e9 - 1.0).abs() < 2e-3, "{w:?}");
        assert!((w.transmission - 0.185).abs() < 1.5e-3, "{w:?}");
        assert!((w.reflection + 0.815).abs() < 1.5e-3, "{w:?}");
    }
}
