//! Wavefront OBJ reading (`v`, `f`; polygons fan-triangulated; negative indices) and writing.

use std::io::Write;
use std::path::Path;

use nalgebra::Point3;

use super::atomic::write_atomically;
use super::{MeshIoError, check_mesh};
use crate::IndexedMesh;

/// Reads the `v` and `f` records of an OBJ file. Faces with more than three corners are
/// fan-triangulated from their first corner; `v/vt/vn` corner forms and negative (relative)
/// indices are accepted; other records (`vn`, `vt`, `g`, `o`, `s`, `usemtl`, ...) are ignored.
pub fn read_obj(path: &Path) -> Result<IndexedMesh, MeshIoError> {
    let data = std::fs::read(path).map_err(|e| MeshIoError::io(path, e))?;
    let text = std::str::from_utf8(&data).map_err(|_| MeshIoError::parse(path, None, "OBJ file is not valid UTF-8 text"))?;
    let mut mesh = IndexedMesh::new();
    let mut face: Vec<u32> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let ln = Some(i + 1);
        let line = line.split('#').next().unwrap_or("");
        let mut tok = line.split_ascii_whitespace();
        match tok.next() {
            Some("v") => {
                let mut p = [0.0; 3];
                for (k, x) in p.iter_mut().enumerate() {
                    let s = tok.next().ok_or_else(|| MeshIoError::parse(path, ln, "'v' needs three coordinates"))?;
                    *x = s
                        .parse::<f64>()
                        .map_err(|_| MeshIoError::parse(path, ln, format!("vertex coordinate {k}: '{s}' is not a number")))?;
                    if !x.is_finite() {
                        return Err(MeshIoError::parse(path, ln, format!("vertex coordinate {k} is not finite ({s})")));
                    }
                }
                mesh.vertices.push(Point3::new(p[0], p[1], p[2]));
            }
            Some("f") => {
                face.clear();
                let n = mesh.vertices.len() as i64;
                for s in tok {
                    let first = s.split('/').next().unwrap_or("");
                    let idx: i64 =
                        first.parse().map_err(|_| MeshIoError::parse(path, ln, format!("face corner '{s}' is not a vertex index")))?;
                    let resolved = if idx > 0 { idx - 1 } else { n + idx };
                    if idx == 0 || resolved < 0 || resolved >= n {
                        return Err(MeshIoError::parse(path, ln, format!("face index {idx} out of range (there are {n} vertices so far)")));
                    }
                    face.push(resolved as u32);
                }
                if face.len() < 3 {
                    return Err(MeshIoError::parse(path, ln, format!("face with {} corners (need at least 3)", face.len())));
                }
                for k in 1..face.len() - 1 {
                    mesh.triangles.push([face[0], face[k], face[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok(mesh)
}

/// Writes `mesh` as an OBJ file (`v` with 17 significant digits, 1-based `f`), atomically.
///
/// ```
/// # use surface_recon::{IndexedMesh, io};
/// # use surface_recon::nalgebra::Point3;
/// let mesh = IndexedMesh {
///     vertices: vec![Point3::new(0.1, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 1e-9)],
///     triangles: vec![[0, 1, 2]],
/// };
/// let path = std::env::temp_dir().join(format!("doc_write_obj_{}.obj", std::process::id()));
/// io::write_obj(&path, &mesh).unwrap();
/// assert_eq!(io::read_mesh(&path).unwrap(), mesh);
/// # std::fs::remove_file(&path).unwrap();
/// ```
pub fn write_obj(path: impl AsRef<Path>, mesh: &IndexedMesh) -> Result<(), MeshIoError> {
    let path = path.as_ref();
    check_mesh(path, mesh)?;
    write_atomically(path, |w| {
        writeln!(w, "# written by keyhole surface-recon: {} vertices, {} triangles", mesh.vertices.len(), mesh.triangles.len())?;
        for p in &mesh.vertices {
            writeln!(w, "v {:?} {:?} {:?}", p.x, p.y, p.z)?;
        }
        for t in &mesh.triangles {
            writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
        }
        Ok(())
    })
}
