//! Lagrangian gauges: what a gauge embedded in the material at a reference point reads.
//!
//! * `stress_xx` is the **normal traction across the lattice plane** through the gauge point:
//!   the sum of the pair stress forces of the bonds that cross the plane (and have an end in the
//!   gauge's body), per unit area. This is what a thin foil gauge measures, it is exact by
//!   momentum balance, and it is continuous across an interface, so a gauge in the PMMA at the
//!   Cu/PMMA interface reads the stress the PMMA carries there, not a one-sided or smeared
//!   particle value. Between two lattice planes the tractions of both are interpolated linearly.
//! * Every other quantity is the mean over the gauge body's particles of a lattice layer,
//!   interpolated linearly between the two layers around the gauge point (and taken from the
//!   body's outermost layer when the point lies within half a spacing of its face).
//!
//! * `free_surface_velocity` is what a VISAR or PDV probe on a free face reads: the mean
//!   velocity, along the face's outward normal, of the face's **surface particles**. The face is
//!   the face of the gauge's body normal to x nearest the gauge point (the gauge point lies on
//!   it); its outward normal is `+x` for the body's face at its largest x (the back face of a
//!   target hit from the left) and `-x` for the other. The surface particles are the body's
//!   particles whose reference distance from the face is less than one spacing: on the
//!   unturned lattice exactly the outermost layer (centres `dx/2` inside the face), on a turned
//!   lattice the band one spacing thick, which holds the same number of particles per unit area.
//! * `interface_velocity` is what a velocimeter sees through a window bonded to the body: the
//!   velocity of the bonded interface along the outward normal of the gauge body's face (from the
//!   sample into the window, positive when the interface moves towards the probe). It is the
//!   mean of the two bands one spacing thick on either side of the interface (the sample's and
//!   the window's), i.e. the linear interpolation of the two layer velocities to the interface
//!   plane. It is the material velocity: the refractive-index correction of an apparent window
//!   velocity is the experimenter's, not applied here.
//!
//! In 2D and 3D a gauge averages over the body's cross-section, as a gauge package as wide as
//! the column would, unless it has a `region = { radius = r }`: then only the particles (and,
//! for `stress_xx`, the crossing points of the pairs with the gauge plane) whose lateral
//! reference coordinates lie within `r` of the gauge point count (2D: `|y - y_g| <= r`; 3D: the
//! disc `(y - y_g)^2 + (z - z_g)^2 <= r^2`), the central spot of a plate that a probe or a
//! small gauge sees.

use crate::diagnostics::Probe;
use crate::dim::Vector;
use crate::kernel::Kernel;
use crate::model::Body;
use serde::{Deserialize, Serialize};

/// What a gauge records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Longitudinal stress (Pa, tension positive).
    StressXx,
    /// Velocity along x (m/s).
    VelocityX,
    /// Velocity along y (m/s) (2D, 3D).
    VelocityY,
    /// Velocity along z (m/s) (3D).
    VelocityZ,
    /// Pressure from the equation of state (Pa, compression positive).
    Pressure,
    /// Density (kg/m^3).
    Density,
    /// Equivalent plastic strain (-).
    PlasticStrain,
    /// Mean outward normal velocity of the surface particles of a free face (m/s).
    FreeSurfaceVelocity,
    /// Velocity of a bonded interface along the outward normal of the gauge body's face, into
    /// the window (m/s).
    InterfaceVelocity,
}

