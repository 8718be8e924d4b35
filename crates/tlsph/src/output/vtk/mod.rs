//! ParaView output for particle snapshots and crack surfaces.
//!
//! Each snapshot is a VTK XML `UnstructuredGrid` file (`.vtu`): a particle
//! snapshot ([`write_vtu`]) has one `VTK_VERTEX` cell per particle and point
//! data; a surface ([`write_cells_vtu`]) has cells of one shape (`VTK_LINE`
//! or `VTK_QUAD`) and cell data. All arrays (points, cells, point and cell
//! data) are stored as appended raw binary in a single
//! `<AppendedData encoding="raw">` block, compressed with zlib
//! (`compressor="vtkZLibDataCompressor"`, [`compressed`]: lossless, a fifth of the
//! size): little-endian, `header_type="UInt64"`, `Float64` points and fields,
//! `Int64` connectivity and offsets, `UInt8` cell types.
//!
//! A [`PvdSeries`] collects snapshots into a ParaView `.pvd` collection that
//! is rewritten atomically after every snapshot, so it can be opened at any
//! moment of a run, including after a crash.
//!
//! Every file is written to `<name>.tmp` and renamed into place, so readers
//! never see a partially written file.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Component, Path, PathBuf};

pub mod compressed;

/// VTK cell type of a single-point cell.
const VTK_VERTEX: u8 = 1;

/// Shape of the cells of a [`write_cells_vtu`] file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellShape {
    /// `VTK_LINE` (type 3): a segment, two points.
    Line,
    /// `VTK_QUAD` (type 9): a quadrilateral, four points in order around it.
    Quad,
}

impl CellShape {
    /// VTK cell type.
    fn vtk_type(self) -> u8 {
        match self {
            CellShape::Line => 3,
            CellShape::Quad => 9,
        }
    }

    /// Points per cell.
    pub fn points(self) -> usize {
        match self {
            CellShape::Line => 2,
            CellShape::Quad => 4,
        }
    }
}

/// Cells of one shape: `connectivity` holds `shape.points()` point indices per cell.
#[derive(Debug, Clone, Copy)]
pub struct Cells<'a> {
    /// Shape of every cell.
    pub shape: CellShape,
    /// Point indices, cell after cell.
    pub connectivity: &'a [i64],
}

/// The values of a `Float64` array, point after point: held in memory, or computed as they are
/// written (a particle snapshot computes each of its arrays from the state, so that no array of
/// it is held whole).
#[derive(Clone, Copy)]
pub enum Values<'a> {
    /// Point-major values, `points * components` long.
    Held(&'a [f64]),
    /// `points` points; `each(k, out)` writes the components of point `k` into `out` (as long
    /// as the array's component count). It is called twice for every point (the file's
    /// compressed sizes are measured before it is written), and must give the same values.
    Computed {
        /// The number of points.
        points: usize,
        /// The components of one point.
        each: &'a (dyn Fn(usize, &mut [f64]) + Sync),
    },
}

impl<'a> Values<'a> {
    /// Points held in memory, three coordinates each.
    pub fn points(points: &'a [[f64; 3]]) -> Self {
        Values::Held(points.as_flattened())
    }

    /// The number of points of an array of `components` values a point (a held array of a
    /// length that is not a multiple of it is `None`).
    fn points_of(&self, components: usize) -> Option<usize> {
        match *self {
            Values::Held(d) => {
                (components > 0 && d.len() % components == 0).then(|| d.len() / components)
            }
            Values::Computed { points, .. } => Some(points),
        }
    }

    /// Writes the `components` values of every point, little-endian.
    fn write_to<W: Write + ?Sized>(&self, components: usize, w: &mut W) -> io::Result<()> {
        match *self {
            Values::Held(d) => d.iter().try_for_each(|v| w.write_all(&v.to_le_bytes())),
            Values::Computed { points, each } => {
                let mut point = vec![0.0; components];
                (0..points).try_for_each(|k| {
                    each(k, &mut point);
                    point.iter().try_for_each(|v| w.write_all(&v.to_le_bytes()))
                })
            }
        }
    }
}

