//! Speed benchmark on the column of `docs/perf/lammps/in.plate_impact_1d` (3D, Cu flyer
//! 2 mm at 304 m/s on a Cu target 4 mm, 10 x 10 particles across, dx = 20 um, 30,000
//! particles), built from `cases/bench_column_3d.toml` through the library
//! (`tlsph::case::load` + `tlsph::case::build`). See `docs/performance.md`.
//!
//! ```text
//! cargo bench -p tlsph --bench column                         # headline + small sweep (~3 min)
//! TLSPH_BENCH_SWEEP=full cargo bench -p tlsph --bench column  # + 1e6 particles, width sweep
//! ```
//!
//! Every measurement runs in its own child process (this binary re-executed with `--child`),
//! so the peak memory (`VmHWM`) of each configuration is its own. A child builds the case,
//! takes `warmup` steps, then times `steps` calls of `Simulation::step` inside a rayon pool of
//! `threads` threads, each step on its own clock. Thread counts are run alternately, `reps`
//! times; the table gives the median run. Besides the plain rate (steps / wall time of the
//! run), it gives a *quiet* rate from the 10th percentile of the step time over blocks of 10
//! steps, which is close to what the code does when no other process takes the cores (the
//! machine is shared).
//!
//! Environment (all optional):
//! - `TLSPH_BENCH_STEPS` timed steps of the headline column (default 100), `TLSPH_BENCH_WARMUP`
//!   (default 5), `TLSPH_BENCH_REPS` repetitions (default 3; 0 skips the headline),
//!   `TLSPH_BENCH_THREADS` thread counts (default `1,2`);
//! - `TLSPH_BENCH_SWEEP`: `none`, `small` (default: 1e4, 3e4 and 1e5 particles, longer columns
//!   at 10 x 10), `full` (also 1e6 particles, and a sweep over the cross-section at 300
//!   layers up to 58 x 58 = 1e6); `TLSPH_BENCH_SWEEP_THREADS` (default 1);
//!   `TLSPH_BENCH_SWEEP_STEPS` overrides the steps of every sweep point;
//! - `TLSPH_BENCH_STAGES=1`: also time, interleaved with whole steps and on the current state,
//!   the stress stage (`tlsph::stress::update_particle` over all particles), its `F` loop
//!   alone (`tlsph::stress::deformation_gradient_solid`), the force stage
//!   (`tlsph::forces::compute_forces`) and the force stage with the hourglass coefficient 0;
//!   the rest of a step is the difference;
//! - `TLSPH_BENCH_SET`: extra `--set` overrides of the case, `;`-separated, for experiments
//!   (`TLSPH_BENCH_SET=numerics.hourglass=0.0` times a step without the hourglass control).
//!
//! Bonds are directed neighbour entries (`Simulation::bonds.len()`); bond-steps/s per core is
//! `bonds * steps / wall / threads`; the 2-thread efficiency is
//! `rate(2 threads) / (2 rate(1 thread))`.

use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;
use tlsph::bonds::BondKernels;
use tlsph::case::{self, Prepared};
use tlsph::damage::bond::BondDamage;
use tlsph::forces::{compute_forces, ForceInputs};
use tlsph::stress::{deformation_gradient_solid, update_particle, StressInputs};
use tlsph::Simulation;

/// dx of the column (m); must match `cases/bench_column_3d.toml`.
const DX: f64 = 2.0e-5;
/// Steps per block of the per-step statistics.
const BLOCK: usize = 10;

/// One column: flyer and target lengths in lattice layers, particles across (y and z).
#[derive(Debug, Clone, Copy)]
struct Column {
    flyer: usize,
    target: usize,
    width: usize,
}

impl Column {
    /// The column of the case file (and of the LAMMPS deck with dx 0.02, ny 10).
    const BENCH: Column = Column {
        flyer: 100,
        target: 200,
        width: 10,
    };