impl Quantity {
    /// Name as in the case file.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::StressXx => "stress_xx",
            Quantity::VelocityX => "velocity_x",
            Quantity::VelocityY => "velocity_y",
            Quantity::VelocityZ => "velocity_z",
            Quantity::Pressure => "pressure",
            Quantity::Density => "density",
            Quantity::PlasticStrain => "plastic_strain",
            Quantity::FreeSurfaceVelocity => "free_surface_velocity",
            Quantity::InterfaceVelocity => "interface_velocity",
        }
    }

    /// Whether the quantity is a velocity (m/s; `gauges_velocity.png`).
    pub fn is_velocity(self) -> bool {
        matches!(
            self,
            Quantity::VelocityX
                | Quantity::VelocityY
                | Quantity::VelocityZ
                | Quantity::FreeSurfaceVelocity
                | Quantity::InterfaceVelocity
        )
    }

    /// Whether the quantity is read on a face of the gauge's body (velocimetry).
    pub fn on_face(self) -> bool {
        matches!(
            self,
            Quantity::FreeSurfaceVelocity | Quantity::InterfaceVelocity
        )
    }
}

/// A gauge: a reference point in a body and a quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct Gauge<const D: usize> {
    /// Name (the column of `gauges.csv`).
    pub name: String,
    /// Reference position (m).
    pub position: Vector<D>,
    /// Index of the body the gauge sits in.
    pub body: usize,
    /// What it records.
    pub quantity: Quantity,
    /// Radius `r` of the lateral spot it averages over (m); `None` = the whole cross-section.
    pub region: Option<f64>,
}

impl<const D: usize> Gauge<D> {
    /// Whether the reference point `x0` lies in the gauge's lateral spot (always without a
    /// region): `sum_{a >= 1} (x0_a - X_g,a)^2 <= r^2`.
    fn in_spot(&self, x0: &Vector<D>) -> bool {
        self.region.is_none_or(|r| {
            let d2: f64 = (1..D).map(|a| (x0[a] - self.position[a]).powi(2)).sum();
            d2 <= r * r * (1.0 + 1e-12)
        })
    }
}

/// The layer whose particles a gauge reads (over several ranks its owner reads it): the
/// layer of the gauge point, or of its face for velocimetry.
fn gauge_layer<const D: usize>(p: &Probe<D>, g: &Gauge<D>) -> usize {
    let x = if g.quantity.on_face() {
        face(p.model.bodies(), g).0
    } else {
        g.position[0]
    };
    p.topology.lattice().layer_of(x)
}

/// `value` of the rank that owns the layer gauge `g` reads, on every rank (collective);
/// `value` itself in one process.
fn read_by_gauge_owner<const D: usize>(
    p: &Probe<D>,
    g: &Gauge<D>,
    value: impl FnOnce() -> f64,
) -> f64 {
    match p.halo.domain() {
        None => value(),
        Some(d) => {
            let mine = d.owns_layer(gauge_layer(p, g));
            let v = if mine { value() } else { f64::NAN };
            d.pick(&[v], &[mine])[0]
        }
    }
}

/// Current readings of the gauges (SI units), collective over ranks.
pub fn values<const D: usize>(p: &Probe<D>, gauges: &[Gauge<D>]) -> Vec<f64> {
    match p.halo.domain() {
        None => gauges.iter().map(|g| value(p, g)).collect(),
        Some(d) => {
            let mine: Vec<bool> = gauges
                .iter()
                .map(|g| d.owns_layer(gauge_layer(p, g)))
                .collect();
            let values: Vec<f64> = gauges
                .iter()
                .zip(&mine)
                .map(|(g, &m)| if m { value(p, g) } else { f64::NAN })
                .collect();
            d.pick(&values, &mine)
        }
    }
}

