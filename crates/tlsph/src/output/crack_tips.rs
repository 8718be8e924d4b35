//! The cracks that run from the notches' tips: `crack_tips.csv` (each crack's tip, its length
//! and speed against time) and the `cracks` block of `summary.json` (where it started, how fast
//! it ran, the angle of its first part).
//!
//! **The crack of a notch** at time `t` is the set of cohesive faces cut by `t` that are joined
//! to the notch's tip through faces cut by `t`: a face joins where its reference centre lies
//! within [`LINK`] spacings of the tip or of a face already joined (neighbouring faces of one
//! crack are `dx` apart, or `sqrt(2) dx` across a corner of its staircase; the band rule keeps a
//! second crack at least `3.5 dx` away, docs/cracks.md). Its **tip** is the joined face farthest
//! from the notch's tip, and its **length** `L(t)` that distance (straight, from the notch's tip).
//! The faces are joined in the order they were cut (a union-find over the faces, with the
//! notch's tip as one more node), so the crack at every sample time comes from the faces' cut
//! times alone, and the file is the same whether the run was restarted or not.
//!
//! **Speed:** `L` is sampled every `output.history_interval`; the speed at a sample is the
//! least-squares slope of `L` over the samples within `w` of it, `w` the larger of the interval
//! and [`SPEED_WINDOW`] (a crack advances a face at a time, so a shorter window sees the
//! lattice's steps, not the tip's speed; a centred difference over the same window reads up to
//! `dx / 2w` high or low).
//!
//! **Angle:** a straight line fitted to the centres of the crack's faces between `5` and `25 mm`
//! from the notch's tip (the first part of the path, docs/validation.md's Kalthoff-Winkler rows;
//! `crack.N.angle_window` sets other bounds) by total least squares (the principal axis of their
//! scatter), pointed away from the tip; the angle is the one between it and the notch's
//! direction (from `from` to `to`), in degrees.

use crate::cracks::Notch;
pub use crate::cracks::ANGLE_WINDOW;
use crate::dim::{embed, Tensor, Vector};
use crate::output::table::{Column, Table};
use serde::Serialize;
use std::collections::HashMap;

/// How near a cut face must be to the crack (in spacings) to join it.
pub const LINK: f64 = 2.5;

/// The shortest window of the speed's centred difference (s).
pub const SPEED_WINDOW: f64 = 2.0e-6;

/// What `summary.json` reports of the crack of one notch.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrackSummary {
    /// The notch (`crack.N`).
    pub notch: usize,
    /// Cut faces of the crack at the end.
    pub faces: usize,
    /// Time of its first cut (s), `null` where nothing was cut.
    pub first_cut_time: Option<f64>,
    /// Distance of its first cut face from the notch's tip (m).
    pub first_cut_distance: Option<f64>,
    /// Its tip at the end (reference position, m).
    pub tip: Vec<f64>,
    /// Its length at the end (m).
    pub length: f64,
    /// The largest speed of its tip (m/s).
    pub max_speed: f64,
    /// The bounds of the part its angle is fitted to (m from the notch's tip).
    pub angle_window: [f64; 2],
    /// The angle of its first part to the notch's direction (degrees), `null` where fewer
    /// than 3 faces lie within the window.
    pub angle: Option<f64>,
}

/// A cut face: its reference centre and cut time.
struct Cut<const D: usize> {
    centre: Vector<D>,
    time: f64,
}

/// The root of `a` in `parent`, halving the path.
fn root(parent: &mut [usize], mut a: usize) -> usize {
    while parent[a] != a {
        parent[a] = parent[parent[a]];
        a = parent[a];
    }
    a
}

/// The least-squares slope of the lengths of `path` against `times` (m/s; 0 for one sample).
fn slope<const D: usize>(times: &[f64], path: &[(f64, Vector<D>)]) -> f64 {
    let n = times.len() as f64;
    let (mt, ml) = (
        times.iter().sum::<f64>() / n,
        path.iter().map(|p| p.0).sum::<f64>() / n,
    );
    let (mut stl, mut stt) = (0.0, 0.0);
    for (t, p) in times.iter().zip(path) {
        stl += (t - mt) * (p.0 - ml);
        stt += (t - mt) * (t - mt);
    }
    if stt > 0.0 {
        stl / stt
    } else {
        0.0
    }
}

