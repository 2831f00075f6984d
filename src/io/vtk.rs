//! Legacy ASCII VTK PolyData files (`# vtk DataFile Version 3.0`) for ParaView: bars as `LINES`,
//! panels as triangle `POLYGONS`, plus per-point vectors/scalars and per-cell scalars.
//!
//! Cells are numbered as VTK numbers them: first every line, then every triangle, so a cell
//! scalar array holds `lines.len() + triangles.len()` values in that order. Numbers are written
//! with the shortest text that round-trips exactly.

use std::fmt::Write as _;
use std::path::Path;

use super::error::IoError;
use super::number::fmt_f64;

/// Geometry and connectivity of a mesh to write (borrowed, nothing is copied).
#[derive(Debug, Clone, Copy)]
pub struct VtkMesh<'a> {
    /// Point coordinates (m).
    pub points: &'a [[f64; 3]],
    /// Two-point line cells (bars), as indices into `points`.
    pub lines: &'a [[usize; 2]],
    /// Triangle cells (panels), as indices into `points`.
    pub triangles: &'a [[usize; 3]],
}

impl VtkMesh<'_> {
    /// Number of cells, lines first then triangles (the length of every cell scalar array).
    pub fn num_cells(&self) -> usize {
        self.lines.len() + self.triangles.len()
    }
}

/// Optional data arrays attached to a [`VtkMesh`], each as `(name, values)`.
///
/// Names must be non-empty and free of whitespace (the legacy format is token based) and unique
/// among the point arrays and among the cell arrays.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VtkData {
    /// Per-point 3-vectors (displacements, mode shapes, forces), one per point.
    pub point_vectors: Vec<(String, Vec<[f64; 3]>)>,
    /// Per-point scalars, one per point.
    pub point_scalars: Vec<(String, Vec<f64>)>,
    /// Per-cell scalars, one per line then one per triangle.
    pub cell_scalars: Vec<(String, Vec<f64>)>,
}

impl VtkData {
    /// No data arrays.
    pub fn new() -> Self {
        Self::default()
    }

    /// Add a per-point vector array.
    pub fn with_point_vectors(mut self, name: impl Into<String>, values: Vec<[f64; 3]>) -> Self {
        self.point_vectors.push((name.into(), values));
        self
    }

    /// Add a per-point scalar array.
    pub fn with_point_scalars(mut self, name: impl Into<String>, values: Vec<f64>) -> Self {
        self.point_scalars.push((name.into(), values));
        self
    }

    /// Add a per-cell scalar array (lines first, then triangles).
    pub fn with_cell_scalars(mut self, name: impl Into<String>, values: Vec<f64>) -> Self {
        self.cell_scalars.push((name.into(), values));
        self
    }
}

/// Write `mesh` and `data` as a legacy ASCII VTK PolyData file at `path`.
///
/// Everything is validated before the file is created; see [`vtk_string`] for the checks.
pub fn write_vtk(path: &Path, title: &str, mesh: &VtkMesh, data: &VtkData) -> Result<(), IoError> {
    let text = vtk_string(title, mesh, data)?;
    std::fs::write(path, text).map_err(|e| IoError::io(path, e))
}

/// The legacy ASCII VTK PolyData text of `mesh` and `data`.
///
/// Errors: a title that is not one line of at most 255 characters ([`IoError::InvalidInput`]),
/// a non-finite coordinate or value ([`IoError::NonFinite`]), a cell referring to a missing
/// point ([`IoError::IndexOutOfRange`]), a data array of the wrong length
/// ([`IoError::LengthMismatch`]) and a bad or repeated array name ([`IoError::InvalidName`]).
pub fn vtk_string(title: &str, mesh: &VtkMesh, data: &VtkData) -> Result<String, IoError> {
    validate(title, mesh, data)?;
    let n = mesh.points.len();
    let mut s = String::new();
    // `write!` into a String cannot fail; the results are ignored on purpose.
    let _ = write!(s, "# vtk DataFile Version 3.0\n{title}\nASCII\nDATASET POLYDATA\n");
    let _ = writeln!(s, "POINTS {n} double");
    for p in mesh.points {
        push_vec3(&mut s, p);
    }
    if !mesh.lines.is_empty() {
        let _ = writeln!(s, "LINES {} {}", mesh.lines.len(), 3 * mesh.lines.len());
        for [a, b] in mesh.lines {
            let _ = writeln!(s, "2 {a} {b}");
        }
    }
    if !mesh.triangles.is_empty() {
        let nt = mesh.triangles.len();
        let _ = writeln!(s, "POLYGONS {nt} {}", 4 * nt);
        for [a, b, c] in mesh.triangles {
            let _ = writeln!(s, "3 {a} {b} {c}");
        }
    }
    if !data.point_vectors.is_empty() || !data.point_scalars.is_empty() {
        let _ = writeln!(s, "POINT_DATA {n}");
        for (name, values) in &data.point_vectors {
            let _ = writeln!(s, "VECTORS {name} double");
            for v in values {
                push_vec3(&mut s, v);
            }
        }
        for (name, values) in &data.point_scalars {
            push_scalars(&mut s, name, values);
        }
    }
    if !data.cell_scalars.is_empty() {
        let _ = writeln!(s, "CELL_DATA {}", mesh.num_cells());
        for (name, values) in &data.cell_scalars {
            push_scalars(&mut s, name, values);
        }
    }
    Ok(s)
}

