//! Every file in `cases/` parses, validates, builds and runs a few steps; bad input is
//! rejected before anything runs, with the dotted key in the message; outputs are written.

use std::path::{Path, PathBuf};
use tlsph::case;
use tlsph::output::RunOptions;
use tlsph::Error;

fn cases_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases")
}

fn canonical_text() -> String {
    std::fs::read_to_string(cases_dir().join("plate_impact_1d_nodamage.toml")).unwrap()
}

#[test]
fn every_case_parses_builds_and_steps() {
    let mut n = 0;
    for entry in std::fs::read_dir(cases_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let loaded = case::load(&path, &[]).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut prepared =
            case::build(&loaded).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let dir = std::env::temp_dir().join(format!("tlsph-case-{}", std::process::id()));
        let out = dir.join(path.file_stem().unwrap());
        let opts = RunOptions {
            out_dir: Some(out.clone()),
            threads: 1,
            plots: false,
            restart: false,
            keep_checkpoint: false,
        };
        let mut steps = 0;
        let result = tlsph::output::run_prepared(&mut prepared, &opts, &mut |_| {
            steps += 1;
            steps < 5
        });
        assert!(
            matches!(result, Err(Error::Interrupted { .. })),
            "{}: {result:?}",
            path.display()
        );
        // An interrupted run keeps and completes its outputs.
        for f in ["gauges.csv", "energy.csv", "final.csv", "summary.json"] {
            assert!(out.join(f).exists(), "{}: missing {f}", path.display());
        }
        // The outputs of the wide cases take gigabytes (a checkpoint of the 2D plate is 1.1 GB).
        let _ = std::fs::remove_dir_all(&out);
        n += 1;
    }
    assert!(n >= 1, "no cases found");
}

fn reject(text: &str, key: &str) {
    match case::load_str(text, "test.toml", &[]) {
        Ok(_) => panic!("accepted a case that should fail at `{key}`"),
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.contains(key), "message `{msg}` does not name `{key}`");
        }
    }
}

#[test]
fn unknown_missing_and_mistyped_keys_are_named() {
    let good = canonical_text();
    reject(
        &good.replace("spacing = 1.0e-5", "spacing = 1.0e-5\nspaceing = 1.0"),
        "discretisation",
    );
    reject(&good.replace("[time]\nend = 6.0e-6", "[time]"), "time");
    reject(
        &good.replace("density = 8930.0", "density = \"heavy\""),
        "material.copper.density",
    );
    reject(
        &good.replace("c0 = 3940.0", "c0 = 3940.0, cc = 1.0"),
        "material.copper.eos",
    );
    reject(
        &good.replace("model = \"von_mises\"", "model = \"von_mises_x\""),
        "material.copper.strength",
    );
    reject(
        &good.replace("velocity = [304.0]", "velocity = [304.0, 1.0]"),
        "body.flyer.velocity",
    );
    reject(
        &good.replace("quantity = \"stress_xx\"", "quantity = \"strain\""),
        "gauge.gauge.quantity",
    );
}

#[test]
fn unknown_keys_and_values_get_a_suggestion_from_the_schema() {
    let good = canonical_text();
    let message = |text: &str| case::load_str(text, "t", &[]).unwrap_err().to_string();
    let m = message(&good.replace("spacing = 1.0e-5", "spacng = 1.0e-5"));
    assert!(
        m.contains("`discretisation.spacng`") && m.contains("did you mean `spacing`?"),
        "{m}"
    );
    // Inside an internally tagged table the key is still named.
    let m = message(&good.replace("c0 = 3940.0", "c00 = 3940.0"));
    assert!(
        m.contains("`material.copper.eos.c00`") && m.contains("did you mean `c0`?"),
        "{m}"
    );
    let m = message(&good.replace("c0 = 3940.0", "c0 = \"fast\""));
    assert!(
        m.contains("`material.copper.eos.c0`: expected a number in m/s"),
        "{m}"
    );
    let m = message(&good.replace("c0 = 3940.0, ", ""));
    assert!(
        m.contains("`material.copper.eos.c0`: required key is missing"),
        "{m}"
    );
    let m = message(&good.replace("\"von_mises\"", "\"von_mise\""));
    assert!(
        m.contains("`material.copper.strength.model`") && m.contains("did you mean `von_mises`?"),
        "{m}"
    );
    let m = message(&good.replace("[time]", "[tmie]"));
    assert!(m.contains("did you mean `time`?"), "{m}");
    let far = case::load_str(&good, "t", &["output.zzzzzzzz=1".into()])
        .unwrap_err()
        .to_string();
    assert!(
        !far.contains("did you mean") && far.contains("allowed: `directory`"),
        "{far}"
    );
}

#[test]
fn non_physical_values_are_rejected() {
    let good = canonical_text();
    reject(
        &good.replace("density = 8930.0", "density = -8930.0"),
        "material.copper.density",
    );
    reject(
        &good.replace("c0 = 3940.0", "c0 = 0.0"),
        "material.copper.eos.c0",
    );
    reject(
        &good.replace("yield_stress = 0.12e9", "yield_stress = -1.0"),
        "material.copper.strength.yield_stress",
    );
    reject(
        &good.replace("spacing = 1.0e-5", "spacing = 1.0e-2"),
        "body.flyer.box",
    );
    reject(&good.replace("end = 6.0e-6", "end = -1.0"), "time.end");
    reject(
        &good.replace(
            "position = [5.0e-3]\nbody = \"window\"\nquantity = \"stress_xx\"",
            "position = [20.0e-3]\nbody = \"window\"\nquantity = \"stress_xx\"",
        ),
        "gauge.gauge.position",
    );
    reject(
        &good.replace("material = \"pmma\"", "material = \"glass\""),
        "body.window.material",
    );
    reject(&good.replace("dimension = 1", "dimension = 4"), "dimension");
    // A bonded interface between bodies in relative motion (an impact glued shut).
    reject(
        &good.replace(
            "bodies = [\"flyer\", \"target\"]\nkind = \"contact\"",
            "bodies = [\"flyer\", \"target\"]\nkind = \"bonded\"",
        ),
        "interface.0.kind",
    );
}

