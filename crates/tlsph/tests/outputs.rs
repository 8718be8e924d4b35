//! The crack outputs of 2D and 3D runs with facet damage: `cracks.pvd` + `cracks/*.vtu` read
//! back against the faces of the simulation, and `damage_map.png` drawn by the run and by a
//! redraw; a 1D run writes neither. The spall block of `summary.json`: a spall strength only
//! where the sample can fail and was damaged, else `null` with a note that says why. A run
//! kept in memory (`run_prepared_collecting`): without an output directory it writes nothing,
//! and its tables and summary are those of the files a run with one writes.

use std::path::{Path, PathBuf};
use tlsph::case::{self, Prepared};
use tlsph::output::figures::draw_run;
use tlsph::output::files::read_csv;
use tlsph::output::{Collected, RunOptions, Summary};

fn out_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tlsph-outputs-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// A short column that spalls within its end time: a 0.4 mm flyer at 304 m/s on a free 0.8 mm
/// target, dx = 40 um, facet damage; in 2D and 3D periodic along y (5 periods of the lattice
/// turned by atan(1/2) in 2D); `extra` holds more keys of `[discretisation]`.
fn column(dimension: usize, extra: &str) -> String {
    let (upper, zero) = match dimension {
        1 => ("", ""),
        2 => (", 4.47213595499958e-4", ", 0.0"),
        _ => (", 2.4e-4, 1.6e-4", ", 0.0, 0.0"),
    };
    let periodic = if dimension == 1 {
        ""
    } else {
        "[[boundary]]\nkind = \"periodic\"\naxis = \"y\"\n"
    };
    format!(
        r#"
title = "Crack outputs test column, {dimension}D"
dimension = {dimension}
[time]
end = 0.42e-6
[discretisation]
spacing = 4.0e-5
{extra}
[material.copper]
density = 8930.0
eos = {{ model = "mie_gruneisen", c0 = 3940.0, s = 1.49, gamma0 = 2.0 }}
strength = {{ model = "von_mises", shear_modulus = 47.7e9, yield_stress = 0.12e9 }}
damage = {{ model = "cochran_banner", spall_strength = 1.4e9, critical_opening = 5.0e-6, variant = "facets" }}
[[body]]
name = "flyer"
material = "copper"
box = {{ min = [-0.4e-3{zero}], max = [0.0{upper}] }}
velocity = [304.0{zero}]
[[body]]
name = "target"
material = "copper"
box = {{ min = [0.0{zero}], max = [0.8e-3{upper}] }}
[[interface]]
bodies = ["flyer", "target"]
kind = "contact"
{periodic}
[output]
directory = "out/column"
history_interval = 1.0e-8
snapshot_interval = 1.0e-7
"#
    )
}

fn run(text: &str, dir: &Path) -> Prepared {
    let loaded = case::load_str(text, "column.toml", &[]).unwrap();
    let mut prepared = case::build(&loaded).unwrap();
    let opts = RunOptions {
        out_dir: Some(dir.to_path_buf()),
        threads: 1,
        plots: true,
        restart: false,
        keep_checkpoint: false,
    };
    tlsph::output::run_prepared(&mut prepared, &opts, &mut |_| true).unwrap();
    prepared
}

/// The value of attribute `key` in `tag`.
fn attr<'t>(tag: &'t str, key: &str) -> &'t str {
    let start = tag.find(&format!(" {key}=\"")).unwrap() + key.len() + 3;
    &tag[start..start + tag[start..].find('"').unwrap()]
}

/// One array of a VTU: name, little-endian 8-byte words, raw bytes.
type Array = (String, Vec<u64>, Vec<u8>);

/// One zlib-compressed array at the start of `data` (`vtkZLibDataCompressor`: the `UInt64`
/// words `[blocks, block size, partial last block, compressed sizes]`, then the blocks): its
/// raw bytes.
fn decompress(data: &[u8]) -> Vec<u8> {
    use std::io::Read;
    let word = |k: usize| u64::from_le_bytes(data[8 * k..8 * k + 8].try_into().unwrap()) as usize;
    let mut at = 8 * (3 + word(0));
    let mut raw = Vec::new();
    for b in 0..word(0) {
        let size = word(3 + b);
        flate2::read::ZlibDecoder::new(&data[at..at + size])
            .read_to_end(&mut raw)
            .unwrap();
        at += size;
    }
    raw
}