/// The crack of `notch` among `cuts` (sorted by cut time): its length at each of `samples`, and
/// the faces joined at the end.
fn trace<const D: usize>(
    notch: &Notch<D>,
    cuts: &[Cut<D>],
    spacing: f64,
    samples: &[f64],
) -> (Vec<(f64, Vector<D>)>, Vec<usize>) {
    let tip0 = notch.tip();
    let link = LINK * spacing;
    let cell =
        |x: &Vector<D>| -> [i64; D] { std::array::from_fn(|a| (x[a] / link).floor() as i64) };
    // Node `n` is face `n`, node `cuts.len()` the notch's tip; each root keeps its farthest face.
    let tip_node = cuts.len();
    let mut parent: Vec<usize> = (0..=cuts.len()).collect();
    let mut far: Vec<(f64, usize)> = (0..=cuts.len())
        .map(|n| match cuts.get(n) {
            Some(c) => ((c.centre - tip0).norm(), n),
            None => (-1.0, n),
        })
        .collect();
    let mut grid: HashMap<[i64; D], Vec<usize>> = HashMap::new();
    let join = |parent: &mut Vec<usize>, far: &mut Vec<(f64, usize)>, a: usize, b: usize| {
        let (ra, rb) = (root(parent, a), root(parent, b));
        if ra != rb {
            let (lo, hi) = (ra.min(rb), ra.max(rb));
            parent[hi] = lo;
            if far[hi].0 > far[lo].0 {
                far[lo] = far[hi];
            }
        }
    };
    let mut out = Vec::with_capacity(samples.len());
    let mut next = 0;
    for &t in samples {
        while next < cuts.len() && cuts[next].time <= t {
            let c = &cuts[next].centre;
            let home = cell(c);
            for m in 0..3usize.pow(D as u32) {
                let mut rest = m;
                let around: [i64; D] = std::array::from_fn(|a| {
                    let d = (rest % 3) as i64 - 1;
                    rest /= 3;
                    home[a] + d
                });
                for &o in grid.get(&around).map_or(&[][..], |v| v.as_slice()) {
                    if (cuts[o].centre - c).norm() <= link {
                        join(&mut parent, &mut far, next, o);
                    }
                }
            }
            if (c - tip0).norm() <= link {
                join(&mut parent, &mut far, next, tip_node);
            }
            grid.entry(home).or_default().push(next);
            next += 1;
        }
        let r = root(&mut parent, tip_node);
        let (length, face) = far[r];
        out.push(if length < 0.0 {
            (0.0, tip0)
        } else {
            (length, cuts[face].centre)
        });
    }
    let r = root(&mut parent, tip_node);
    let joined = (0..next).filter(|&n| root(&mut parent, n) == r).collect();
    (out, joined)
}

/// The angle of the faces `joined` of a crack within `window` of the notch's tip to the notch's
/// direction (degrees; module docs), `None` with fewer than 3 faces there.
fn angle<const D: usize>(
    notch: &Notch<D>,
    cuts: &[Cut<D>],
    joined: &[usize],
    window: [f64; 2],
) -> Option<f64> {
    let tip0 = notch.tip();
    let near: Vec<Vector<D>> = joined
        .iter()
        .map(|&n| cuts[n].centre)
        .filter(|c| (window[0]..=window[1]).contains(&(c - tip0).norm()))
        .collect();
    if near.len() < 3 {
        return None;
    }
    let mean = near.iter().fold(Vector::<D>::zeros(), |a, c| a + c) / near.len() as f64;
    let scatter = near.iter().fold(Tensor::<D>::zeros(), |a, c| {
        a + (c - mean) * (c - mean).transpose()
    });
    let eig = embed(&scatter, 0.0).symmetric_eigen();
    let best = (0..3)
        .max_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]))
        .unwrap_or(0);
    let axis = Vector::<D>::from_fn(|a, _| eig.eigenvectors[(a, best)]);
    let axis = if axis.dot(&(mean - tip0)) < 0.0 {
        -axis
    } else {
        axis
    };
    Some(
        axis.dot(&notch.direction())
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees(),
    )
}

