//! Velocimetry gauges and gauge regions (docs/case-format.md, "Velocimetry gauges"), against
//! closed forms:
//!
//! * under the velocity field `v_x = a + b X + c Y` a `free_surface_velocity` gauge on the back
//!   face reads `a + b (L - dx/2) + c <Y>` (the outermost layer, `<Y>` over the spot), on the
//!   front face `-(a + b dx/2 + c <Y>)` (outward normal `-x`), and an `interface_velocity`
//!   gauge on a bonded interface at `X = L` reads `a + b L + c <Y>` (the two layers around it),
//!   in 1D, 2D and 3D;
//! * under the uniform stress of `F = diag(1 + eps, 1, 1)` in a column with symmetry planes, a
//!   2D `stress_xx` gauge with a region whose edges fall between the crossing points of the pairs
//!   reads `sigma_xx` to round-off, and a region that covers the cross-section reads what the
//!   gauge without a region reads;
//! * misplaced velocimetry gauges and bad regions are rejected naming the key.

use tlsph::case::{build, load_str, Prepared};
use tlsph::{Gauge, Numerics, Quantity, Simulation};

const DX: f64 = 1.0e-4;

fn case(dimension: usize, bodies: &str, extra: &str) -> String {
    format!(
        "dimension = {dimension}\n[time]\nend = 1e-6\n[discretisation]\nspacing = {DX:e}\n\
         [material.cu]\ndensity = 8930.0\n\
         eos = {{ model = \"mie_gruneisen\", c0 = 3940.0, s = 1.49, gamma0 = 2.0 }}\n\
         strength = {{ model = \"elastic\", shear_modulus = 47.7e9 }}\n{bodies}\n{extra}\n\
         [output]\ndirectory = \"unused\"\nhistory_interval = 1e-8\n"
    )
}

/// `n` floats: `x` then `rest` repeated.
fn point(d: usize, x: f64, rest: f64) -> String {
    let mut v = vec![format!("{x:e}")];
    v.extend((1..d).map(|_| format!("{rest:e}")));
    format!("[{}]", v.join(", "))
}

fn body(d: usize, name: &str, x0: f64, x1: f64, width: f64) -> String {
    format!(
        "[[body]]\nname = \"{name}\"\nmaterial = \"cu\"\nbox = {{ min = {}, max = {} }}\n",
        point(d, x0, 0.0),
        point(d, x1, width)
    )
}

fn prepared(text: &str) -> tlsph::Result<Prepared> {
    build(&load_str(text, "velocimetry test", &[])?)
}

/// Sets `v_x = a + b X + c Y` and reads each gauge.
fn readings<const D: usize>(sim: &mut Simulation<D>, gauges: &[Gauge<D>]) -> Vec<f64> {
    let (a, b, c) = (100.0, 3.0e5, 2.0e5);
    for i in 0..sim.len() {
        let x0 = sim.particles().reference.x0[i];
        let y = if D > 1 { x0[1] } else { 0.0 };
        sim.particles_mut().motion.v[i][0] = a + b * x0[0] + c * y;
    }
    gauges.iter().map(|g| sim.gauge_value(g)).collect()
}

fn check<const D: usize>(p: &mut tlsph::case::PreparedCase<D>) {
    let (a, b, c) = (100.0, 3.0e5, 2.0e5);
    let (l, width) = (10.0 * DX, 6.0 * DX);
    let gauges = p.gauges.clone();
    let got = readings(&mut p.sim, &gauges);
    // <Y>: the whole width (3 dx), or the spot about y = 1.5 dx of radius 1 dx (rows 0.5, 1.5,
    // 2.5 dx; in 3D the disc also takes the rows z = 1.5 dx +- 1 dx at y = 1.5 dx, mean 1.5 dx).
    let mean_y = |g: &Gauge<D>| match (D, g.region) {
        (1, _) => 0.0,
        (_, None) => 0.5 * width,
        (_, Some(_)) => 1.5 * DX,
    };
    for (g, v) in gauges.iter().zip(&got) {
        let y = c * mean_y(g);
        let expected = match (g.quantity, g.name.as_str()) {
            (Quantity::FreeSurfaceVelocity, "back" | "back_spot") => {
                a + b * (2.0 * l - 0.5 * DX) + y
            }
            (Quantity::FreeSurfaceVelocity, _) => -(a + b * 0.5 * DX + y),
            _ => a + b * l + y,
        };
        assert!(
            (v - expected).abs() < 1e-10 * expected.abs(),
            "D={D} gauge `{}`: {v} m/s, expected {expected}",
            g.name
        );
    }
}

fn velocimetry_case(d: usize) -> String {
    let (l, width) = (10.0 * DX, 6.0 * DX);
    let bodies = body(d, "sample", 0.0, l, width) + &body(d, "window", l, 2.0 * l, width);
    let gauge = |name: &str, x: f64, b: &str, q: &str, spot: bool| {
        let region = if spot && d > 1 {
            format!("region = {{ radius = {:e} }}\n", 1.0 * DX)
        } else {
            String::new()
        };
        format!(
            "[[gauge]]\nname = \"{name}\"\nposition = {}\nbody = \"{b}\"\nquantity = \"{q}\"\n{region}",
            point(d, x, 1.5 * DX)
        )
    };
    let extra =
        String::from("[[interface]]\nbodies = [\"sample\", \"window\"]\nkind = \"bonded\"\n")
            + &gauge("front", 0.0, "sample", "free_surface_velocity", false)
            + &gauge("back", 2.0 * l, "window", "free_surface_velocity", false)
            + &gauge(
                "back_spot",
                2.0 * l,
                "window",
                "free_surface_velocity",
                true,
            )
            + &gauge("interface", l, "sample", "interface_velocity", false)
            + &gauge("interface_spot", l, "sample", "interface_velocity", true);
    case(d, &bodies, &extra)
}

