//! Checkpoint and restart: a run stopped (interrupted, or cut back to a periodic checkpoint)
//! and continued with `restart` gives bit for bit the outputs and the final state of an
//! uninterrupted run, with spall (1D), symmetry planes (2D), cracks on a turned lattice and a
//! prescribed-velocity boundary.

use std::path::{Path, PathBuf};
use tlsph::case::{self, Prepared, PreparedCase};
use tlsph::damage::bond::BondDamage;
use tlsph::output::RunOptions;
use tlsph::simulation::Simulation;

fn case_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../cases")
        .join(name)
}

fn out_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tlsph-restart-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs `case` (with `set`) into `dir`, stopping after `stop_after` steps when given, or
/// continues the run in `dir` when `restart` (with `dir/case.toml`).
fn run(
    case: &Path,
    set: &[String],
    dir: &Path,
    stop_after: Option<u64>,
    restart: bool,
) -> Prepared {
    let loaded = if restart {
        case::load(&dir.join("case.toml"), &[]).unwrap()
    } else {
        case::load(case, set).unwrap()
    };
    let mut prepared = case::build(&loaded).unwrap();
    let opts = RunOptions {
        out_dir: Some(dir.to_path_buf()),
        threads: 2,
        plots: false,
        restart,
        keep_checkpoint: true,
    };
    let mut steps = 0;
    let result = tlsph::output::run_prepared(&mut prepared, &opts, &mut |_| {
        steps += 1;
        stop_after.is_none_or(|n| steps < n)
    });
    match stop_after {
        None => assert!(result.is_ok(), "{result:?}"),
        Some(_) => assert!(
            matches!(result, Err(tlsph::Error::Interrupted { .. })),
            "{result:?}"
        ),
    }
    prepared
}

fn bits<const D: usize>(s: &Simulation<D>) -> Vec<u64> {
    let p = &s.particles();
    let mut out = vec![s.time().to_bits(), s.steps()];
    for i in 0..p.len() {
        out.extend(p.motion.x[i].iter().map(|v| v.to_bits()));
        out.extend(p.motion.v[i].iter().map(|v| v.to_bits()));
        out.extend(p.thermo.stress[i].iter().map(|v| v.to_bits()));
        out.push(p.thermo.state[i].energy.to_bits());
    }
    let damage = s.damage();
    if let Some(b) = damage.model::<BondDamage>() {
        out.extend(b.pair_damage.iter().map(|v| v.to_bits()));
    }
    if let Some(planes) = damage.planes() {
        out.extend(planes.opening.iter().map(|v| v.to_bits()));
    }
    if let Some(c) = damage.faces() {
        out.extend(c.all_openings().iter().map(|v| v.to_bits()));
        out.extend(c.cut.iter().map(|&c| u64::from(c)));
    }
    out
}

fn same_state<const D: usize>(a: &PreparedCase<D>, b: &PreparedCase<D>) {
    assert_eq!(a.sim.time(), b.sim.time());
    assert_eq!(a.sim.steps(), b.sim.steps());
    let (x, y) = (bits(&a.sim), bits(&b.sim));
    let first = x.iter().zip(&y).position(|(p, q)| p != q);
    assert!(
        first.is_none() && x.len() == y.len(),
        "state differs at word {first:?}"
    );
}

fn same_files(a: &Path, b: &Path) {
    for f in [
        "gauges.csv",
        "energy.csv",
        "xt_stress.csv",
        "xt_damage.csv",
        "final.csv",
    ] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs after the restart");
    }
}

fn one(p: &Prepared) -> &PreparedCase<1> {
    match p {
        Prepared::One(p) => p,
        _ => unreachable!(),
    }
}

fn two(p: &Prepared) -> &PreparedCase<2> {
    match p {
        Prepared::Two(p) => p,
        _ => unreachable!(),
    }
}