/// A VTU of the project's writer read back: `NumberOfCells`, and each array by name as raw
/// little-endian words.
fn read_vtu(path: &Path) -> (usize, Vec<Array>) {
    let raw = std::fs::read(path).unwrap();
    let marker = b"<AppendedData encoding=\"raw\">";
    let at = raw.windows(marker.len()).position(|w| w == marker).unwrap();
    let header = String::from_utf8(raw[..at].to_vec()).unwrap();
    let data = &raw[at + marker.len()..];
    let data = &data[data.iter().position(|&b| b == b'_').unwrap() + 1..];
    let cells = attr(&header, "NumberOfCells").parse().unwrap();
    let arrays = header
        .match_indices("<DataArray ")
        .map(|(i, _)| {
            let tag = &header[i..i + header[i..].find("/>").unwrap()];
            let offset: usize = attr(tag, "offset").parse().unwrap();
            let bytes = decompress(&data[offset..]);
            let words = bytes
                .chunks_exact(8)
                .map(|c| u64::from_le_bytes(c.try_into().unwrap()))
                .collect();
            (attr(tag, "Name").to_string(), words, bytes)
        })
        .collect();
    (cells, arrays)
}

fn floats(arrays: &[Array], name: &str) -> Vec<f64> {
    let a = arrays.iter().find(|a| a.0 == name).unwrap();
    a.1.iter().map(|&w| f64::from_bits(w)).collect()
}

/// The `file` entries of a `.pvd`.
fn pvd_files(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| l.contains("<DataSet "))
        .map(|l| attr(l, "file").to_string())
        .collect()
}

/// Checks the crack series of a finished run in `dir` against its faces: the last file holds
/// one cell of `points` points per face with damage, in face order, with the face's state,
/// centred on the midpoint of the current positions of its two particles.
fn check_cracks<const D: usize>(dir: &Path, sim: &tlsph::Simulation<D>, shape: u8, points: usize) {
    let files = pvd_files(&dir.join("cracks.pvd"));
    assert_eq!(files.len(), pvd_files(&dir.join("particles.pvd")).len());
    let (cells, arrays) = read_vtu(&dir.join(files.last().unwrap()));
    let c = sim.damage().faces().expect("cell faces");
    let damaged: Vec<usize> = (0..c.len()).filter(|&f| c.damage(f) > 0.0).collect();
    assert!(damaged.iter().any(|&f| c.cut[f]), "the column must spall");
    assert_eq!(cells, damaged.len());
    let types = &arrays.iter().find(|a| a.0 == "types").unwrap().2;
    assert!(types.len() == cells && types.iter().all(|&t| t == shape));
    let face = floats(&arrays, "face");
    let damage = floats(&arrays, "damage");
    let opening = floats(&arrays, "opening");
    let cut = floats(&arrays, "cut");
    let direction = floats(&arrays, "direction");
    let xyz = floats(&arrays, "Points");
    assert_eq!(xyz.len(), 3 * points * cells);
    let x = &sim.particles().motion.x;
    for (k, &f) in damaged.iter().enumerate() {
        assert_eq!(face[k], f as f64);
        assert_eq!(damage[k], c.damage(f));
        assert_eq!(opening[k], c.opening(f));
        assert_eq!(cut[k], f64::from(u8::from(c.cut[f])));
        for a in 0..D {
            assert_eq!(direction[3 * k + a], c.direction(f)[a]);
            let [p, q] = c.sides[f];
            let mid = 0.5 * (x[p as usize][a] + x[q as usize][a]);
            let centre: f64 = (0..points)
                .map(|m| xyz[3 * (points * k + m) + a])
                .sum::<f64>()
                / points as f64;
            assert!((centre - mid).abs() < 1e-12, "face {f}: {centre} vs {mid}");
        }
    }
}

fn check_damage_map(dir: &Path) {
    let png = dir.join("damage_map.png");
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert!(bytes.len() > 20_000, "only {} bytes", bytes.len());
    std::fs::remove_file(&png).unwrap();
    let drawn = draw_run(dir).unwrap();
    assert!(drawn.contains(&png) && png.exists(), "{drawn:?}");
}

