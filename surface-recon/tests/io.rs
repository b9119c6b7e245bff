//! Mesh I/O: round trips through every writer/reader pair, hand-written files in every
//! supported flavour, and errors that name the file and the line.

use std::path::PathBuf;

use surface_recon::io::{self, MeshIoError, PlyFormat};
use surface_recon::nalgebra::{Point3, Vector3};
use surface_recon::{IndexedMesh, PointCloud, read_mesh};

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("surface_recon_io_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A closed unit cube, outward-oriented, translated far from the origin.
fn cube() -> IndexedMesh {
    let o = 1000.0;
    let vertices =
        (0..8).map(|i| Point3::new(o + (i & 1) as f64, o + ((i >> 1) & 1) as f64 * 0.5, o + ((i >> 2) & 1) as f64 * 0.25)).collect();
    let triangles = vec![
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    IndexedMesh { vertices, triangles }
}

#[test]
fn cube_is_closed_and_outward() {
    let m = cube();
    // Volume 1 × 0.5 × 0.25 exactly (to rounding), area 2(0.5 + 0.25 + 0.125).
    assert!((m.signed_volume() - 0.125).abs() < 1e-9);
    assert!((m.area() - 1.75).abs() < 1e-12);
}

#[test]
fn ply_round_trip_ascii_and_binary_with_normals() {
    let m = cube();
    let normals = m.vertex_normals();
    for fmt in [PlyFormat::Ascii, PlyFormat::BinaryLittleEndian] {
        let p = tmp(&format!("cube_{fmt:?}.ply"));
        io::write_ply(&p, &m, Some(&normals), fmt).unwrap();
        assert_eq!(read_mesh(&p).unwrap(), m, "{fmt:?}: exact round trip");
        let cloud = io::read_ply_points(&p).unwrap();
        assert_eq!(cloud.points, m.vertices);
        assert_eq!(cloud.normals.unwrap(), normals);
    }
}

#[test]
fn stl_round_trip_merges_vertices() {
    let mut m = cube();
    // Coordinates representable in f32 so the binary STL is exact.
    for v in &mut m.vertices {
        *v = v.map(|x| x as f32 as f64);
    }
    let p = tmp("cube.stl");
    io::write_stl(&p, &m).unwrap();
    assert_eq!(std::fs::metadata(&p).unwrap().len(), 84 + 50 * 12);
    let r = read_mesh(&p).unwrap();
    assert_eq!(r.vertices.len(), 8, "36 corners merge into the 8 cube vertices");
    assert_eq!(r.triangles.len(), 12);
    assert!((r.signed_volume() - 0.125).abs() < 1e-9);
}

#[test]
fn obj_round_trip() {
    let m = cube();
    let p = tmp("cube.obj");
    io::write_obj(&p, &m).unwrap();
    assert_eq!(read_mesh(&p).unwrap(), m);
}

#[test]
fn ascii_stl_with_duplicates_and_negative_zero() {
    let p = tmp("two.stl");
    std::fs::write(
        &p,
        "solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\n\
         facet normal 0 0 1\n  outer loop\n   vertex 1 0 0\n   vertex 1 1 0\n   vertex -0.0 1 0\n  endloop\n endfacet\nendsolid t\n",
    )
    .unwrap();
    let m = read_mesh(&p).unwrap();
    assert_eq!(m.vertices.len(), 4);
    assert_eq!(m.triangles, vec![[0, 1, 2], [1, 3, 2]]);
}

#[test]
fn binary_stl_starting_with_solid_is_read_as_binary() {
    let p = tmp("solid_header.stl");
    let mut b = vec![b' '; 80];
    b[..5].copy_from_slice(b"solid");
    b.extend_from_slice(&1u32.to_le_bytes());
    for x in [0.0f32, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        b.extend_from_slice(&x.to_le_bytes());
    }
    b.extend_from_slice(&[0, 0]);
    std::fs::write(&p, &b).unwrap();
    let m = read_mesh(&p).unwrap();
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    assert_eq!(m.vertices[2], Point3::new(0.0, 1.0, 0.0));
}

#[test]
fn obj_polygons_negative_indices_and_slashes() {
    let p = tmp("poly.obj");
    std::fs::write(
        &p,
        "# comment\no thing\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvt 0 0\nf 1/1/1 2//1 3/1 4\nv 0 0 1\nf -1 -5 -4\n",
    )
    .unwrap();
    let m = read_mesh(&p).unwrap();
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [4, 0, 1]]);
}

#[test]
fn ply_float32_binary_with_uchar_int_faces_and_extra_props() {
    // Quad face + an extra element and extra vertex properties that must be skipped.
    let p = tmp("f32.ply");
    let mut b = b"ply\nformat binary_little_endian 1.0\ncomment test\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\nproperty float quality\nelement edge 1\nproperty int a\nproperty int b\nend_header\n".to_vec();
    for (x, y) in [(0.0f32, 0.0f32), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
        for v in [x, y, 2.5] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.push(255);
    }
    b.push(4);
    for i in [0i32, 1, 2, 3] {
        b.extend_from_slice(&i.to_le_bytes());
    }
    b.extend_from_slice(&0.5f32.to_le_bytes());
    b.extend_from_slice(&0i32.to_le_bytes());
    b.extend_from_slice(&1i32.to_le_bytes());
    std::fs::write(&p, &b).unwrap();
    let m = read_mesh(&p).unwrap();
    assert_eq!(m.vertices[2], Point3::new(1.0, 1.0, 2.5));
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert!(io::read_ply_points(&p).unwrap().normals.is_none());
}

