//! STL reading (ASCII and binary) with exact merging of duplicate vertices, and binary writing.

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use nalgebra::Point3;

use super::atomic::write_atomically;
use super::{MeshIoError, check_mesh};
use crate::IndexedMesh;

/// Reads an STL file (binary or ASCII, detected from the content). Vertices with bit-identical
/// coordinates are merged (`-0.0` and `0.0` count as equal), so a closed STL solid comes back
/// as a connected indexed mesh.
pub fn read_stl(path: &Path) -> Result<IndexedMesh, MeshIoError> {
    let data = std::fs::read(path).map_err(|e| MeshIoError::io(path, e))?;
    if is_binary_stl(&data) { parse_binary(path, &data) } else { parse_ascii(path, &data) }
}

fn is_binary_stl(data: &[u8]) -> bool {
    if data.len() < 84 {
        return false;
    }
    let n = u32::from_le_bytes([data[80], data[81], data[82], data[83]]) as u64;
    let expected = 84 + 50 * n;
    if expected == data.len() as u64 {
        return true;
    }
    // Not the exact binary size: binary only if it does not look like text.
    !data.trim_ascii_start().starts_with(b"solid")
}

#[derive(Default)]
struct Merger {
    map: HashMap<[u64; 3], u32>,
    mesh: IndexedMesh,
}