/// A value of the wrong type is named with what its key takes: the kind of value, its unit and
/// an example, and a number written with its unit gets the number to write.
#[test]
fn type_errors_say_the_unit_and_an_example() {
    let good = canonical_text();
    let message = |set: &str| {
        case::load_str(&good, "t", &[set.into()])
            .unwrap_err()
            .to_string()
    };
    let m = message("time.end=fine");
    assert!(
        m.contains("`time.end`")
            && m.contains("expected a number in s, e.g. 6e-6; got the string \"fine\""),
        "{m}"
    );
    assert!(!m.contains("f64"), "{m}");
    let m = message("time.end=6us");
    assert!(m.contains("`6us` is 6e-6 s"), "{m}");
    let m = message("material.copper.strength.yield_stress=0.12GPa");
    assert!(
        m.contains("`material.copper.strength.yield_stress`")
            && m.contains("`0.12GPa` is 0.12e9 Pa"),
        "{m}"
    );
    let m = message("body.flyer.velocity=304");
    assert!(
        m.contains("`body.flyer.velocity`")
            && m.contains("expected a list [vx] in m/s, e.g. [304.0]; got the integer 304"),
        "{m}"
    );
    assert!(!m.contains("sequence"), "{m}");
}

/// The spacing a box does not divide gets the nearest round spacings that divide every body.
#[test]
fn the_spacing_error_suggests_round_spacings() {
    let e = build_error(&canonical_text().replace("spacing = 1.0e-5", "spacing = 3.0e-6"));
    assert!(
        e.contains("the nearest spacings that divide every body are 2.5e-6 and 4e-6 m"),
        "{e}"
    );
}

/// A preset whose every value the case replaces is named; a preset set with `--set` replaces
/// the table's own values; bodies that never meet are named.
#[test]
fn warnings_and_the_switch_of_a_material() {
    let good = canonical_text();
    assert!(case::load_str(&good, "t", &[]).unwrap().warnings.is_empty());
    let with_preset = good.replace(
        "[material.copper]\n",
        "[material.copper]\npreset = \"tantalum\"\n",
    );
    let loaded = case::load_str(&with_preset, "t", &[]).unwrap();
    assert_eq!(loaded.warnings.len(), 1, "{:?}", loaded.warnings);
    assert!(
        loaded.warnings[0].contains("changes nothing"),
        "{:?}",
        loaded.warnings
    );
    assert_eq!(loaded.case.material["copper"].density, 8930.0);
    // One `--set` switches the material: tantalum's values, and no warning.
    let tantalum = tlsph::material::library::Preset::Tantalum
        .entry()
        .unwrap()
        .material()
        .unwrap();
    for text in [&good, &with_preset] {
        let loaded =
            case::load_str(text, "t", &["material.copper.preset=tantalum".into()]).unwrap();
        let ta = &loaded.case.material["copper"];
        assert_eq!(
            (ta.density, ta.eos, &ta.strength),
            (tantalum.density, tantalum.eos, &tantalum.strength)
        );
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    }
    // A key set next to the switch stays.
    let loaded = case::load_str(
        &good,
        "t",
        &[
            "material.copper.density=16000".into(),
            "material.copper.preset=tantalum".into(),
        ],
    )
    .unwrap();
    assert_eq!(loaded.case.material["copper"].density, 16000.0);
    let loaded = case::load_str(&good, "t", &["body.flyer.velocity=[-304.0]".into()]).unwrap();
    assert_eq!(loaded.warnings.len(), 1, "{:?}", loaded.warnings);
    assert!(
        loaded.warnings[0].contains("no two bodies approach")
            && loaded.warnings[0].contains("`body.flyer.velocity` = [-304.0]"),
        "{}",
        loaded.warnings[0]
    );
}

#[test]
fn geometry_errors_are_found_by_the_builder() {
    let good = canonical_text();
    let overlapping = good.replace(
        "box = { min = [0.0], max = [5.0e-3] }",
        "box = { min = [-1.0e-3], max = [5.0e-3] }",
    );
    let loaded = case::load_str(&overlapping, "t", &[]).unwrap();
    let err = case::build(&loaded).unwrap_err().to_string();
    assert!(
        err.contains("body.target.box") && err.contains("overlaps"),
        "{err}"
    );
    let misaligned = good.replace("max = [5.0e-3] }", "max = [5.0005e-3] }");
    let loaded = case::load_str(&misaligned, "t", &[]);
    match loaded.map(|l| case::build(&l)) {
        Ok(Err(e)) | Err(e) => assert!(e.to_string().contains("body."), "{e}"),
        Ok(Ok(_)) => panic!("misaligned box accepted"),
    }
}

