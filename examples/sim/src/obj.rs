//! A small Wavefront OBJ reader for `render` and `bake`: `v`, `vt`, `vn` and
//! `f`, everything else ignored.
//!
//! Why not `tobj`: its errors (`LoadError`) carry no line number, and it
//! accepts faces of one or two corners as points and lines, while the
//! simulator must reject those naming the line. The subset read here is
//! small enough to do exactly:
//!
//! * corners `v`, `v/vt`, `v/vt/vn` and `v//vn`, 1-based indices, negative
//!   indices counting back from the last element defined so far;
//! * polygons of `n >= 3` corners fanned as `(0, i, i + 1)`, keeping the
//!   file's winding;
//! * `vt u v` in OBJ's habit (v = 0 at the bottom of the image), stored as
//!   fixel's uv `(u, 1 - v)` (v = 0 at the top, conventions §5);
//! * each distinct `(v, vt)` pair becomes one mesh vertex (normals are
//!   checked for range, then dropped); at most 65536 of them, what `u16`
//!   indices can name. A corner without `vt` gets uv `(0, 0)`; a file with
//!   no `vt` at all is drawn (every texel lookup at uv `(0, 0)`) with a
//!   warning on standard error;
//! * `v x y z w` (homogeneous) is the point `(x/w, y/w, z/w)`; `w = 0` (a
//!   point at infinity) is refused. Six or seven numbers (`x y z r g b`,
//!   a common extension) keep `x y z`;
//! * index 0 is refused ("OBJ indices start at 1"), so is a file with no
//!   faces and a file that is not text (a NUL byte or invalid UTF-8).

use std::collections::HashMap;
use std::path::Path;

use crate::error::{CliError, Result};

/// The tables of a mesh read from an OBJ file, in fixel's conventions.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ObjMesh {
    /// Object-space positions, one per distinct `(v, vt)` pair.
    pub positions: Vec<[f32; 3]>,
    /// Texture coordinates in fixel's convention (v down), one per position.
    pub uvs: Vec<[f32; 2]>,
    /// Triangles (polygons fanned).
    pub triangles: Vec<[u16; 3]>,
    /// True if any corner named a `vt`.
    pub has_uvs: bool,
}

impl ObjMesh {
    /// The tables as a validated [`fixel::Mesh`].
    pub fn mesh(&self) -> std::result::Result<fixel::Mesh<'_>, fixel::Error> {
        fixel::Mesh::new(&self.positions, &self.triangles)?.with_uvs(&self.uvs)
    }
}

/// Most mesh vertices a `u16` index table can name.
pub const MAX_VERTICES: usize = 1 << 16;

/// Reads and parses the OBJ file at `path`; warns on standard error if it
/// has no texture coordinates.
pub fn load(path: &Path) -> Result<ObjMesh> {
    let bytes =
        std::fs::read(path).map_err(|e| CliError::file(path, format!("cannot read: {e}")))?;
    let text = text(&bytes, path)?;
    let mesh = parse(&text, path)?;
    if !mesh.has_uvs {
        eprintln!(
            "fixel-sim: warning: {}",
            CliError::file(
                path,
                "has no texture coordinates (vt): every vertex gets uv (0, 0), \
                 so the whole mesh shows one texel"
            )
        );
    }
    Ok(mesh)
}

/// The file as text, or "not a text OBJ" naming the first NUL byte (no
/// text file has one; every binary mesh format does). Bytes that are not
/// UTF-8 (a Latin-1 comment) are read as U+FFFD.
fn text<'a>(bytes: &'a [u8], path: &Path) -> Result<std::borrow::Cow<'a, str>> {
    if let Some(at) = bytes.iter().position(|&b| b == 0) {
        return Err(CliError::file(
            path,
            format!("not a text OBJ file (binary data: a NUL byte at byte {at})"),
        ));
    }
    Ok(String::from_utf8_lossy(bytes))
}