impl Merger {
    fn vertex(&mut self, p: [f64; 3]) -> u32 {
        // +0.0 turns -0.0 into 0.0 so both merge.
        let key = [(p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits(), (p[2] + 0.0).to_bits()];
        let next = self.mesh.vertices.len() as u32;
        *self.map.entry(key).or_insert_with(|| {
            self.mesh.vertices.push(Point3::new(p[0], p[1], p[2]));
            next
        })
    }
}

fn parse_binary(path: &Path, data: &[u8]) -> Result<IndexedMesh, MeshIoError> {
    if data.len() < 84 {
        return Err(MeshIoError::parse(path, None, format!("binary STL shorter than its 84-byte header ({} bytes)", data.len())));
    }
    let n = u32::from_le_bytes([data[80], data[81], data[82], data[83]]) as usize;
    let need = 84 + 50 * n;
    if data.len() < need {
        return Err(MeshIoError::parse(
            path,
            None,
            format!("binary STL header announces {n} triangles ({need} bytes) but the file has {} bytes", data.len()),
        ));
    }
    let mut m = Merger::default();
    m.mesh.triangles.reserve(n);
    for t in 0..n {
        let rec = &data[84 + 50 * t..84 + 50 * (t + 1)];
        let f = |k: usize| f32::from_le_bytes([rec[4 * k], rec[4 * k + 1], rec[4 * k + 2], rec[4 * k + 3]]) as f64;
        let mut tri = [0u32; 3];
        for (c, v) in tri.iter_mut().enumerate() {
            let p = [f(3 + 3 * c), f(4 + 3 * c), f(5 + 3 * c)];
            if p.iter().any(|x| !x.is_finite()) {
                return Err(MeshIoError::parse(path, None, format!("triangle {t}: vertex {c} has a non-finite coordinate")));
            }
            *v = m.vertex(p);
        }
        m.mesh.triangles.push(tri);
    }
    Ok(m.mesh)
}

fn parse_ascii(path: &Path, data: &[u8]) -> Result<IndexedMesh, MeshIoError> {
    let text = std::str::from_utf8(data).map_err(|_| MeshIoError::parse(path, None, "neither a binary STL nor valid ASCII text"))?;
    let mut m = Merger::default();
    let mut corners: Vec<u32> = Vec::with_capacity(3);
    let mut in_facet = false;
    let mut seen_solid = false;
    for (i, line) in text.lines().enumerate() {
        let ln = Some(i + 1);
        let mut tok = line.split_ascii_whitespace();
        match tok.next() {
            None => {}
            Some("solid") => seen_solid = true,
            Some("facet") => {
                if in_facet {
                    return Err(MeshIoError::parse(path, ln, "'facet' inside a facet (missing 'endfacet')"));
                }
                in_facet = true;
                corners.clear();
            }
            Some("outer") | Some("endloop") | Some("endsolid") => {}
            Some("vertex") => {
                if !in_facet {
                    return Err(MeshIoError::parse(path, ln, "'vertex' outside a facet"));
                }
                let mut p = [0.0; 3];
                for (k, x) in p.iter_mut().enumerate() {
                    let s = tok.next().ok_or_else(|| MeshIoError::parse(path, ln, "'vertex' needs three coordinates"))?;
                    *x = s
                        .parse::<f64>()
                        .map_err(|_| MeshIoError::parse(path, ln, format!("vertex coordinate {k}: '{s}' is not a number")))?;
                    if !x.is_finite() {
                        return Err(MeshIoError::parse(path, ln, format!("vertex coordinate {k} is not finite ({s})")));
                    }
                }
                if corners.len() == 3 {
                    return Err(MeshIoError::parse(path, ln, "facet with more than three vertices"));
                }
                corners.push(m.vertex(p));
            }
            Some("endfacet") => {
                if corners.len() != 3 {
                    return Err(MeshIoError::parse(path, ln, format!("facet with {} vertices (STL facets have 3)", corners.len())));
                }
                m.mesh.triangles.push([corners[0], corners[1], corners[2]]);
                in_facet = false;
            }
            Some(other) => return Err(MeshIoError::parse(path, ln, format!("unexpected keyword '{other}' in ASCII STL"))),
        }
    }
    if !seen_solid {
        return Err(MeshIoError::parse(path, Some(1), "ASCII STL must start with 'solid'"));
    }
    if in_facet {
        return Err(MeshIoError::parse(path, None, "file ends inside a facet (missing 'endfacet')"));
    }
    Ok(m.mesh)
}

/// Writes `mesh` as a binary STL (facet normals from the right-hand rule, coordinates as f32),
/// atomically (temporary file, then rename).
///
/// ```
/// # use surface_recon::{IndexedMesh, io};
/// # use surface_recon::nalgebra::Point3;
/// let mesh = IndexedMesh {
///     vertices: vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0)],
///     triangles: vec![[0, 1, 2]],
/// };
/// let path = std::env::temp_dir().join(format!("doc_write_stl_{}.stl", std::process::id()));
/// io::write_stl(&path, &mesh).unwrap();
/// assert_eq!(io::read_mesh(&path).unwrap(), mesh);
/// # std::fs::remove_file(&path).unwrap();
/// ```
pub fn write_stl(path: impl AsRef<Path>, mesh: &IndexedMesh) -> Result<(), MeshIoError> {
    let path = path.as_ref();
    check_mesh(path, mesh)?;
    let n = u32::try_from(mesh.triangles.len())
        .map_err(|_| MeshIoError::InvalidData { path: path.to_path_buf(), message: "more than 2^32 triangles".into() })?;
    write_atomically(path, |w| {
        let mut header = [b' '; 80];
        let tag = b"binary STL written by keyhole surface-recon";
        header[..tag.len()].copy_from_slice(tag);
        w.write_all(&header)?;
        w.write_all(&n.to_le_bytes())?;
        for t in 0..mesh.triangles.len() {
            let normal = mesh.triangle_normal(t).unwrap_or_else(nalgebra::Vector3::zeros);
            let mut rec = [0u8; 50];
            let mut put = |k: usize, x: f64| rec[4 * k..4 * k + 4].copy_from_slice(&(x as f32).to_le_bytes());
            put(0, normal.x);
            put(1, normal.y);
            put(2, normal.z);
            for (c, p) in mesh.corners(t).iter().enumerate() {
                put(3 + 3 * c, p.x);
                put(4 + 3 * c, p.y);
                put(5 + 3 * c, p.z);
            }
            w.write_all(&rec)?;
        }
        Ok(())
    })
}