    /// `--set` overrides of `cases/bench_column_3d.toml` for this column (for `BENCH` they
    /// repeat the file's values).
    fn overrides(&self) -> Vec<String> {
        let lf = self.flyer as f64 * DX;
        let lt = self.target as f64 * DX;
        let w = self.width as f64 * DX;
        vec![
            format!("body.flyer.box.min=[{:e}, 0.0, 0.0]", -lf),
            format!("body.flyer.box.max=[0.0, {w:e}, {w:e}]"),
            format!("body.target.box.max=[{lt:e}, {w:e}, {w:e}]"),
            format!(
                "gauge.stress_2mm.position=[{:e}, {:e}, {:e}]",
                0.5 * lt,
                0.5 * w,
                0.5 * w
            ),
        ]
    }
}

/// What a child reports.
#[derive(Debug, Clone, Copy, Default)]
struct Measurement {
    particles: usize,
    bonds: usize,
    threads: usize,
    steps: usize,
    build_s: f64,
    wall_s: f64,
    cpu_s: f64,
    /// 10th percentile and median of the step time over blocks of `BLOCK` steps (s).
    step_p10: f64,
    step_med: f64,
    /// Stage split (medians of interleaved timings, s): whole step, stress, forces.
    split_step: f64,
    split: Split,
    hwm_build: u64,
    hwm: u64,
    rss: u64,
    /// Bytes allocated (capacity) and used (length) by the CSR bonds (with the kernel-table ids)
    /// and by the pairs.
    bonds_cap: u64,
    bonds_len: u64,
    pairs_cap: u64,
    pairs_len: u64,
}

impl Measurement {
    fn particle_steps_per_s(&self) -> f64 {
        (self.particles * self.steps) as f64 / self.wall_s
    }
    fn quiet_particle_steps_per_s(&self) -> f64 {
        self.particles as f64 / self.step_p10
    }
    fn bond_steps_per_s_per_core(&self) -> f64 {
        (self.bonds * self.steps) as f64 / self.wall_s / self.threads as f64
    }
    fn quiet_bond_steps_per_s_per_core(&self) -> f64 {
        self.bonds as f64 / self.step_p10 / self.threads as f64
    }
    fn cpu_share(&self) -> f64 {
        self.cpu_s / self.wall_s / self.threads as f64
    }
}

fn case_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/bench_column_3d.toml")
}

fn status_kb(key: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(key))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
        })
        .unwrap_or(0)
}

/// CPU time (user + system) of the whole process so far (s), from `/proc/self/stat`.
fn cpu_time_s() -> f64 {
    let ticks = std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            // The fields after the command name `(...)`; utime and stime are fields 14, 15.
            let rest = &s[s.rfind(')')? + 2..];
            let f: Vec<&str> = rest.split_whitespace().collect();
            Some(f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?)
        })
        .unwrap_or(f64::NAN);
    ticks / 100.0 // USER_HZ
}

fn build(col: Column) -> Simulation<3> {
    let mut overrides = col.overrides();
    if let Ok(extra) = std::env::var("TLSPH_BENCH_SET") {
        overrides.extend(
            extra
                .split(';')
                .filter(|s| !s.trim().is_empty())
                .map(String::from),
        );
    }
    let loaded = case::load(&case_path(), &overrides).expect("bench case loads");
    match case::build(&loaded).expect("bench case builds") {
        Prepared::Three(p) => p.sim,
        _ => panic!("bench_column_3d.toml must be 3D"),
    }
}

/// Stage timings of one step (s).
#[derive(Debug, Clone, Copy, Default)]
struct Split {
    /// The stress stage (all particles): `F` loop and constitutive update.
    stress: f64,
    /// The `F` loop alone (`tlsph::stress::deformation_gradient_solid`).
    fgrad: f64,
    /// The force stage (stress pair forces and hourglass control).
    forces: f64,
    /// The force stage with the hourglass coefficient set to 0 (stress pair forces only).
    forces_no_hg: f64,
}