/// Parses OBJ text; `path` is only used in messages.
pub fn parse(text: &str, path: &Path) -> Result<ObjMesh> {
    let mut v: Vec<[f32; 3]> = Vec::new();
    let mut vt: Vec<[f32; 2]> = Vec::new();
    let mut vn_count = 0usize;
    let mut out = ObjMesh::default();
    let mut index_of: HashMap<(usize, Option<usize>), u16> = HashMap::new();

    for (n, raw) in text.lines().enumerate() {
        let line_no = n + 1;
        let err = |msg: String| CliError::line(path, line_no, msg);
        let line = raw.split('#').next().unwrap_or("");
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else { continue };
        let rest: Vec<&str> = words.collect();
        match key {
            "v" => {
                if !(3..=7).contains(&rest.len()) {
                    return Err(err(format!(
                        "a vertex needs 3 coordinates (x y z), found {}",
                        rest.len()
                    )));
                }
                let x = numbers(&rest, &err)?;
                if x.len() == 4 {
                    let w = x[3];
                    if w == 0.0 {
                        return Err(err(
                            "w is 0 in 'v x y z w' (a point at infinity): cannot be drawn"
                                .to_string(),
                        ));
                    }
                    let p = [x[0] / w, x[1] / w, x[2] / w];
                    if p.iter().any(|c| !c.is_finite()) {
                        return Err(err(format!("x/w, y/w, z/w overflow for w = {w}")));
                    }
                    v.push(p);
                } else {
                    v.push([x[0], x[1], x[2]]);
                }
            }
            "vt" => {
                if !(1..=3).contains(&rest.len()) {
                    return Err(err(format!(
                        "a texture coordinate needs 1 to 3 numbers (u [v [w]]), found {}",
                        rest.len()
                    )));
                }
                let x = numbers(&rest, &err)?;
                let v_obj = x.get(1).copied().unwrap_or(0.0);
                vt.push([x[0], 1.0 - v_obj]);
            }
            "vn" => {
                if rest.len() != 3 {
                    return Err(err(format!(
                        "a normal needs 3 numbers, found {}",
                        rest.len()
                    )));
                }
                numbers(&rest, &err)?;
                vn_count += 1;
            }
            "f" => {
                if rest.len() < 3 {
                    return Err(err(format!(
                        "a face needs at least 3 corners, found {}",
                        rest.len()
                    )));
                }
                let mut face = Vec::with_capacity(rest.len());
                for word in &rest {
                    let (pi, ti) = corner(word, v.len(), vt.len(), vn_count, &err)?;
                    out.has_uvs |= ti.is_some();
                    let key = (pi, ti);
                    let index = match index_of.get(&key) {
                        Some(&i) => i,
                        None => {
                            if out.positions.len() >= MAX_VERTICES {
                                return Err(err(format!(
                                    "more than {MAX_VERTICES} distinct vertices (v/vt pairs): \
                                     u16 indices cannot name them"
                                )));
                            }
                            let i = out.positions.len() as u16;
                            out.positions.push(v[pi]);
                            out.uvs.push(ti.map_or([0.0, 0.0], |t| vt[t]));
                            index_of.insert(key, i);
                            i
                        }
                    };
                    face.push(index);
                }
                for i in 1..face.len() - 1 {
                    out.triangles.push([face[0], face[i], face[i + 1]]);
                }
            }
            _ => {}
        }
    }
    if out.triangles.is_empty() {
        return Err(CliError::file(
            path,
            "no faces (f lines): nothing to draw or bake",
        ));
    }
    Ok(out)
}

/// Parses finite numbers.
fn numbers(words: &[&str], err: &dyn Fn(String) -> CliError) -> Result<Vec<f32>> {
    words
        .iter()
        .map(|w| match w.parse::<f32>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(err(format!("bad number '{w}'"))),
        })
        .collect()
}

/// Resolves one face corner to (position index, optional uv index), 0-based.
fn corner(
    word: &str,
    nv: usize,
    nvt: usize,
    nvn: usize,
    err: &dyn Fn(String) -> CliError,
) -> Result<(usize, Option<usize>)> {
    let parts: Vec<&str> = word.split('/').collect();
    if parts.len() > 3 {
        return Err(err(format!(
            "bad face corner '{word}' (expected v, v/vt, v/vt/vn or v//vn)"
        )));
    }
    if parts.len() == 2 && parts[1].is_empty() {
        return Err(err(format!(
            "face corner '{word}' has an empty texture index"
        )));
    }
    let p = resolve(parts[0], nv, "vertex", word, err)?;
    let t = match parts.get(1) {
        None | Some(&"") => None,
        Some(s) => Some(resolve(s, nvt, "texture coordinate", word, err)?),
    };
    match parts.get(2) {
        None => {}
        Some(&"") => {
            return Err(err(format!(
                "face corner '{word}' has an empty normal index"
            )));
        }
        Some(s) => {
            resolve(s, nvn, "normal", word, err)?;
        }
    }
    Ok((p, t))
}