fn push_vec3(s: &mut String, v: &[f64; 3]) {
    let _ = writeln!(s, "{} {} {}", fmt_f64(v[0]), fmt_f64(v[1]), fmt_f64(v[2]));
}

fn push_scalars(s: &mut String, name: &str, values: &[f64]) {
    let _ = writeln!(s, "SCALARS {name} double 1\nLOOKUP_TABLE default");
    for &v in values {
        s.push_str(&fmt_f64(v));
        s.push('\n');
    }
}

fn validate(title: &str, mesh: &VtkMesh, data: &VtkData) -> Result<(), IoError> {
    if title.contains(['\n', '\r']) || title.chars().count() > 255 {
        return Err(IoError::InvalidInput(
            "VTK title must be a single line of at most 255 characters".into(),
        ));
    }
    let n = mesh.points.len();
    check_finite("points", mesh.points.iter().flatten().copied(), 3)?;
    check_indices("lines", mesh.lines.iter().map(|c| &c[..]), n)?;
    check_indices("triangles", mesh.triangles.iter().map(|c| &c[..]), n)?;

    let mut point_names = Vec::new();
    for (name, values) in &data.point_vectors {
        let array = format!("point vectors {name:?}");
        check_name(name, &mut point_names)?;
        check_len(&array, values.len(), n)?;
        check_finite(&array, values.iter().flatten().copied(), 3)?;
    }
    for (name, values) in &data.point_scalars {
        let array = format!("point scalars {name:?}");
        check_name(name, &mut point_names)?;
        check_len(&array, values.len(), n)?;
        check_finite(&array, values.iter().copied(), 1)?;
    }
    let mut cell_names = Vec::new();
    for (name, values) in &data.cell_scalars {
        let array = format!("cell scalars {name:?}");
        check_name(name, &mut cell_names)?;
        check_len(&array, values.len(), mesh.num_cells())?;
        check_finite(&array, values.iter().copied(), 1)?;
    }
    Ok(())
}

/// `per_entry` values make one entry (3 for a point), so errors report the entry index.
fn check_finite(
    array: &str,
    values: impl Iterator<Item = f64>,
    per_entry: usize,
) -> Result<(), IoError> {
    for (i, value) in values.enumerate() {
        if !value.is_finite() {
            return Err(IoError::NonFinite { array: array.into(), entry: i / per_entry, value });
        }
    }
    Ok(())
}

fn check_indices<'c>(
    array: &str,
    cells: impl Iterator<Item = &'c [usize]>,
    len: usize,
) -> Result<(), IoError> {
    for (entry, cell) in cells.enumerate() {
        if let Some(&index) = cell.iter().find(|&&i| i >= len) {
            return Err(IoError::IndexOutOfRange { array: array.into(), entry, index, len });
        }
    }
    Ok(())
}

fn check_len(array: &str, found: usize, expected: usize) -> Result<(), IoError> {
    if found == expected {
        Ok(())
    } else {
        Err(IoError::LengthMismatch { array: array.into(), expected, found })
    }
}

fn check_name<'n>(name: &'n str, seen: &mut Vec<&'n str>) -> Result<(), IoError> {
    let reason = if name.is_empty() || name.chars().any(|c| c.is_whitespace() || c.is_control()) {
        "VTK array names must be non-empty and contain no whitespace"
    } else if seen.contains(&name) {
        "VTK array names must be unique among point arrays and among cell arrays"
    } else {
        seen.push(name);
        return Ok(());
    };
    Err(IoError::InvalidName { name: name.into(), reason })
}

#[cfg(test)]
mod tests {
    use super::*;

