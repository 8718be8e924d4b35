//! Round trips of the VTU and PVD writers: framing, values, cells, series, bad input.

use super::*;

/// A fresh, empty directory unique to this process and test.
fn scratch_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tlsph-vtk-{}-{test}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn fld<'a>(name: &'a str, components: usize, data: &'a [f64]) -> PointField<'a> {
    PointField {
        name,
        components,
        data: Values::Held(data),
    }
}

fn attr<'t>(tag: &'t str, key: &str) -> Option<&'t str> {
    let start = tag.find(&format!(" {key}=\""))? + key.len() + 3;
    Some(&tag[start..start + tag[start..].find('"')?])
}

/// One appended array: name, type, components, payload.
type Array = (String, String, usize, Vec<u8>);

/// Splits a `.vtu` into its XML header (up to the `AppendedData` tag),
/// the DataArray offsets in document order and the arrays (decompressed),
/// checking the framing: `_` first, contiguous compressed blocks, proper
/// closing.
fn parse(path: &Path) -> (String, Vec<usize>, Vec<Array>) {
    let raw = fs::read(path).unwrap();
    let marker = b"<AppendedData encoding=\"raw\">";
    let end = marker.len() + raw.windows(marker.len()).position(|w| w == marker).unwrap();
    let header = String::from_utf8(raw[..end].to_vec()).unwrap();
    let rest = &raw[end..];
    let underscore = rest.iter().position(|&b| b == b'_').unwrap();
    assert!(
        rest[..underscore].iter().all(u8::is_ascii_whitespace),
        "'_' must come first"
    );
    let data = &rest[underscore + 1..];

    let tags: Vec<&str> = header
        .match_indices("<DataArray ")
        .map(|(i, _)| &header[i..i + header[i..].find("/>").unwrap()])
        .collect();
    let offsets: Vec<usize> = tags
        .iter()
        .map(|t| attr(t, "offset").unwrap().parse().unwrap())
        .collect();
    let mut order: Vec<usize> = (0..tags.len()).collect();
    order.sort_by_key(|&i| offsets[i]);
    let (mut arrays, mut next) = (Vec::new(), 0);
    for i in order {
        let (tag, at) = (tags[i], offsets[i]);
        assert_eq!(at, next, "arrays must be contiguous");
        assert_eq!(attr(tag, "format"), Some("appended"));
        let (raw, used) = compressed::read_block(&data[at..]);
        next = at + used;
        let comps = attr(tag, "NumberOfComponents").map_or(1, |c| c.parse().unwrap());
        let (name, ty) = (attr(tag, "Name").unwrap(), attr(tag, "type").unwrap());
        arrays.push((name.into(), ty.into(), comps, raw));
    }
    assert_eq!(
        &data[next..],
        b"\n  </AppendedData>\n</VTKFile>\n",
        "trailing bytes"
    );
    (header, offsets, arrays)
}

fn array<'p>(arrays: &'p [Array], name: &str) -> &'p Array {
    arrays.iter().find(|a| a.0 == name).unwrap()
}

