//! The vertex stage: model-view-projection to clip coordinates, the
//! outcode against the clip planes and, for vertices inside them all, the
//! divide to snapped window coordinates — once per vertex while it stays in
//! a small post-transform cache.

use crate::clip::{ClipVertex, Planes};
use crate::setup::{Viewport, WinVertex, to_window};
use crate::{Mat4, Mesh};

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
