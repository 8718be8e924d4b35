//! The simple-cubic reference lattice shared by all bodies.
//!
//! Particles sit at cell centres `X = origin + R (m + 1/2) dx` for integer vectors `m`, with
//! `R` the rotation of the lattice relative to the case's frame (`discretisation.
//! lattice_rotation`; the identity by default). On the unturned lattice every body's box must be
//! aligned with the lattice (its faces on lattice planes), so that bodies that touch form one
//! continuous lattice and a lattice plane normal to x can be a contact or crack plane. On a
//! turned lattice the bodies stay boxes in the case's frame, and a particle belongs to the box
//! its site falls in (boxes are half-open, `[min, max)`, so a site on a shared face belongs to
//! exactly one body).

use crate::dim::{Tensor, Vector};

/// The lattice: spacing, origin, rotation and the layers along x.
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice<const D: usize> {
    /// Particle spacing `dx` (m).
    pub spacing: f64,
    /// Corner of the lattice (the smallest box corner over all bodies) (m).
    pub origin: Vector<D>,
    /// Number of layers along x (bins of width `dx` along x on a turned lattice).
    pub layers: usize,
    /// Rotation `R` from the lattice's axes to the case's frame (the identity if unturned).
    pub rotation: Tensor<D>,
}

impl<const D: usize> Lattice<D> {
    /// Whether the lattice is turned relative to the case's frame.
    pub fn is_turned(&self) -> bool {
        self.rotation != Tensor::<D>::identity()
    }

    /// The integer lattice offset `o` of a reference separation `x0_ij = R o dx`, if it is one
    /// to `1e-9` of the spacing.
    pub fn offset_of(&self, x0_ij: &Vector<D>) -> Option<[i64; D]> {
        let s = self.rotation.transpose() * x0_ij / self.spacing;
        let o: [i64; D] = std::array::from_fn(|a| s[a].round() as i64);
        (0..D)
            .all(|a| (s[a] - o[a] as f64).abs() <= 1e-9)
            .then_some(o)
    }

    /// The shortest translation along the case's axis `axis` that maps the lattice onto itself
    /// (m), if there is one of at most 1000 spacings: the smallest `L` with
    /// `L R^T e_axis / dx` an integer vector (to 1e-9).
    pub fn period(&self, axis: usize) -> Option<f64> {
        let u = self.rotation.transpose().column(axis).into_owned();
        let b = (0..D).max_by(|&a, &c| u[a].abs().total_cmp(&u[c].abs()))?;
        (1..=1000).find_map(|q| {
            let l = q as f64 / u[b].abs();
            (0..D)
                .all(|a| (l * u[a] - (l * u[a]).round()).abs() <= 1e-9)
                .then_some(l * self.spacing)
        })
    }

    /// The separation `R o dx` of an integer lattice offset `o` (m).
    pub fn separation(&self, o: &[i64; D]) -> Vector<D> {
        self.rotation * Vector::<D>::from_fn(|a, _| o[a] as f64) * self.spacing
    }

    /// The x position of the lattice plane between layer `k` and layer `k + 1` (m).
    pub fn plane_position(&self, k: usize) -> f64 {
        self.origin[0] + (k + 1) as f64 * self.spacing
    }

    /// Layer index of a reference position (x only).
    pub fn layer_of(&self, x: f64) -> usize {
        (((x - self.origin[0]) / self.spacing).floor().max(0.0) as usize)
            .min(self.layers.max(1) - 1)
    }

    /// Number of lattice cells `n` on `(lo, hi)` along an axis, if `hi - lo` is a positive
    /// multiple of the spacing (relative tolerance 1e-6) and `lo` lies on a lattice plane.
    pub fn cells(&self, axis: usize, lo: f64, hi: f64) -> Option<usize> {
        let n = (hi - lo) / self.spacing;
        let shift = (lo - self.origin[axis]) / self.spacing;
        let aligned = |v: f64| (v - v.round()).abs() < 1e-6 * v.abs().max(1.0);
        if n.round() >= 1.0 && aligned(n) && aligned(shift) {
            Some(n.round() as usize)
        } else {
            None
        }
    }
}

