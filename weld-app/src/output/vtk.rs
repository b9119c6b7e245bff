//! Minimal VTK XML writers for ParaView: particles as `.vtu` (UnstructuredGrid
//! of vertex cells), triangle meshes as `.vtp` (PolyData), and `.pvd` time
//! series. Data arrays are Float64/Int64/UInt8 in base64 "binary" inline
//! encoding (readable by VTK ≥ 5 and ParaView), written atomically.
//!
//! ```
//! use weld_app::output::vtk::{write_vtp, Field, PvdSeries};
//! let dir = std::env::temp_dir().join("keyhole-doc-vtk");
//! std::fs::create_dir_all(&dir).unwrap();
//! let v = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
//! write_vtp(&dir.join("tri.vtp"), &v, &[[0u32, 1, 2]], &[], &[Field::Scalar("irradiance_w_m2", &[5.0])]).unwrap();
//! let mut s = PvdSeries::new();
//! s.push(0.0, "tri.vtp");
//! s.write(&dir.join("series.pvd")).unwrap();
//! ```

use std::io::{self, Write};
use std::path::Path;

use super::write_atomic;

/// A named data array attached to points or cells.
#[derive(Clone, Copy, Debug)]
pub enum Field<'a> {
    /// One f64 per point/cell.
    Scalar(&'a str, &'a [f64]),
    /// Three f64 per point/cell.
    Vector(&'a str, &'a [[f64; 3]]),
    /// One i64 per point/cell (ids, flags, phases).
    Int(&'a str, &'a [i64]),
    /// One u8 per point/cell.
    U8(&'a str, &'a [u8]),
}

impl Field<'_> {
    fn len(&self) -> usize {
        match self {
            Field::Scalar(_, d) => d.len(),
            Field::Vector(_, d) => d.len(),
            Field::Int(_, d) => d.len(),
            Field::U8(_, d) => d.len(),
        }
    }
    fn name(&self) -> &str {
        match self {
            Field::Scalar(n, _) | Field::Vector(n, _) | Field::Int(n, _) | Field::U8(n, _) => n,
        }
    }
}

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 (with padding).
fn base64(bytes: &[u8], out: &mut String) {
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        out.push(B64[(n >> 18) as usize & 63] as char);
        out.push(B64[(n >> 12) as usize & 63] as char);
        out.push(if chunk.len() > 1 { B64[(n >> 6) as usize & 63] as char } else { '=' });
        out.push(if chunk.len() > 2 { B64[n as usize & 63] as char } else { '=' });
    }
}

/// VTK inline binary: base64 of (u32 byte count, little-endian) + data.
fn encode(payload: &[u8]) -> String {
    let mut framed = Vec::with_capacity(payload.len() + 4);
    framed.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    framed.extend_from_slice(payload);
    let mut s = String::with_capacity(framed.len() * 4 / 3 + 4);
    base64(&framed, &mut s);
    s
}

fn f64_bytes(it: impl Iterator<Item = f64>) -> Vec<u8> {
    it.flat_map(f64::to_le_bytes).collect()
}
fn i64_bytes(it: impl Iterator<Item = i64>) -> Vec<u8> {
    it.flat_map(i64::to_le_bytes).collect()
}

fn array(w: &mut dyn Write, vtk_type: &str, name: &str, components: usize, payload: &[u8]) -> io::Result<()> {
    writeln!(w, r#"<DataArray type="{vtk_type}" Name="{}" NumberOfComponents="{components}" format="binary">"#, xml_escape(name))?;
    writeln!(w, "{}", encode(payload))?;
    writeln!(w, "</DataArray>")
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('"', "&quot;").replace('<', "&lt;").replace('>', "&gt;")
}

fn fields(w: &mut dyn Write, tag: &str, fs: &[Field], n: usize) -> io::Result<()> {
    if fs.is_empty() {
        return Ok(());
    }
    writeln!(w, "<{tag}>")?;
    for f in fs {
        if f.len() != n {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("VTK field `{}` has {} values for {n} {}", f.name(), f.len(), if tag == "PointData" { "points" } else { "cells" }),
            ));
        }
        match f {
            Field::Scalar(name, d) => array(w, "Float64", name, 1, &f64_bytes(d.iter().copied()))?,
            Field::Vector(name, d) => array(w, "Float64", name, 3, &f64_bytes(d.iter().flatten().copied()))?,
            Field::Int(name, d) => array(w, "Int64", name, 1, &i64_bytes(d.iter().copied()))?,
            Field::U8(name, d) => array(w, "UInt8", name, 1, d)?,
        }
    }
    writeln!(w, "</{tag}>")
}

fn points<P: Copy + Into<[f64; 3]>>(w: &mut dyn Write, pts: &[P]) -> io::Result<()> {
    writeln!(w, "<Points>")?;
    array(w, "Float64", "Points", 3, &f64_bytes(pts.iter().flat_map(|p| Into::<[f64; 3]>::into(*p))))?;
    writeln!(w, "</Points>")
}

