//! Writing OBJ (+ MTL, + the texture copied beside it), always through `write_atomic`.
//!
//! Every `skin.obj` facefit writes has one `v` line per skin vertex in the generic's order (DESIGN §4):
//! a mesh split at UV seams (`TriMesh::source_vertex`) is written with one `v` per source vertex and its
//! seams expressed through `vt` indices only.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::geom::TriMesh;

use super::{write_atomic, FileError};

/// One named part (`o name`) of an OBJ file.
#[derive(Clone, Copy, Debug)]
pub struct ObjPart<'a> {
    /// The object name, e.g. `skin`, `eyes`, `teeth_upper`.
    pub name: &'a str,
    /// Its mesh.
    pub mesh: &'a TriMesh,
}

/// The one material an OBJ file refers to.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjMaterial {
    /// Material name (`newmtl`).
    pub name: String,
    /// Diffuse colour (`Kd`).
    pub diffuse: [f32; 3],
    /// A texture to copy beside the OBJ and reference as `map_Kd`.
    pub texture: Option<PathBuf>,
}

/// Writes `parts` to `path` (and, with a material, `path` with extension `.mtl`, plus the texture copied
/// into the same folder unless it is already there). Returns the paths written.
pub fn write_obj(
    path: &Path,
    parts: &[ObjPart<'_>],
    material: Option<&ObjMaterial>,
) -> Result<Vec<PathBuf>, FileError> {
    write_obj_commented(path, &[], parts, material)
}

/// `write_obj` with extra `# ` comment lines in the OBJ's header (e.g. the units a scan is in).
pub fn write_obj_commented(
    path: &Path,
    comments: &[&str],
    parts: &[ObjPart<'_>],
    material: Option<&ObjMaterial>,
) -> Result<Vec<PathBuf>, FileError> {
    let mut written = Vec::new();
    let dir = path.parent().unwrap_or(Path::new("."));
    let mtl_path = path.with_extension("mtl");
    if let Some(material) = material {
        let texture_name = match &material.texture {
            Some(texture) => {
                let name = texture
                    .file_name()
                    .ok_or_else(|| FileError::new(texture, "texture path has no file name"))?;
                let dest = dir.join(name);
                let same = match (texture.canonicalize(), dest.canonicalize()) {
                    (Ok(a), Ok(b)) => a == b,
                    _ => false,
                };
                if !same {
                    let bytes = std::fs::read(texture).map_err(|e| {
                        FileError::new(texture, format!("cannot read texture: {e}"))
                    })?;
                    super::atomic::write_atomic_bytes(&dest, &bytes)
                        .map_err(|e| FileError::new(&dest, format!("cannot write: {e}")))?;
                    written.push(dest);
                }
                Some(name.to_string_lossy().into_owned())
            }
            None => None,
        };
        let [r, g, b] = material.diffuse;
        let mut mtl = format!(
            "# written by facefit\nnewmtl {}\nKa 0 0 0\nKd {r} {g} {b}\nKs 0 0 0\nd 1\nillum 1\n",
            material.name
        );
        if let Some(name) = texture_name {
            mtl.push_str(&format!("map_Kd {name}\n"));
        }
        super::atomic::write_atomic_bytes(&mtl_path, mtl.as_bytes())
            .map_err(|e| FileError::new(&mtl_path, format!("cannot write: {e}")))?;
        written.push(mtl_path.clone());
    }
    write_atomic(path, |w| {
        writeln!(w, "# written by facefit")?;
        for comment in comments {
            writeln!(w, "# {comment}")?;
        }
        if let Some(material) = material {
            let name = mtl_path.file_name().unwrap_or_default().to_string_lossy();
            writeln!(w, "mtllib {name}")?;
            writeln!(w, "usemtl {}", material.name)?;
        }
        let (mut v_base, mut vt_base, mut vn_base) = (1usize, 1usize, 1usize);
        for part in parts {
            let counts = write_part(w, part, v_base, vt_base, vn_base)?;
            v_base += counts.0;
            vt_base += counts.1;
            vn_base += counts.2;
        }
        Ok(())
    })
    .map_err(|e| FileError::new(path, format!("cannot write: {e}")))?;
    written.push(path.to_path_buf());
    Ok(written)
}

/// Writes one part; returns how many `v`, `vt` and `vn` lines it wrote.
fn write_part(
    w: &mut dyn Write,
    part: &ObjPart<'_>,
    v_base: usize,
    vt_base: usize,
    vn_base: usize,
) -> std::io::Result<(usize, usize, usize)> {
    let mesh = part.mesh;
    writeln!(w, "o {}", part.name)?;
    // Position index of each mesh vertex: its source vertex when split at seams, else itself.
    let source: Vec<usize> = match &mesh.source_vertex {
        Some(s) => s.iter().map(|&i| i as usize).collect(),
        None => (0..mesh.positions.len()).collect(),
    };
    let v_count = source.iter().map(|&i| i + 1).max().unwrap_or(0);
    let mut first_of_source = vec![usize::MAX; v_count];
    for (vertex, &s) in source.iter().enumerate() {
        if first_of_source[s] == usize::MAX {
            first_of_source[s] = vertex;
        }
    }
    for &vertex in &first_of_source {
        let p = mesh.positions.get(vertex).copied().unwrap_or_default();
        match mesh.colors.as_ref().and_then(|c| c.get(vertex)) {
            Some(c) => writeln!(w, "v {} {} {} {} {} {}", p.x, p.y, p.z, c.x, c.y, c.z)?,
            None => writeln!(w, "v {} {} {}", p.x, p.y, p.z)?,
        }
    }
    if let Some(uvs) = &mesh.uvs {
        for uv in uvs {
            writeln!(w, "vt {} {}", uv.x, uv.y)?;
        }
    }
    if let Some(normals) = &mesh.normals {
        for n in normals {
            writeln!(w, "vn {} {} {}", n.x, n.y, n.z)?;
        }
    }
    let (has_uv, has_n) = (mesh.uvs.is_some(), mesh.normals.is_some());
    for tri in &mesh.triangles {
        write!(w, "f")?;
        for &i in tri {
            let i = i as usize;
            let v = source[i] + v_base;
            match (has_uv, has_n) {
                (true, true) => write!(w, " {v}/{}/{}", i + vt_base, i + vn_base)?,
                (true, false) => write!(w, " {v}/{}", i + vt_base)?,
                (false, true) => write!(w, " {v}//{}", i + vn_base)?,
                (false, false) => write!(w, " {v}")?,
            }
        }
        writeln!(w)?;
    }
    let vt = if has_uv { mesh.positions.len() } else { 0 };
    let vn = if has_n { mesh.positions.len() } else { 0 };
    Ok((v_count, vt, vn))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Vec2, Vec3};

    #[test]
    fn a_seam_split_mesh_writes_one_v_per_source_vertex() {
        let mut mesh = TriMesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::X],
            vec![[0, 1, 2], [3, 2, 0]],
        );
        mesh.uvs = Some(vec![Vec2::ZERO, Vec2::X, Vec2::Y, Vec2::ONE]);
        mesh.source_vertex = Some(vec![0, 1, 2, 1]);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("skin.obj");
        write_obj(
            &path,
            &[ObjPart {
                name: "skin",
                mesh: &mesh,
            }],
            None,
        )
        .unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text.lines().filter(|l| l.starts_with("v ")).count(), 3);
        assert_eq!(text.lines().filter(|l| l.starts_with("vt ")).count(), 4);
        assert!(text.contains("f 2/4 3/3 1/1"), "{text}");
    }
}