#[test]
fn periodic_boundaries_are_checked() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/plate_impact_2d.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let start = text.find("[[boundary]]").unwrap();
    let end = text.find("[output]").unwrap();
    let with = |boundary: &str| format!("{}{boundary}\n{}", &text[..start], &text[end..]);
    let error = |case: &str| match case::load_str(case, "t", &[]).map(|l| case::build(&l)) {
        Ok(Err(e)) | Err(e) => e.to_string(),
        Ok(Ok(_)) => panic!("accepted: {case}"),
    };
    let periodic = "[[boundary]]\nkind = \"periodic\"\naxis = \"y\"\n";
    let loaded = case::load_str(&with(periodic), "t", &[]).unwrap();
    let built = case::build(&loaded).unwrap();
    let tlsph::case::Prepared::Two(p) = built else {
        panic!("a 2D case");
    };
    assert!(!p.sim.halo().ghosts().is_empty(), "periodic images");
    let e = error(&with(&periodic.replace("\"y\"", "\"z\"")));
    assert!(
        e.contains("boundary.0.axis") && e.contains("dimension 2"),
        "{e}"
    );
    let e = error(&with(&format!("{periodic}normal = [0.0, 1.0]\n")));
    assert!(
        e.contains("boundary.0.normal") && e.contains("periodic"),
        "{e}"
    );
    let e = error(&with("[[boundary]]\nkind = \"periodic\"\n"));
    assert!(
        e.contains("boundary.0.axis") && e.contains("missing"),
        "{e}"
    );
    let narrow = with(periodic).replace(
        "box = { min = [5.0e-3, 0.0], max = [17.0e-3, 4.0e-05] }",
        "box = { min = [5.0e-3, 0.0], max = [17.0e-3, 2.0e-05] }",
    );
    let e = error(&narrow);
    assert!(e.contains("body.window.box") && e.contains("period"), "{e}");
    // A lattice turned by atan(1/2) has the shortest period sqrt(5) dx along y; the 2 dx of the
    // case is none, and the message names it; 3 dx lies between 1 and 2 of them.
    let turned = with(periodic)
        .replace("kernel = \"cubic_spline\"", "kernel = \"cubic_spline\"\nlattice_rotation = { angle = 26.56505117707799 }")
        .replace("kind = \"contact\"", "kind = \"bonded\"")
        .replace("velocity = [304.0, 0.0]", "velocity = [0.0, 0.0]")
        .replace("damage = { model = \"cochran_banner\", spall_strength = 1.4e9, critical_opening = 5.0e-6 }\n", "");
    let e = error(&turned);
    assert!(
        e.contains("does not map the lattice")
            && e.contains("shortest period that does is 4.472135954999"),
        "{e}"
    );
    let e = error(&turned.replace("4.0e-05]", "6.0e-05]"));
    assert!(
        e.contains("nearest periods that do are 4.472135954999")
            && e.contains("and 8.944271909999"),
        "{e}"
    );
    let fitting = turned.replace("4.0e-05]", "4.47213595499958e-05]");
    let loaded = case::load_str(&fitting, "t", &[]).unwrap();
    assert!(case::build(&loaded).is_ok());
}

/// The message with which the case in `text` loads but does not build.
fn build_error(text: &str) -> String {
    let loaded = case::load_str(text, "t", &[]).unwrap();
    case::build(&loaded).unwrap_err().to_string()
}

/// Builds the 2D case in `text`.
fn build_2d(text: &str) -> tlsph::case::PreparedCase<2> {
    let loaded = case::load_str(text, "t", &[]).unwrap();
    let tlsph::case::Prepared::Two(p) = case::build(&loaded).unwrap() else {
        panic!("a 2D case");
    };
    *p
}

#[test]
fn spall_on_a_turned_lattice_is_on_the_cell_faces() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/plate_impact_2d_turned.toml");
    let text = std::fs::read_to_string(path).unwrap();
    // Without a variant the faces are the default there.
    let default = text.replace(", variant = \"facets\" }", " }");
    assert_ne!(default, text);
    let p = build_2d(&default);
    assert!(
        p.sim.damage().faces().expect("cell faces").len() > 1000,
        "{} faces",
        p.sim.damage().faces().expect("cell faces").len()
    );
    assert!(p.sim.damage().planes().is_none());
    // The plane variant by name is refused, with the key.
    let planes = text.replace("variant = \"facets\"", "variant = \"opening\"");
    let e = build_error(&planes);
    assert!(
        e.contains("material.copper.damage.variant") && e.contains("unturned"),
        "{e}"
    );
}

/// `radius` cuts a quarter disc out of a 3D box: every lattice layer of a body holds the
/// lattice sites within the radius of the axis, about `pi r^2 / (4 dx^2)` of them; the key is
/// refused outside 3D and for non-positive lengths.
#[test]
fn a_radius_makes_a_box_a_quarter_disc() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/plate_impact_3d_disc.toml");
    let text = std::fs::read_to_string(path)
        .unwrap()
        .replace("spacing = 1.0e-04", "spacing = 5.0e-04");
    let loaded = case::load_str(&text, "t", &[]).unwrap();
    let tlsph::case::Prepared::Three(p) = case::build(&loaded).unwrap() else {
        panic!("a 3D case");
    };
    let (r, dx) = (15.0e-3, 5.0e-4);
    let sim = &p.sim;
    let x0 = &sim.particles().reference.x0;
    let flyer: Vec<_> = (0..sim.len())
        .filter(|&i| sim.particles().reference.body[i] == 0)
        .collect();
    assert!(flyer.iter().all(|&i| x0[i][1].hypot(x0[i][2]) < r));
    let per_layer = flyer.len() as f64 / 5.0;
    let disc = std::f64::consts::PI * r * r / (4.0 * dx * dx);
    assert!(
        (per_layer / disc - 1.0).abs() < 0.03,
        "{per_layer} sites per layer against {disc}"
    );
    reject(
        &text.replace("radius = 15.0e-3\nvelocity", "radius = -15.0e-3\nvelocity"),
        "body.flyer.radius",
    );
    let two_d =
        canonical_text().replace("velocity = [304.0]", "velocity = [304.0]\nradius = 1.0e-3");
    reject(&two_d, "body.flyer.radius");
}

#[test]
fn syntax_errors_give_line_and_column() {
    let bad = canonical_text().replace("dimension = 1", "dimension = = 1");
    match case::load_str(&bad, "bad.toml", &[]) {
        Err(Error::Syntax { line, .. }) => assert_eq!(line, 2),
        other => panic!("expected a syntax error, got {other:?}"),
    }
}

#[test]
fn overrides_reach_named_elements_and_are_validated() {
    let text = canonical_text();
    let sets = [
        "body.flyer.velocity=[250.0]".to_string(),
        "discretisation.spacing=2e-5".to_string(),
    ];
    let loaded = case::load_str(&text, "t", &sets).unwrap();
    assert_eq!(loaded.case.body[0].velocity.as_deref(), Some(&[250.0][..]));
    assert_eq!(loaded.case.discretisation.spacing, 2e-5);
    let bad = ["material.copper.density=-1".to_string()];
    assert!(case::load_str(&text, "t", &bad)
        .unwrap_err()
        .to_string()
        .contains("material.copper.density"));
    let unknown = ["body.nobody.velocity=[1.0]".to_string()];
    assert!(case::load_str(&text, "t", &unknown).is_err());
}