impl std::fmt::Debug for Values<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Values::Held(d) => f.debug_tuple("Held").field(&d.len()).finish(),
            Values::Computed { points, .. } => {
                f.debug_struct("Computed").field("points", points).finish()
            }
        }
    }
}

impl<'a> From<&'a [f64]> for Values<'a> {
    fn from(data: &'a [f64]) -> Self {
        Values::Held(data)
    }
}

/// One per-point (or, in [`write_cells_vtu`], per-cell) array of a snapshot, written as a
/// `Float64` `DataArray`.
#[derive(Debug, Clone, Copy)]
pub struct PointField<'a> {
    /// Array name as shown in ParaView (e.g. `velocity`).
    pub name: &'a str,
    /// Values per point: 1 for a scalar, 3 for a vector, 9 for a tensor
    /// (row-major). Any non-zero count is accepted.
    pub components: usize,
    /// The values, point after point.
    pub data: Values<'a>,
}

/// Contents of one block of the appended data.
enum Payload<'a> {
    /// `Float64` values, `components` a point.
    F64(Values<'a>, usize),
    /// `Int64` values.
    I64(&'a [i64]),
    /// `Int64` values `start, start + step, ..., start + (count - 1) step`.
    Range { start: i64, step: i64, count: usize },
    /// `count` copies of one `UInt8` value.
    Fill { value: u8, count: usize },
}

impl Payload<'_> {
    fn byte_len(&self) -> usize {
        match self {
            Payload::F64(d, c) => d.points_of(*c).unwrap_or(0) * c * 8,
            Payload::I64(d) => d.len() * 8,
            Payload::Range { count, .. } => count * 8,
            Payload::Fill { count, .. } => *count,
        }
    }

    /// Writes the little-endian values.
    fn write_to<W: Write + ?Sized>(&self, w: &mut W) -> io::Result<()> {
        match *self {
            Payload::F64(d, components) => d.write_to(components, w),
            Payload::I64(d) => d.iter().try_for_each(|v| w.write_all(&v.to_le_bytes())),
            Payload::Range { start, step, count } => {
                (0..count as i64).try_for_each(|k| w.write_all(&(start + k * step).to_le_bytes()))
            }
            Payload::Fill { value, count } => {
                let chunk = [value; 4096];
                (0..count)
                    .step_by(chunk.len())
                    .try_for_each(|done| w.write_all(&chunk[..(count - done).min(chunk.len())]))
            }
        }
    }
}

/// One `DataArray`: its opening attributes (without offset) and contents.
struct Array<'a> {
    attrs: String,
    payload: Payload<'a>,
}

impl<'a> Array<'a> {
    fn new(ty: &str, name: &str, components: Option<usize>, payload: Payload<'a>) -> Self {
        let comps = components.map_or(String::new(), |c| format!(" NumberOfComponents=\"{c}\""));
        let name = xml_escape(name);
        let attrs = format!("type=\"{ty}\" Name=\"{name}\"{comps} format=\"appended\"");
        Self { attrs, payload }
    }
}

fn invalid(msg: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, msg)
}

