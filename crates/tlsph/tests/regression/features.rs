//! Gauge-trace features exactly as docs/validation.md section 2 defines them, and a runner that
//! records what the tests need from a plate-impact run.

use std::path::Path;
use tlsph::case::{self, Prepared, PreparedCase};

/// A gauge trace: time [s] and stress, compression positive [GPa].
#[derive(Debug, Clone, Default)]
pub struct Trace {
    pub t: Vec<f64>,
    pub gpa: Vec<f64>,
}

/// Features of a gauge trace (times in us, stresses in GPa), as docs/validation.md defines them.
#[derive(Debug, Clone, Copy)]
pub struct Features {
    pub arrival_us: f64,
    pub plateau: f64,
    pub release_us: f64,
    pub pullback_min: f64,
    pub pullback_min_us: f64,
    pub recompressed: f64,
}

impl Trace {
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

    /// The features of docs/validation.md section 2.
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

impl Trace {
    /// The early trace after the rise (issue 13 item 6): the largest relative deviation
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
}

/// Loads a case from `cases/` (relative to the workspace root) with overrides.
pub fn prepare(name: &str, overrides: &[&str]) -> Prepared {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../cases")
        .join(name);
    let sets: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let loaded = case::load(&path, &sets).expect("case loads");
    case::build(&loaded).expect("case builds")
}

/// RMS of `a - b` over `[0, t_end]`, with `b` interpolated linearly at `a`'s samples (GPa).
pub fn rms_difference(a: &Trace, b: &Trace, t_end: f64) -> f64 {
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

/// The 1D case, or a panic.
pub fn one_d(p: Prepared) -> PreparedCase<1> {
    match p {
        Prepared::One(p) => *p,
        _ => panic!("expected a 1D case"),
    }
}

/// Alternating part of neighbour gaps, `max |g_b - (g_(b-1) + g_(b+1))/2| / dx`, over the
/// gaps whose four particles lie in one body and within `[lo, hi]` (reference x).
pub fn odd_even(p: &PreparedCase<1>, lo: f64, hi: f64) -> f64 {
    let s = &p.sim;
    let x = &s.particles.motion.x;
    let x0 = &s.particles.reference.x0;
    let body = &s.particles.reference.body;
    let dx = s.lattice.spacing;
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