/// Current reading of a gauge (SI units), of this process's particles (see
/// [`values`] for a decomposed simulation).
pub fn value<const D: usize>(p: &Probe<D>, g: &Gauge<D>) -> f64 {
    let lattice = p.topology.lattice();
    let dx = lattice.spacing;
    let u = (g.position[0] - lattice.origin[0]) / dx;
    match g.quantity {
        Quantity::StressXx if lattice.is_turned() || g.region.is_some() => traction_across(p, g),
        Quantity::FreeSurfaceVelocity | Quantity::InterfaceVelocity => face_velocity(p, g).0,
        Quantity::StressXx => {
            // Plane k lies at u = k + 1.
            let planes = p.topology.planes();
            if planes == 0 {
                return 0.0;
            }
            let at = (u - 1.0).clamp(0.0, (planes - 1) as f64);
            let k0 = at.floor() as usize;
            let frac = at - k0 as f64;
            let t0 = plane_traction(p, k0, g.body);
            if frac < 1e-9 || k0 + 1 >= planes {
                t0
            } else {
                (1.0 - frac) * t0 + frac * plane_traction(p, k0 + 1, g.body)
            }
        }
        q => {
            let Some((first, last)) = body_layers(p, g.body) else {
                return f64::NAN;
            };
            let c = (u - 0.5).clamp(first as f64, last as f64);
            let l0 = c.floor() as usize;
            let frac = c - l0 as f64;
            let v0 = layer_mean(p, l0, g.body, q);
            if frac < 1e-9 || l0 + 1 > last {
                v0
            } else {
                (1.0 - frac) * v0 + frac * layer_mean(p, l0 + 1, g.body, q)
            }
        }
    }
}

/// Normal traction across plane `k` through bonds with an end in `body`, per unit area of
/// the body's cross-section there.
fn plane_traction<const D: usize>(p: &Probe<D>, k: usize, body: usize) -> f64 {
    let b = body as u16;
    let r = &p.particles.reference;
    let count = |l: usize| p.topology.layer(l).filter(|&i| r.body[i] == b).count();
    let n = count(k).max(count(k + 1));
    if n == 0 {
        return 0.0;
    }
    let area = n as f64 * p.topology.spacing().powi(D as i32 - 1);
    p.topology
        .plane_traction(r, k, &p.particles.deformation.pk, Some(b), area)
}

/// Normal traction across the plane `X = x` of the case's frame through the gauge (Pa,
/// tension positive): the x component of the pair stress forces of the pairs whose
/// reference segment crosses it (`X_i < x <= X_j`, each pair once, an end in the gauge's
/// body), over the body's lateral cross-section. On a turned lattice no lattice plane lies
/// along the gauge plane, and this is the traction a foil gauge across the column reads.
///
/// With a `region`, only the pairs whose crossing point `X_i + t (X_j - X_i)`,
/// `t = (x - X_i)/(X_j - X_i)`, lies in the spot count, over the area of the spot within
/// the body's cross-section ([`spot_area`]). The crossing point may lie beyond a symmetry
/// plane (a pair to a ghost): it then stands for its mirror pair, which starts at a ghost
/// and is not summed, so a spot centred on a symmetry plane is exact.
fn traction_across<const D: usize>(p: &Probe<D>, g: &Gauge<D>) -> f64 {
    let x = g.position[0];
    let r = &p.particles.reference;
    let pk = &p.particles.deformation.pk;
    let b = g.body as u16;
    let t = p.topology;
    let (bonds, kernels, lattice) = (t.bonds(), t.kernels(), t.lattice());
    let reach = Kernel::SUPPORT * t.h();
    let lo = lattice.layer_of(x - reach);
    let hi = lattice.layer_of(x);
    let mut sum = 0.0;
    for i in t.layers_range(lo, hi) {
        if r.x0[i][0] >= x {
            continue;
        }
        for k in bonds.row(i) {
            let j = bonds.neighbour[k] as usize;
            if r.x0[j][0] < x || (r.body[i] != b && r.body[j] != b) {
                continue;
            }
            if g.region.is_some() {
                let t = (x - r.x0[i][0]) / (r.x0[j][0] - r.x0[i][0]);
                if !g.in_spot(&(r.x0[i] + (r.x0[j] - r.x0[i]) * t)) {
                    continue;
                }
            }
            let gw = kernels.bond(k, &r.x0, i, j).grad_w0;
            let f: Vector<D> = (pk[i] + pk[j]) * gw * (r.volume0[i] * r.volume0[j]);
            sum += f[0];
        }
    }
    let body = &p.model.bodies()[g.body];
    let area = match g.region {
        None => (1..D).map(|a| body.hi[a] - body.lo[a]).product(),
        Some(radius) => spot_area::<D>(&g.position, radius, &body.lo, &body.hi),
    };
    sum / area
}