/// The spacings nearest `dx` below and above it that divide every one of `lengths` (m; the
/// extents of the boxes and their offsets from the lattice origin, zeros ignored) a whole number
/// of times, round ones first: `dx` itself where it divides them; else of the divisors `G/n` of
/// the common divisor `G` of the lengths (found on a grid of 1e-12 m, 1 pm) within a factor of 2
/// of `dx`, the nearest with at most two significant digits (2.5e-6, not 2.994012e-6), else
/// with three, else the nearest `G/n` (`n = ceil(G/dx)` and `floor(G/dx)`). A round spacing is
/// the nearest `f64` of its decimal. `None` where no length is positive, or where the lengths
/// share no divisor above 1 nm (they are not commensurate).
pub fn dividing_spacings(lengths: &[f64], dx: f64) -> Option<(f64, Option<f64>)> {
    fn gcd(a: u128, b: u128) -> u128 {
        if b == 0 {
            a
        } else {
            gcd(b, a % b)
        }
    }
    let g_pm = lengths
        .iter()
        .map(|l| (l.abs() * 1e12).round() as u128)
        .filter(|&n| n > 0)
        .fold(0u128, gcd);
    if g_pm < 1000 {
        return None;
    }
    let g = g_pm as f64 * 1e-12;
    let n = (g / dx).ceil().max(1.0);
    if (g / dx - (g / dx).round()).abs() <= 1e-9 * (g / dx) {
        let above = round_divisor(g_pm, dx, false).or_else(|| {
            let m = (g / dx).round();
            (m > 1.0).then(|| g / (m - 1.0))
        });
        return Some((dx, above.filter(|&a| a > dx)));
    }
    let below = round_divisor(g_pm, dx, true).unwrap_or(g / n);
    let above = round_divisor(g_pm, dx, false)
        .or_else(|| (n > 1.0).then(|| g / (n - 1.0)))
        .filter(|&a| a > dx);
    Some((below, above))
}

/// The divisor of `g_pm` (pm) with at most two, else three, significant digits nearest `dx`
/// (m), below it (`below`) or above it, within a factor of 2; as the nearest `f64` of its
/// decimal.
fn round_divisor(g_pm: u128, dx: f64, below: bool) -> Option<f64> {
    let in_range = |v: f64| {
        if below {
            v < dx && v >= 0.5 * dx
        } else {
            v > dx && v <= 2.0 * dx
        }
    };
    (2..=3).find_map(|digits: i32| {
        // Candidates m 10^e with m < 10^digits over the decades of dx/2 to 2 dx.
        let top = (2.0 * dx).log10().floor() as i32;
        let mut best: Option<f64> = None;
        for e in (top - digits)..=top {
            // The candidate in pm must be a whole number to divide g exactly.
            let Some(scale) = u32::try_from(e + 12)
                .ok()
                .and_then(|p| 10u128.checked_pow(p))
            else {
                continue;
            };
            for m in 1..10u128.pow(digits as u32) {
                let pm = m * scale;
                let v: f64 = format!("{m}e{e}").parse().ok()?;
                if in_range(v)
                    && g_pm % pm == 0
                    && best.is_none_or(|b| (v - dx).abs() < (b - dx).abs())
                {
                    best = Some(v);
                }
            }
        }
        best
    })
}

/// A spacing as people write it: the shortest decimal of at most 7 significant digits that is
/// the same `f64` (`2.5e-6`), else 7 digits (`2.994012e-6`).
pub fn format_spacing(dx: f64) -> String {
    (0..7)
        .map(|p| format!("{dx:.p$e}"))
        .find(|s| s.parse::<f64>() == Ok(dx))
        .unwrap_or_else(|| format!("{dx:.6e}"))
}

