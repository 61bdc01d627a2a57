//! Tessellated models (notes 11.3): a vertex table and an index table.
//!
//! [`Mesh`] borrows its tables, so a model can sit in flash as `const` data,
//! and validates them once; after [`Mesh::new`] no drawing call can fail or
//! panic on it. Values stored at vertices (texture coordinates, colour or
//! irradiance) are interpolated across each triangle by the rasterizer.

use crate::Error;

/// A triangle mesh: positions, optional per-vertex uv and colour, and
/// triangles as index triples.
///
/// ```
/// use fixel::Mesh;
/// const POS: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
/// const UV: [[f32; 2]; 3] = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
/// const TRI: [[u16; 3]; 1] = [[0, 1, 2]];
/// let mesh = Mesh::new(&POS, &TRI).unwrap().with_uvs(&UV).unwrap();
/// assert_eq!(mesh.triangle(0).unwrap().indices(), [0, 1, 2]);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Mesh<'a> {
    positions: &'a [[f32; 3]],
    uvs: Option<&'a [[f32; 2]]>,
    colors: Option<&'a [[u8; 3]]>,
    triangles: &'a [[u16; 3]],
    /// The largest biased f32 exponent of any coordinate (the integer
    /// vertex path scales positions by it).
    pos_exp: u8,
}

impl<'a> Mesh<'a> {
    /// A mesh of `positions` and `triangles`. Fails if an index is out of
    /// range, a position is not finite, or there are more than 65536 vertices.
    pub fn new(positions: &'a [[f32; 3]], triangles: &'a [[u16; 3]]) -> Result<Self, Error> {
        if positions.len() > 1 << 16 {
            return Err(Error::TooManyVertices(positions.len()));
        }
        // One pass over the bits: the largest exponent field, which is 255
        // exactly when some coordinate is NaN or infinite.
        let pos_exp = positions
            .iter()
            .flatten()
            .fold(0u32, |m, c| m.max((c.to_bits() >> 23) & 0xFF));
        if pos_exp == 0xFF {
            let vertex = positions
                .iter()
                .position(|p| p.iter().any(|c| !c.is_finite()))
                .unwrap_or(0);
            return Err(Error::NonFinite {
                table: "position",
                vertex,
            });
        }
        let pos_exp = pos_exp as u8;
        for (triangle, t) in triangles.iter().enumerate() {
            for &index in t {
                if usize::from(index) >= positions.len() {
                    return Err(Error::IndexOutOfRange {
                        triangle,
                        index,
                        vertices: positions.len(),
                    });
                }
            }
        }
        Ok(Mesh {
            positions,
            uvs: None,
            colors: None,
            triangles,
            pos_exp,
        })
    }

    /// Adds per-vertex texture coordinates (one per vertex, finite).
    pub fn with_uvs(mut self, uvs: &'a [[f32; 2]]) -> Result<Self, Error> {
        self.check_len("uv", uvs.len())?;
        if let Some(vertex) = uvs.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
            return Err(Error::NonFinite {
                table: "uv",
                vertex,
            });
        }
        self.uvs = Some(uvs);
        Ok(self)
    }

    /// Adds per-vertex colour or irradiance, 8 bits per channel.
    pub fn with_colors(mut self, colors: &'a [[u8; 3]]) -> Result<Self, Error> {
        self.check_len("color", colors.len())?;
        self.colors = Some(colors);
        Ok(self)
    }

    fn check_len(&self, table: &'static str, len: usize) -> Result<(), Error> {
        if len != self.positions.len() {
            return Err(Error::TableLength {
                table,
                len,
                vertices: self.positions.len(),
            });
        }
        Ok(())
    }

    /// The vertex table.
    pub fn positions(&self) -> &'a [[f32; 3]] {
        self.positions
    }

    /// The largest biased exponent of the coordinates' f32 bits: every
    /// coordinate's magnitude is under `2^(exp - 126)`.
    pub(crate) fn position_exponent(&self) -> u32 {
        u32::from(self.pos_exp)
    }

    /// The uv table, if any.
    pub fn uvs(&self) -> Option<&'a [[f32; 2]]> {
        self.uvs
    }

    /// The colour table, if any.
    pub fn colors(&self) -> Option<&'a [[u8; 3]]> {
        self.colors
    }

    /// The index table.
    pub fn indices(&self) -> &'a [[u16; 3]] {
        self.triangles
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// True if the mesh has no triangles.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Triangle `i`, or `None` past the end.
    pub fn triangle(&self, i: usize) -> Option<MeshTriangle<'a>> {
        let indices = *self.triangles.get(i)?;
        Some(MeshTriangle {
            mesh: *self,
            indices,
        })
    }

    /// The three vertex indices of triangle `i`, or `None` past the end
    /// (the triangle loop's fetch: no [`MeshTriangle`] built for a
    /// triangle that is culled).
    #[inline(always)]
    pub(crate) fn indices_of(&self, i: usize) -> Option<[u16; 3]> {
        self.triangles.get(i).copied()
    }

    /// The corners at vertices `idx` ([`MeshTriangle::corners`]).
    #[inline]
    pub(crate) fn corners_of(&self, [a, b, c]: [u16; 3]) -> [Corner; 3] {
        // (Written out: through `map` the compiler kept an out-of-line
        // helper that builds every field, used or not.)
        [self.corner(a), self.corner(b), self.corner(c)]
    }

    /// All triangles in order.
    pub fn triangles(&self) -> impl Iterator<Item = MeshTriangle<'a>> + '_ {
        let mesh = *self;
        self.triangles
            .iter()
            .map(move |&indices| MeshTriangle { mesh, indices })
    }

    /// Everything stored at vertex `i`, as the shading stage sees it.
    /// `i` must be in range (it is for every index of a validated mesh).
    #[inline]
    pub fn corner(&self, i: u16) -> Corner {
        let i = usize::from(i);
        Corner {
            position: self.positions.get(i).copied().unwrap_or([0.0; 3]),
            uv: self.uvs.and_then(|t| t.get(i).copied()).unwrap_or([0.0; 2]),
            color: self
                .colors
                .and_then(|t| t.get(i).copied())
                .unwrap_or([255; 3]),
        }
    }
}

/// What is stored at one mesh vertex: object-space position, texture
/// coordinates (0 when the mesh has none) and colour or irradiance (white
/// when it has none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corner {
    /// Object-space position.
    pub position: [f32; 3],
    /// Texture coordinates; (0, 0) is the top-left of the texture, v grows down.
    pub uv: [f32; 2],
    /// Per-vertex colour or irradiance, 8 bits per channel.
    pub color: [u8; 3],
}

/// One triangle of a mesh: the notes' `meshtriangle`, a reference to the
/// mesh and three indices.
#[derive(Debug, Clone, Copy)]
pub struct MeshTriangle<'a> {
    mesh: Mesh<'a>,
    indices: [u16; 3],
}

impl<'a> MeshTriangle<'a> {
    /// The three vertex indices.
    pub fn indices(&self) -> [u16; 3] {
        self.indices
    }

    /// The mesh it belongs to.
    pub fn mesh(&self) -> Mesh<'a> {
        self.mesh
    }

    /// The three corners.
    #[inline]
    pub fn corners(&self) -> [Corner; 3] {
        self.mesh.corners_of(self.indices)
    }
}