/// The cracks of `notches` from the cut faces `words` (all ranks', `D + 1` words each:
/// centre, cut time), sampled every `interval` to `end`: `crack_tips.csv`'s table (`crack,time,
/// x,(y,z,)length,speed`, from the first sample with a cut face of the crack) and the
/// summaries. `windows` are the notches' angle windows.
pub fn crack_tips<const D: usize>(
    notches: &[Notch<D>],
    windows: &[[f64; 2]],
    words: &[f64],
    spacing: f64,
    interval: f64,
    end: f64,
) -> (Table, Vec<CrackSummary>) {
    let mut cuts: Vec<Cut<D>> = words
        .chunks_exact(D + 1)
        .map(|w| Cut {
            centre: Vector::<D>::from_fn(|a, _| w[a]),
            time: w[D],
        })
        .collect();
    cuts.sort_by(|a, b| {
        a.time.total_cmp(&b.time).then_with(|| {
            (0..D).fold(std::cmp::Ordering::Equal, |o, k| {
                o.then(a.centre[k].total_cmp(&b.centre[k]))
            })
        })
    });
    let n = if interval > 0.0 {
        (end / interval).floor() as usize
    } else {
        0
    };
    let mut samples: Vec<f64> = (1..=n).map(|k| k as f64 * interval).collect();
    // The end itself, unless the last sample is the end up to round-off.
    if samples.last().is_none_or(|&t| end - t > 1e-9 * interval) {
        samples.push(end);
    }
    let axes = ["x", "y", "z"];
    let mut header = vec!["crack".to_string(), "time".to_string()];
    header.extend(axes[..D].iter().map(|s| s.to_string()));
    header.extend(["length", "speed"].map(String::from));
    let (mut crack, mut time, mut length, mut speed) = (vec![], vec![], vec![], vec![]);
    let mut position: Vec<Vec<f64>> = vec![Vec::new(); D];
    let mut summaries = Vec::new();
    let span = (SPEED_WINDOW.max(interval) / interval.max(f64::MIN_POSITIVE)).ceil() as usize;
    for (k, notch) in notches.iter().enumerate() {
        let (path, joined) = trace(notch, &cuts, spacing, &samples);
        let mut max_speed: f64 = 0.0;
        let start = path.iter().position(|p| p.0 > 0.0).unwrap_or(path.len());
        for (s, &(l, tip)) in path.iter().enumerate().skip(start) {
            let (a, b) = (s.saturating_sub(span), (s + span).min(path.len() - 1));
            let v = slope(&samples[a..=b], &path[a..=b]);
            max_speed = max_speed.max(v);
            crack.push(k as i64);
            time.push(samples[s]);
            for (c, x) in position.iter_mut().zip(tip.iter()) {
                c.push(*x);
            }
            length.push(l);
            speed.push(v);
        }
        let first = joined
            .iter()
            .min_by(|&&a, &&b| cuts[a].time.total_cmp(&cuts[b].time));
        let window = windows.get(k).copied().unwrap_or(ANGLE_WINDOW);
        let (l, tip) = path.last().copied().unwrap_or((0.0, notch.tip()));
        summaries.push(CrackSummary {
            notch: k,
            faces: joined.len(),
            first_cut_time: first.map(|&f| cuts[f].time),
            first_cut_distance: first.map(|&f| (cuts[f].centre - notch.tip()).norm()),
            tip: tip.iter().copied().collect(),
            length: l,
            max_speed,
            angle_window: window,
            angle: angle(notch, &cuts, &joined, window),
        });
    }
    let mut columns = vec![Column::Integer(crack), Column::Real(time)];
    columns.extend(position.into_iter().map(Column::Real));
    columns.extend([Column::Real(length), Column::Real(speed)]);
    (Table { header, columns }, summaries)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight crack at 70 degrees from the tip of a notch along +x, a face every dx cut at
    /// 2 km/s, and a second crack elsewhere that never joins it.
    #[test]
    fn a_straight_crack_is_traced_timed_and_fitted() {
        let dx = 0.5e-3;
        let notch = Notch::<2> {
            origin: Vector::<2>::new(0.0, 25.0e-3),
            edges: vec![Vector::<2>::new(50.0e-3, 0.0)],
        };
        let theta = 70f64.to_radians();
        let dir = Vector::<2>::new(theta.cos(), theta.sin());
        let mut words = Vec::new();
        for k in 1..=60 {
            let r = k as f64 * dx;
            let c = notch.tip() + dir * r;
            words.extend([c[0], c[1], 10.0e-6 + r / 2000.0]);
        }
        words.extend([10.0e-3, 80.0e-3, 5.0e-6]);
        let (table, summary) = crack_tips(&[notch], &[ANGLE_WINDOW], &words, dx, 0.5e-6, 40.0e-6);
        let s = &summary[0];
        assert_eq!(s.faces, 60);
        assert!((s.first_cut_distance.unwrap() - dx).abs() < 1e-12);
        assert!((s.first_cut_time.unwrap() - (10.0e-6 + dx / 2000.0)).abs() < 1e-15);
        assert!((s.length - 60.0 * dx).abs() < 1e-12);
        assert!((s.angle.unwrap() - 70.0).abs() < 1e-9, "{:?}", s.angle);
        // The tip runs at 2 km/s while it runs.
        assert!(
            (s.max_speed - 2000.0).abs() < 0.1 * 2000.0,
            "{}",
            s.max_speed
        );
        let speeds = table.reals("speed").unwrap();
        let times = table.reals("time").unwrap();
        let mid = times.iter().position(|&t| t >= 20.0e-6).unwrap();
        assert!(
            (speeds[mid] - 2000.0).abs() < 0.05 * 2000.0,
            "{}",
            speeds[mid]
        );
        assert!(table
            .reals("length")
            .unwrap()
            .windows(2)
            .all(|w| w[1] >= w[0]));
    }

    #[test]
    fn a_notch_with_nothing_cut_has_no_rows() {
        let notch = Notch::<2> {
            origin: Vector::<2>::new(0.0, 0.0),
            edges: vec![Vector::<2>::new(1.0e-3, 0.0)],
        };
        let (table, summary) = crack_tips(&[notch], &[ANGLE_WINDOW], &[], 1e-4, 1e-7, 1e-6);
        assert_eq!(table.rows(), 0);
        assert_eq!(summary[0].faces, 0);
        assert!(summary[0].angle.is_none() && summary[0].first_cut_time.is_none());
    }
}
