//! Gauge-trace features exactly as the validation targets define them (docs/validation.md,
//! section 2, the reading rules above its table), and the RMS difference of two traces that
//! the 2D/3D rows compare against the 1D trace.
//!
//! One implementation for the regression tests (`crates/tlsph/tests/regression/`) and for
//! `tlsph validate`.

use crate::case::PreparedCase;

/// A gauge trace: time (s) and stress, compression positive (GPa).
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// Sample times (s), increasing.
    pub t: Vec<f64>,
    /// Stress at each sample, compression positive (GPa).
    pub gpa: Vec<f64>,
}

/// Features of a gauge trace (times in us, stresses in GPa), as docs/validation.md defines
/// them.
#[derive(Debug, Clone, Copy)]
pub struct Features {
    /// First time the smoothed trace reaches half its maximum (us).
    pub arrival_us: f64,
    /// Mean of the smoothed trace from arrival + 0.25 us to arrival + 0.6 us (GPa).
    pub plateau: f64,
    /// First time after arrival + 0.3 us that it falls 0.03 GPa below the plateau (us).
    pub release_us: f64,
    /// Lowest value within 1 us after the release onset (GPa).
    pub pullback_min: f64,
    /// Time of that minimum (us).
    pub pullback_min_us: f64,
    /// Highest value from 0.2 to 0.5 us after the minimum (GPa).
    pub recompressed: f64,
}

impl Trace {
    /// The early trace after the rise (the gauge dip of a one-sided stencil at a bonded interface, docs/interfaces.md): the largest relative deviation
    /// `|sigma / sigma_plateau - 1|` of the raw samples from the first one that reaches
    /// `(1 - rise) sigma_plateau` to arrival + 0.1 us, and the time of that sample (us).
    pub fn early_deviation(&self, rise: f64) -> (f64, f64) {
        let f = self.features();
        let start = self
            .gpa
            .iter()
            .position(|&g| g >= (1.0 - rise) * f.plateau)
            .unwrap_or(0);
        let mut worst = (0.0, self.t[start] * 1e6);
        for (t, g) in self.t.iter().zip(&self.gpa).skip(start) {
            let us = t * 1e6;
            if us > f.arrival_us + 0.1 {
                break;
            }
            let d = (g / f.plateau - 1.0).abs();
            if d > worst.0 {
                worst = (d, us);
            }
        }
        worst
    }

    /// 20 ns trailing moving average.
    pub fn smoothed(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.t.len());
        let mut start = 0;
        let mut sum = 0.0;
        for i in 0..self.t.len() {
            sum += self.gpa[i];
            while self.t[i] - self.t[start] > 20e-9 + 1e-15 {
                sum -= self.gpa[start];
                start += 1;
            }
            out.push(sum / (i - start + 1) as f64);
        }
        out
    }

    /// The features of docs/validation.md section 2. An empty trace has no features
    /// (`None`).
    pub fn try_features(&self) -> Option<Features> {
        if self.t.is_empty() || self.t.len() != self.gpa.len() {
            return None;
        }
        Some(self.features())
    }

    /// The features of docs/validation.md section 2.
    ///
    /// # Panics
    ///
    /// On an empty trace ([`Trace::try_features`] does not).
    pub fn features(&self) -> Features {
        let s = self.smoothed();
        let us: Vec<f64> = self.t.iter().map(|t| t * 1e6).collect();
        let max = s.iter().cloned().fold(f64::MIN, f64::max);
        let ia = s.iter().position(|&v| v >= 0.5 * max).unwrap_or(0);
        let arrival = us[ia];
        let us = &us;
        let window = |a: f64, b: f64| (0..s.len()).filter(move |&i| us[i] >= a && us[i] <= b);
        let plateau_idx: Vec<usize> = window(arrival + 0.25, arrival + 0.6).collect();
        let plateau =
            plateau_idx.iter().map(|&i| s[i]).sum::<f64>() / plateau_idx.len().max(1) as f64;
        let ir = (0..s.len())
            .find(|&i| us[i] > arrival + 0.3 && s[i] < plateau - 0.03)
            .unwrap_or(s.len() - 1);
        let release = us[ir];
        let (mut imin, mut vmin) = (ir, f64::MAX);
        for i in window(release, release + 1.0) {
            if s[i] < vmin {
                vmin = s[i];
                imin = i;
            }
        }
        let tmin = us[imin];
        let recompressed = window(tmin + 0.2, tmin + 0.5)
            .map(|i| s[i])
            .fold(f64::MIN, f64::max);
        Features {
            arrival_us: arrival,
            plateau,
            release_us: release,
            pullback_min: vmin,
            pullback_min_us: tmin,
            recompressed,
        }
    }
}

/// RMS of `a - b` over `[0, t_end]`, with `b` interpolated linearly at `a`'s samples (GPa).
/// NaN when `b` has fewer than two samples or `a` none in the window.
pub fn rms_difference(a: &Trace, b: &Trace, t_end: f64) -> f64 {
    if b.t.len() < 2 {
        return f64::NAN;
    }
    let at_b = |t: f64| {
        let k = b.t.partition_point(|&s| s < t).clamp(1, b.t.len() - 1);
        let f = ((t - b.t[k - 1]) / (b.t[k] - b.t[k - 1])).clamp(0.0, 1.0);
        b.gpa[k - 1] + f * (b.gpa[k] - b.gpa[k - 1])
    };
    let (mut sum, mut n) = (0.0, 0usize);
    for (&t, &y) in a.t.iter().zip(&a.gpa) {
        if t <= t_end {
            sum += (y - at_b(t)).powi(2);
            n += 1;
        }
    }
    (sum / n as f64).sqrt()
}

/// Alternating part of neighbour gaps, `max |g_b - (g_(b-1) + g_(b+1))/2| / dx`, over the
/// gaps whose four particles lie in one body and within `[lo, hi]` (reference x): the
/// zero-energy (odd-even) mode of docs/validation.md section 2.
pub fn odd_even(p: &PreparedCase<1>, lo: f64, hi: f64) -> f64 {
    let s = &p.sim;
    let x = &s.particles().motion.x;
    let x0 = &s.particles().reference.x0;
    let body = &s.particles().reference.body;
    let dx = s.topology().lattice().spacing;
    let mut m: f64 = 0.0;
    for k in 1..x.len().saturating_sub(2) {
        if x0[k - 1][0] < lo || x0[k + 2][0] > hi {
            continue;
        }
        if body[k - 1] != body[k + 2] {
            continue;
        }
        let g0 = x[k][0] - x[k - 1][0];
        let g1 = x[k + 1][0] - x[k][0];
        let g2 = x[k + 2][0] - x[k + 1][0];
        m = m.max((g1 - 0.5 * (g0 + g2)).abs() / dx);
    }
    m
}