#[test]
fn a_run_that_blows_up_names_particle_body_and_step() {
    // A time step twenty times the stable one makes the run invert particles.
    let loaded = case::load_str(
        &canonical_text(),
        "t",
        &["discretisation.spacing=5e-5".into()],
    )
    .unwrap();
    let mut p = match case::build(&loaded).unwrap() {
        case::Prepared::One(p) => *p,
        _ => unreachable!(),
    };
    let dt = 20.0 * p.sim.stable_dt();
    let mut err = None;
    for _ in 0..2000 {
        if let Err(e) = p.sim.step_by(dt) {
            err = Some(e);
            break;
        }
    }
    match err {
        Some(Error::Unstable {
            particle,
            body,
            step,
            ..
        }) => {
            assert!(particle < p.sim.len());
            assert!(["flyer", "target", "window"].contains(&body.as_str()));
            assert!(step > 0);
        }
        other => panic!("expected an instability, got {other:?}"),
    }
}

#[test]
fn a_short_run_writes_every_output() {
    let text = canonical_text().replace("end = 6.0e-6", "end = 3.0e-7");
    let loaded = case::load_str(&text, "t", &["discretisation.spacing=5e-5".into()]).unwrap();
    let mut prepared = case::build(&loaded).unwrap();
    let dir = std::env::temp_dir().join(format!("tlsph-out-{}", std::process::id()));
    let opts = RunOptions {
        out_dir: Some(dir.clone()),
        threads: 1,
        plots: true,
        restart: false,
        keep_checkpoint: false,
    };
    let summary = tlsph::output::run_prepared(&mut prepared, &opts, &mut |_| true).unwrap();
    assert_eq!(summary.status, "completed");
    for f in [
        "gauges.csv",
        "energy.csv",
        "final.csv",
        "summary.json",
        "particles.pvd",
        "gauges.png",
        "xt_stress.png",
        "case.toml",
    ] {
        assert!(dir.join(f).exists(), "missing {f}");
    }
    let gauges = std::fs::read_to_string(dir.join("gauges.csv")).unwrap();
    assert!(gauges.starts_with("time,gauge,interface_velocity\n"));
    let final_csv = std::fs::read_to_string(dir.join("final.csv")).unwrap();
    assert!(final_csv.starts_with("id,body,X,x,vx,stress_xx,pressure,plastic_strain,damage\n"));
    assert_eq!(final_csv.lines().count(), summary.particles + 1);
    // `tlsph plot DIR --reference FILE.csv`: the measured trace joins the gauge figure.
    let reference = dir.join("measured.csv");
    std::fs::write(&reference, "time_us,stress_GPa\n0.0,0.0\n0.2,1.0\n").unwrap();
    let trace = tlsph::output::reference::read_reference(&reference).unwrap();
    let overlay = dir.join("overlay");
    std::fs::create_dir_all(&overlay).unwrap();
    let written =
        tlsph::output::figures::draw_overlay(std::slice::from_ref(&dir), &overlay, &[trace])
            .unwrap();
    // Only the overlaid figures: the x-t and energy figures belong to the run.
    assert_eq!(
        written,
        [
            overlay.join("gauges.png"),
            overlay.join("gauges_velocity.png")
        ],
        "{written:?}"
    );
}

#[test]
fn damage_options_are_selectable_and_validated() {
    let text =
        std::fs::read_to_string(cases_dir().join("plate_impact_1d_seed_literal.toml")).unwrap();
    let set = |overrides: &[&str]| {
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        case::load_str(&text, "seed_literal.toml", &o)
    };
    for c in ["none", "first_fails_second", "second_fails_first", "either"] {
        let loaded = set(&[&format!("material.copper.damage.neighbour_criterion={c}")])
            .unwrap_or_else(|e| panic!("criterion {c}: {e}"));
        let d = loaded.case.material["copper"].damage.unwrap();
        assert_eq!(
            d.bond_law()
                .map(|l| format!("{:?}", l.criterion).to_lowercase()),
            Some(c.replace('_', "")),
        );
    }
    let named = |overrides: &[&str], key: &str| match set(overrides) {
        Ok(_) => panic!("accepted {overrides:?}"),
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.contains(&format!("`{key}`")),
                "`{msg}` does not name `{key}`"
            );
        }
    };
    named(
        &["material.copper.damage.variant=literal"],
        "material.copper.damage.variant",
    );
    named(
        &["material.copper.damage.neighbour_criterion=both"],
        "material.copper.damage.neighbour_criterion",
    );
    named(
        &[
            "material.copper.damage.variant=opening",
            "material.copper.damage.neighbour_criterion=either",
        ],
        "material.copper.damage.neighbour_criterion",
    );
    named(
        &["material.copper.damage.model=particle"],
        "material.copper.damage.model",
    );
    named(
        &["material.copper.damage.spall_strength=0.0"],
        "material.copper.damage.spall_strength",
    );
    let pf =
        std::fs::read_to_string(cases_dir().join("plate_impact_1d_particle_failure.toml")).unwrap();
    let loaded = case::load_str(&pf, "pf.toml", &[]).unwrap();
    assert_eq!(
        loaded.case.material["copper"]
            .damage
            .unwrap()
            .particle_failure(),
        Some(1.4e9)
    );
    match case::load_str(
        &pf,
        "pf.toml",
        &["material.copper.damage.critical_opening=5e-6".into()],
    ) {
        Ok(_) => panic!("particle failure accepted a critical opening"),
        Err(e) => assert!(e.to_string().contains("material.copper.damage")),
    }
}

