//! Notches (`[[crack]]`, docs/cracks.md "Notches"): the cell faces a notch crosses are cut at
//! t = 0 and behave as the contact faces between two bodies do. A notch across the whole width
//! of the periodic 2D column of docs/validation.md section 3, at X = 2.5 mm in the target, is
//! therefore the same problem as a target made of two bodies in contact at that plane: the
//! compressive wave passes it, the release's tension opens it, and the rear part flies off.
//! The gauge behind the window's face must read the same trace in both, on the unturned lattice
//! and on the lattice turned by atan(1/2) (where the notch cuts a staircase of faces).

use tlsph::case::{self, Prepared};
use tlsph::cracks::{Cracks, FaceKind};

const END: &str = "time.end=2.5e-6";

/// The column's lateral keys at `degrees` (a whole number of lattice periods wide).
fn column(degrees: f64) -> Vec<String> {
    let w = if degrees == 0.0 {
        10.0 * 2.0e-5
    } else {
        5.0 * 5f64.sqrt() * 2.0e-5
    };
    vec![
        format!("discretisation.lattice_rotation.angle={degrees}"),
        format!("body.flyer.box.max=[0.0, {w}]"),
        format!("body.window.box.max=[17.0e-3, {w}]"),
        format!("gauge.gauge.position=[5.0e-3, {}]", w / 2.0),
        format!("gauge.interface_velocity.position=[5.0e-3, {}]", w / 2.0),
        END.to_string(),
    ]
}

/// The case text of `cases/plate_impact_2d_turned.toml` with its target cut at X = 2.5 mm,
/// by a notch (`notch`) or into two bodies in contact.
fn cut_target(notch: bool) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../cases/plate_impact_2d_turned.toml");
    let text = std::fs::read_to_string(path).expect("case reads");
    if notch {
        // Beyond the period on both sides, so that the faces through the periodic images are
        // cut too.
        return text
            + "\n[[crack]]\nbody = \"target\"\nfrom = [2.5e-3, -1.0e-3]\nto = [2.5e-3, 1.0e-3]\n";
    }
    let target = "box = { min = [0.0, 0.0], max = [5.0e-3, 2.23606797749979e-04] }";
    assert!(text.contains(target));
    text.replace(
        target,
        "box = { min = [0.0, 0.0], max = [2.5e-3, 2.23606797749979e-04] }\n\n[[body]]\n\
         name = \"rear\"\nmaterial = \"copper\"\n\
         box = { min = [2.5e-3, 0.0], max = [5.0e-3, 2.23606797749979e-04] }\n\n\
         [[interface]]\nbodies = [\"target\", \"rear\"]\nkind = \"contact\"",
    )
    .replace(
        "bodies = [\"target\", \"window\"]",
        "bodies = [\"rear\", \"window\"]",
    )
}

/// The gauge trace of the column cut at 2.5 mm, and the number of faces cut at t = 0 (notch
/// faces, or contact faces between the target's two halves).
fn run(notch: bool, degrees: f64) -> (Vec<[f64; 2]>, usize) {
    let mut sets = column(degrees);
    let w = sets[1].clone();
    let target_max = w.replace("flyer", "target").replace("[0.0,", "[2.5e-3,");
    if notch {
        sets.push(target_max.replace("[2.5e-3,", "[5.0e-3,"));
    } else {
        sets.push(target_max);
        sets.push(w.replace("flyer", "rear").replace("[0.0,", "[5.0e-3,"));
    }
    let loaded = case::load_str(&cut_target(notch), "cut column", &sets).expect("case loads");
    let Prepared::Two(p) = case::build(&loaded).expect("case builds") else {
        panic!("expected a 2D case");
    };
    let mut p = *p;
    let kind = if notch {
        FaceKind::Notch
    } else {
        FaceKind::Contact
    };
    let faces = p.sim.damage().model::<Cracks<2>>().map_or(0, |c| {
        (0..c.len())
            .filter(|&f| {
                c.kind(f) == kind
                    && c.sides[f].iter().all(|&s| {
                        let x = p.sim.particles().reference.x0[s as usize][0];
                        x > 2.0e-3 && x < 3.0e-3
                    })
            })
            .count()
    });
    let mut trace = Vec::new();
    let gauges = p.gauges.clone();
    p.sim
        .run_until(p.end_time, |s| {
            trace.push([s.time(), s.gauge_value(&gauges[0])]);
            true
        })
        .expect("stable run");
    (trace, faces)
}

#[test]
fn a_notch_across_the_column_is_a_contact_between_two_bodies() {
    for degrees in [0.0, 26.56505117707799] {
        let (notched, cut) = run(true, degrees);
        let (split, contact) = run(false, degrees);
        assert!(
            cut > 0 && cut == contact,
            "{cut} notch faces, {contact} contact faces"
        );
        assert_eq!(notched.len(), split.len());
        let plateau = split.iter().map(|s| -s[1]).fold(0.0, f64::max);
        let worst = notched
            .iter()
            .zip(&split)
            .map(|(a, b)| (a[1] - b[1]).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{degrees} deg: {cut} faces cut at t = 0; plateau {:.4} GPa; largest difference {worst:.2e} Pa",
            plateau * 1e-9
        );
        // The same faces with the same direction: the two runs differ by round-off only (the
        // sign of a zero in a direction, the order of a sum).
        assert!(plateau > 0.9e9, "the wave passed the cut: {plateau:e} Pa");
        assert!(
            worst <= 1e-8 * plateau,
            "{worst:e} Pa against {plateau:e} Pa"
        );
    }
}

#[test]
fn a_notch_is_cut_at_the_start_and_reported_so() {
    let mut sets = column(0.0);
    sets.push("body.target.box.max=[5.0e-3, 2.0e-4]".to_string());
    sets.push("time.end=1.0e-8".to_string());
    // A notch 0.1 mm long from the column's lower edge: 5 faces at dx = 20 um.
    let text = cut_target(true).replace(
        "from = [2.5e-3, -1.0e-3]\nto = [2.5e-3, 1.0e-3]",
        "from = [2.5e-3, 0.0]\nto = [2.5e-3, 1.0e-4]",
    );
    let loaded = case::load_str(&text, "notched column", &sets).expect("case loads");
    let prepared = case::build(&loaded).expect("case builds");
    let overview = prepared.overview();
    assert_eq!(overview.openable.notch_faces, 5);
    assert!(overview
        .describe()
        .contains("5 cell face(s) cut by the notches"));
    let Prepared::Two(p) = prepared else {
        panic!("expected a 2D case");
    };
    let c = p.sim.damage().model::<Cracks<2>>().expect("faces");
    let notch: Vec<usize> = (0..c.len())
        .filter(|&f| c.kind(f) == FaceKind::Notch)
        .collect();
    assert_eq!(notch.len(), 5);
    for &f in &notch {
        assert!(c.is_cut(f) && c.damage(f) == 1.0 && c.cut_time(f) == 0.0);
        assert_eq!(c.direction(f), tlsph::dim::Vector::<2>::new(1.0, 0.0));
        let [p0, q0] = c.sides[f];
        let x = &p.sim.particles().reference.x0;
        assert!(x[p0 as usize][0] < 2.5e-3 && x[q0 as usize][0] > 2.5e-3);
        assert!(x[p0 as usize][1] < 1.0e-4);
    }
}