/// The face of the gauge's body normal to x nearest the gauge point: its x (m) and the x
/// component of its outward normal (`-1` at the body's smallest x, `+1` at its largest).
pub fn face<const D: usize>(bodies: &[Body], g: &Gauge<D>) -> (f64, f64) {
    let body = &bodies[g.body];
    let (lo, hi) = (body.lo[0], body.hi[0]);
    if (g.position[0] - lo).abs() <= (g.position[0] - hi).abs() {
        (lo, -1.0)
    } else {
        (hi, 1.0)
    }
}

/// Velocimetry: the mean of `n . v` over the surface particles of the gauge's face (module
/// documentation), and how many particles that mean is over. `interface_velocity` averages
/// the sample's band and the window's band, each with weight 1/2. NaN without particles.
fn face_velocity<const D: usize>(p: &Probe<D>, g: &Gauge<D>) -> (f64, usize) {
    let (face, normal) = face(p.model.bodies(), g);
    let lattice = p.topology.lattice();
    let dx = lattice.spacing;
    let r = &p.particles.reference;
    let v = &p.particles.motion.v;
    let b = g.body as u16;
    let lo = lattice.layer_of(face - dx);
    let hi = lattice.layer_of(face + dx);
    // (sum, count) of the sample's band and of the band across the face.
    let (mut inner, mut outer) = ((0.0, 0usize), (0.0, 0usize));
    for i in p.topology.layers_range(lo, hi) {
        let d = (r.x0[i][0] - face) * normal;
        if d.abs() >= dx * (1.0 - 1e-9) || !g.in_spot(&r.x0[i]) {
            continue;
        }
        let side = if r.body[i] == b && d < 0.0 {
            &mut inner
        } else if r.body[i] != b && d > 0.0 {
            &mut outer
        } else {
            continue;
        };
        side.0 += normal * v[i][0];
        side.1 += 1;
    }
    let mean = |(s, n): (f64, usize)| if n == 0 { f64::NAN } else { s / n as f64 };
    match g.quantity {
        Quantity::InterfaceVelocity => (0.5 * (mean(inner) + mean(outer)), inner.1.min(outer.1)),
        _ => (mean(inner), inner.1),
    }
}

/// How many particles a velocimetry gauge averages over (0 means the gauge reads nothing:
/// its spot holds no surface particle, or an interface gauge has no window across its
/// face); `None` for the other quantities.
pub fn particles<const D: usize>(p: &Probe<D>, g: &Gauge<D>) -> Option<usize> {
    g.quantity
        .on_face()
        .then(|| read_by_gauge_owner(p, g, || face_velocity(p, g).1 as f64) as usize)
}

/// First and last layer that hold particles of `body`.
fn body_layers<const D: usize>(p: &Probe<D>, body: usize) -> Option<(usize, usize)> {
    if let Some(d) = p.halo.domain() {
        return d.body_layers.get(body).copied().flatten();
    }
    let r = &p.particles.reference;
    let b = body as u16;
    let real = p.halo.real();
    let first = (0..real).find(|&i| r.body[i] == b)?;
    let last = (0..real).rev().find(|&i| r.body[i] == b)?;
    Some((r.layer[first] as usize, r.layer[last] as usize))
}