#[test]
fn spall_in_a_plate_with_free_edges_is_on_the_cell_faces() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases");
    let text = std::fs::read_to_string(root.join("plate_impact_2d_plate.toml")).unwrap();
    // The plate coarse enough to set up quickly; without a variant the faces are the default.
    let coarse = text.replace("spacing = 2.0e-05", "spacing = 2.5e-04");
    assert_ne!(coarse, text);
    let default = coarse.replace(", variant = \"facets\" }", " }");
    assert_ne!(default, coarse);
    let p = build_2d(&default);
    assert!(
        p.sim.damage().faces().expect("cell faces").len() > 1000,
        "{} faces",
        p.sim.damage().faces().expect("cell faces").len()
    );
    // No spall plane: the faces are the default.
    let cohesive = |planes: &tlsph::planes::Planes| {
        planes
            .active
            .iter()
            .filter(|&&k| matches!(planes.kind[k], tlsph::planes::PlaneKind::Cohesive { .. }))
            .count()
    };
    assert_eq!(p.sim.damage().planes().map_or(0, cohesive), 0);
    // The plane variant by name is refused, naming the key and the body with the free edge.
    let planes = coarse.replace("variant = \"facets\"", "variant = \"opening\"");
    let e = build_error(&planes);
    assert!(
        e.contains("material.copper.damage.variant") && e.contains("free lateral edge"),
        "{e}"
    );
    // A column bounded by symmetry planes cracks on the faces too, and there the plane
    // variant by name builds the planes.
    let column = std::fs::read_to_string(root.join("plate_impact_2d.toml")).unwrap();
    let p = build_2d(&column);
    assert!(
        p.sim.damage().faces().expect("cell faces").len() > 1000,
        "{} faces",
        p.sim.damage().faces().expect("cell faces").len()
    );
    assert_eq!(p.sim.damage().planes().map_or(0, cohesive), 0);
    let opening = column.replace(
        "critical_opening = 5.0e-6 }",
        "critical_opening = 5.0e-6, variant = \"opening\" }",
    );
    assert_ne!(opening, column);
    let p = build_2d(&opening);
    // The faces left are the contact between flyer and target: no cohesive face.
    let faces = p.sim.damage().faces().expect("the contact faces");
    assert!(!faces.is_empty());
    assert!((0..faces.len()).all(|f| matches!(faces.kind(f), tlsph::cracks::FaceKind::Contact)));
    assert!(p.sim.damage().planes().map_or(0, cohesive) > 100);
}

#[test]
fn notches_are_checked() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/plate_impact_2d.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let error = |crack: &str| match case::load_str(&format!("{text}\n{crack}"), "t", &[])
        .map(|l| case::build(&l))
    {
        Ok(Err(e)) | Err(e) => e.to_string(),
        Ok(Ok(_)) => panic!("accepted: {crack}"),
    };
    let notch = "[[crack]]\nbody = \"target\"\nfrom = [2.5e-3, 0.0]\nto = [2.5e-3, 3.0e-5]\n";
    let p = build_2d(&format!("{text}\n{notch}"));
    assert!(p
        .sim
        .damage()
        .faces()
        .is_some_and(|c| (0..c.len()).any(|f| c.kind(f) == tlsph::cracks::FaceKind::Notch)));
    for (crack, key, what) in [
        (notch.replace("target", "plate"), "crack.0.body", "no body"),
        (
            notch.replace("from = [2.5e-3, 0.0]\n", ""),
            "crack.0.from",
            "missing",
        ),
        (
            notch.replace("to = [2.5e-3, 3.0e-5]", "to = [2.5e-3]"),
            "crack.0.to",
            "components",
        ),
        (
            notch.replace("3.0e-5]", "3.0e-5]\ncorner = [0.0, 0.0]"),
            "crack.0.corner",
            "dimension 2",
        ),
        (
            notch.replace("[2.5e-3, 3.0e-5]", "[2.5e-3, 0.0]"),
            "crack.0.to",
            "no length",
        ),
        (notch.replace("3.0e-5]", "nan]"), "crack.0.to", "finite"),
        // Within one cell, between two rows of sites: it separates no two particles.
        (
            notch
                .replace("[2.5e-3, 0.0]", "[2.5e-3, 1.5e-5]")
                .replace("[2.5e-3, 3.0e-5]", "[2.5e-3, 2.5e-5]"),
            "crack.0",
            "cuts no cell face",
        ),
    ] {
        let e = error(&crack);
        assert!(e.contains(key) && e.contains(what), "{key}: {e}");
    }
}

#[test]
fn notches_in_3d_are_rectangles() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/plate_impact_3d.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let rectangle = "[[crack]]\nbody = \"target\"\ncorner = [2.5e-3, 0.0, 0.0]\n\
                     edges = [[0.0, 1.0e-4, 0.0], [0.0, 0.0, 1.0e-4]]\n";
    assert!(case::load_str(&format!("{text}\n{rectangle}"), "t", &[]).is_ok());
    let segment =
        "[[crack]]\nbody = \"target\"\nfrom = [2.5e-3, 0.0, 0.0]\nto = [2.5e-3, 1.0e-4, 0.0]\n";
    reject(&format!("{text}\n{segment}"), "crack.0.from");
    let flat = rectangle.replace("[0.0, 0.0, 1.0e-4]]", "[0.0, 2.0e-4, 0.0]]");
    reject(&format!("{text}\n{flat}"), "crack.0.edges");
    let one = rectangle.replace(", [0.0, 0.0, 1.0e-4]]", "]");
    reject(&format!("{text}\n{one}"), "crack.0.edges");
}

/// The 1D canonical case with its copper replaced by `material` (the TOML lines of a
/// `[material.steel]` table) for flyer and target.
fn steel_case(material: &str) -> String {
    let text = std::fs::read_to_string(cases_dir().join("plate_impact_1d.toml")).unwrap();
    let start = text.find("[material.copper]").unwrap();
    let end = text.find("[material.pmma]").unwrap();
    let with = format!(
        "{}[material.steel]\n{material}\n\n{}",
        &text[..start],
        &text[end..]
    )
    .replace("material = \"copper\"", "material = \"steel\"");
    assert_ne!(with, text);
    with
}

