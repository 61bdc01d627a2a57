//! The vertex stage: model-view-projection to clip coordinates, the
//! outcode against the clip planes and, for vertices inside them all, the
//! divide to snapped window coordinates — once per vertex while it stays in
//! a small post-transform cache.

use crate::clip::{ClipVertex, Planes};
use crate::fmath;
use crate::formats::{ATTR_ONE, AttrCoord, DEPTH_FRAC_BITS, DepthQ, SUBPIXEL_ONE, Subpixel};
use crate::setup::SUBPIXEL_LIMIT;
use crate::{Mat4, Mesh};

/// The screen as the vertex and set-up stages see it.
#[derive(Debug, Clone, Copy)]
pub struct Viewport {
    half_w: f32,
    half_h: f32,
    pub(crate) width: i32,
    pub(crate) height: i32,
}

impl Viewport {
    /// glViewport(0, 0, width, height), row 0 at the top.
    pub fn new(width: usize, height: usize) -> Viewport {
        Viewport {
            half_w: width as f32 * 0.5,
            half_h: height as f32 * 0.5,
            width: width as i32,
            height: height as i32,
        }
    }
}

/// A vertex after the divide: snapped window position (for coverage), the
/// unsnapped one (for attributes), depth, `1/h` and varyings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WinVertex<const N: usize> {
    /// Window x, 24.8, snapped: coverage is decided on these.
    pub x: Subpixel,
    /// Window y (down), 24.8, snapped.
    pub y: Subpixel,
    /// Window x, 16.16, as computed (f32 converted exactly to 2^-16 px):
    /// attributes are interpolated over these.
    pub fx: AttrCoord,
    /// Window y (down), 16.16, unsnapped.
    pub fy: AttrCoord,
    /// Depth in `u16` units, 16.8, in `0 ..= 65535 << 8`.
    pub z: DepthQ,
    /// `1/h`.
    pub inv_h: f32,
    /// Varyings.
    pub var: [i32; N],
}

/// Divides, maps to the window and snaps; `None` if not finite or out of range.
pub fn to_window<const N: usize>(v: &ClipVertex<N>, vp: &Viewport) -> Option<WinVertex<N>> {
    let [x, y, z, h] = v.pos;
    let inv_h = 1.0 / h;
    let xw = (x * inv_h + 1.0) * vp.half_w;
    let yw = (1.0 - y * inv_h) * vp.half_h;
    let zw = (z * inv_h + 1.0) * 0.5;
    let lim = SUBPIXEL_LIMIT as f32;
    let sx = fmath::floor(xw * SUBPIXEL_ONE as f32 + 0.5);
    let sy = fmath::floor(yw * SUBPIXEL_ONE as f32 + 0.5);
    if !(sx.abs() < lim && sy.abs() < lim && inv_h.is_finite() && inv_h > 0.0 && zw.is_finite()) {
        return None;
    }
    let zmax = (65535 << DEPTH_FRAC_BITS) as f32;
    let zq = fmath::floor(zw * zmax + 0.5).clamp(0.0, zmax);
    // |xw| < 2^15 px here, so xw 2^16 < 2^31; scaling by a power of two is
    // exact, and f32 values past 2^23 are already whole.
    let fine = ATTR_ONE as f32;
    Some(WinVertex {
        x: sx as i32,
        y: sy as i32,
        fx: fmath::floor(xw * fine + 0.5) as i32,
        fy: fmath::floor(yw * fine + 0.5) as i32,
        z: zq as i32,
        inv_h,
        var: v.var,
    })
}

/// Entries of the post-transform cache (direct-mapped by vertex index).
/// Grid and sphere meshes reuse each vertex within about one row of
/// triangles, so 64 entries catch most reuse; each entry is 36 bytes of stack.
pub const CACHE: usize = 64;

/// A vertex after the vertex stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transformed {
    /// Clip coordinates `(x, y, z, h)`.
    pub pos: [f32; 4],
    /// Outcode ([`Planes::outcode`]).
    pub code: u8,
    /// Snapped window position, when the vertex is inside every plane.
    pub win: Option<WinVertex<0>>,
}

/// The vertex stage of one draw call.
pub struct VertexStage<'m> {
    positions: &'m [[f32; 3]],
    mvp: Mat4,
    vp: Viewport,
    planes: Planes,
    tags: [u32; CACHE],
    cache: [Transformed; CACHE],
}

impl<'m> VertexStage<'m> {
    /// The stage for `mesh` under `mvp` on a `width x height` screen.
    pub fn new(mesh: &Mesh<'m>, mvp: &Mat4, width: usize, height: usize) -> Self {
        VertexStage {
            positions: mesh.positions(),
            mvp: *mvp,
            vp: Viewport::new(width, height),
            planes: Planes::new(width, height),
            tags: [u32::MAX; CACHE],
            cache: [Transformed {
                pos: [0.0; 4],
                code: 0,
                win: None,
            }; CACHE],
        }
    }

    /// The viewport.
    pub fn viewport(&self) -> &Viewport {
        &self.vp
    }

    /// The clip planes.
    pub fn planes(&self) -> &Planes {
        &self.planes
    }

    /// Vertex `i`, transformed (from the cache when it is there).
    #[inline]
    pub fn get(&mut self, i: u16) -> Transformed {
        let slot = usize::from(i) % CACHE;
        if self.tags[slot] != u32::from(i) {
            let p = self
                .positions
                .get(usize::from(i))
                .copied()
                .unwrap_or_default();
            let pos = self.mvp.transform(p);
            let code = self.planes.outcode(&pos);
            let win = if code == 0 {
                to_window(&ClipVertex { pos, var: [] }, &self.vp)
            } else {
                None
            };
            self.tags[slot] = u32::from(i);
            self.cache[slot] = Transformed { pos, code, win };
        }
        self.cache[slot]
    }
}