/// Times the stress stage (all particles), the `F` loop alone, the force stage, and the force
/// stage without hourglass control, on the current state (the inputs of the step before are
/// approximated by the current ones: same arithmetic, same memory traffic).
fn time_stages(sim: &Simulation<3>) -> Split {
    let p = sim.particles();
    let n = sim.len();
    let dt = sim.last_dt().max(1e-12);
    let view = sim.damage().view();
    let sinp = StressInputs::new(
        &p.reference,
        &p.motion,
        sim.topology(),
        sim.model(),
        view,
        &p.deformation.f,
        dt,
    );
    let state = &p.thermo.state;
    let stress = &p.thermo.stress;
    let mut out = vec![update_particle(&sinp, 0, &state[0], &stress[0]); n];
    let t0 = Instant::now();
    out.par_iter_mut()
        .enumerate()
        .for_each(|(i, o)| *o = update_particle(&sinp, i, &state[i], &stress[i]));
    let stress = t0.elapsed().as_secs_f64();
    std::hint::black_box(&out);

    // The `F` loop alone: the stress stage's own bond sum, without the constitutive update.
    let mut fs = vec![p.deformation.f[0]; n];
    let t0 = Instant::now();
    fs.par_iter_mut()
        .enumerate()
        .for_each(|(i, f)| *f = deformation_gradient_solid(&sinp, i));
    let fgrad = t0.elapsed().as_secs_f64();
    std::hint::black_box(&fs);

    let xi: Vec<_> = (0..n)
        .map(|i| {
            let mut w = p.motion.x[i];
            w[0] -= view.offsets[p.reference.layer[i] as usize];
            w
        })
        .collect();
    let finp = ForceInputs::new(p, sim.topology(), sim.model(), view, &xi, &p.motion.v, 0);
    let mut acc = vec![p.motion.acc[0]; n];
    let mut heating = vec![0.0; n];
    let t0 = Instant::now();
    compute_forces(
        &finp,
        &mut acc,
        &mut heating,
        &mut vec![tlsph::dim::Vector::<3>::zeros(); n],
    );
    let forces = t0.elapsed().as_secs_f64();
    std::hint::black_box((&acc, &heating));
    let no_hg = ForceInputs {
        hourglass: 0.0,
        ..finp
    };
    let t0 = Instant::now();
    compute_forces(
        &no_hg,
        &mut acc,
        &mut heating,
        &mut vec![tlsph::dim::Vector::<3>::zeros(); n],
    );
    let forces_no_hg = t0.elapsed().as_secs_f64();
    std::hint::black_box((&acc, &heating));
    Split {
        stress,
        fgrad,
        forces,
        forces_no_hg,
    }
}