/// A linear elastic solid given by Young's modulus and Poisson's ratio (docs/materials.md):
/// the case form resolves `K = E/(3(1 - 2 nu))` into the linear equation of state and
/// `G = E/(2(1 + nu))` into the strength, the same solid as the one given by its moduli and as
/// the `maraging_steel_18ni300` preset; every non-physical or conflicting form is refused with
/// its dotted key.
#[test]
fn a_linear_elastic_solid_is_given_by_e_and_nu_and_its_errors_are_named() {
    use tlsph::{Eos, Strength};
    let e_nu = "density = 8000.0\neos = { model = \"linear\" }\n\
                strength = { model = \"elastic\", youngs_modulus = 190.0e9, poisson_ratio = 0.3 }";
    let loaded = case::load_str(&steel_case(e_nu), "steel.toml", &[]).unwrap();
    let steel = loaded.case.material["steel"];
    let (k, g) = (190.0e9 / (3.0 * (1.0 - 0.6)), 190.0e9 / 2.6);
    assert_eq!(steel.eos, Eos::Linear { bulk_modulus: k });
    assert_eq!(steel.strength.shear_modulus(), g);
    // The same solid by its moduli, and as the preset.
    let moduli = format!(
        "density = 8000.0\neos = {{ model = \"linear\", bulk_modulus = {k:e} }}\n\
         strength = {{ model = \"elastic\", shear_modulus = {g:e} }}"
    );
    let by_moduli = case::load_str(&steel_case(&moduli), "steel.toml", &[]).unwrap();
    let m = by_moduli.case.material["steel"];
    assert_eq!((m.eos, m.strength.shear_modulus()), (steel.eos, g));
    assert_eq!(m.strength, Strength::elastic(g));
    let preset = "preset = \"maraging_steel_18ni300\"";
    let by_preset = case::load_str(&steel_case(preset), "steel.toml", &[]).unwrap();
    let p = by_preset.case.material["steel"];
    assert_eq!(
        (p.density, p.eos, p.strength),
        (8000.0, steel.eos, steel.strength)
    );
    // The case as run reads back as the same material.
    let again = case::load_str(
        &toml::to_string(&by_preset.table).unwrap(),
        "steel.toml",
        &[],
    )
    .unwrap();
    assert_eq!(again.case.material["steel"], p);
    // Under the preset, E and nu change key by key and K and G follow.
    let softer = case::load_str(
        &steel_case(preset),
        "steel.toml",
        &["material.steel.strength.poisson_ratio=0.25".into()],
    )
    .unwrap();
    let s = softer.case.material["steel"];
    assert_eq!(
        s.eos,
        Eos::Linear {
            bulk_modulus: 190.0e9 / 1.5
        }
    );
    assert_eq!(s.strength.shear_modulus(), 190.0e9 / 2.5);
    assert!(case::build(&softer).is_ok());

    let refused = |material: &str, sets: &[&str], key: &str, words: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        match case::load_str(&steel_case(material), "steel.toml", &sets) {
            Ok(_) => panic!("accepted {material} {sets:?}"),
            Err(e) => {
                let msg = e.to_string();
                assert!(
                    msg.contains(&format!("`{key}`")) && words.iter().all(|w| msg.contains(w)),
                    "`{msg}` does not name `{key}` and {words:?}"
                );
            }
        }
    };
    let strength = "material.steel.strength";
    for (sets, key) in [
        ("youngs_modulus=0.0", "youngs_modulus"),
        ("youngs_modulus=-190e9", "youngs_modulus"),
        ("youngs_modulus=nan", "youngs_modulus"),
        ("poisson_ratio=0.5", "poisson_ratio"),
        ("poisson_ratio=0.7", "poisson_ratio"),
        ("poisson_ratio=-1.0", "poisson_ratio"),
        ("poisson_ratio=-1.5", "poisson_ratio"),
    ] {
        refused(
            e_nu,
            &[&format!("{strength}.{sets}")],
            &format!("{strength}.{key}"),
            &[],
        );
    }
    // Both forms of G; E without nu and nu without E.
    refused(
        e_nu,
        &["material.steel.strength.shear_modulus=73e9"],
        "material.steel.strength.shear_modulus",
        &["`youngs_modulus`", "`poisson_ratio`", "not both"],
    );
    refused(
        preset,
        &["material.steel.strength.shear_modulus=73e9"],
        "material.steel.strength.shear_modulus",
        &["not both"],
    );
    refused(
        &e_nu.replace(", poisson_ratio = 0.3", ""),
        &[],
        "material.steel.strength.poisson_ratio",
        &["missing"],
    );
    refused(
        &e_nu.replace("youngs_modulus = 190.0e9, ", ""),
        &[],
        "material.steel.strength.youngs_modulus",
        &["missing"],
    );
    refused(
        "density = 8000.0\neos = { model = \"linear\" }\nstrength = { model = \"elastic\" }",
        &[],
        "material.steel.strength.shear_modulus",
        &["missing"],
    );
    // Both forms of K, neither, and E and nu with an equation of state that sets K itself.
    refused(
        e_nu,
        &["material.steel.eos.bulk_modulus=158e9"],
        "material.steel.eos.bulk_modulus",
        &["`youngs_modulus`", "`poisson_ratio`"],
    );
    refused(
        &moduli.replace(&format!(", bulk_modulus = {k:e}"), ""),
        &[],
        "material.steel.eos.bulk_modulus",
        &["missing"],
    );
    refused(
        &moduli,
        &["material.steel.eos.bulk_modulus=-1.0"],
        "material.steel.eos.bulk_modulus",
        &["positive"],
    );
    refused(
        &e_nu.replace(
            "eos = { model = \"linear\" }",
            "eos = { model = \"mie_gruneisen\", c0 = 4500.0, s = 1.5, gamma0 = 2.0 }",
        ),
        &[],
        "material.steel.strength.youngs_modulus",
        &["`eos = { model = \"linear\" }`"],
    );
    refused(
        &e_nu.replace("\"elastic\"", "\"von_mises\""),
        &[],
        "material.steel.strength.poisson_ratio",
        &["unknown key"],
    );
    refused(
        e_nu,
        &["material.steel.eos.c0=4000.0"],
        "material.steel.eos.c0",
        &[],
    );
}