/// The hint of a box that is not a whole number of spacings: the nearest spacings that divide
/// every body ([`dividing_spacings`]), or nothing where there are none.
pub fn dividing_hint(lengths: &[f64], dx: f64) -> String {
    match dividing_spacings(lengths, dx) {
        Some((below, Some(above))) => format!(
            "; the nearest spacings that divide every body are {} and {} m",
            format_spacing(below),
            format_spacing(above)
        ),
        Some((below, None)) => format!(
            "; the nearest spacing below it that divides every body is {} m",
            format_spacing(below)
        ),
        None => String::new(),
    }
}

/// Reference positions of the sites of a turned lattice that fall in the box `[lo, hi)`, in
/// the order of their integer coordinates (first axis slowest).
pub fn fill_box_turned<const D: usize>(
    lattice: &Lattice<D>,
    lo: &Vector<D>,
    hi: &Vector<D>,
) -> Vec<Vector<D>> {
    let dx = lattice.spacing;
    let to_lattice = |x: &Vector<D>| lattice.rotation.transpose() * (x - lattice.origin) / dx;
    // The integer range of the box's corners in lattice coordinates bounds its sites.
    let mut m_lo = [i64::MAX; D];
    let mut m_hi = [i64::MIN; D];
    for corner in 0..(1usize << D) {
        let c = Vector::<D>::from_fn(|a, _| if corner >> a & 1 == 1 { hi[a] } else { lo[a] });
        let u = to_lattice(&c);
        for a in 0..D {
            m_lo[a] = m_lo[a].min((u[a] - 0.5).floor() as i64 - 1);
            m_hi[a] = m_hi[a].max((u[a] - 0.5).ceil() as i64 + 1);
        }
    }
    // A site within round-off of a face belongs to the box above it.
    let tol = 1e-9 * dx;
    let inside = |x: &Vector<D>| (0..D).all(|a| x[a] >= lo[a] - tol && x[a] < hi[a] - tol);
    integer_points(m_lo, m_hi)
        .map(|m| {
            lattice.origin + lattice.rotation * Vector::<D>::from_fn(|a, _| m[a] as f64 + 0.5) * dx
        })
        .filter(|site| inside(site))
        .collect()
}

/// Every integer point `m` with `lo[a] <= m[a] <= hi[a]` on each axis, the last axis fastest
/// (none where some `lo[a] > hi[a]`).
pub fn integer_points<const D: usize>(
    lo: [i64; D],
    hi: [i64; D],
) -> impl Iterator<Item = [i64; D]> {
    let first = (0..D).all(|a| lo[a] <= hi[a]).then_some(lo);
    std::iter::successors(first, move |&m| {
        // Odometer increment.
        let mut m = m;
        for a in (0..D).rev() {
            m[a] += 1;
            if m[a] <= hi[a] {
                return Some(m);
            }
            m[a] = lo[a];
        }
        None
    })
}