/// Little-endian 8-byte words of `bytes`, as raw bits.
fn words(bytes: &[u8]) -> Vec<u64> {
    bytes
        .chunks_exact(8)
        .map(|c| u64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn vtu_round_trips_header_framing_and_values() {
    let dir = scratch_dir("roundtrip");
    let path = dir.join("snap.vtu");
    let points = [[0.0, 1.5, -2.0], [1e-300, f64::MAX, -0.0], [3.0, 4.0, 5.0]];
    let velocity: Vec<f64> = (0..9).map(|i| i as f64 * 0.1).collect();
    let stress: Vec<f64> = (0..27).map(|i| -(i as f64) * 1e9).collect();
    let fields = [
        fld("pressure", 1, &[1.0, f64::NAN, f64::NEG_INFINITY]),
        fld("velocity", 3, &velocity),
        fld("stress", 9, &stress),
        fld("a<b&\"c\"", 1, &[0.0; 3]),
    ];
    write_vtu(&path, Values::points(&points), &fields).unwrap();
    assert!(!dir.join("snap.vtu.tmp").exists());

    let (header, offsets, arrays) = parse(&path);
    assert!(header.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\""));
    for needle in [
        "header_type=\"UInt64\"",
        "compressor=\"vtkZLibDataCompressor\"",
        "byte_order=\"LittleEndian\"",
        "<Piece NumberOfPoints=\"3\" NumberOfCells=\"3\">",
        "Name=\"a&lt;b&amp;&quot;c&quot;\"",
    ] {
        assert!(header.contains(needle), "missing {needle}");
    }
    // Reverse document order of the blocks (see write_vtu, for meshio).
    assert!(offsets.windows(2).all(|w| w[0] > w[1]), "{offsets:?}");
    assert_eq!(arrays.len(), 8);

    let pts = array(&arrays, "Points");
    assert_eq!((pts.1.as_str(), pts.2), ("Float64", 3));
    assert_eq!(words(&pts.3), bits(points.as_flattened()));
    for f in &fields[..3] {
        let a = array(&arrays, f.name);
        assert_eq!((a.1.as_str(), a.2), ("Float64", f.components));
        let Values::Held(data) = f.data else {
            unreachable!("the fields are held")
        };
        assert_eq!(words(&a.3), bits(data), "field {}", f.name);
    }
    let conn = array(&arrays, "connectivity");
    assert_eq!((conn.1.as_str(), words(&conn.3)), ("Int64", vec![0, 1, 2]));
    let offs = array(&arrays, "offsets");
    assert_eq!((offs.1.as_str(), words(&offs.3)), ("Int64", vec![1, 2, 3]));
    let types = array(&arrays, "types");
    assert_eq!(
        (types.1.as_str(), types.3.clone()),
        ("UInt8", vec![VTK_VERTEX; 3])
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn empty_point_set_is_well_formed() {
    let dir = scratch_dir("empty");
    let path = dir.join("empty.vtu");
    write_vtu(&path, Values::points(&[]), &[fld("damage", 1, &[])]).unwrap();
    assert!(parse(&path).2.iter().all(|a| a.3.is_empty()));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn malformed_fields_are_invalid_input_naming_the_field() {
    let dir = scratch_dir("invalid");
    let path = dir.join("bad.vtu");
    let z = [0.0; 5];
    let cases: [(&[PointField], &str); 4] = [
        (&[fld("velocity", 3, &z)], "velocity"),
        (&[fld("density", 0, &[])], "density"),
        (&[fld("body", 1, &z[..2]), fld("body", 1, &z[..2])], "body"),
        (&[fld("", 1, &z[..2])], "empty name"),
    ];
    for (fields, name) in cases {
        let err = write_vtu(&path, Values::points(&[[0.0; 3]; 2]), fields).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        assert!(err.to_string().contains(name), "{err}");
    }
    assert_eq!(
        fs::read_dir(&dir).unwrap().count(),
        0,
        "nothing may be written"
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn cells_round_trip_with_cell_data() {
    let dir = scratch_dir("cells");
    let path = dir.join("faces.vtu");
    let points = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [2.0, 0.0, 0.0],
        [2.0, 1.0, 0.0],
    ];
    let connectivity = [0, 1, 2, 3, 1, 4, 5, 2];
    let cells = Cells {
        shape: CellShape::Quad,
        connectivity: &connectivity,
    };
    let damage = [1.0, 0.5];
    let direction = [1.0, 0.0, 0.0, 0.6, 0.8, 0.0];
    let fields = [fld("damage", 1, &damage), fld("direction", 3, &direction)];
    write_cells_vtu(&path, &points, cells, &fields).unwrap();
    let (header, offsets, arrays) = parse(&path);
    assert!(header.contains("<Piece NumberOfPoints=\"6\" NumberOfCells=\"2\">"));
    let cell_data =
        &header[header.find("<CellData>").unwrap()..header.find("</CellData>").unwrap()];
    assert!(cell_data.contains("Name=\"damage\"") && cell_data.contains("Name=\"direction\""));
    assert!(offsets.windows(2).all(|w| w[0] > w[1]), "{offsets:?}");
    assert_eq!(words(&array(&arrays, "damage").3), bits(&damage));
    assert_eq!(words(&array(&arrays, "direction").3), bits(&direction));
    let conn: Vec<u64> = connectivity.iter().map(|&c| c as u64).collect();
    assert_eq!(words(&array(&arrays, "connectivity").3), conn);
    assert_eq!(words(&array(&arrays, "offsets").3), vec![4, 8]);
    assert_eq!(array(&arrays, "types").3, vec![9, 9]);

    let lines = Cells {
        shape: CellShape::Line,
        connectivity: &[],
    };
    write_cells_vtu(&path, &[], lines, &[fld("damage", 1, &[])]).unwrap();
    assert!(parse(&path).2.iter().all(|a| a.3.is_empty()));
    for (conn, fields, what) in [
        (&[0i64, 1, 2][..], &fields[..0], "multiple of 2"),
        (&[0, 9][..], &fields[..0], "point 9"),
        (&[0, 1][..], &fields[..1], "damage"),
    ] {
        let cells = Cells {
            shape: CellShape::Line,
            connectivity: conn,
        };
        let err = write_cells_vtu(&path, &points, cells, fields).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        assert!(err.to_string().contains(what), "{err}");
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// `(timestep, file)` of every `DataSet` in a `.pvd`.
fn pvd_entries(path: &Path) -> Vec<(f64, String)> {
    let xml = fs::read_to_string(path).unwrap();
    assert!(xml.contains("<VTKFile type=\"Collection\""));
    assert!(xml.ends_with("  </Collection>\n</VTKFile>\n"));
    let sets = xml.lines().filter(|l| l.contains("<DataSet "));
    sets.map(|l| {
        assert!(l.contains(" group=\"\" part=\"0\" "), "{l}");
        let time = attr(l, "timestep").unwrap().parse().unwrap();
        (time, attr(l, "file").unwrap().to_string())
    })
    .collect()
}

#[test]
fn series_is_valid_after_new_and_every_add() {
    let dir = scratch_dir("series");
    let mut series = PvdSeries::new(&dir, "particles.pvd", "snapshots").unwrap();
    assert_eq!(series.pvd_path(), dir.join("particles.pvd"));
    assert!(series.is_empty() && pvd_entries(series.pvd_path()).is_empty());

    let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
    for (i, t) in [0.0, 1.234_567_890_123_456_7e-7].into_iter().enumerate() {
        let rho = [7800.0 + i as f64, 7801.0];
        let written = series
            .add(t, Values::points(&pts), &[fld("density", 1, &rho)])
            .unwrap();
        let expected = format!("snapshots/particles_{i:06}.vtu");
        assert_eq!(written, dir.join(&expected));
        let entries = pvd_entries(series.pvd_path());
        assert_eq!(entries.len(), i + 1);
        assert_eq!(entries[i].0.to_bits(), t.to_bits(), "time must round-trip");
        assert_eq!(entries[i].1, expected);
        assert_eq!(words(&array(&parse(&written).2, "density").3), bits(&rho));
    }
    let err = series.add(f64::NAN, Values::points(&pts), &[]).unwrap_err();
    assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
    assert!(series
        .add(1.0, Values::points(&pts), &[fld("damage", 1, &[0.0])])
        .is_err());
    assert_eq!((series.len(), pvd_entries(series.pvd_path()).len()), (2, 2));

    let names: Vec<String> = [dir.clone(), dir.join("snapshots")]
        .iter()
        .flat_map(|d| fs::read_dir(d).unwrap())
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!names.iter().any(|n| n.ends_with(".tmp")), "{names:?}");
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn series_rejects_unsafe_names() {
    let dir = scratch_dir("names");
    for (pvd, sub) in [
        ("a/b.pvd", "s"),
        (".pvd", "s"),
        ("p.pvd", "../x"),
        ("p", "/abs"),
    ] {
        assert!(PvdSeries::new(&dir, pvd, sub).is_err(), "{pvd} {sub}");
    }
    let s = PvdSeries::new(&dir, "run", "").unwrap();
    assert_eq!(s.pvd_path(), dir.join("run.pvd"));
    fs::remove_dir_all(&dir).unwrap();
}

/// Arrays computed point by point as they are written give the file of the same arrays held,
/// to the byte (arrays of 45,000 values, whose compressed streams fill the compressor's output
/// buffer several times); a computed array of another length is refused, naming it.
#[test]
fn computed_arrays_write_the_file_of_held_ones() {
    let dir = scratch_dir("computed");
    let n = 5000;
    let points: Vec<[f64; 3]> = (0..n)
        .map(|k| [k as f64 * 1e-3, (k as f64).sin(), 0.0])
        .collect();
    let stress: Vec<f64> = (0..9 * n).map(|k| (k as f64 * 0.37).cos() * 1e9).collect();
    let (held, computed) = (dir.join("held.vtu"), dir.join("computed.vtu"));
    write_vtu(&held, Values::points(&points), &[fld("stress", 9, &stress)]).unwrap();
    let each_point = |k: usize, out: &mut [f64]| out.copy_from_slice(&points[k]);
    let each_stress = |k: usize, out: &mut [f64]| out.copy_from_slice(&stress[9 * k..9 * k + 9]);
    let field = |points| PointField {
        name: "stress",
        components: 9,
        data: Values::Computed {
            points,
            each: &each_stress,
        },
    };
    let at = Values::Computed {
        points: n,
        each: &each_point,
    };
    write_vtu(&computed, at, &[field(n)]).unwrap();
    assert_eq!(fs::read(&held).unwrap(), fs::read(&computed).unwrap());
    let err = write_vtu(&computed, at, &[field(n - 1)]).unwrap_err();
    assert!(err.to_string().contains("'stress'"), "{err}");
}
