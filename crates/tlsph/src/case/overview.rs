//! What `tlsph check` prints of a built case, as data ([`Overview`]) and as its lines
//! ([`Overview::describe`]): the particles and bonds, the bodies, the velocity boundaries, what
//! can open, the memory estimate, the gauges and the time steps. The Python module's `Case.check()` returns the same
//! data (docs/python.md).

use super::build::{Prepared, PreparedCase};
use crate::cracks::{Cracks, FaceKind};
use crate::planes::{PlaneKind, Planes};
use crate::simulation::Simulation;
use serde::Serialize;

/// A built case, as `tlsph check` describes it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Overview {
    /// The case's title (empty where it has none).
    pub title: String,
    /// 1, 2 or 3.
    pub dimension: usize,
    /// Real particles.
    pub particles: usize,
    /// Directed bonds.
    pub bonds: usize,
    /// Undirected pairs with bond damage (the seed's literal variant; 0 otherwise).
    pub pairs: usize,
    /// Lattice spacing dx (m).
    pub spacing: f64,
    /// Smoothing length h (m).
    pub smoothing_length: f64,
    /// Lattice layers along x.
    pub layers: usize,
    /// The bodies, in case-file order.
    pub bodies: Vec<BodyOverview>,
    /// Ghost particles (mirror and periodic images).
    pub ghosts: usize,
    /// The prescribed-velocity boundaries, in case-file order.
    pub velocity_boundaries: Vec<VelocityOverview>,
    /// What can open and fail.
    pub openable: Openable,
    /// The estimate of the peak memory and the limit it was checked against.
    pub memory: MemoryOverview,
    /// The gauges' names, in case-file order.
    pub gauges: Vec<String>,
    /// The first (stable) time step (s).
    pub first_time_step: f64,
    /// End time (s).
    pub end_time: f64,
    /// About how many steps the run takes: the end time over the first time step, rounded up.
    pub steps: f64,
    /// The output directory the case asks for (`output.directory`).
    pub output_directory: String,
}

/// One body of an [`Overview`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BodyOverview {
    /// Its name.
    pub name: String,
    /// The name of its material.
    pub material: String,
    /// Its particles.
    pub particles: usize,
}

/// A prescribed-velocity boundary of an [`Overview`] (docs/physics.md 1.12).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VelocityOverview {
    /// Its key, `boundary.N`.
    pub key: String,
    /// The body whose particles it holds.
    pub body: String,
    /// The particles it holds.
    pub particles: usize,
    /// The prescribed components (`x`, `y`, `z`); the others are free.
    pub components: Vec<String>,
    /// The times of its history (s): piecewise linear through them, held after the last.
    pub time: Vec<f64>,
    /// Its velocity at each time, of the prescribed components (m/s).
    pub velocity: Vec<Vec<f64>>,
}

/// What can open in a simulation (docs/physics.md 3.7 and 3.8): the contact interfaces between
/// bodies (cut from the start: they carry compression and open freely in tension) and the
/// openable spall surfaces inside damageable bodies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Openable {
    /// Contact cell faces between bodies.
    pub contact_faces: usize,
    /// Cell faces cut by the notches (`[[crack]]`) at t = 0.
    pub notch_faces: usize,
    /// Spall planes of the plane model (`variant = "opening"`).
    pub spall_planes: usize,
    /// Spall cell faces inside damageable bodies (cracks in any direction).
    pub spall_faces: usize,
    /// Particles that can crack (embedded cracks, the comparison design of docs/cracks.md).
    pub embedded: usize,
    /// Whether some material has a damage model.
    pub can_fail: bool,
}

/// The memory estimate of an [`Overview`] (docs/performance.md, "Memory known before the run").
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MemoryOverview {
    /// The estimated peak resident memory (B).
    pub bytes: f64,
    /// The memory the case may take (B), where known.
    pub available_bytes: Option<u64>,
    /// Where that figure comes from (`MemAvailable in /proc/meminfo`, `--memory-limit`).
    pub available_source: Option<String>,
    /// The particles the estimate counts.
    pub particles: f64,
    /// The ghosts it counts.
    pub ghosts: f64,
    /// The directed bonds it counts.
    pub bonds: f64,
    /// The openable cell faces it counts.
    pub faces: f64,
    /// The crossings of the faces by the bonds it counts.
    pub crossings: f64,
    /// The memory of those crossings if every face neared its strength (B): found as the faces
    /// near it, beyond the estimate.
    pub crossings_bytes: f64,
    /// The pairs of the seed's literal bond damage it counts.
    pub pairs: f64,
    /// The line `tlsph check` and `tlsph run` print.
    pub description: String,
}