/// Writes particles as a `.vtu` file of vertex cells with point data.
///
/// `positions` may be `[f64; 3]`, `nalgebra::Point3<f64>` or `Vector3<f64>`.
pub fn write_vtu_points<P: Copy + Into<[f64; 3]>>(path: &Path, positions: &[P], point_data: &[Field]) -> io::Result<()> {
    let n = positions.len();
    write_atomic(path, |w| {
        writeln!(w, r#"<?xml version="1.0"?>"#)?;
        writeln!(w, r#"<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt32">"#)?;
        writeln!(w, "<UnstructuredGrid>")?;
        writeln!(w, r#"<Piece NumberOfPoints="{n}" NumberOfCells="{n}">"#)?;
        fields(w, "PointData", point_data, n)?;
        points(w, positions)?;
        writeln!(w, "<Cells>")?;
        array(w, "Int64", "connectivity", 1, &i64_bytes(0..n as i64))?;
        array(w, "Int64", "offsets", 1, &i64_bytes(1..=n as i64))?;
        array(w, "UInt8", "types", 1, &vec![1u8; n])?;
        writeln!(w, "</Cells>")?;
        writeln!(w, "</Piece>\n</UnstructuredGrid>\n</VTKFile>")
    })
}

/// Writes a triangle mesh as a `.vtp` PolyData file with point and cell data.
pub fn write_vtp<P: Copy + Into<[f64; 3]>>(
    path: &Path,
    vertices: &[P],
    triangles: &[[u32; 3]],
    point_data: &[Field],
    cell_data: &[Field],
) -> io::Result<()> {
    let (n, m) = (vertices.len(), triangles.len());
    if let Some((i, t)) = triangles.iter().enumerate().find(|(_, t)| t.iter().any(|&v| v as usize >= n)) {
        return Err(io::Error::new(io::ErrorKind::InvalidInput, format!("triangle {i} {t:?} refers to a vertex beyond the {n} vertices")));
    }
    write_atomic(path, |w| {
        writeln!(w, r#"<?xml version="1.0"?>"#)?;
        writeln!(w, r#"<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt32">"#)?;
        writeln!(w, "<PolyData>")?;
        writeln!(w, r#"<Piece NumberOfPoints="{n}" NumberOfVerts="0" NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="{m}">"#)?;
        fields(w, "PointData", point_data, n)?;
        fields(w, "CellData", cell_data, m)?;
        points(w, vertices)?;
        writeln!(w, "<Polys>")?;
        array(w, "Int64", "connectivity", 1, &i64_bytes(triangles.iter().flatten().map(|&v| i64::from(v))))?;
        array(w, "Int64", "offsets", 1, &i64_bytes((1..=m as i64).map(|i| 3 * i)))?;
        writeln!(w, "</Polys>")?;
        writeln!(w, "</Piece>\n</PolyData>\n</VTKFile>")
    })
}

/// A ParaView `.pvd` collection: one entry per time step.
#[derive(Clone, Debug, Default)]
pub struct PvdSeries {
    entries: Vec<(f64, String)>,
}

impl PvdSeries {
    /// An empty series.
    pub fn new() -> Self {
        Self::default()
    }
    /// Adds `file` (relative to the `.pvd`'s folder) at simulated time `time_s`.
    pub fn push(&mut self, time_s: f64, file: impl Into<String>) {
        self.entries.push((time_s, file.into()));
    }
    /// Entries so far.
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }
    /// Writes (or rewrites) the `.pvd` file.
    pub fn write(&self, path: &Path) -> io::Result<()> {
        write_atomic(path, |w| {
            writeln!(w, r#"<?xml version="1.0"?>"#)?;
            writeln!(w, r#"<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">"#)?;
            writeln!(w, "<Collection>")?;
            for (t, f) in &self.entries {
                writeln!(w, r#"<DataSet timestep="{t:e}" group="" part="0" file="{}"/>"#, xml_escape(f))?;
            }
            writeln!(w, "</Collection>\n</VTKFile>")
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (input, expected) in [("", ""), ("f", "Zg=="), ("fo", "Zm8="), ("foo", "Zm9v"), ("foob", "Zm9vYg=="), ("foobar", "Zm9vYmFy")] {
            let mut s = String::new();
            base64(input.as_bytes(), &mut s);
            assert_eq!(s, expected);
        }
    }

    #[test]
    fn field_length_mismatch_is_an_error_and_leaves_no_file() {
        let dir = std::env::temp_dir().join(format!("keyhole-vtk-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("bad.vtu");
        let err = write_vtu_points(&p, &[[0.0; 3], [1.0; 3]], &[Field::Scalar("t", &[1.0])]).unwrap_err();
        assert!(err.to_string().contains("`t` has 1 values for 2 points"));
        assert!(!p.exists());
        assert!(std::fs::read_dir(&dir).unwrap().next().is_none(), "temporary file left behind");
    }
}
