//! Meshes made at run time, in fixed-capacity `heapless` tables: a cube, a
//! plane grid and a UV sphere. Going over capacity is an [`Error::Capacity`],
//! never a panic or an allocation.

use crate::{Error, Mesh, fmath};
use heapless::Vec;

/// Owned vertex and index tables with room for `V` vertices and `T` triangles.
///
/// ```
/// use fixel::MeshBuf;
/// let sphere = MeshBuf::<561, 1024>::uv_sphere(32, 16).unwrap();
/// let mesh = sphere.mesh().unwrap();
/// assert_eq!((mesh.positions().len(), mesh.len()), (561, 1024));
/// assert!(MeshBuf::<100, 100>::uv_sphere(32, 16).is_err());
/// ```
#[derive(Debug, Clone)]
pub struct MeshBuf<const V: usize, const T: usize> {
    /// Positions.
    pub positions: Vec<[f32; 3], V>,
    /// Texture coordinates, one per position.
    pub uvs: Vec<[f32; 2], V>,
    /// Triangles.
    pub triangles: Vec<[u16; 3], T>,
}

impl<const V: usize, const T: usize> Default for MeshBuf<V, T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const V: usize, const T: usize> MeshBuf<V, T> {
    /// Empty tables.
    pub const fn new() -> Self {
        MeshBuf {
            positions: Vec::new(),
            uvs: Vec::new(),
            triangles: Vec::new(),
        }
    }