impl Prepared {
    /// What `tlsph check` prints of the built case, as data ([`Overview`]).
    pub fn overview(&self) -> Overview {
        match self {
            Prepared::One(p) => overview(p),
            Prepared::Two(p) => overview(p),
            Prepared::Three(p) => overview(p),
        }
    }

    /// A few lines that describe the built case (what `tlsph check` prints).
    pub fn describe(&self) -> String {
        self.overview().describe()
    }
}

/// The overview of a built case.
fn overview<const D: usize>(p: &PreparedCase<D>) -> Overview {
    let s = &p.sim;
    let t = s.topology();
    let dt = s.stable_dt();
    let model = s.model();
    let bodies = model
        .bodies()
        .iter()
        .enumerate()
        .map(|(b, body)| BodyOverview {
            name: body.name.clone(),
            material: model.material_names()[body.material].clone(),
            particles: s.particles().reference.body[..s.len()]
                .iter()
                .filter(|&&x| x as usize == b)
                .count(),
        })
        .collect();
    let budget = &p.memory;
    let counts = &budget.estimate.counts;
    Overview {
        title: p.title.clone(),
        dimension: D,
        particles: s.len(),
        bonds: t.bonds().len(),
        pairs: t.pairs().i.len(),
        spacing: t.spacing(),
        smoothing_length: t.h(),
        layers: t.layers(),
        bodies,
        ghosts: s.halo().ghosts().len(),
        velocity_boundaries: velocity_boundaries(s),
        openable: openable(s),
        memory: MemoryOverview {
            bytes: budget.estimate.bytes,
            available_bytes: budget.available.as_ref().map(|a| a.bytes),
            available_source: budget.available.as_ref().map(|a| a.source.clone()),
            particles: counts.particles,
            ghosts: counts.ghosts,
            bonds: counts.bonds,
            faces: counts.faces,
            crossings: counts.crossings,
            crossings_bytes: budget.estimate.crossings_bytes,
            pairs: counts.pairs,
            description: budget.describe(),
        },
        gauges: p.gauges.iter().map(|g| g.name.clone()).collect(),
        first_time_step: dt,
        end_time: p.end_time,
        steps: (p.end_time / dt).ceil(),
        output_directory: p.output.directory.clone(),
    }
}