#[test]
fn restarts_in_1d_with_spall_are_bitwise_identical() {
    let case = case_path("plate_impact_1d.toml");
    let set: Vec<String> = [
        "discretisation.spacing=2.5e-5",
        "time.end=2.6e-6",
        "output.snapshot_interval=5e-7",
    ]
    .map(String::from)
    .into();
    let whole = out_dir("1d-whole");
    let a = run(&case, &set, &whole, None, false);
    let a = one(&a);
    assert!(
        a.sim
            .damage()
            .faces()
            .is_some_and(|c| c.cut.iter().any(|&c| c))
            || a.sim.broken_bonds() > 0,
        "the case must have spalled by its end time to test the damage state"
    );
    // A periodic checkpoint before the end: the restart cuts the rows after it and appends.
    let mut periodic = set.clone();
    periodic.push("output.checkpoint_interval=7e-7".into());
    let cut = out_dir("1d-periodic");
    run(&case, &periodic, &cut, None, false);
    let b = run(&case, &[], &cut, None, true);
    same_state(a, one(&b));
    same_files(&whole, &cut);
    // Ctrl-C writes a checkpoint.
    let stopped = out_dir("1d-interrupted");
    run(&case, &set, &stopped, Some(300), false);
    let c = run(&case, &[], &stopped, None, true);
    same_state(a, one(&c));
    same_files(&whole, &stopped);
    // A checkpoint is refused by another case.
    let mut other = set.clone();
    other.push("time.cfl=0.3".into());
    let loaded = case::load(&case, &other).unwrap();
    let mut prepared = case::build(&loaded).unwrap();
    let opts = RunOptions {
        out_dir: Some(stopped.clone()),
        threads: 1,
        plots: false,
        restart: true,
        keep_checkpoint: false,
    };
    let err = tlsph::output::run_prepared(&mut prepared, &opts, &mut |_| true)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("checkpoint") && err.contains("another case"),
        "{err}"
    );
    for d in [whole, cut, stopped] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_restart_in_2d_with_symmetry_planes_is_bitwise_identical() {
    let case = case_path("plate_impact_2d.toml");
    let set: Vec<String> = ["time.end=6e-7"].map(String::from).into();
    let whole = out_dir("2d-whole");
    let a = run(&case, &set, &whole, None, false);
    let a = two(&a);
    assert!(!a.sim.halo().ghosts().is_empty());
    let stopped = out_dir("2d-interrupted");
    run(&case, &set, &stopped, Some(100), false);
    let b = run(&case, &[], &stopped, None, true);
    same_state(a, two(&b));
    same_files(&whole, &stopped);
    for d in [whole, stopped] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// A prescribed-velocity boundary (`cases/velocity_bar_1d.toml`) stopped while its wave runs and
/// continued: the held particles' work and internal force come back from the checkpoint, so
/// `energy.csv`'s `boundary_work` and the balance are those of the uninterrupted run.
#[test]
fn a_restart_with_a_velocity_boundary_is_bitwise_identical() {
    let case = case_path("velocity_bar_1d.toml");
    let set: Vec<String> = ["time.end=4e-7"].map(String::from).into();
    let whole = out_dir("velocity-whole");
    let a = run(&case, &set, &whole, None, false);
    let a = one(&a);
    assert!(a.sim.boundary_work() > 0.0);
    let stopped = out_dir("velocity-interrupted");
    run(&case, &set, &stopped, Some(300), false);
    let b = run(&case, &[], &stopped, None, true);
    same_state(a, one(&b));
    assert_eq!(
        a.sim.boundary_work().to_bits(),
        one(&b).sim.boundary_work().to_bits()
    );
    same_files(&whole, &stopped);
    let header = std::fs::read_to_string(whole.join("energy.csv")).unwrap();
    assert!(
        header.starts_with("time,kinetic,internal,boundary_work,total\n"),
        "{}",
        header.lines().next().unwrap_or_default()
    );
    for d in [whole, stopped] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Cracks in any direction: the turned periodic column (`cases/plate_impact_2d_turned.toml`,
/// cell-face openings and contact) cut short, stopped in the middle of the spall and
/// continued: the faces' openings, directions, cuts and jumps come back from the checkpoint.
#[test]
fn a_restart_with_cracks_on_a_turned_lattice_is_bitwise_identical() {
    let case = case_path("plate_impact_2d_turned.toml");
    // A thin flyer and target so that the target spalls within a short run.
    let set: Vec<String> = [
        "time.end=4e-7",
        "body.flyer.box.min=[-2.5e-4, 0.0]",
        "body.target.box.max=[5e-4, 2.23606797749979e-04]",
        "body.window.box.min=[5e-4, 0.0]",
        "body.window.box.max=[1.7e-3, 2.23606797749979e-04]",
        "gauge.gauge.position=[5e-4, 1.1e-04]",
        "gauge.interface_velocity.position=[5e-4, 1.1e-04]",
        "output.snapshot_interval=0",
    ]
    .map(String::from)
    .into();
    let whole = out_dir("turned-whole");
    let a = run(&case, &set, &whole, None, false);
    let a = two(&a);
    let cut = a
        .sim
        .damage()
        .faces()
        .expect("cell faces")
        .cut
        .iter()
        .filter(|&&c| c)
        .count();
    assert!(cut > 0, "the target must spall within the run");
    let stopped = out_dir("turned-interrupted");
    // Stop after the first faces have opened (about 0.26 us into the run).
    run(&case, &set, &stopped, Some(250), false);
    let b = run(&case, &[], &stopped, None, true);
    same_state(a, two(&b));
    same_files(&whole, &stopped);
    for d in [whole, stopped] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// A run that completes removes its checkpoint unless asked to keep it, and after a restart
/// `wall_time_total_s` counts both parts.
#[test]
fn a_completed_run_removes_its_checkpoint_and_counts_the_wall_time_of_every_part() {
    let case = case_path("plate_impact_1d.toml");
    let set: Vec<String> = ["discretisation.spacing=5e-5", "time.end=1e-6"]
        .map(String::from)
        .into();
    let dir = out_dir("1d-checkpoint");
    let go = |set: &[String], restart: bool, keep: bool, stop: Option<u64>| {
        let loaded = if restart {
            case::load(&dir.join("case.toml"), &[]).unwrap()
        } else {
            case::load(&case, set).unwrap()
        };
        let mut prepared = case::build(&loaded).unwrap();
        let opts = RunOptions {
            out_dir: Some(dir.clone()),
            threads: 1,
            plots: false,
            restart,
            keep_checkpoint: keep,
        };
        let mut steps = 0;
        let _ = tlsph::output::run_prepared(&mut prepared, &opts, &mut |_| {
            steps += 1;
            stop.is_none_or(|n| steps < n)
        });
        let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
        serde_json::from_str::<serde_json::Value>(&text).unwrap()
    };
    let checkpoint = dir.join("checkpoint.bin");
    // Interrupted: the checkpoint is kept for the restart.
    let first = go(&set, false, false, Some(50));
    assert_eq!(first["status"], "interrupted");
    assert_eq!(first["checkpoint"], "kept");
    assert!(checkpoint.is_file());
    // Continued to its end: removed, and the wall time of both parts counted.
    let second = go(&[], true, false, None);
    assert_eq!(second["status"], "completed");
    assert_eq!(second["checkpoint"], "removed");
    assert!(!checkpoint.exists());
    let wall = |s: &serde_json::Value, k: &str| s[k].as_f64().unwrap();
    // To the last bits of the numbers as read back (serde_json's parse of a float is not
    // correctly rounded in its last bit).
    let total = wall(&second, "wall_time_total_s");
    let parts = wall(&first, "wall_time_s") + wall(&second, "wall_time_s");
    assert!(
        (total - parts).abs() <= 1e-12 * total,
        "{total} against {parts}"
    );
    // Kept on request; none without a checkpoint.
    let mut periodic = set.clone();
    periodic.push("output.checkpoint_interval=5e-7".into());
    assert_eq!(go(&periodic, false, true, None)["checkpoint"], "kept");
    assert!(checkpoint.is_file());
    std::fs::remove_file(&checkpoint).unwrap();
    let plain = go(&set, false, false, None);
    assert_eq!(plain["checkpoint"], "none");
    assert_eq!(
        wall(&plain, "wall_time_total_s"),
        wall(&plain, "wall_time_s")
    );
    let _ = std::fs::remove_dir_all(&dir);
}