    const POINTS: [[f64; 3]; 4] =
        [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.1, 0.1, 1e-300], [0.0, 1.0 / 3.0, 0.0]];
    const LINES: [[usize; 2]; 1] = [[0, 2]];
    const TRIANGLES: [[usize; 3]; 2] = [[0, 1, 2], [0, 2, 3]];

    fn mesh() -> VtkMesh<'static> {
        VtkMesh { points: &POINTS, lines: &LINES, triangles: &TRIANGLES }
    }

    /// The integer after `keyword` at the start of a line, e.g. `POINTS 4 double` -> 4.
    fn count_after(text: &str, keyword: &str) -> usize {
        let line = text.lines().find(|l| l.starts_with(keyword)).expect(keyword);
        line.split_whitespace().nth(1).unwrap().parse().unwrap()
    }

    #[test]
    fn two_triangles_with_vector_field_parse_back() {
        let u: Vec<[f64; 3]> = POINTS.iter().map(|p| [p[1], -p[0], 0.1 + 0.2]).collect();
        let data = VtkData::new()
            .with_point_vectors("displacement", u.clone())
            .with_point_scalars("height", POINTS.iter().map(|p| p[2]).collect())
            .with_cell_scalars("strain_energy", vec![1.0, 2.5e-9, 3.0]);
        let text = vtk_string("two panels", &mesh(), &data).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            &lines[..4],
            ["# vtk DataFile Version 3.0", "two panels", "ASCII", "DATASET POLYDATA"]
        );
        assert_eq!(count_after(&text, "POINTS"), 4);
        assert_eq!(count_after(&text, "LINES"), 1);
        assert_eq!(count_after(&text, "POLYGONS"), 2);
        assert_eq!(count_after(&text, "POINT_DATA"), 4);
        assert_eq!(count_after(&text, "CELL_DATA"), 3);
        assert!(text.contains("LINES 1 3\n2 0 2\n"));
        assert!(text.contains("POLYGONS 2 8\n3 0 1 2\n3 0 2 3\n"));
        assert!(
            text.contains("SCALARS strain_energy double 1\nLOOKUP_TABLE default\n1\n2.5e-9\n3\n")
        );

        // Coordinates and vectors round-trip bit for bit.
        let parse = |start: usize| -> Vec<[f64; 3]> {
            lines[start..start + 4]
                .iter()
                .map(|l| {
                    let v: Vec<f64> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
                    [v[0], v[1], v[2]]
                })
                .collect()
        };
        assert_eq!(parse(5), POINTS.to_vec());
        let vec_at = lines.iter().position(|l| *l == "VECTORS displacement double").unwrap();
        assert_eq!(parse(vec_at + 1), u);
    }

    #[test]
    fn file_is_written_and_empty_sections_are_omitted() {
        let dir = std::env::temp_dir().join(format!("activeweave-io-vtk-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("points.vtk");
        let m = VtkMesh { points: &POINTS, lines: &[], triangles: &[] };
        write_vtk(&path, "cloud", &m, &VtkData::new()).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("POINTS 4 double"));
        assert!(!text.contains("LINES") && !text.contains("POLYGONS") && !text.contains("_DATA"));
        let missing = dir.join("missing/x.vtk");
        let err = write_vtk(&missing, "t", &m, &VtkData::new()).unwrap_err();
        crate::io::error::assert_not_found(&err, &missing);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn err(data: &VtkData) -> String {
        vtk_string("t", &mesh(), data).unwrap_err().to_string()
    }

    #[test]
    fn bad_inputs_have_exact_messages() {
        let d = VtkData::new().with_point_vectors("mode_1", vec![[0.0; 3]; 3]);
        assert_eq!(err(&d), "point vectors \"mode_1\": expected 4 entries, found 3");
        let d = VtkData::new().with_point_scalars("T", vec![0.0; 5]);
        assert_eq!(err(&d), "point scalars \"T\": expected 4 entries, found 5");
        let d = VtkData::new().with_cell_scalars("energy", vec![1.0, 2.0]);
        assert_eq!(err(&d), "cell scalars \"energy\": expected 3 entries, found 2");
        let d = VtkData::new().with_cell_scalars("energy", vec![1.0, f64::NAN, 2.0]);
        assert_eq!(err(&d), "cell scalars \"energy\"[1]: value NaN is not finite");
        let d = VtkData::new().with_point_scalars("bad name", vec![0.0; 4]);
        assert_eq!(
            err(&d),
            "invalid name \"bad name\": VTK array names must be non-empty and contain no whitespace"
        );
        let d = VtkData::new()
            .with_point_vectors("u", vec![[0.0; 3]; 4])
            .with_point_scalars("u", vec![0.0; 4]);
        assert_eq!(
            err(&d),
            "invalid name \"u\": VTK array names must be unique among point arrays and among cell arrays"
        );

        let tri = [[0, 1, 2], [0, 2, 4]];
        let m = VtkMesh { triangles: &tri, ..mesh() };
        let e = vtk_string("t", &m, &VtkData::new()).unwrap_err();
        assert_eq!(e.to_string(), "triangles[1]: point index 4 is out of range for 4 points");
        let line = [[7, 0]];
        let m = VtkMesh { lines: &line, ..mesh() };
        let e = vtk_string("t", &m, &VtkData::new()).unwrap_err();
        assert_eq!(e.to_string(), "lines[0]: point index 7 is out of range for 4 points");
        let pts = [[0.0; 3], [0.0, f64::INFINITY, 0.0]];
        let m = VtkMesh { points: &pts, lines: &[], triangles: &[] };
        let e = vtk_string("t", &m, &VtkData::new()).unwrap_err();
        assert_eq!(e.to_string(), "points[1]: value inf is not finite");
        let e = vtk_string("two\nlines", &mesh(), &VtkData::new()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "invalid input: VTK title must be a single line of at most 255 characters"
        );
    }
}