#[test]
fn a_2d_turned_column_writes_the_crack_surface_and_the_damage_map() {
    let dir = out_dir("2d");
    let lateral = "lattice_rotation = { angle = 26.56505117707799 }";
    let prepared = run(&column(2, lateral), &dir);
    let Prepared::Two(p) = &prepared else {
        unreachable!()
    };
    check_cracks(&dir, &p.sim, 3, 2);
    check_damage_map(&dir);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_3d_column_writes_the_crack_surface_and_the_damage_map() {
    let dir = out_dir("3d");
    let text = column(3, "")
        + "\n[[boundary]]\nkind = \"symmetry\"\nnormal = [0.0, 0.0, 1.0]\npoint = [0.0, 0.0, 0.0]\n"
        + "[[boundary]]\nkind = \"symmetry\"\nnormal = [0.0, 0.0, 1.0]\npoint = [0.0, 0.0, 1.6e-4]\n";
    let prepared = run(&text, &dir);
    let Prepared::Three(p) = &prepared else {
        unreachable!()
    };
    check_cracks(&dir, &p.sim, 9, 4);
    check_damage_map(&dir);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_1d_run_writes_neither() {
    let dir = out_dir("1d");
    run(&column(1, ""), &dir);
    assert!(dir.join("final.csv").exists());
    for f in ["cracks.pvd", "cracks", "damage_map.png"] {
        assert!(!dir.join(f).exists(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The canonical 1D case (`cases/NAME.toml`) run to its end at dx = 50 um with `set`, without
/// figures: its spall block and note.
fn spall_of(name: &str, text_edit: &dyn Fn(String) -> String, set: &[&str]) -> Summary {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../cases/{name}.toml"));
    let text = text_edit(std::fs::read_to_string(path).unwrap());
    let mut overrides = vec![String::from("discretisation.spacing=5e-5")];
    overrides.extend(set.iter().map(|s| s.to_string()));
    let loaded = case::load_str(&text, name, &overrides).unwrap();
    let mut prepared = case::build(&loaded).unwrap();
    let dir = out_dir(&format!("spall-{}", set.len()));
    let opts = RunOptions {
        out_dir: Some(dir.clone()),
        threads: 1,
        plots: false,
        restart: false,
        keep_checkpoint: false,
    };
    let summary = tlsph::output::run_prepared(&mut prepared, &opts, &mut |_| true).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    summary
}

/// The note of a run without a spall block, which must name `why`.
fn assert_no_spall(s: &Summary, why: &str) {
    assert!(s.spall.is_none(), "a spall block: {:?}", s.spall);
    let note = s.spall_note.as_deref().unwrap_or("");
    assert!(note.contains(why), "note `{note}` does not say `{why}`");
}

#[test]
fn a_spall_strength_is_read_only_where_the_sample_spalled() {
    let same = |t: String| t;
    // The control: the canonical case spalls, and its window gauge gives the spall strength,
    // 1.53 GPa at this coarse spacing (1.40 GPa at 5 um, docs/spall-analysis.md) against the
    // model's sigma_s = 1.4 GPa.
    let s = spall_of("plate_impact_1d", &same, &[]);
    let a = s.spall.as_ref().expect("the canonical case spalls");
    assert!(s.spall_note.is_none());
    assert!((a.spall_strength / 1.4e9 - 1.0).abs() < 0.15, "{a:?}");
    // No damage model anywhere: its pullback (the full release and a reverberation) read
    // 4.58 GPa.
    assert_no_spall(
        &spall_of("plate_impact_1d_nodamage", &same, &[]),
        "no damage model",
    );
    // Tantalum without damage: no spall strength that reads as tantalum's.
    let tantalum = |t: String| {
        let start = t.find("density = 8930.0").unwrap();
        let end = t.find("[material.pmma]").unwrap();
        format!("{}preset = \"tantalum\"\n\n{}", &t[..start], &t[end..])
    };
    let s = spall_of("plate_impact_1d_nodamage", &tantalum, &[]);
    assert_no_spall(&s, "no damage model");
    // The flyer can fail, the sample cannot.
    let intact_target = |t: String| {
        t.replace(
            "[material.pmma]",
            "[material.intact]\npreset = \"copper_ofhc\"\n\n[material.pmma]",
        )
        .replacen(
            "material = \"copper\"\nbox = { min = [0.0]",
            "material = \"intact\"\nbox = { min = [0.0]",
            1,
        )
    };
    let s = spall_of("plate_impact_1d", &intact_target, &[]);
    assert_no_spall(
        &s,
        "the sample, body `target` (material `intact`), has no damage model",
    );
    // The flyer moves away: nothing is shocked, and the record is round-off noise (it read
    // 0.065 Pa).
    let s = spall_of("plate_impact_1d", &same, &["body.flyer.velocity=[-304.0]"]);
    assert_no_spall(&s, "nothing spalled");
}

/// The canonical 1D case at dx = 50 um (spall on the cell faces, a window gauge), run once into
/// a directory and once in memory alone, both collecting.
#[test]
fn a_run_in_memory_writes_nothing_and_holds_what_the_files_hold() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/plate_impact_1d.toml");
    let dir = out_dir("memory");
    let nowhere = out_dir("memory-nowhere");
    let sets = [
        String::from("discretisation.spacing=5e-5"),
        format!("output.directory=\"{}\"", nowhere.display()),
    ];
    let loaded = case::load(&path, &sets).unwrap();
    let collect = |out_dir: Option<PathBuf>| {
        let mut prepared = case::build(&loaded).unwrap();
        let opts = RunOptions {
            out_dir,
            threads: 1,
            plots: false,
            restart: false,
            keep_checkpoint: false,
        };
        let mut collected = Collected::default();
        let summary = tlsph::output::run_prepared_collecting(
            &mut prepared,
            &opts,
            &mut |_| true,
            &mut collected,
        )
        .unwrap();
        (summary, collected)
    };
    let (on_disk, files) = collect(Some(dir.clone()));
    let (in_memory, memory) = collect(None);
    assert!(
        !nowhere.exists(),
        "a run without a directory wrote into the case's own"
    );
    // The tables of the end are the files' text, to the byte.
    let text = |name: &str| std::fs::read(dir.join(name)).unwrap();
    assert_eq!(memory.final_state.csv(), text("final.csv"));
    let faces = memory.faces.as_ref().expect("faces in the canonical case");
    assert_eq!(faces.csv(), text("faces.csv"));
    assert!(faces.rows() > 0, "the canonical case cuts faces");
    assert_eq!(memory.cracks.csv(), text("cracks.csv"));
    // The histories: the gauges and the energy in full, as the files hold them; the x-t
    // histories within the files' six significant digits.
    for (table, name) in [
        (&memory.gauges, "gauges.csv"),
        (&memory.energy, "energy.csv"),
    ] {
        let (header, rows) = read_csv(&dir.join(name)).unwrap();
        assert_eq!(
            *table,
            tlsph::output::Table::from_rows(header, &rows),
            "{name}"
        );
    }
    let (header, rows) = read_csv(&dir.join("xt_stress.csv")).unwrap();
    assert_eq!(memory.xt_stress.header, header);
    assert_eq!(memory.xt_stress.rows(), rows.len());
    let stress = memory.xt_stress.reals(&header[1]).unwrap();
    for (row, v) in rows.iter().zip(stress) {
        assert!((row[1] - v).abs() <= 5e-6 * v.abs(), "{} vs {v}", row[1]);
    }
    // The same summary, the spall block included; no checkpoint and nothing else on disk.
    let summary = &in_memory;
    assert_eq!(summary.spall, on_disk.spall);
    assert!(summary.spall.is_some(), "{:?}", summary.spall_note);
    assert_eq!(
        (summary.steps, summary.broken_bonds, summary.energy_error),
        (on_disk.steps, on_disk.broken_bonds, on_disk.energy_error)
    );
    assert_eq!(
        memory.summary.as_ref().map(|s| s.steps),
        Some(summary.steps)
    );
    assert_eq!(files.final_state, memory.final_state);
    let _ = std::fs::remove_dir_all(&dir);
}