#[test]
fn ply_big_endian_and_ascii_vertex_index() {
    let p = tmp("be.ply");
    let mut b = b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\nproperty float nx\nproperty float ny\nproperty float nz\nend_header\n".to_vec();
    for i in 0..3 {
        for v in [i as f64, 0.5, -1.0] {
            b.extend_from_slice(&v.to_be_bytes());
        }
        for v in [0.0f32, 0.0, 1.0] {
            b.extend_from_slice(&v.to_be_bytes());
        }
    }
    std::fs::write(&p, &b).unwrap();
    let c = io::read_ply_points(&p).unwrap();
    assert_eq!(c.points[2], Point3::new(2.0, 0.5, -1.0));
    assert_eq!(c.normals.unwrap()[1], Vector3::z());

    let p = tmp("ascii_vi.ply");
    std::fs::write(&p, "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float32 x\r\nproperty float32 y\r\nproperty float32 z\r\nelement face 1\r\nproperty list uint8 int32 vertex_index\r\nend_header\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n").unwrap();
    assert_eq!(read_mesh(&p).unwrap().triangles, vec![[0, 1, 2]]);
}

#[test]
fn point_cloud_round_trip() {
    let cloud = PointCloud {
        points: (0..50).map(|i| Point3::new(i as f64 * 0.1, (i as f64).sin(), 1e-7 * i as f64)).collect(),
        normals: Some((0..50).map(|i| Vector3::new((i as f64).cos(), 0.0, (i as f64).sin())).collect()),
    };
    for fmt in [PlyFormat::Ascii, PlyFormat::BinaryLittleEndian] {
        let p = tmp(&format!("cloud_{fmt:?}.ply"));
        io::write_ply_points(&p, &cloud, fmt).unwrap();
        assert_eq!(io::read_ply_points(&p).unwrap(), cloud);
    }
}

fn parse_err(e: MeshIoError) -> (Option<usize>, String) {
    match e {
        MeshIoError::Parse { line, message, .. } => (line, message),
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn errors_name_file_and_line() {
    let p = tmp("bad_ascii.ply");
    std::fs::write(
        &p,
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 zwei 0\n",
    )
    .unwrap();
    let e = read_mesh(&p).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("bad_ascii.ply:9:") && msg.contains("'zwei'"), "{msg}");

    let p = tmp("nan.obj");
    std::fs::write(&p, "v 0 0 0\nv NaN 0 0\n").unwrap();
    assert_eq!(parse_err(read_mesh(&p).unwrap_err()).0, Some(2));

    let p = tmp("range.obj");
    std::fs::write(&p, "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
    let (line, msg) = parse_err(read_mesh(&p).unwrap_err());
    assert_eq!(line, Some(3));
    assert!(msg.contains("out of range"), "{msg}");

    let p = tmp("short.ply");
    std::fs::write(&p, b"ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\nend_header\n\0\0\0\0").unwrap();
    let (_, msg) = parse_err(read_mesh(&p).unwrap_err());
    assert!(msg.contains("unexpected end of file"), "{msg}");

    let p = tmp("noxyz.ply");
    std::fs::write(&p, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n").unwrap();
    assert!(parse_err(read_mesh(&p).unwrap_err()).1.contains("x, y, z"));

    let p = tmp("face_range.ply");
    std::fs::write(&p, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n").unwrap();
    assert_eq!(parse_err(read_mesh(&p).unwrap_err()), (Some(13), "face index 7 out of range (3 vertices)".to_string()));

    let p = tmp("trunc.stl");
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&5u32.to_le_bytes());
    b.extend_from_slice(&[0u8; 60]);
    std::fs::write(&p, &b).unwrap();
    assert!(parse_err(read_mesh(&p).unwrap_err()).1.contains("announces 5 triangles"));

    let p = tmp("facet.stl");
    std::fs::write(&p, "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid\n").unwrap();
    assert_eq!(parse_err(read_mesh(&p).unwrap_err()).0, Some(7));

    assert!(matches!(read_mesh(tmp("mesh.vtk")), Err(MeshIoError::UnsupportedFormat { .. })));
    let missing = read_mesh(tmp("does_not_exist.stl")).unwrap_err();
    assert!(matches!(missing, MeshIoError::Io { .. }) && missing.to_string().contains("does_not_exist.stl"));
}

#[test]
fn failed_writes_leave_nothing_behind() {
    let m = cube();
    // Own directory: the other tests write temporary files concurrently.
    let dir = tmp("failed_writes");
    std::fs::create_dir_all(&dir).unwrap();
    // Bad index: rejected before anything is written; an existing file is untouched.
    let p = dir.join("keep.ply");
    io::write_ply(&p, &m, None, PlyFormat::Ascii).unwrap();
    let before = std::fs::read(&p).unwrap();
    let mut bad = m.clone();
    bad.triangles.push([0, 1, 99]);
    assert!(matches!(io::write_ply(&p, &bad, None, PlyFormat::Ascii), Err(MeshIoError::InvalidData { .. })));
    assert!(matches!(io::write_ply(&p, &m, Some(&[Vector3::z()]), PlyFormat::Ascii), Err(MeshIoError::InvalidData { .. })));
    assert_eq!(std::fs::read(&p).unwrap(), before);
    // Unwritable directory: an I/O error naming the path, no temporary file left.
    let missing = dir.join("no_such_dir");
    let e = io::write_stl(missing.join("x.stl"), &m).unwrap_err();
    assert!(e.to_string().contains("no_such_dir"), "{e}");
    let leftovers: Vec<_> = std::fs::read_dir(p.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
}
