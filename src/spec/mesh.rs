//! Mesh files: STL (binary and ASCII), OBJ and Collada `.dae` through `mesh-loader`, PLY
//! (ASCII and binary little-endian) read here; the triangles become a validated
//! [`Mesh`] in metres after the file's `scale`.
//!
//! Where a mesh is: a plain path is relative to the file that names it; `file:///abs`
//! is absolute; `package://NAME/rest` is `rest` inside the first directory named NAME
//! found in the package search path: the directories given with [`set_package_path`]
//! (the CLI's `--package-path`), then those in `ROS_PACKAGE_PATH`, then the naming
//! file's directory and each of its parents (so a checkout that keeps the package beside
//! its URDF needs no setting). Each search-path directory may be the package itself
//! (its name NAME) or hold it.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use super::error::{Location, SpecError};
use crate::model::{MAX_MESH_TRIANGLES, Mesh};

/// Mesh files larger than this are refused before they are read, bytes (a binary STL
/// of [`MAX_MESH_TRIANGLES`] triangles is 50 MB).
pub const MAX_MESH_BYTES: u64 = 256 << 20;

/// A mesh file's vertices (m, before scaling) and triangles (indices into them).
pub type Triangles = (Vec<[f64; 3]>, Vec<[u32; 3]>);

static PACKAGE_PATH: OnceLock<Vec<PathBuf>> = OnceLock::new();

/// Directories searched first for `package://` meshes (set once, before any file is
/// read; later calls are ignored).
pub fn set_package_path(dirs: Vec<PathBuf>) {
    let _ = PACKAGE_PATH.set(dirs);
}

fn search_path(near: &Path) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = PACKAGE_PATH.get().cloned().unwrap_or_default();
    if let Some(ros) = std::env::var_os("ROS_PACKAGE_PATH") {
        dirs.extend(std::env::split_paths(&ros));
    }
    dirs.extend(near.ancestors().map(Path::to_path_buf));
    dirs
}

/// The file a mesh reference names, relative to `near` (the directory of the file that
/// names it). `at` is where the reference is written.
pub fn resolve(reference: &str, near: &Path, at: &Location) -> Result<PathBuf, SpecError> {
    if let Some(rest) = reference.strip_prefix("package://") {
        let (name, inner) = rest.split_once('/').unwrap_or((rest, ""));
        let dirs = search_path(near);
        for d in &dirs {
            for root in [d.join(name), d.clone()] {
                if root.file_name().is_some_and(|n| n == name) {
                    let p = root.join(inner);
                    if p.is_file() {
                        return Ok(p);
                    }
                }
            }
        }
        let shown: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
        return Err(SpecError::invalid(
            at.clone(),
            format!(
                "mesh `{reference}`: no package `{name}` holding `{inner}` in the search path ({}); give the directory that holds `{name}` with --package-path DIR or ROS_PACKAGE_PATH",
                shown.join(", ")
            ),
        ));
    }
    let path = match reference.strip_prefix("file://") {
        Some(abs) => PathBuf::from(abs),
        None => near.join(reference),
    };
    if !path.is_file() {
        return Err(SpecError::invalid(
            at.clone(),
            format!(
                "mesh file `{}` not found (tried {})",
                reference,
                path.display()
            ),
        ));
    }
    Ok(path)
}