fn quantile(mut v: Vec<f64>, q: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn median(v: Vec<f64>) -> f64 {
    quantile(v, 0.5)
}

/// Bytes of a vector's allocation (`capacity`) or of its elements (`len`).
fn bytes<T>(v: &Vec<T>, capacity: bool) -> u64 {
    ((if capacity { v.capacity() } else { v.len() }) * std::mem::size_of::<T>()) as u64
}

/// The child: build, warm up, time; prints one `RESULT` line.
/// Bytes of the per-bond offset ids of the kernel table.
fn kernel_ids(kernels: &BondKernels<3>, capacity: bool) -> u64 {
    match kernels {
        BondKernels::Lattice { id, .. } => bytes(id, capacity),
        BondKernels::Computed { .. } => 0,
    }
}

fn child(col: Column, threads: usize, warmup: usize, steps: usize, stages: bool) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    pool.install(|| {
        let t0 = Instant::now();
        let mut sim = build(col);
        let build_s = t0.elapsed().as_secs_f64();
        let hwm_build = status_kb("VmHWM:");
        for _ in 0..warmup {
            sim.step().expect("warm-up step");
        }
        let mut per_step = Vec::with_capacity(steps);
        let c0 = cpu_time_s();
        let t0 = Instant::now();
        for _ in 0..steps {
            let t = Instant::now();
            sim.step().expect("timed step");
            per_step.push(t.elapsed().as_secs_f64());
        }
        let wall_s = t0.elapsed().as_secs_f64();
        let cpu_s = cpu_time_s() - c0;
        // Mean step time of each block of `BLOCK` consecutive steps (LAMMPS's thermo
        // interval in the timing runs of docs/performance.md, so the quantiles compare).
        let blocks: Vec<f64> = per_step
            .chunks(BLOCK.min(per_step.len().max(1)))
            .map(|c| c.iter().sum::<f64>() / c.len() as f64)
            .collect();
        // Stage split: a whole step, the stress stage alone and the force stage alone,
        // interleaved so that a change of the machine's load hits all three alike.
        let mut whole = Vec::new();
        let mut splits = Vec::new();
        if stages {
            for _ in 0..9 {
                let t = Instant::now();
                sim.step().expect("stage step");
                whole.push(t.elapsed().as_secs_f64());
                splits.push(time_stages(&sim));
            }
        }
        let med_of = |f: fn(&Split) -> f64| median(splits.iter().map(f).collect());
        let no_pairs = Vec::new();
        let pair_damage = sim
            .damage()
            .model::<BondDamage>()
            .map_or(&no_pairs, |b| &b.pair_damage);
        println!(
            "RESULT particles={} bonds={} threads={} steps={} build_s={:.6} wall_s={:.6} \
             cpu_s={:.3} step_p10={:.6} step_med={:.6} split_step={:.6} split_stress={:.6} \
             split_fgrad={:.6} split_forces={:.6} split_forces_no_hg={:.6} hwm_build_kb={} \
             hwm_kb={} rss_kb={} bonds_cap={} bonds_len={} pairs_cap={} pairs_len={}",
            sim.len(),
            sim.topology().bonds().len(),
            threads,
            steps,
            build_s,
            wall_s,
            cpu_s,
            quantile(blocks.clone(), 0.1),
            median(blocks),
            median(whole),
            med_of(|s| s.stress),
            med_of(|s| s.fgrad),
            med_of(|s| s.forces),
            med_of(|s| s.forces_no_hg),
            hwm_build,
            status_kb("VmHWM:"),
            status_kb("VmRSS:"),
            bytes(&sim.topology().bonds().offsets, true)
                + bytes(&sim.topology().bonds().neighbour, true)
                + bytes(&sim.topology().bonds().pair, true)
                + kernel_ids(sim.topology().kernels(), true),
            bytes(&sim.topology().bonds().offsets, false)
                + bytes(&sim.topology().bonds().neighbour, false)
                + bytes(&sim.topology().bonds().pair, false)
                + kernel_ids(sim.topology().kernels(), false),
            bytes(&sim.topology().pairs().i, true)
                + bytes(&sim.topology().pairs().j, true)
                + bytes(&sim.topology().pairs().area, true)
                + bytes(pair_damage, true),
            bytes(&sim.topology().pairs().i, false)
                + bytes(&sim.topology().pairs().j, false)
                + bytes(&sim.topology().pairs().area, false)
                + bytes(pair_damage, false),
        );
    });
}

fn run_child(
    col: Column,
    threads: usize,
    warmup: usize,
    steps: usize,
    stages: bool,
) -> Measurement {
    let exe = std::env::current_exe().expect("current exe");
    let out = Command::new(exe)
        .args([
            "--child".to_string(),
            col.flyer.to_string(),
            col.target.to_string(),
            col.width.to_string(),
            threads.to_string(),
            warmup.to_string(),
            steps.to_string(),
            (stages as u8).to_string(),
        ])
        .output()
        .expect("child runs");
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .find(|l| l.starts_with("RESULT "))
        .unwrap_or_else(|| {
            panic!(
                "child failed: {}\n{}",
                text,
                String::from_utf8_lossy(&out.stderr)
            )
        });
    let mut m = Measurement::default();
    for kv in line.split_whitespace().skip(1) {
        let (k, v) = kv.split_once('=').expect("key=value");
        let f = || v.parse::<f64>().expect("number");
        let kib = || v.parse::<u64>().expect("integer") * 1024;
        match k {
            "particles" => m.particles = f() as usize,
            "bonds" => m.bonds = f() as usize,
            "threads" => m.threads = f() as usize,
            "steps" => m.steps = f() as usize,
            "build_s" => m.build_s = f(),
            "wall_s" => m.wall_s = f(),
            "cpu_s" => m.cpu_s = f(),
            "step_p10" => m.step_p10 = f(),
            "step_med" => m.step_med = f(),
            "split_step" => m.split_step = f(),
            "split_stress" => m.split.stress = f(),
            "split_fgrad" => m.split.fgrad = f(),
            "split_forces" => m.split.forces = f(),
            "split_forces_no_hg" => m.split.forces_no_hg = f(),
            "hwm_build_kb" => m.hwm_build = kib(),
            "hwm_kb" => m.hwm = kib(),
            "rss_kb" => m.rss = kib(),
            "bonds_cap" => m.bonds_cap = f() as u64,
            "bonds_len" => m.bonds_len = f() as u64,
            "pairs_cap" => m.pairs_cap = f() as u64,
            "pairs_len" => m.pairs_len = f() as u64,
            _ => {}
        }
    }
    m
}