/// The velocity boundaries of `s`.
fn velocity_boundaries<const D: usize>(s: &Simulation<D>) -> Vec<VelocityOverview> {
    let b = s.velocity_boundaries();
    b.histories()
        .iter()
        .zip(b.holdings())
        .map(|(h, held)| {
            let prescribed: Vec<usize> = (0..D).filter(|&c| h.held()[c]).collect();
            let (time, velocity) = h.points();
            VelocityOverview {
                key: format!("boundary.{}", held.key),
                body: s.model().bodies()[held.body].name.clone(),
                particles: held.particles,
                components: prescribed.iter().map(|&c| AXES[c].to_string()).collect(),
                time: time.to_vec(),
                velocity: velocity
                    .iter()
                    .map(|v| prescribed.iter().map(|&c| v[c]).collect())
                    .collect(),
            }
        })
        .collect()
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// What can open in `s`.
fn openable<const D: usize>(s: &Simulation<D>) -> Openable {
    let planes = s.damage().model::<Planes>();
    let count = |kind: fn(&PlaneKind) -> bool| {
        planes.map_or(0, |p| p.kind.iter().filter(|k| kind(k)).count())
    };
    let cracks = s.damage().model::<Cracks<D>>();
    let faces = |kind: fn(&FaceKind) -> bool| {
        cracks.map_or(0, |c| {
            (0..c.len())
                .filter(|&f| !c.embedded[f] && kind(&c.kind(f)))
                .count()
        })
    };
    let model = s.model();
    Openable {
        contact_faces: faces(|k| matches!(k, FaceKind::Contact)),
        notch_faces: faces(|k| matches!(k, FaceKind::Notch)),
        spall_planes: count(|k| matches!(k, PlaneKind::Cohesive { .. })),
        spall_faces: faces(|k| matches!(k, FaceKind::Cohesive { .. })),
        embedded: cracks.map_or(0, |c| c.embedded.iter().filter(|&&e| e).count()),
        can_fail: model
            .bodies()
            .iter()
            .any(|b| model.materials()[b.material].damage.is_some()),
    }
}

impl Overview {
    /// The lines `tlsph check` prints.
    pub fn describe(&self) -> String {
        let mut out = format!(
            "{}\n  dimension {}, {} particles, {} bonds ({:.1} per particle){}\n  \
             spacing {:e} m, h {:e} m, {} lattice layers along x\n",
            if self.title.is_empty() {
                "(untitled)"
            } else {
                &self.title
            },
            self.dimension,
            self.particles,
            self.bonds,
            self.bonds as f64 / self.particles.max(1) as f64,
            if self.pairs == 0 {
                String::new()
            } else {
                format!(
                    ", {} pairs with bond damage (the seed's literal variant)",
                    self.pairs
                )
            },
            self.spacing,
            self.smoothing_length,
            self.layers,
        );
        for body in &self.bodies {
            out.push_str(&format!(
                "  body `{}`: material `{}`, {} particles\n",
                body.name, body.material, body.particles
            ));
        }
        if self.ghosts > 0 {
            out.push_str(&format!(
                "  {} ghost particle(s) (mirror and periodic images)\n",
                self.ghosts
            ));
        }
        for b in &self.velocity_boundaries {
            out.push_str(&b.describe(self.dimension));
        }
        out.push_str(&self.openable.describe());
        out.push_str(&format!("  {}\n", self.memory.description));
        out.push_str(&format!(
            "  {} gauge(s)\n  first time step {:.3e} s; end time {:e} s (about {} steps)\n",
            self.gauges.len(),
            self.first_time_step,
            self.end_time,
            self.steps
        ));
        out
    }
}

impl VelocityOverview {
    /// Its line: the body, the particles held, and the history of each component.
    pub fn describe(&self, dimension: usize) -> String {
        let mut parts = Vec::new();
        for axis in &AXES[..dimension] {
            let Some(c) = self.components.iter().position(|a| a == axis) else {
                parts.push(format!("{axis} free"));
                continue;
            };
            let v: Vec<f64> = self.velocity.iter().map(|row| row[c]).collect();
            let history = match (&self.time[..], &v[..]) {
                _ if v.iter().all(|&v| v == 0.0) => String::from("held at 0 m/s"),
                ([_], [v]) => format!("{v} m/s from t = 0"),
                ([_, ramp], [start, v]) if *start == 0.0 => {
                    format!("from 0 to {v} m/s over {ramp:e} s, then held")
                }
                _ => {
                    let points: Vec<String> = self
                        .time
                        .iter()
                        .zip(&v)
                        .map(|(t, v)| format!("{v} m/s at {t:e} s"))
                        .collect();
                    format!("piecewise linear through {}, then held", points.join(", "))
                }
            };
            parts.push(format!("{axis} {history}"));
        }
        format!(
            "  velocity boundary `{}` on body `{}`: {} particle(s) held; {}\n",
            self.key,
            self.body,
            self.particles,
            parts.join("; ")
        )
    }
}

impl Openable {
    /// One line per kind of what can open.
    pub fn describe(&self) -> String {
        let mut out = String::new();
        if self.contact_faces > 0 {
            out.push_str(&format!(
                "  {} contact cell face(s) between bodies, cut from the start (carry \
                 compression, open freely in tension)\n",
                self.contact_faces
            ));
        }
        if self.notch_faces > 0 {
            out.push_str(&format!(
                "  {} cell face(s) cut by the notches at t = 0 (a notch with contact: open \
                 freely, carry compression when they close; without: no bond crosses it)\n",
                self.notch_faces
            ));
        }
        if self.spall_planes > 0 {
            out.push_str(&format!(
                "  {} spall plane(s): the lattice planes normal to x inside damageable \
                 bodies, each can open above the spall strength and is cut at the critical \
                 opening\n",
                self.spall_planes
            ));
        }
        if self.spall_faces > 0 {
            out.push_str(&format!(
                "  {} spall cell face(s) inside damageable bodies (cracks in any \
                 direction), each can open above the spall strength and is cut at the critical \
                 opening\n",
                self.spall_faces
            ));
        }
        if self.embedded > 0 {
            out.push_str(&format!(
                "  {} particle(s) that can crack (embedded cracks, the comparison design of \
                 docs/cracks.md)\n",
                self.embedded
            ));
        }
        if out.is_empty() && self.can_fail {
            out.push_str("  nothing can open: no contact interface and no spall surface\n");
        }
        if !self.can_fail {
            out.push_str(
                "  no damage model: nothing can fail (a material spalls only with a `damage` \
                 table, docs/case-format.md)\n",
            );
        }
        out
    }
}