/// Read the mesh at `path`, scaled by `scale` per axis (each > 0), named by its path.
pub fn read_mesh(path: &Path, scale: [f64; 3], at: &Location) -> Result<Mesh, SpecError> {
    let refuse =
        |why: String| SpecError::invalid(at.clone(), format!("mesh {}: {why}", path.display()));
    if let Some(s) = scale
        .iter()
        .find(|s| !(s.is_finite() && **s > 0.0 && **s <= 1e6))
    {
        return Err(refuse(format!(
            "scale {s}: expected a factor > 0 and at most 1e6"
        )));
    }
    let size = std::fs::metadata(path)
        .map_err(|e| refuse(format!("cannot read: {e}")))?
        .len();
    if size > MAX_MESH_BYTES {
        return Err(refuse(format!(
            "{size} bytes, more than the {MAX_MESH_BYTES} a mesh file may have"
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| refuse(format!("cannot read: {e}")))?;
    let (vertices, triangles) = parse(path, &bytes).map_err(refuse)?;
    let scaled: Vec<[f64; 3]> = vertices
        .iter()
        .map(|v| [v[0] * scale[0], v[1] * scale[1], v[2] * scale[2]])
        .collect();
    Mesh::new(&path.display().to_string(), &scaled, &triangles).map_err(|e| refuse(e.to_string()))
}

/// Vertices and triangles of a mesh file's bytes (by extension; `path` names it in
/// messages).
pub fn parse(path: &Path, bytes: &[u8]) -> Result<Triangles, String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    match ext.as_str() {
        "ply" => parse_ply(bytes),
        "stl" if bytes.len() >= 84 && !bytes.starts_with(b"solid") => {
            // Binary STL: refuse an oversized triangle count before reading it.
            let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
            if count > MAX_MESH_TRIANGLES {
                return Err(format!(
                    "the file declares {count} triangles, more than the {MAX_MESH_TRIANGLES} a mesh may have: simplify it (or give its convex hull)"
                ));
            }
            load_with_mesh_loader(path, bytes, &ext)
        }
        "stl" | "obj" | "dae" => load_with_mesh_loader(path, bytes, &ext),
        _ => Err(format!(
            "unknown mesh format `.{ext}`: expected .stl, .obj, .dae or .ply"
        )),
    }
}

/// Vertices and triangles of an STL, OBJ or Collada file, its meshes merged.
fn load_with_mesh_loader(path: &Path, bytes: &[u8], ext: &str) -> Result<Triangles, String> {
    let loader = mesh_loader::Loader::default().merge_meshes(true);
    let scene = match ext {
        "stl" => loader.load_stl_from_slice(bytes, path),
        "obj" => loader.load_obj_from_slice(bytes, path),
        _ => loader.load_collada_from_slice(bytes, path),
    }
    .map_err(|e| format!("not a readable {} file: {e}", ext.to_uppercase()))?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for m in scene.meshes {
        let base = u32::try_from(vertices.len()).map_err(|_| "too many vertices".to_string())?;
        if triangles.len() + m.faces.len() > MAX_MESH_TRIANGLES {
            return Err(format!(
                "more than the {MAX_MESH_TRIANGLES} triangles a mesh may have: simplify it (or give its convex hull)"
            ));
        }
        vertices.extend(m.vertices.iter().map(|v| v.map(f64::from)));
        triangles.extend(m.faces.iter().map(|f| f.map(|i| i + base)));
    }
    Ok((vertices, triangles))
}

/// PLY, ASCII or binary little-endian: `vertex` elements with x, y, z (float or double)
/// and `face` elements with a vertex-index list (polygons are fanned into triangles);
/// other properties are skipped.
fn parse_ply(bytes: &[u8]) -> Result<Triangles, String> {
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n" || w.starts_with(b"end_header\r"))
        .ok_or("not a PLY file: no `end_header` line")?;
    let header = std::str::from_utf8(&bytes[..end]).map_err(|_| "PLY header is not text")?;
    let mut body = &bytes[end + 10..];
    body = body.strip_prefix(b"\r").unwrap_or(body);
    body = body.strip_prefix(b"\n").unwrap_or(body);
    let mut lines = header.lines();
    if lines.next().map(str::trim) != Some("ply") {
        return Err("not a PLY file: it must start with `ply`".into());
    }
    #[derive(Debug)]
    struct Element {
        name: String,
        count: usize,
        /// (name, scalar type, list count type when a list).
        props: Vec<(String, String, Option<String>)>,
    }
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    for line in lines {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.as_slice() {
            ["format", f, _] => format = Some(f.to_string()),
            ["element", name, count] => elements.push(Element {
                name: name.to_string(),
                count: count
                    .parse()
                    .map_err(|_| format!("PLY: bad element count `{count}`"))?,
                props: Vec::new(),
            }),
            ["property", "list", ct, t, name] => elements
                .last_mut()
                .ok_or("PLY: a property before any element")?
                .props
                .push((name.to_string(), t.to_string(), Some(ct.to_string()))),
            ["property", t, name] => elements
                .last_mut()
                .ok_or("PLY: a property before any element")?
                .props
                .push((name.to_string(), t.to_string(), None)),
            _ => {}
        }
    }
    let ascii = match format.as_deref() {
        Some("ascii") => true,
        Some("binary_little_endian") => false,
        other => {
            return Err(format!(
                "PLY format {other:?}: expected ascii or binary_little_endian"
            ));
        }
    };
    let total: usize = elements.iter().map(|e| e.count).sum();
    if total > 4 * MAX_MESH_TRIANGLES {
        return Err(format!("PLY: {total} elements, more than a mesh may have"));
    }
    let mut tokens = std::str::from_utf8(body)
        .ok()
        .filter(|_| ascii)
        .map(|t| t.split_ascii_whitespace());
    let mut pos = 0usize;
    let mut read = |t: &str| -> Result<f64, String> {
        if let Some(tok) = tokens.as_mut() {
            let s = tok.next().ok_or("PLY: the data ends early")?;
            return s
                .parse::<f64>()
                .map_err(|_| format!("PLY: `{s}` is not a number"));
        }
        let n = match t {
            "char" | "int8" | "uchar" | "uint8" => 1,
            "short" | "int16" | "ushort" | "uint16" => 2,
            "int" | "int32" | "uint" | "uint32" | "float" | "float32" => 4,
            "double" | "float64" => 8,
            _ => return Err(format!("PLY: unknown type `{t}`")),
        };
        let b = body.get(pos..pos + n).ok_or("PLY: the data ends early")?;
        pos += n;
        Ok(match t {
            "char" | "int8" => b[0] as i8 as f64,
            "uchar" | "uint8" => b[0] as f64,
            "short" | "int16" => i16::from_le_bytes([b[0], b[1]]) as f64,
            "ushort" | "uint16" => u16::from_le_bytes([b[0], b[1]]) as f64,
            "int" | "int32" => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            "uint" | "uint32" => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            "float" | "float32" => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            _ => f64::from_le_bytes(b.try_into().expect("8 bytes")),
        })
    };
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for e in &elements {
        for _ in 0..e.count {
            let mut xyz = [0.0; 3];
            for (name, t, list) in &e.props {
                match list {
                    Some(ct) => {
                        let n = read(ct)? as usize;
                        if n > 64 {
                            return Err(format!("PLY: a face of {n} vertices"));
                        }
                        let mut idx = Vec::with_capacity(n);
                        for _ in 0..n {
                            idx.push(read(t)? as u32);
                        }
                        if e.name == "face" && n >= 3 {
                            for k in 1..n - 1 {
                                triangles.push([idx[0], idx[k], idx[k + 1]]);
                            }
                        }
                    }
                    None => {
                        let v = read(t)?;
                        match name.as_str() {
                            "x" => xyz[0] = v,
                            "y" => xyz[1] = v,
                            "z" => xyz[2] = v,
                            _ => {}
                        }
                    }
                }
            }
            if e.name == "vertex" {
                vertices.push(xyz);
            }
        }
        if triangles.len() > MAX_MESH_TRIANGLES {
            return Err(format!(
                "more than the {MAX_MESH_TRIANGLES} triangles a mesh may have"
            ));
        }
    }
    Ok((vertices, triangles))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ply_ascii_and_binary_read_the_same_tetrahedron() {
        let ascii = b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
        let (v, t) = parse_ply(ascii).unwrap();
        assert_eq!((v.len(), t.len()), (4, 4));
        let mut bin = b"ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty double x\nproperty double y\nproperty double z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
        for p in &v {
            for c in p {
                bin.extend(c.to_le_bytes());
            }
        }
        for f in &t {
            bin.push(3);
            for i in f {
                bin.extend((*i as i32).to_le_bytes());
            }
        }
        assert_eq!(parse_ply(&bin).unwrap(), (v.clone(), t.clone()));
        let m = Mesh::new("tet", &v, &t).unwrap();
        assert!(m.is_closed());
        assert!((m.volume() - 1.0 / 6.0).abs() < 1e-15);
    }
}