fn env_usize(key: &str, default: usize) -> usize {
    std::env::var(key)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The run with the median wall time.
fn median_run(runs: &[Measurement]) -> Measurement {
    let mut sorted = runs.to_vec();
    sorted.sort_by(|a, b| a.wall_s.partial_cmp(&b.wall_s).unwrap());
    sorted[(sorted.len() - 1) / 2]
}

/// The headline column for each thread count, `reps` alternating runs.
fn headline(threads: &[usize], reps: usize, warmup: usize, steps: usize, stages: bool) {
    let mut runs: Vec<Vec<Measurement>> = vec![Vec::new(); threads.len()];
    for rep in 0..reps {
        for (k, &t) in threads.iter().enumerate() {
            let m = run_child(Column::BENCH, t, warmup, steps, stages);
            println!(
                "  rep {rep} threads {t}: {:.3} s, {:.4e} particle-steps/s (quiet {:.4e}), \
                 CPU {:.0} % of {t} core(s)",
                m.wall_s,
                m.particle_steps_per_s(),
                m.quiet_particle_steps_per_s(),
                100.0 * m.cpu_share()
            );
            runs[k].push(m);
        }
    }
    let med: Vec<Measurement> = runs.iter().map(|r| median_run(r)).collect();
    let m0 = med[0];
    println!();
    println!(
        "column: {} particles, {} bonds (directed), {:.2} bonds/particle, build {:.2} s",
        m0.particles,
        m0.bonds,
        m0.bonds as f64 / m0.particles as f64,
        m0.build_s
    );
    println!(
        "{:>7} {:>5} {:>8} {:>8} {:>8} {:>13} {:>15} {:>7} {:>13} {:>15} {:>7} {:>5} {:>8} {:>8}",
        "threads",
        "steps",
        "wall_s",
        "min_s",
        "max_s",
        "particle-st/s",
        "bond-st/s/core",
        "effic",
        "quiet p-st/s",
        "quiet b-st/s/c",
        "effic",
        "CPU%",
        "HWM_B/p",
        "RSS_B/p"
    );
    let base = med.iter().find(|m| m.threads == 1).copied();
    for (k, m) in med.iter().enumerate() {
        let walls: Vec<f64> = runs[k].iter().map(|r| r.wall_s).collect();
        let eff = base.map_or(f64::NAN, |b| {
            m.particle_steps_per_s() / (b.particle_steps_per_s() * m.threads as f64)
        });
        let quiet_eff = base.map_or(f64::NAN, |b| {
            m.quiet_particle_steps_per_s() / (b.quiet_particle_steps_per_s() * m.threads as f64)
        });
        println!(
            "{:>7} {:>5} {:>8.3} {:>8.3} {:>8.3} {:>13.4e} {:>15.4e} {:>6.1}% {:>13.4e} {:>15.4e} \
             {:>6.1}% {:>5.0} {:>8.0} {:>8.0}",
            m.threads,
            m.steps,
            m.wall_s,
            walls.iter().cloned().fold(f64::INFINITY, f64::min),
            walls.iter().cloned().fold(0.0, f64::max),
            m.particle_steps_per_s(),
            m.bond_steps_per_s_per_core(),
            100.0 * eff,
            m.quiet_particle_steps_per_s(),
            m.quiet_bond_steps_per_s_per_core(),
            100.0 * quiet_eff,
            100.0 * m.cpu_share(),
            m.hwm as f64 / m.particles as f64,
            m.rss as f64 / m.particles as f64,
        );
    }
    println!(
        "(median run of {reps}; quiet = from the 10th percentile of the step time over blocks of 10 steps; CPU% = \
         CPU time / (wall time x threads); HWM_B/p = peak resident memory (VmHWM) of the \
         process / particles ({:.0} B/p of it reached by the end of the build), RSS_B/p = \
         resident at the end; both include the fixed size of the process)",
        m0.hwm_build as f64 / m0.particles as f64
    );
    let per = |b: u64| b as f64 / m0.particles as f64;
    println!(
        "allocated per particle: CSR bonds {:.0} B ({:.0} B used), pairs {:.0} B ({:.0} B used)",
        per(m0.bonds_cap),
        per(m0.bonds_len),
        per(m0.pairs_cap),
        per(m0.pairs_len)
    );
    if stages {
        println!();
        println!("stage split (medians of 9 interleaved timings; percentages of a whole step):");
        for m in &med {
            let step = m.split_step;
            let sp = m.split;
            let pct = |x: f64| 100.0 * x / step;
            let rest = step - sp.stress - sp.forces;
            let hg = sp.forces - sp.forces_no_hg;
            let point = sp.stress - sp.fgrad;
            println!(
                "  {} thread(s): step {:.1} ms = stress stage {:.1} ms ({:.0} %: F loop {:.0} %, \
                 point update {:.0} %) + force stage {:.1} ms ({:.0} %: stress pair forces \
                 {:.0} %, hourglass control {:.0} %) + rest {:.1} ms ({:.0} %)",
                m.threads,
                1e3 * step,
                1e3 * sp.stress,
                pct(sp.stress),
                pct(sp.fgrad),
                pct(point),
                1e3 * sp.forces,
                pct(sp.forces),
                pct(sp.forces_no_hg),
                pct(hg),
                1e3 * rest,
                pct(rest),
            );
            println!(
                "    per bond-step: F loop {:.1} ns, stress pair force {:.1} ns, hourglass {:.1} \
                 ns; point update {:.0} ns per particle",
                1e9 * sp.fgrad * m.threads as f64 / m.bonds as f64,
                1e9 * sp.forces_no_hg * m.threads as f64 / m.bonds as f64,
                1e9 * hg * m.threads as f64 / m.bonds as f64,
                1e9 * point * m.threads as f64 / m.particles as f64,
            );
        }
    }
}

/// Cost per particle-step and per bond-step over column sizes.
fn sweep(kind: &str, threads: usize, warmup: usize, steps: Option<usize>) {
    let col = |flyer, target, width| Column {
        flyer,
        target,
        width,
    };
    let mut points: Vec<(Column, usize)> = Vec::new();
    if kind == "none" {
        return;
    }
    // Longer columns at 10 x 10 (flyer : target = 1 : 2): bonds per particle fixed.
    points.push((col(33, 67, 10), 100));
    points.push((Column::BENCH, 50));
    points.push((col(333, 667, 10), 30));
    if kind == "full" {
        points.push((col(3333, 6667, 10), 10));
        // Wider cross-sections at 300 layers: more bulk, more bonds per particle.
        for (w, st) in [(6, 100), (18, 30), (32, 20), (58, 10)] {
            points.push((col(100, 200, w), st));
        }
    }
    println!();
    println!("size sweep, {threads} thread(s), {warmup} warm-up steps:");
    println!(
        "{:>9} {:>6} {:>6} {:>7} {:>5} {:>7} {:>8} {:>13} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>7} {:>5} {:>9}",
        "particles",
        "layers",
        "width",
        "bonds/p",
        "steps",
        "build_s",
        "wall_s",
        "particle-st/s",
        "ns/p-st",
        "ns/b-st",
        "quiet",
        "quiet",
        "HWM_B/p",
        "RSS_B/p",
        "HWM_GiB",
        "CPU%",
        "slack_B/p"
    );
    println!(
        "{:>9} {:>6} {:>6} {:>7} {:>5} {:>7} {:>8} {:>13} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>7} {:>5} {:>9}",
        "", "", "", "", "", "", "", "", "", "", "ns/p-st", "ns/b-st", "", "", "", "", ""
    );
    for (c, st) in points {
        let st = steps.unwrap_or(st);
        let m = run_child(c, threads, warmup, st, false);
        let core_s = m.wall_s * m.threads as f64;
        let quiet_core_s = m.step_p10 * m.threads as f64;
        println!(
            "{:>9} {:>6} {:>6} {:>7.2} {:>5} {:>7.2} {:>8.3} {:>13.4e} {:>9.1} {:>9.1} {:>9.1} \
             {:>9.1} {:>8.0} {:>8.0} {:>7.3} {:>5.0} {:>9.0}",
            m.particles,
            c.flyer + c.target,
            format!("{}x{}", c.width, c.width),
            m.bonds as f64 / m.particles as f64,
            m.steps,
            m.build_s,
            m.wall_s,
            m.particle_steps_per_s(),
            1e9 * core_s / (m.particles * m.steps) as f64,
            1e9 * core_s / (m.bonds * m.steps) as f64,
            1e9 * quiet_core_s / m.particles as f64,
            1e9 * quiet_core_s / m.bonds as f64,
            m.hwm as f64 / m.particles as f64,
            m.rss as f64 / m.particles as f64,
            m.hwm as f64 / (1u64 << 30) as f64,
            100.0 * m.cpu_share(),
            (m.bonds_cap + m.pairs_cap - m.bonds_len - m.pairs_len) as f64 / m.particles as f64,
        );
    }
    println!(
        "(ns/p-st, ns/b-st: core-nanoseconds per particle-step and per bond-step of the whole \
         run; quiet: the same from the 10th percentile of the step time over blocks of 10 steps; \
         slack_B/p: allocated but unused capacity of the bond and pair vectors per particle)"
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(pos) = args.iter().position(|a| a == "--child") {
        let n = |k: usize| -> usize { args[pos + k].parse().expect("child argument") };
        let col = Column {
            flyer: n(1),
            target: n(2),
            width: n(3),
        };
        child(col, n(4), n(5), n(6), n(7) != 0);
        return;
    }

    let steps = env_usize("TLSPH_BENCH_STEPS", 100);
    let warmup = env_usize("TLSPH_BENCH_WARMUP", 5);
    let reps = env_usize("TLSPH_BENCH_REPS", 3);
    let stages = std::env::var("TLSPH_BENCH_STAGES").is_ok_and(|v| v == "1");
    let threads: Vec<usize> = std::env::var("TLSPH_BENCH_THREADS")
        .unwrap_or_else(|_| "1,2".into())
        .split(',')
        .filter_map(|t| t.trim().parse().ok())
        .collect();
    let kind = std::env::var("TLSPH_BENCH_SWEEP").unwrap_or_else(|_| "small".into());

    println!(
        "tlsph column benchmark: {} (dx = 20 um), {steps} timed steps after {warmup} warm-up, \
         {reps} alternating repetitions, threads {threads:?}, {} cores available",
        case_path().display(),
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    if let Ok(extra) = std::env::var("TLSPH_BENCH_SET") {
        println!("extra overrides: {extra}");
    }
    if reps > 0 && !threads.is_empty() {
        headline(&threads, reps, warmup, steps, stages);
    }
    sweep(
        &kind,
        env_usize("TLSPH_BENCH_SWEEP_THREADS", 1),
        warmup.min(3),
        std::env::var("TLSPH_BENCH_SWEEP_STEPS")
            .ok()
            .and_then(|v| v.parse::<usize>().ok()),
    );
}