#[test]
fn velocimetry_gauges_read_the_surface_layers_in_1d_2d_and_3d() {
    for d in 1..=3 {
        match prepared(&velocimetry_case(d)).unwrap() {
            Prepared::One(mut p) => check(&mut p),
            Prepared::Two(mut p) => check(&mut p),
            Prepared::Three(mut p) => check(&mut p),
        }
    }
}

#[test]
fn a_stress_gauge_region_reads_the_uniform_stress() {
    let (l, width) = (12.0 * DX, 8.0 * DX);
    let planes = "[[boundary]]\nkind = \"symmetry\"\nnormal = [0.0, 1.0]\npoint = [0.0, 0.0]\n\
                  [[boundary]]\nkind = \"symmetry\"\nnormal = [0.0, 1.0]\npoint = [0.0, 8e-4]\n";
    let gauge = |name: &str, y: f64, r: Option<f64>| {
        let region = r.map_or(String::new(), |r| {
            format!("region = {{ radius = {r:e} }}\n")
        });
        format!(
            "[[gauge]]\nname = \"{name}\"\nposition = [{:e}, {y:e}]\nbody = \"block\"\n\
             quantity = \"stress_xx\"\n{region}",
            0.5 * l
        )
    };
    let extra = String::from(planes)
        + &gauge("whole", 0.5 * DX, None)
        + &gauge("spot", 4.125 * DX, Some(2.0 * DX))
        + &gauge("wide", 4.0 * DX, Some(20.0 * DX));
    let text = case(2, &body(2, "block", 0.0, l, width), &extra);
    let Prepared::Two(mut p) = prepared(&text).unwrap() else {
        panic!("not 2D")
    };
    let sim = &mut p.sim;
    sim.set_numerics(Numerics {
        hourglass: 0.0,
        ..*sim.model().numerics()
    });
    let eps = (2.0f64).powi(-7);
    for i in 0..sim.len() {
        let x0 = sim.particles().reference.x0[i];
        sim.particles_mut().motion.x[i] = x0;
        sim.particles_mut().motion.x[i][0] = (1.0 + eps) * x0[0];
    }
    sim.step_by(1e-9).unwrap();
    let sigma = sim.particles().thermo.stress[0][(0, 0)];
    let read: Vec<f64> = p.gauges.iter().map(|g| p.sim.gauge_value(g)).collect();
    assert!(sigma > 1e8, "{sigma}");
    assert!(
        (read[0] - sigma).abs() < 1e-12 * sigma,
        "whole: {read:?} vs {sigma}"
    );
    assert!(
        (read[1] - sigma).abs() < 1e-12 * sigma,
        "spot: {read:?} vs {sigma}"
    );
    assert_eq!(
        read[2], read[0],
        "a spot wider than the column is the whole column"
    );
}

#[test]
fn misplaced_velocimetry_gauges_and_bad_regions_name_the_key() {
    let bodies = body(2, "sample", 0.0, 10.0 * DX, 6.0 * DX)
        + &body(2, "window", 10.0 * DX, 20.0 * DX, 6.0 * DX);
    let bonded = "[[interface]]\nbodies = [\"sample\", \"window\"]\nkind = \"bonded\"\n";
    let gauge = |x: f64, b: &str, q: &str, region: &str| {
        format!(
            "[[gauge]]\nname = \"g\"\nposition = [{x:e}, 1.5e-4]\nbody = \"{b}\"\nquantity = \"{q}\"\n{region}"
        )
    };
    let error = |extra: String| {
        prepared(&case(2, &bodies, &extra))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    let e = error(gauge(5.0 * DX, "sample", "free_surface_velocity", ""));
    assert!(
        e.contains("`gauge.g.position`") && e.contains("half a spacing"),
        "{e}"
    );
    let e = error(String::from(bonded) + &gauge(10.0 * DX, "sample", "free_surface_velocity", ""));
    assert!(
        e.contains("`gauge.g.quantity`") && e.contains("interface_velocity"),
        "{e}"
    );
    let e = error(String::from(bonded) + &gauge(0.0, "sample", "interface_velocity", ""));
    assert!(
        e.contains("`gauge.g.quantity`") && e.contains("bonded"),
        "{e}"
    );
    let e = error(gauge(
        0.0,
        "sample",
        "pressure",
        "region = { radius = 1e-4 }\n",
    ));
    assert!(
        e.contains("`gauge.g.region`") && e.contains("`pressure`"),
        "{e}"
    );
    let e = error(gauge(
        0.0,
        "sample",
        "free_surface_velocity",
        "region = { radius = 0.0 }\n",
    ));
    assert!(e.contains("`gauge.g.region.radius`"), "{e}");
    // Between the particle rows y = 0.5 dx and 1.5 dx.
    let between = gauge(
        0.0,
        "sample",
        "free_surface_velocity",
        "region = { radius = 1e-6 }\n",
    )
    .replace("1.5e-4", "1.0e-4");
    let e = error(between);
    assert!(
        e.contains("`gauge.g.region.radius`") && e.contains("no surface particle"),
        "{e}"
    );
    let one = case(1, &body(1, "s", 0.0, 10.0 * DX, 0.0), "[[gauge]]\nname = \"g\"\nposition = [0.0]\nbody = \"s\"\nquantity = \"free_surface_velocity\"\nregion = { radius = 1e-4 }\n");
    let e = prepared(&one)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("`gauge.g.region`") && e.contains("1D"), "{e}");
}