/// `damage.fracture_energy` instead of `critical_opening`: `D_c = 2 G_c / sigma_s` is the
/// critical opening the run sees, so the canonical case with `G_c = sigma_s D_c / 2 =
/// 3.5 kJ/m^2` (sigma_s = 1.4 GPa, D_c = 5 um) runs to the bit as with `critical_opening =
/// 5e-6`, through spall; both keys, or a non-positive energy, are refused with the keys.
#[test]
fn a_fracture_energy_runs_as_its_critical_opening() {
    let text = std::fs::read_to_string(cases_dir().join("plate_impact_1d.toml")).unwrap();
    let energy = text.replace("critical_opening = 5.0e-6 }", "fracture_energy = 3.5e3 }");
    assert_ne!(energy, text);
    let sets: Vec<String> = ["discretisation.spacing=2e-5", "time.end=4e-6"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let run = |text: &str| {
        let loaded = case::load_str(text, "t.toml", &sets).unwrap();
        let law = loaded.case.material["copper"].damage.unwrap().facet_law();
        let case::Prepared::One(mut p) = case::build(&loaded).unwrap() else {
            panic!("a 1D case");
        };
        while p.sim.time() < 4e-6 {
            p.sim.step().unwrap();
        }
        (law, p)
    };
    let (law_g, g) = run(&energy);
    let (law_d, d) = run(&text);
    assert_eq!(law_g, Some((1.4e9, 5.0e-6)));
    assert_eq!(law_g, law_d);
    let (a, b) = (g.sim.particles(), d.sim.particles());
    assert_eq!(g.sim.time(), d.sim.time());
    assert_eq!(a.motion.x, b.motion.x);
    assert_eq!(a.motion.v, b.motion.v);
    assert_eq!(a.deformation.f, b.deformation.f);
    assert_eq!(a.thermo.stress, b.thermo.stress);
    assert_eq!(a.thermo.state, b.thermo.state);
    let damage = g.sim.particle_damage();
    assert_eq!(damage, d.sim.particle_damage());
    let most = damage.iter().fold(0.0f64, |m, &x| m.max(x));
    assert!(
        most > 0.5,
        "the target did not spall (largest damage {most}): the test is void"
    );
    println!(
        "fracture_energy = 3.5e3 and critical_opening = 5e-6: {} particles identical at t = \
         {:.3e} s, largest damage {most:.3}",
        a.motion.x.len(),
        g.sim.time()
    );

    let named = |text: &str, key: &str, words: &[&str]| match case::load_str(text, "t.toml", &[]) {
        Ok(_) => panic!("accepted {key}"),
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.contains(&format!("`{key}`")) && words.iter().all(|w| msg.contains(w)),
                "`{msg}` does not name `{key}` and {words:?}"
            );
        }
    };
    named(
        &text.replace(
            "critical_opening = 5.0e-6 }",
            "critical_opening = 5.0e-6, fracture_energy = 3.5e3 }",
        ),
        "material.copper.damage",
        &["`critical_opening`", "`fracture_energy`", "not both"],
    );
    for bad in ["0.0", "-3.5e3", "inf", "nan"] {
        named(
            &energy.replace(
                "fracture_energy = 3.5e3",
                &format!("fracture_energy = {bad}"),
            ),
            "material.copper.damage.fracture_energy",
            &["positive"],
        );
    }
    named(
        &text.replace(", critical_opening = 5.0e-6 }", " }"),
        "material.copper.damage",
        &["`critical_opening`", "`fracture_energy`"],
    );
}

/// The case `cases/velocity_bar_1d.toml` with its `[[boundary]]` table replaced by `boundary`.
fn with_velocity_boundary(boundary: &str) -> String {
    let text = std::fs::read_to_string(cases_dir().join("velocity_bar_1d.toml")).unwrap();
    let start = text.find("[[boundary]]").unwrap();
    let end = text.find("[[gauge]]").unwrap();
    format!("{}{boundary}\n{}", &text[..start], &text[end..])
}