/// A 1-based or negative OBJ index into a table of `len` elements, 0-based.
fn resolve(
    s: &str,
    len: usize,
    what: &str,
    word: &str,
    err: &dyn Fn(String) -> CliError,
) -> Result<usize> {
    if s.is_empty() {
        return Err(err(format!(
            "face corner '{word}' is missing its {what} index"
        )));
    }
    let i: i64 = s
        .parse()
        .map_err(|_| err(format!("bad {what} index '{s}' in face corner '{word}'")))?;
    if i == 0 {
        return Err(err(format!(
            "{what} index 0 in face corner '{word}': OBJ indices start at 1"
        )));
    }
    let len_i = len as i64;
    let resolved = if i > 0 { i - 1 } else { len_i + i };
    if resolved < 0 || resolved >= len_i {
        return Err(err(format!(
            "{what} index {i} is out of range: {len} defined so far"
        )));
    }
    Ok(resolved as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(s: &str) -> Result<ObjMesh> {
        parse(s, Path::new("t.obj"))
    }

    #[test]
    fn corners_of_every_form_and_negative_indices() {
        let m = p(
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 1\nvn 0 0 1\n\
                   f 1 2 3\nf 1/1 2/2 3/1\nf 1/1/1 2/2/1 3/1/1\nf 1//1 2//1 3//1\nf -4 -3 -2 -1\n",
        )
        .unwrap();
        // Quad fanned (0, 1, 2), (0, 2, 3).
        assert_eq!(m.triangles.len(), 6);
        assert_eq!(m.triangles[4], [0, 1, 2]);
        assert_eq!(m.triangles[5], [0, 2, 6]);
        // vt 0 0 (bottom-left in OBJ) is the table's (0, 1).
        assert_eq!(m.uvs[3], [0.0, 1.0]);
        assert_eq!(m.uvs[4], [1.0, 0.0]);
        assert!(m.has_uvs);
    }

    #[test]
    fn homogeneous_vertices_are_divided_by_w() {
        let m = p("v 2 4 -6 2\nv 1 0 0 1\nv 0 1 0 0.5\nf 1 2 3\n").unwrap();
        assert_eq!(
            m.positions,
            [[1.0, 2.0, -3.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0]]
        );
        // x y z r g b: the colour is not a w.
        let m = p("v 1 2 3 0.5 0.5 0.5\nv 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
        assert_eq!(m.positions[0], [1.0, 2.0, 3.0]);
    }

    #[test]
    fn binary_files_are_not_text() {
        let e = text(b"v 0 0 0\n\0\x01", Path::new("t.obj")).unwrap_err().0;
        assert_eq!(
            e,
            "t.obj: not a text OBJ file (binary data: a NUL byte at byte 8)"
        );
        assert!(text(b"# caf\xe9\nv 0 0 0\n", Path::new("t.obj")).is_ok());
    }

    #[test]
    fn bad_input_names_the_line() {
        let cases = [
            ("v 0 0 x\n", "t.obj:1: bad number 'x'"),
            ("v 0 0\n", "t.obj:1: a vertex needs 3"),
            (
                "v 0 0 0\nv 1 0 0\n\nf 1 2\n",
                "t.obj:4: a face needs at least 3 corners, found 2",
            ),
            (
                "v 0 0 0\nf 1 2 3\n",
                "t.obj:2: vertex index 2 is out of range",
            ),
            (
                "v 0 0 0\nf 1 1 -2\n",
                "t.obj:2: vertex index -2 is out of range",
            ),
            (
                "v 0 0 0\nf 0 1 1\n",
                "t.obj:2: vertex index 0 in face corner '0': OBJ indices start at 1",
            ),
            (
                "v 0 0 0\nf 1/1 1 1\n",
                "t.obj:2: texture coordinate index 1 is out of range",
            ),
            (
                "v 0 0 0\nf 1//2 1 1\n",
                "t.obj:2: normal index 2 is out of range",
            ),
            ("v 0 0 0\nf a 1 1\n", "t.obj:2: bad vertex index 'a'"),
            ("v 0 0 nan\n", "t.obj:1: bad number 'nan'"),
            ("v 0 0 0 0\n", "t.obj:1: w is 0"),
            ("v 0 0 0\nvt 0 0\n", "t.obj: no faces"),
            ("", "t.obj: no faces"),
        ];
        for (src, want) in cases {
            let e = p(src).unwrap_err().0;
            assert!(e.starts_with(want), "{src:?}: {e}");
        }
    }
}