fn layer_mean<const D: usize>(probe: &Probe<D>, l: usize, body: usize, q: Quantity) -> f64 {
    let p = probe.particles;
    let mut sum = 0.0;
    let mut n = 0usize;
    for i in probe.topology.layer(l) {
        if p.reference.body[i] as usize != body {
            continue;
        }
        let v = &p.motion.v[i];
        sum += match q {
            Quantity::VelocityX => v[0],
            Quantity::VelocityY => {
                if D > 1 {
                    v[1]
                } else {
                    0.0
                }
            }
            Quantity::VelocityZ => {
                if D > 2 {
                    v[2]
                } else {
                    0.0
                }
            }
            Quantity::Pressure => p.thermo.state[i].pressure,
            Quantity::Density => {
                let rho0 = probe.model.materials()[p.reference.material[i] as usize].density;
                rho0 / crate::dim::det(&p.deformation.f[i])
            }
            Quantity::PlasticStrain => p.thermo.state[i].plastic_strain,
            Quantity::StressXx | Quantity::FreeSurfaceVelocity | Quantity::InterfaceVelocity => {
                p.thermo.stress[i][(0, 0)]
            }
        };
        n += 1;
    }
    if n == 0 {
        f64::NAN
    } else {
        sum / n as f64
    }
}

/// Area of the gauge spot of radius `r` about `centre` within the lateral cross-section
/// `[lo, hi]` of a body (m^(D-1); 1D: 1): 2D the length of `[y_g - r, y_g + r] ∩ [lo, hi]`;
/// 3D the area of the disc within the rectangle, `∫ |[z_g - s(y), z_g + s(y)] ∩ [lo_z, hi_z]| dy`
/// with `s(y) = sqrt(r^2 - (y - y_g)^2)`, by the midpoint rule on 4096 strips after the
/// substitution `y = y_g + r sin(theta)` (no square-root end singularity; relative error below
/// 1e-6).
pub fn spot_area<const D: usize>(centre: &Vector<D>, r: f64, lo: &[f64], hi: &[f64]) -> f64 {
    let clip = |a: f64, b: f64, axis: usize| (b.min(hi[axis]) - a.max(lo[axis])).max(0.0);
    match D {
        1 => 1.0,
        2 => clip(centre[1] - r, centre[1] + r, 1),
        _ => {
            const STRIPS: usize = 4096;
            let dtheta = std::f64::consts::PI / STRIPS as f64;
            (0..STRIPS)
                .map(|k| {
                    let theta = -std::f64::consts::FRAC_PI_2 + (k as f64 + 0.5) * dtheta;
                    let y = centre[1] + r * theta.sin();
                    if y < lo[1] || y > hi[1] {
                        return 0.0;
                    }
                    let s = r * theta.cos();
                    clip(centre[2] - s, centre[2] + s, 2) * r * theta.cos() * dtheta
                })
                .sum()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spot_areas_are_the_clipped_interval_and_disc() {
        let c2 = Vector::<2>::new(0.0, 1.0);
        assert_eq!(spot_area::<2>(&c2, 0.5, &[0.0, 0.0], &[1.0, 3.0]), 1.0);
        assert_eq!(spot_area::<2>(&c2, 2.0, &[0.0, 0.0], &[1.0, 3.0]), 3.0);
        let c3 = Vector::<3>::new(0.0, 0.0, 0.0);
        let pi = std::f64::consts::PI;
        let whole = spot_area::<3>(&c3, 1.0, &[0.0, -2.0, -2.0], &[1.0, 2.0, 2.0]);
        assert!((whole / pi - 1.0).abs() < 1e-6, "{whole}");
        // The quarter of the disc at the corner of the cross-section (two symmetry planes).
        let quarter = spot_area::<3>(&c3, 1.0, &[0.0, 0.0, 0.0], &[1.0, 2.0, 2.0]);
        assert!((quarter / (pi / 4.0) - 1.0).abs() < 1e-6, "{quarter}");
        // Cut by z = 0.5: the circular segment above it is (pi/3 - sqrt(3)/4) r^2.
        let cut = spot_area::<3>(&c3, 1.0, &[0.0, -2.0, -2.0], &[1.0, 2.0, 0.5]);
        let segment = pi / 3.0 - 3f64.sqrt() / 4.0;
        assert!(((pi - cut) / segment - 1.0).abs() < 1e-5, "{cut}");
    }
}