#[test]
fn velocity_boundaries_are_checked() {
    let error = |boundary: &str| {
        let case = with_velocity_boundary(boundary);
        match case::load_str(&case, "t", &[]).map(|l| case::build(&l)) {
            Ok(Err(e)) | Err(e) => e.to_string(),
            Ok(Ok(_)) => panic!("accepted: {boundary}"),
        }
    };
    let expect = |boundary: &str, parts: &[&str]| {
        let e = error(boundary);
        assert!(parts.iter().all(|p| e.contains(p)), "{e}");
    };
    let good = "[[boundary]]\nkind = \"velocity\"\nbody = \"bar\"\nregion = { min = [0.0], max = \
                [1.0e-5] }\nvelocity = [5.0]\nramp = 2.0e-8\n";
    let loaded = case::load_str(&with_velocity_boundary(good), "t", &[]).unwrap();
    let built = case::build(&loaded).unwrap();
    let description = built.describe();
    assert!(
        description.contains(
            "velocity boundary `boundary.0` on body `bar`: 1 particle(s) held; x from 0 to 5 m/s \
             over 2e-8 s, then held"
        ),
        "{description}"
    );
    // The body: missing, unknown (with a suggestion).
    expect(
        &good.replace("body = \"bar\"\n", ""),
        &["`boundary.0.body`", "missing"],
    );
    expect(
        &good.replace("body = \"bar\"", "body = \"bars\""),
        &["`boundary.0.body`", "no body `bars`", "did you mean `bar`?"],
    );
    // The region: missing, a component count, non-finite, outside the body, empty.
    expect(
        &good.replace("region = { min = [0.0], max = [1.0e-5] }\n", ""),
        &["`boundary.0.region`", "missing"],
    );
    expect(
        &good.replace("min = [0.0]", "min = [0.0, 0.0]"),
        &["`boundary.0.region.min`", "needs 1 components"],
    );
    expect(
        &good.replace("max = [1.0e-5]", "max = [inf]"),
        &["`boundary.0.region.max`", "finite"],
    );
    expect(
        &good.replace(
            "min = [0.0], max = [1.0e-5]",
            "min = [2.0e-2], max = [3.0e-2]",
        ),
        &["`boundary.0.region`", "outside body `bar`"],
    );
    expect(
        &good.replace("max = [1.0e-5]", "max = [2.0e-6]"),
        &["`boundary.0.region`", "holds no particle of body `bar`"],
    );
    // The velocity: missing, a component count, a word other than "free", non-finite, all free.
    expect(
        &good.replace("velocity = [5.0]\n", ""),
        &["`boundary.0.velocity`", "missing"],
    );
    expect(
        &good.replace("velocity = [5.0]", "velocity = [5.0, \"free\"]"),
        &["`boundary.0.velocity`", "needs 1 components"],
    );
    expect(
        &good.replace("velocity = [5.0]", "velocity = [\"fixed\"]"),
        &["`boundary.0.velocity[0]`", "`fixed`", "`free`"],
    );
    expect(
        &good.replace("velocity = [5.0]", "velocity = [nan]"),
        &["`boundary.0.velocity`", "finite"],
    );
    expect(
        &good.replace("velocity = [5.0]", "velocity = [\"free\"]"),
        &["`boundary.0.velocity`", "every component is \"free\""],
    );
    // The ramp: negative, non-finite, longer than the run.
    expect(
        &good.replace("ramp = 2.0e-8", "ramp = -1.0e-8"),
        &["`boundary.0.ramp`", ">= 0"],
    );
    expect(
        &good.replace("ramp = 2.0e-8", "ramp = inf"),
        &["`boundary.0.ramp`", "finite"],
    );
    expect(
        &good.replace("ramp = 2.0e-8", "ramp = 2.0e-6"),
        &["`boundary.0.ramp`", "longer than the run", "`time.end`"],
    );
    // A history instead: with `velocity`, increasing from 0 to at most `time.end`, one velocity a
    // time, the same components free at every time.
    let table = |time: &str, velocity: &str| {
        good.replace(
            "velocity = [5.0]\nramp = 2.0e-8\n",
            &format!("history = {{ time = {time}, velocity = {velocity} }}\n"),
        )
    };
    let loaded = case::load_str(
        &with_velocity_boundary(&table("[0.0, 1.0e-7, 5.0e-7]", "[[0.0], [5.0], [2.0]]")),
        "t",
        &[],
    )
    .unwrap();
    let description = case::build(&loaded).unwrap().describe();
    assert!(
        description.contains(
            "x piecewise linear through 0 m/s at 0e0 s, 5 m/s at 1e-7 s, 2 m/s at 5e-7 s, then \
             held"
        ),
        "{description}"
    );
    expect(
        &format!(
            "{}ramp = 1.0e-8\n",
            table("[0.0, 1.0e-7]", "[[0.0], [5.0]]")
        ),
        &["`boundary.0.ramp`", "`ramp` goes with `velocity`"],
    );
    expect(
        &format!("{good}history = {{ time = [0.0, 1.0e-7], velocity = [[0.0], [5.0]] }}\n"),
        &["`boundary.0.history`", "not both"],
    );
    expect(
        &table("[0.0]", "[[5.0]]"),
        &["`boundary.0.history.time`", "at least two"],
    );
    expect(
        &table("[1.0e-8, 1.0e-7]", "[[0.0], [5.0]]"),
        &["`boundary.0.history.time`", "start at 0"],
    );
    expect(
        &table("[0.0, 1.0e-7, 1.0e-7]", "[[0.0], [5.0], [5.0]]"),
        &["`boundary.0.history.time`", "must increase"],
    );
    expect(
        &table("[0.0, 2.0e-6]", "[[0.0], [5.0]]"),
        &["`boundary.0.history.time`", "after the end of the run"],
    );
    expect(
        &table("[0.0, 1.0e-7]", "[[0.0], [5.0], [5.0]]"),
        &["`boundary.0.history.velocity`", "3 velocities for 2 times"],
    );
    expect(
        &table("[0.0, 1.0e-7]", "[[0.0], [inf]]"),
        &["`boundary.0.history.velocity[1]`", "finite"],
    );
    // The keys of the other kinds, and theirs on a velocity boundary.
    expect(
        &format!("{good}normal = [1.0]\n"),
        &["`boundary.0.normal`", "not a key of a `velocity` boundary"],
    );
    // Two boundaries that hold one particle.
    expect(
        &format!("{good}\n{good}"),
        &["`boundary.1.region`", "`boundary.0` holds already"],
    );
}

#[test]
fn velocity_boundaries_in_2d_check_their_components_and_the_other_kinds_their_keys() {
    let path = cases_dir().join("plate_impact_2d.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let end = text.find("[output]").unwrap();
    let with = |boundary: &str| format!("{}{boundary}\n{}", &text[..end], &text[end..]);
    let error = |case: &str| match case::load_str(case, "t", &[]).map(|l| case::build(&l)) {
        Ok(Err(e)) | Err(e) => e.to_string(),
        Ok(Ok(_)) => panic!("accepted: {case}"),
    };
    // The target's left column, along x only, on a column bounded by symmetry planes.
    let held =
        "[[boundary]]\nkind = \"velocity\"\nbody = \"target\"\nregion = { min = [0.0, 0.0], \
                max = [1.0e-5, 4.0e-5] }\nvelocity = [\"free\", 0.0]\n";
    let loaded = case::load_str(&with(held), "t", &[]).unwrap();
    let tlsph::case::Prepared::Two(p) = case::build(&loaded).unwrap() else {
        panic!("a 2D case");
    };
    assert_eq!(p.sim.velocity_boundaries().holdings()[0].particles, 2);
    let e = error(&with(&held.replace("[\"free\", 0.0]", "[0.0]")));
    assert!(
        e.contains("`boundary.2.velocity`") && e.contains("needs 2 components"),
        "{e}"
    );
    let e = error(&with(
        &held.replace("[\"free\", 0.0]", "[\"free\", \"free\"]"),
    ));
    assert!(e.contains("every component is \"free\""), "{e}");
    let e = error(&with(
        "[[boundary]]\nkind = \"symmetry\"\nnormal = [0.0, 1.0]\npoint = [0.0, 0.0]\nbody = \"target\"\n",
    ));
    assert!(
        e.contains("`boundary.2.body`") && e.contains("a `velocity` boundary only"),
        "{e}"
    );
}