/// Reference positions of a box `(lo, hi)` filled with the lattice, x slowest. The box must be
/// aligned (see [`Lattice::cells`]); `counts(a)` is the number of cells along axis `a`.
pub fn fill_box<const D: usize>(
    lo: &Vector<D>,
    counts: [usize; D],
    spacing: f64,
) -> Vec<Vector<D>> {
    let total: usize = counts.iter().product();
    let mut out = Vec::with_capacity(total);
    let mut idx = [0usize; D];
    for _ in 0..total {
        out.push(Vector::<D>::from_fn(|a, _| {
            lo[a] + (idx[a] as f64 + 0.5) * spacing
        }));
        // Odometer increment, last axis fastest.
        for a in (0..D).rev() {
            idx[a] += 1;
            if idx[a] < counts[a] {
                break;
            }
            idx[a] = 0;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_dividing_spacings_are_round_and_divide_every_length() {
        // 2.5, 5 and 12 mm share 0.5 mm: around 3 um the round divisors are 2.5 um
        // (0.5 mm / 200) and 4 um (/ 125), where the nearest are 0.5 mm / 167 and / 166.
        let lengths = [2.5e-3, 5e-3, 12e-3, 2.5e-3, 7.5e-3];
        assert_eq!(
            dividing_spacings(&lengths, 3e-6),
            Some((2.5e-6, Some(4e-6)))
        );
        assert_eq!(
            dividing_hint(&lengths, 3e-6),
            "; the nearest spacings that divide every body are 2.5e-6 and 4e-6 m"
        );
        // A spacing that divides is kept; above it the nearest with two digits is 10 um
        // (6.25 um, nearer, has three).
        assert_eq!(dividing_spacings(&lengths, 5e-6), Some((5e-6, Some(1e-5))));
        // Without a round divisor near dx, the nearest G/n: 2.333333 and 4.666666 um share
        // G = 2.333333 um; around 1 um lie G/3 and G/2.
        let g = 2.333333e-6;
        let (below, above) = dividing_spacings(&[g, 2.0 * g], 1e-6).unwrap();
        assert!((below - g / 3.0).abs() < 1e-18, "{below}");
        assert!((above.unwrap() - g / 2.0).abs() < 1e-18, "{above:?}");
        assert_eq!(format_spacing(g / 3.0), "7.777777e-7");
        let (below, above) = dividing_spacings(&[1e-3], 2e-3).unwrap();
        assert_eq!((below, above), (1e-3, None));
        assert_eq!(dividing_spacings(&[0.0], 1e-6), None);
        for (dx, l) in [(3e-6, &lengths[..]), (7e-7, &[1e-3, 3.3e-3][..])] {
            let (b, a) = dividing_spacings(l, dx).unwrap();
            for v in std::iter::once(b).chain(a) {
                for len in l {
                    let n = len / v;
                    assert!(
                        (n - n.round()).abs() < 1e-6 * n,
                        "{v} does not divide {len}"
                    );
                }
            }
        }
    }

    #[test]
    fn fills_cell_centres_x_slowest() {
        let p = fill_box(&Vector::<2>::new(0.0, 0.0), [2, 3], 1.0);
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], Vector::<2>::new(0.5, 0.5));
        assert_eq!(p[1], Vector::<2>::new(0.5, 1.5));
        assert_eq!(p[3], Vector::<2>::new(1.5, 0.5));
    }

    #[test]
    fn a_turned_lattice_fills_a_box_with_its_density() {
        let theta = 0.5f64.atan();
        let (c, s) = (theta.cos(), theta.sin());
        let l = Lattice::<2> {
            spacing: 1.0,
            origin: Vector::<2>::zeros(),
            layers: 0,
            rotation: Tensor::<2>::new(c, -s, s, c),
        };
        let hi = Vector::<2>::new(40.0, 5.0 * 5f64.sqrt());
        let p = fill_box_turned(&l, &Vector::<2>::zeros(), &hi);
        // One site per cell of area dx^2: the box area to within its perimeter.
        let area = hi[0] * hi[1];
        assert!(
            (p.len() as f64 - area).abs() < 2.0 * (hi[0] + hi[1]),
            "{}",
            p.len()
        );
        for x in &p {
            assert!(x[0] >= 0.0 && x[0] < hi[0] && x[1] >= 0.0 && x[1] < hi[1]);
            let o = l
                .offset_of(&(x - p[0]))
                .expect("every site is on the lattice");
            assert!((l.separation(&o) - (x - p[0])).norm() < 1e-12);
        }
    }

    #[test]
    fn alignment_is_checked() {
        let l = Lattice::<1> {
            spacing: 1e-5,
            origin: Vector::<1>::new(-2.5e-3),
            layers: 0,
            rotation: Tensor::<1>::identity(),
        };
        assert_eq!(l.cells(0, 0.0, 5e-3), Some(500));
        assert_eq!(l.cells(0, 0.0, 5.000_5e-3), None);
        assert_eq!(l.cells(0, 3e-6, 5e-3), None);
    }
}