/// Escapes a string for use inside a double-quoted XML attribute.
fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Writes a file through `<path>.tmp` and renames it to `path`; the temporary
/// file is removed if anything fails.
fn write_atomically(
    path: &Path,
    body: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> io::Result<()> {
    let Some(name) = path.file_name() else {
        return Err(invalid(format!("'{}' has no file name", path.display())));
    };
    let mut tmp_name = name.to_os_string();
    tmp_name.push(".tmp");
    let tmp = path.with_file_name(tmp_name);
    let result = File::create(&tmp).and_then(|file| {
        let mut w = BufWriter::with_capacity(1 << 20, file);
        body(&mut w)?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        fs::rename(&tmp, path)
    });
    if result.is_err() {
        // Best-effort cleanup; the original error is what matters.
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Checks field shapes against the point (or cell) count `n`; the error names the field.
/// `what` is `point` or `cell`.
fn validate(n: usize, fields: &[PointField], what: &str) -> io::Result<()> {
    for (i, f) in fields.iter().enumerate() {
        let name = f.name;
        if name.is_empty() {
            return Err(invalid(format!("VTU {what} field #{i} has an empty name")));
        }
        if f.components == 0 {
            return Err(invalid(format!(
                "VTU {what} field '{name}' has 0 components"
            )));
        }
        if fields[..i].iter().any(|g| g.name == name) {
            return Err(invalid(format!("VTU {what} field '{name}' appears twice")));
        }
        match f.data {
            Values::Held(d) if n.checked_mul(f.components) != Some(d.len()) => {
                return Err(invalid(format!(
                    "VTU {what} field '{name}' has {} values, expected {n} {what}s x {} components",
                    d.len(),
                    f.components
                )));
            }
            Values::Computed { points, .. } if points != n => {
                return Err(invalid(format!(
                    "VTU {what} field '{name}' has {points} {what}s, expected {n}"
                )));
            }
            _ => {}
        }
    }
    Ok(())
}

/// The three arrays of the `<Cells>` section: connectivity, offsets, types.
struct Topology<'a> {
    cells: usize,
    connectivity: Payload<'a>,
    offsets: Payload<'a>,
    types: Payload<'a>,
}

/// Writes one particle snapshot as a VTK XML `UnstructuredGrid` (`.vtu`).
///
/// Every point becomes a `VTK_VERTEX` cell (type 1). Points and fields are
/// stored as `Float64`, connectivity and offsets as `Int64`, cell types as
/// `UInt8`, all in one appended raw binary block (`header_type="UInt64"`,
/// little-endian), each array compressed with zlib ([`compressed`]). The file is written to `<path>.tmp` and renamed to `path`,
/// so `path` is either absent, the previous version or complete.
///
/// # Errors
///
/// Returns [`io::ErrorKind::InvalidInput`] naming the field if a field's
/// length is not that of `points` (three coordinates each) times its components, its
/// component count is 0, its name is empty or repeated; otherwise any I/O error from writing.
pub fn write_vtu(path: &Path, points: Values, fields: &[PointField]) -> io::Result<()> {
    let Some(n) = points.points_of(3) else {
        return Err(invalid(
            "VTU points are not a whole number of 3 coordinates".to_string(),
        ));
    };
    validate(n, fields, "point")?;
    let topology = Topology {
        cells: n,
        connectivity: Payload::Range {
            start: 0,
            step: 1,
            count: n,
        },
        offsets: Payload::Range {
            start: 1,
            step: 1,
            count: n,
        },
        types: Payload::Fill {
            value: VTK_VERTEX,
            count: n,
        },
    };
    write_grid(path, (n, points), topology, fields, &[])
}

/// Writes a surface (or a set of segments) as a VTK XML `UnstructuredGrid` (`.vtu`): `cells`
/// over `points`, with per-cell `fields`, stored as in [`write_vtu`].
///
/// # Errors
///
/// [`io::ErrorKind::InvalidInput`] if the connectivity is not a whole number of cells or
/// names a point that does not exist, or a field is malformed (as in [`write_vtu`], with one
/// entry per cell); otherwise any I/O error from writing.
pub fn write_cells_vtu(
    path: &Path,
    points: &[[f64; 3]],
    cells: Cells,
    fields: &[PointField],
) -> io::Result<()> {
    let per = cells.shape.points();
    if cells.connectivity.len() % per != 0 {
        return Err(invalid(format!(
            "VTU connectivity has {} indices, not a multiple of {per}",
            cells.connectivity.len()
        )));
    }
    if let Some(bad) = cells
        .connectivity
        .iter()
        .find(|&&p| p < 0 || p as usize >= points.len())
    {
        return Err(invalid(format!(
            "VTU connectivity names point {bad} of {}",
            points.len()
        )));
    }
    let n = cells.connectivity.len() / per;
    validate(n, fields, "cell")?;
    let topology = Topology {
        cells: n,
        connectivity: Payload::I64(cells.connectivity),
        offsets: Payload::Range {
            start: per as i64,
            step: per as i64,
            count: n,
        },
        types: Payload::Fill {
            value: cells.shape.vtk_type(),
            count: n,
        },
    };
    write_grid(
        path,
        (points.len(), Values::points(points)),
        topology,
        &[],
        fields,
    )
}

/// Writes the `.vtu` of [`write_vtu`] and [`write_cells_vtu`] (fields already checked): the
/// `n` points, the topology and the fields. Each array is compressed twice, once to measure
/// the block the header's offsets need and once as it is written, so that no block is held
/// whole in memory (the compressor is deterministic: the second pass checks the size).
fn write_grid(
    path: &Path,
    (n, points): (usize, Values),
    topology: Topology,
    point_fields: &[PointField],
    cell_fields: &[PointField],
) -> io::Result<()> {
    let cells = topology.cells;
    // Arrays in document order: point data, cell data, points, cells.
    let mut arrays: Vec<Array> = point_fields
        .iter()
        .chain(cell_fields)
        .map(|f| {
            let payload = Payload::F64(f.data, f.components);
            Array::new("Float64", f.name, Some(f.components), payload)
        })
        .collect();
    arrays.extend([
        Array::new("Float64", "Points", Some(3), Payload::F64(points, 3)),
        Array::new("Int64", "connectivity", None, topology.connectivity),
        Array::new("Int64", "offsets", None, topology.offsets),
        Array::new("UInt8", "types", None, topology.types),
    ]);

    let blocks = arrays
        .iter()
        .map(|a| compressed::measure(a.payload.byte_len(), |w| a.payload.write_to(w)))
        .collect::<io::Result<Vec<_>>>()?;
    // The binary blocks are stored in the reverse of the tags' document
    // order. meshio converts raw offsets to base64 offsets one block at a
    // time, looking each raw offset up as the first tag (in document order)
    // carrying it; in forward order an already converted tag can carry the
    // raw offset of a later block and steal its data. Reversed, every
    // converted tag comes after the one being looked up.
    let mut tags = vec![String::new(); arrays.len()];
    let mut offset = 0usize;
    for ((tag, array), block) in tags.iter_mut().zip(&arrays).zip(&blocks).rev() {
        *tag = format!("        <DataArray {} offset=\"{offset}\"/>\n", array.attrs);
        offset += block.len();
    }
    let (np, nc) = (point_fields.len(), point_fields.len() + cell_fields.len());
    let xml = format!(
        "<?xml version=\"1.0\"?>
<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\" compressor=\"{}\">
  <UnstructuredGrid>
    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{cells}\">
      <PointData>\n{}      </PointData>
      <CellData>\n{}      </CellData>
      <Points>\n{}      </Points>
      <Cells>\n{}      </Cells>
    </Piece>
  </UnstructuredGrid>
  <AppendedData encoding=\"raw\">
   _",
        compressed::COMPRESSOR,
        tags[..np].concat(),
        tags[np..nc].concat(),
        tags[nc],
        tags[nc + 1..].concat()
    );

    write_atomically(path, |w| {
        w.write_all(xml.as_bytes())?;
        for (array, block) in arrays.iter().zip(&blocks).rev() {
            compressed::write(w, block, |z| array.payload.write_to(z))?;
        }
        // The newline before the closing tag is required by meshio, which
        // drops everything after the last newline of the appended block.
        w.write_all(b"\n  </AppendedData>\n</VTKFile>\n")
    })
}

/// The file of snapshot `index` that rank `rank` of a run over several ranks writes for the
/// series `pvd_name` in `snapshot_subdir`, relative to the series' directory:
/// `<snapshot_subdir>/<stem>_NNNNNN_rR.vtu` (what [`PvdSeries::piece_file`] gives, for the
/// ranks that hold no series).
pub fn piece_file(snapshot_subdir: &str, pvd_name: &str, index: usize, rank: usize) -> String {
    let stem = pvd_name.strip_suffix(".pvd").unwrap_or(pvd_name);
    format!("{snapshot_subdir}/{stem}_{index:06}_r{rank}.vtu")
}

/// A time series of `.vtu` snapshots indexed by a ParaView `.pvd` collection.
///
/// Snapshots go to `<dir>/<snapshot_subdir>/<stem>_NNNNNN.vtu` (6-digit
/// running index from 0, `<stem>` being the `.pvd` name without extension).
/// The `.pvd` is rewritten atomically (temporary file + rename) after each
/// snapshot is complete, so it is a valid collection that references only
/// complete files at every moment, even if the run crashes.
#[derive(Debug, Clone)]
pub struct PvdSeries {
    dir: PathBuf,
    pvd_path: PathBuf,
    /// `<snapshot_subdir>/<stem>_` with `/` separators.
    file_prefix: String,
    /// `(time, file relative to dir)` per snapshot.
    entries: Vec<(f64, String)>,
}

impl PvdSeries {
    /// Starts a new series in `dir`, creating `dir/snapshot_subdir` and
    /// writing an empty collection `dir/pvd_name` (`.pvd` is appended to
    /// `pvd_name` if missing). An existing collection of that name is replaced.
    ///
    /// # Errors
    ///
    /// [`io::ErrorKind::InvalidInput`] if `pvd_name` is not a plain file name
    /// or `snapshot_subdir` is not a relative path without `..`; otherwise
    /// any I/O error from creating the directories or the `.pvd`.
    pub fn new(dir: &Path, pvd_name: &str, snapshot_subdir: &str) -> io::Result<Self> {
        let mut parts = Path::new(pvd_name).components();
        let stem = pvd_name.strip_suffix(".pvd").unwrap_or(pvd_name);
        if !matches!(
            (parts.next(), parts.next()),
            (Some(Component::Normal(_)), None)
        ) || stem.is_empty()
        {
            return Err(invalid(format!(
                "PVD name '{pvd_name}' must be a plain file name"
            )));
        }
        let mut file_prefix = String::new();
        for part in Path::new(snapshot_subdir).components() {
            match part {
                Component::Normal(s) => {
                    file_prefix.push_str(&s.to_string_lossy());
                    file_prefix.push('/');
                }
                Component::CurDir => {}
                _ => {
                    return Err(invalid(format!(
                        "snapshot subdirectory '{snapshot_subdir}' must be relative, without '..'"
                    )))
                }
            }
        }
        fs::create_dir_all(dir.join(snapshot_subdir))?;
        file_prefix.push_str(stem);
        let series = Self {
            dir: dir.to_path_buf(),
            pvd_path: dir.join(format!("{stem}.pvd")),
            file_prefix,
            entries: Vec::new(),
        };
        series.write_pvd()?;
        Ok(series)
    }

    /// Continues the series of a stopped run: its snapshots at `times` (in order) are kept,
    /// later ones are dropped from the collection, which is rewritten.
    pub fn resume(mut self, times: &[f64]) -> io::Result<Self> {
        // A snapshot of a run over several ranks is a `.pvtu` joining the ranks' pieces.
        let file = |n: usize| {
            let parallel = format!("{}_{n:06}.pvtu", self.file_prefix);
            if self.dir.join(&parallel).is_file() {
                parallel
            } else {
                format!("{}_{n:06}.vtu", self.file_prefix)
            }
        };
        self.entries = times
            .iter()
            .enumerate()
            .map(|(n, &t)| (t, file(n)))
            .collect();
        self.write_pvd()?;
        Ok(self)
    }

    /// Path of the `.pvd` collection.
    pub fn pvd_path(&self) -> &Path {
        &self.pvd_path
    }

    /// Number of snapshots written so far.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether no snapshot has been written yet.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Writes the next snapshot (see [`write_vtu`]) at simulation `time`,
    /// then atomically rewrites the `.pvd` to include it. Returns the path of
    /// the new `.vtu`. Times should increase from one call to the next.
    ///
    /// # Errors
    ///
    /// [`io::ErrorKind::InvalidInput`] if `time` is not finite or a field is
    /// malformed (see [`write_vtu`]); otherwise any I/O error. On error the
    /// `.pvd` still describes the previous, complete snapshots.
    pub fn add(&mut self, time: f64, points: Values, fields: &[PointField]) -> io::Result<PathBuf> {
        self.push(time, |path| write_vtu(path, points, fields))
    }

    /// Writes the next surface snapshot (see [`write_cells_vtu`]) at simulation `time`, as
    /// [`PvdSeries::add`] does a particle snapshot.
    ///
    /// # Errors
    ///
    /// As [`PvdSeries::add`], and those of [`write_cells_vtu`].
    pub fn add_cells(
        &mut self,
        time: f64,
        points: &[[f64; 3]],
        cells: Cells,
        fields: &[PointField],
    ) -> io::Result<PathBuf> {
        self.push(time, |path| write_cells_vtu(path, points, cells, fields))
    }

    /// The file of snapshot `index` written by rank `rank` of a run over several ranks,
    /// relative to the series' directory ([`piece_file`]).
    pub fn piece_file(&self, index: usize, rank: usize) -> String {
        format!("{}_{index:06}_r{rank}.vtu", self.file_prefix)
    }

    /// The next snapshot of a run over several ranks, whose `ranks` pieces
    /// ([`PvdSeries::piece_file`], complete on disk) hold point `fields` of the given names
    /// and component counts: writes the `.pvtu` that joins them, then rewrites the `.pvd`
    /// to include it.
    ///
    /// # Errors
    ///
    /// [`io::ErrorKind::InvalidInput`] if `time` is not finite; otherwise any I/O error.
    pub fn add_pieces(
        &mut self,
        time: f64,
        ranks: usize,
        fields: &[(&str, usize)],
    ) -> io::Result<PathBuf> {
        if !time.is_finite() {
            return Err(invalid(format!("snapshot time {time} is not finite")));
        }
        let index = self.entries.len();
        let file = format!("{}_{index:06}.pvtu", self.file_prefix);
        let path = self.dir.join(&file);
        // The pieces sit beside the .pvtu: their names relative to it.
        let piece = |r: usize| {
            let f = self.piece_file(index, r);
            f.rsplit('/').next().unwrap_or(&f).to_string()
        };
        let arrays: String = fields
            .iter()
            .map(|(name, components)| {
                format!(
                    "      <PDataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{components}\"/>\n",
                    xml_escape(name)
                )
            })
            .collect();
        let pieces: String = (0..ranks)
            .map(|r| format!("    <Piece Source=\"{}\"/>\n", xml_escape(&piece(r))))
            .collect();
        let xml = format!(
            "<?xml version=\"1.0\"?>
<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">
  <PUnstructuredGrid GhostLevel=\"0\">
    <PPointData>
{arrays}    </PPointData>
    <PPoints>
      <PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>
    </PPoints>
{pieces}  </PUnstructuredGrid>
</VTKFile>\n"
        );
        write_atomically(&path, |w| w.write_all(xml.as_bytes()))?;
        self.entries.push((time, file));
        if let Err(e) = self.write_pvd() {
            self.entries.pop();
            return Err(e);
        }
        Ok(path)
    }

    /// Writes the next file with `write` and rewrites the `.pvd` to include it.
    fn push(
        &mut self,
        time: f64,
        write: impl FnOnce(&Path) -> io::Result<()>,
    ) -> io::Result<PathBuf> {
        if !time.is_finite() {
            return Err(invalid(format!("snapshot time {time} is not finite")));
        }
        let file = format!("{}_{:06}.vtu", self.file_prefix, self.entries.len());
        let path = self.dir.join(&file);
        write(&path)?;
        self.entries.push((time, file));
        if let Err(e) = self.write_pvd() {
            self.entries.pop();
            return Err(e);
        }
        Ok(path)
    }

    fn write_pvd(&self) -> io::Result<()> {
        let sets: String = self
            .entries
            .iter()
            .map(|(time, file)| {
                let file = xml_escape(file);
                format!(
                    "    <DataSet timestep=\"{time:e}\" group=\"\" part=\"0\" file=\"{file}\"/>\n"
                )
            })
            .collect();
        let xml = format!(
            "<?xml version=\"1.0\"?>
<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">
  <Collection>\n{sets}  </Collection>
</VTKFile>\n"
        );
        write_atomically(&self.pvd_path, |w| w.write_all(xml.as_bytes()))
    }
}

#[cfg(test)]
mod tests;