    /// The tables as a validated [`Mesh`] with uvs.
    pub fn mesh(&self) -> Result<Mesh<'_>, Error> {
        Mesh::new(&self.positions, &self.triangles)?.with_uvs(&self.uvs)
    }

    /// Room for `vertices` more vertices and `triangles` more triangles
    /// (counts saturate: a product that does not fit `usize` is too many).
    fn reserve(&self, vertices: usize, triangles: usize) -> Result<(), Error> {
        let nv = self.positions.len().saturating_add(vertices);
        let nt = self.triangles.len().saturating_add(triangles);
        if nv > V {
            return Err(Error::Capacity {
                what: "vertex table",
                needed: nv,
                capacity: V,
            });
        }
        if nt > T {
            return Err(Error::Capacity {
                what: "index table",
                needed: nt,
                capacity: T,
            });
        }
        if nv > 1 << 16 {
            return Err(Error::TooManyVertices(nv));
        }
        Ok(())
    }

    /// Adds a vertex; returns its index.
    pub fn push_vertex(&mut self, position: [f32; 3], uv: [f32; 2]) -> Result<u16, Error> {
        self.reserve(1, 0)?;
        let i = self.positions.len() as u16;
        // reserve() checked the room, so neither push can fail.
        let _ = self.positions.push(position);
        let _ = self.uvs.push(uv);
        Ok(i)
    }

    /// Adds a triangle of vertices already pushed.
    pub fn push_triangle(&mut self, t: [u16; 3]) -> Result<(), Error> {
        self.reserve(0, 1)?;
        if let Some(&index) = t.iter().find(|&&i| usize::from(i) >= self.positions.len()) {
            return Err(Error::IndexOutOfRange {
                triangle: self.triangles.len(),
                index,
                vertices: self.positions.len(),
            });
        }
        let _ = self.triangles.push(t);
        Ok(())
    }

    /// A grid of `(nx + 1) x (nz + 1)` vertices over x, z in `[x0, x1] x [z0, z1]`
    /// at height `y`, uv `(i * u_scale / nx, j * v_scale / nz)`, two triangles
    /// per cell `(a, c, b)` and `(b, c, d)` with `a = j (nx + 1) + i`: facing +y
    /// (counter-clockwise seen from above). `sphere_floor`'s floor is
    /// `grid(8, 8, [-20.0, -20.0], [20.0, 20.0], 0.0, [8.0, 8.0])`.
    pub fn grid(
        nx: u16,
        nz: u16,
        min: [f32; 2],
        max: [f32; 2],
        y: f32,
        uv_scale: [f32; 2],
    ) -> Result<Self, Error> {
        let mut m = Self::new();
        m.add_grid(nx, nz, min, max, y, uv_scale)?;
        Ok(m)
    }

    /// Appends a grid (see [`MeshBuf::grid`]).
    pub fn add_grid(
        &mut self,
        nx: u16,
        nz: u16,
        min: [f32; 2],
        max: [f32; 2],
        y: f32,
        uv_scale: [f32; 2],
    ) -> Result<(), Error> {
        if nx == 0 || nz == 0 {
            return Err(Error::BadParameter(
                "a grid needs at least one cell each way",
            ));
        }
        let (cx, cz) = (usize::from(nx), usize::from(nz));
        // (65536 x 65536 vertices overflow a 32-bit usize: saturate.)
        self.reserve(
            (cx + 1).saturating_mul(cz + 1),
            cx.saturating_mul(cz).saturating_mul(2),
        )?;
        let base = self.positions.len() as u16;
        for j in 0..=nz {
            for i in 0..=nx {
                let x = min[0] + (max[0] - min[0]) * f32::from(i) / f32::from(nx);
                let z = min[1] + (max[1] - min[1]) * f32::from(j) / f32::from(nz);
                let uv = [
                    uv_scale[0] * f32::from(i) / f32::from(nx),
                    uv_scale[1] * f32::from(j) / f32::from(nz),
                ];
                self.push_vertex([x, y, z], uv)?;
            }
        }
        // Facing +y: (a, c, b) and (b, c, d).
        self.push_cells(base, nx, nz, |a, b, c, d| [[a, c, b], [b, c, d]])
    }

    /// The two triangles `wind(a, b, c, d)` of each of the `cols x rows`
    /// cells of a lattice of vertices from `base`, row-major with `cols + 1`
    /// per row: `b` right of `a`, `c` below `a`, `d` right of `c`.
    fn push_cells(
        &mut self,
        base: u16,
        cols: u16,
        rows: u16,
        wind: impl Fn(u16, u16, u16, u16) -> [[u16; 3]; 2],
    ) -> Result<(), Error> {
        let row = cols + 1;
        for j in 0..rows {
            for i in 0..cols {
                let a = base + j * row + i;
                let (b, c) = (a + 1, a + row);
                for t in wind(a, b, c, c + 1) {
                    self.push_triangle(t)?;
                }
            }
        }
        Ok(())
    }

    /// A UV sphere of radius 1 with `seg_u` segments around and `seg_v` from
    /// pole to pole: `(seg_u + 1) x (seg_v + 1)` vertices, the seam and pole
    /// vertices duplicated so each has its own uv. Vertex `(i, j)` sits at
    /// `phi = pi j / seg_v`, `theta = 2 pi i / seg_u`, position
    /// `(sin phi cos theta, cos phi, sin phi sin theta)`, uv `(i / seg_u, j / seg_v)`
    /// (the sphere map of notes 11.2). With `a = j (seg_u + 1) + i`, `b = a + 1`,
    /// `c = a + seg_u + 1` and `d = c + 1` the triangles of a cell are
    /// `(a, b, c)` and `(b, d, c)`: counter-clockwise seen from outside, so
    /// their normals point away from the centre and [`Cull::Back`](crate::Cull)
    /// keeps the outside. Those at the poles have zero area.
    ///
    /// The seam and pole vertices are duplicated for their uv but share
    /// their positions bit for bit (the seam column `i = seg_u` reuses the
    /// sine and cosine of `i = 0`, the poles are exactly `(0, +-1, 0)`), so
    /// the sphere is watertight: no pixel along the seam or around a pole is
    /// drawn twice or missed.
    pub fn uv_sphere(seg_u: u16, seg_v: u16) -> Result<Self, Error> {
        let mut m = Self::new();
        m.add_uv_sphere(seg_u, seg_v, [1.0, 1.0])?;
        Ok(m)
    }

    /// Appends a UV sphere (see [`MeshBuf::uv_sphere`]) with uv scaled by
    /// `uv_scale` (`sphere_floor` uses `[4.0, 2.0]`).
    pub fn add_uv_sphere(
        &mut self,
        seg_u: u16,
        seg_v: u16,
        uv_scale: [f32; 2],
    ) -> Result<(), Error> {
        if seg_u < 3 || seg_v < 2 {
            return Err(Error::BadParameter(
                "a UV sphere needs seg_u >= 3 and seg_v >= 2",
            ));
        }
        let (su, sv) = (usize::from(seg_u), usize::from(seg_v));
        self.reserve(
            (su + 1).saturating_mul(sv + 1),
            su.saturating_mul(sv).saturating_mul(2),
        )?;
        let base = self.positions.len() as u16;
        let pi = core::f32::consts::PI;
        for j in 0..=seg_v {
            let phi = pi * f32::from(j) / f32::from(seg_v);
            // The poles exactly: sin(pi) in f32 is not 0, and a pole ring of
            // radius 1e-7 would snap apart seen up close.
            let (sp, cp) = match j {
                0 => (0.0, 1.0),
                j if j == seg_v => (0.0, -1.0),
                _ => fmath::sin_cos(phi),
            };
            for i in 0..=seg_u {
                // The seam column repeats column 0 bit for bit.
                let theta = 2.0 * pi * f32::from(i % seg_u) / f32::from(seg_u);
                let (st, ct) = fmath::sin_cos(theta);
                let uv = [
                    uv_scale[0] * f32::from(i) / f32::from(seg_u),
                    uv_scale[1] * f32::from(j) / f32::from(seg_v),
                ];
                let p = if sp == 0.0 {
                    [0.0, cp, 0.0]
                } else {
                    [sp * ct, cp, sp * st]
                };
                self.push_vertex(p, uv)?;
            }
        }
        // Counter-clockwise seen from outside: (a, b, c) and (b, d, c).
        self.push_cells(base, seg_u, seg_v, |a, b, c, d| [[a, b, c], [b, d, c]])
    }

    /// An axis-aligned cube from -1 to 1: 24 vertices (4 per face, each face
    /// with the whole texture, (0, 0) at its top-left seen from outside) and
    /// 12 triangles, counter-clockwise from outside.
    pub fn cube() -> Result<Self, Error> {
        let mut m = Self::new();
        m.add_cube()?;
        Ok(m)
    }

    /// Appends a cube (see [`MeshBuf::cube`]).
    pub fn add_cube(&mut self) -> Result<(), Error> {
        self.reserve(24, 12)?;
        // Per face: outward normal n, right r and up u as seen from outside.
        const FACES: [([f32; 3], [f32; 3], [f32; 3]); 6] = [
            ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            ([0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            ([1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
            ([-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
            ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]),
            ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ];
        for (n, r, u) in FACES {
            let corner = |sr: f32, su: f32| {
                [
                    n[0] + sr * r[0] + su * u[0],
                    n[1] + sr * r[1] + su * u[1],
                    n[2] + sr * r[2] + su * u[2],
                ]
            };
            // top-left, bottom-left, bottom-right, top-right
            let tl = self.push_vertex(corner(-1.0, 1.0), [0.0, 0.0])?;
            let bl = self.push_vertex(corner(-1.0, -1.0), [0.0, 1.0])?;
            let br = self.push_vertex(corner(1.0, -1.0), [1.0, 1.0])?;
            let tr = self.push_vertex(corner(1.0, 1.0), [1.0, 0.0])?;
            self.push_triangle([tl, bl, br])?;
            self.push_triangle([tl, br, tr])?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sub(a: [f32; 3], b: [f32; 3]) -> [f64; 3] {
        [0, 1, 2].map(|k| f64::from(a[k]) - f64::from(b[k]))
    }

    /// Unit normal and centroid of a triangle.
    type Facet = ([f64; 3], [f64; 3]);

    /// Normal `(p1 - p0) x (p2 - p0)` of every triangle with non-zero area,
    /// with its centroid; and the counts of all and of zero-area triangles.
    fn normals<const V: usize, const T: usize>(m: &MeshBuf<V, T>) -> ([usize; 2], Vec<Facet>) {
        let mesh = m.mesh().unwrap();
        let mut out = Vec::new();
        let mut zero = 0;
        for t in mesh.indices() {
            let p = t.map(|i| mesh.positions()[usize::from(i)]);
            let (u, v) = (sub(p[1], p[0]), sub(p[2], p[0]));
            let n = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if len < 1e-9 {
                zero += 1;
                continue;
            }
            let c = [0, 1, 2].map(|k| p.iter().map(|q| f64::from(q[k])).sum::<f64>() / 3.0);
            out.push((n.map(|x| x / len), c));
        }
        ([mesh.len(), zero], out)
    }

    extern crate std;
    use std::vec::Vec;

    #[test]
    fn sphere_and_cube_normals_point_away_from_the_centre() {
        let sphere = MeshBuf::<561, 1024>::uv_sphere(32, 16).unwrap();
        let ([all, zero], ns) = normals(&sphere);
        assert_eq!(
            (all, zero),
            (1024, 64),
            "only the pole triangles have zero area"
        );
        for (n, c) in &ns {
            let out = (n[0] * c[0] + n[1] * c[1] + n[2] * c[2])
                / (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
            assert!(
                out > 0.9,
                "sphere normal {n:?} at {c:?}: cos to the outward direction {out}"
            );
        }
        let cube = MeshBuf::<24, 12>::cube().unwrap();
        let ([all, zero], ns) = normals(&cube);
        assert_eq!((all, zero), (12, 0));
        for (n, c) in &ns {
            let out = n[0] * c[0] + n[1] * c[1] + n[2] * c[2];
            assert!(out > 0.5, "cube normal {n:?} at {c:?}");
        }
    }

    #[test]
    fn grid_normals_point_up() {
        let grid =
            MeshBuf::<81, 128>::grid(8, 8, [-20.0, -20.0], [20.0, 20.0], 0.0, [8.0; 2]).unwrap();
        let ([all, zero], ns) = normals(&grid);
        assert_eq!((all, zero), (128, 0));
        for (n, _) in &ns {
            assert!(n[1] > 0.999, "grid normal {n:?}");
        }
    }

    #[test]
    fn sphere_seam_and_poles_share_positions_bit_for_bit() {
        let (su, sv) = (32usize, 16usize);
        let sphere = MeshBuf::<561, 1024>::uv_sphere(su as u16, sv as u16).unwrap();
        let mesh = sphere.mesh().unwrap();
        let pos = |i: usize, j: usize| mesh.positions()[j * (su + 1) + i].map(f32::to_bits);
        for j in 0..=sv {
            assert_eq!(pos(0, j), pos(su, j), "seam at row {j}");
        }
        for i in 0..=su {
            assert_eq!(pos(i, 0), [0.0f32, 1.0, 0.0].map(f32::to_bits));
            assert_eq!(pos(i, sv), [0.0f32, -1.0, 0.0].map(f32::to_bits));
        }
    }
}
