//! The vertex stage: model-view-projection to clip coordinates, the
//! outcode against the clip planes and, for vertices inside them all, the
//! divide to snapped window coordinates — once per vertex while it stays in
//! a small post-transform cache.

use crate::clip::{ClipVertex, Planes, Polygon, clip_into};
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
    pub const fn new(width: usize, height: usize) -> Viewport {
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

impl WinVertex<0> {
    /// The same vertex with varyings `var`.
    #[inline(always)]
    pub fn with<const N: usize>(self, var: [i32; N]) -> WinVertex<N> {
        WinVertex {
            x: self.x,
            y: self.y,
            fx: self.fx,
            fy: self.fy,
            z: self.z,
            inv_h: self.inv_h,
            var,
        }
    }
}

/// Divides, maps to the window and snaps; `None` if not finite or out of range.
#[inline]
pub fn to_window<const N: usize>(v: &ClipVertex<N>, vp: &Viewport) -> Option<WinVertex<N>> {
    window(&v.pos, vp).map(|w| w.with(v.var))
}

/// [`to_window`] of a position. Out of line: once per vertex, from the
/// vertex stage and from clipping, for any number of varyings.
#[inline(never)]
fn window(pos: &[f32; 4], vp: &Viewport) -> Option<WinVertex<0>> {
    let [x, y, z, h] = *pos;
    let inv_h = 1.0 / h;
    let xw = (x * inv_h + 1.0) * vp.half_w;
    let yw = (1.0 - y * inv_h) * vp.half_h;
    let zw = (z * inv_h + 1.0) * 0.5;
    // Rounded to 1/256 px (on cores without FPU the floors are taken on the
    // bits, with no float call); NaN is caught here, since `floor_i32`
    // makes it 0.
    let (vx, vy) = (
        xw * SUBPIXEL_ONE as f32 + 0.5,
        yw * SUBPIXEL_ONE as f32 + 0.5,
    );
    let (sx, sy) = (floor_i32(vx), floor_i32(vy));
    let lim = SUBPIXEL_LIMIT as u32;
    let nan = |v: f32| v.to_bits() & 0x7FFF_FFFF > 0x7F80_0000;
    if !(sx.unsigned_abs() < lim
        && sy.unsigned_abs() < lim
        && !nan(vx)
        && !nan(vy)
        && inv_h.is_finite()
        && inv_h > 0.0
        && zw.is_finite())
    {
        return None;
    }
    let zmax = 65535 << DEPTH_FRAC_BITS;
    let zq = floor_i32(zw * zmax as f32 + 0.5).clamp(0, zmax);
    // |xw| < 2^14 px here, so xw 2^16 < 2^30; scaling by a power of two is
    // exact, and f32 values past 2^23 are already whole.
    let fine = ATTR_ONE as f32;
    Some(WinVertex {
        x: sx,
        y: sy,
        fx: floor_i32(xw * fine + 0.5),
        fy: floor_i32(yw * fine + 0.5),
        z: zq,
        inv_h,
        var: [],
    })
}

/// Divides the corners of a clipped polygon and hands `each` the triangles
/// of a fan from its first corner, in order. Every corner must divide, or
/// nothing is handed and the answer is false. The draw and the binning both
/// walk clipped triangles here.
pub(crate) fn fan<const N: usize>(
    poly: &Polygon<N>,
    vp: &Viewport,
    mut each: impl FnMut([&WinVertex<N>; 3]),
) -> bool {
    let mut win: heapless::Vec<WinVertex<N>, 9> = heapless::Vec::new();
    for v in poly {
        match to_window(v, vp) {
            Some(w) => {
                let _ = win.push(w);
            }
            None => return false,
        }
    }
    if let Some((first, rest)) = win.split_first() {
        for pair in rest.windows(2) {
            if let [b, c] = pair {
                each([first, b, c]);
            }
        }
    }
    true
}

/// Cores with a floating-point unit (the `eabihf` Cortex-M, x86, AArch64).
const HARD_FLOAT: bool = cfg!(any(
    target_abi = "eabihf",
    target_arch = "x86_64",
    target_arch = "x86",
    target_arch = "aarch64"
));

/// `x.floor() as i32`: through the FPU where there is one, else on the
/// bits ([`fmath::floor_i32`]); the same value either way.
#[inline(always)]
fn floor_i32(x: f32) -> i32 {
    if HARD_FLOAT {
        fmath::floor(x) as i32
    } else {
        fmath::floor_i32(x)
    }
}

/// Entries of the post-transform cache [`draw`](crate::draw) keeps on its
/// stack: grid and sphere meshes reuse each vertex within about one row of
/// triangles, so 64 entries (36 bytes each; 2,480 bytes with the draw's transform,
/// viewport and planes) catch most reuse.
pub const CACHE: usize = 64;

/// A vertex after the vertex stage (its clip position is recomputed by
/// [`VertexStage::clip_pos`] when clipping needs it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transformed {
    /// Outcode ([`Planes::outcode`]).
    pub code: u8,
    /// Snapped window position, when the vertex is inside every plane.
    pub win: Option<WinVertex<0>>,
}

/// What the vertex stage says of a triangle's corners ([`VertexStage::corners`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Corners {
    /// All three outside one plane: nothing of it can be drawn.
    Outside,
    /// Some corner outside a plane (their outcodes): the triangle needs clipping.
    Clip([u8; 3]),
    /// Every corner inside every plane, at these window positions.
    Window([WinVertex<0>; 3]),
}

/// The post-transform cache of a draw call, direct-mapped by vertex index,
/// in storage the caller owns: `K` entries of 36 bytes (`K` a power of two;
/// another `K` fails to compile), and the draw's transform, viewport and
/// clip planes (176 bytes), which then stay off the stack too. A draw
/// resets it, so one cache serves any number of draws, one at a time.
///
/// ```
/// use fixel::VertexCache;
/// // 2,480 bytes of static RAM instead of stack, for `draw_cached`.
/// static CACHE: std::sync::Mutex<VertexCache<64>> = std::sync::Mutex::new(VertexCache::new());
/// assert_eq!(core::mem::size_of::<VertexCache<64>>(), 64 * 36 + 176);
/// ```
#[derive(Debug, Clone)]
pub struct VertexCache<const K: usize = CACHE> {
    mvp: Mat4,
    vp: Viewport,
    planes: Planes,
    tags: [u32; K],
    entries: [Transformed; K],
}

impl<const K: usize> VertexCache<K> {
    const POWER_OF_TWO: () = assert!(
        K.is_power_of_two(),
        "VertexCache size must be a power of two"
    );

    /// An empty cache.
    pub const fn new() -> Self {
        let () = Self::POWER_OF_TWO;
        VertexCache {
            mvp: Mat4::IDENTITY,
            vp: Viewport::new(1, 1),
            planes: Planes::new(1, 1),
            tags: [u32::MAX; K],
            entries: [Transformed { code: 0, win: None }; K],
        }
    }
}

impl<const K: usize> Default for VertexCache<K> {
    fn default() -> Self {
        Self::new()
    }
}

/// The vertex stage of one draw call, over a caller's [`VertexCache`].
pub struct VertexStage<'m, 'c, const K: usize = CACHE> {
    positions: &'m [[f32; 3]],
    cache: &'c mut VertexCache<K>,
}

impl<'m, 'c, const K: usize> VertexStage<'m, 'c, K> {
    /// The stage for `mesh` under `mvp` on a `width x height` screen,
    /// emptying `cache`.
    ///
    /// ```
    /// use fixel::{VertexCache, internal::vertex::VertexStage};
    /// use fixel::{Mat4, Mesh};
    /// let mesh = Mesh::new(&[[0.0, 0.0, 0.5], [100.0, 0.0, 0.5], [0.0, 1.0, 0.5]], &[[0, 1, 2]]).unwrap();
    /// let mut cache = VertexCache::<16>::new();
    /// let mut stage = VertexStage::new(&mesh, &Mat4::IDENTITY, 320, 240, &mut cache);
    /// assert!(stage.get(0).win.is_some());
    /// assert_eq!(stage.get(1).win, None); // outside the guard band
    /// ```
    pub fn new(
        mesh: &Mesh<'m>,
        mvp: &Mat4,
        width: usize,
        height: usize,
        cache: &'c mut VertexCache<K>,
    ) -> Self {
        cache.tags.fill(u32::MAX);
        cache.mvp = *mvp;
        cache.vp = Viewport::new(width, height);
        cache.planes = Planes::new(width, height);
        VertexStage {
            positions: mesh.positions(),
            cache,
        }
    }

    /// The viewport.
    pub fn viewport(&self) -> &Viewport {
        &self.cache.vp
    }

    /// The clip planes.
    pub fn planes(&self) -> &Planes {
        &self.cache.planes
    }

    /// Triangle `idx` (outcodes `codes`, varyings `var`) clipped into
    /// `poly`: false when nothing is left to draw (outside a plane, or
    /// inside every plane yet not divisible, `h` 0 or huge).
    pub(crate) fn clip<const N: usize>(
        &self,
        idx: [u16; 3],
        codes: [u8; 3],
        var: [[i32; N]; 3],
        poly: &mut Polygon<N>,
    ) -> bool {
        poly.clear();
        for (i, var) in idx.into_iter().zip(var) {
            let _ = poly.push(ClipVertex {
                pos: self.clip_pos(i),
                var,
            });
        }
        clip_into(&self.cache.planes, codes, poly)
    }

    /// Clip coordinates `(x, y, z, h)` of vertex `i` (computed anew: only
    /// clipping needs them, and the same bits come out every time).
    #[inline(never)]
    pub fn clip_pos(&self, i: u16) -> [f32; 4] {
        let p = self
            .positions
            .get(usize::from(i))
            .copied()
            .unwrap_or_default();
        self.cache.mvp.transform(p)
    }

    /// Vertex `i`, transformed (from the cache when it is there).
    #[inline]
    pub fn get(&mut self, i: u16) -> Transformed {
        let slot = usize::from(i) & (K - 1);
        if self.cache.tags[slot] != u32::from(i) {
            self.miss(i, slot);
        }
        self.cache.entries[slot]
    }

    /// The corners of triangle `idx` as the vertex stage sees them: the
    /// one trivial reject and pre-filter of the draw and the binning.
    #[inline(always)]
    pub fn corners(&mut self, idx: [u16; 3]) -> Corners {
        let v = idx.map(|i| self.get(i));
        let codes = v.map(|v| v.code);
        if codes[0] & codes[1] & codes[2] != 0 {
            return Corners::Outside;
        }
        match v.map(|v| v.win) {
            [Some(a), Some(b), Some(c)] => Corners::Window([a, b, c]),
            _ => Corners::Clip(codes),
        }
    }

    /// Transforms vertex `i` into cache slot `slot`. Out of line: the
    /// triangle loop looks up three vertices, and one copy of the transform
    /// serves them all.
    #[inline(never)]
    fn miss(&mut self, i: u16, slot: usize) {
        let pos = self.clip_pos(i);
        let code = self.cache.planes.outcode(&pos);
        let win = if code == 0 {
            window(&pos, &self.cache.vp)
        } else {
            None
        };
        if let (Some(tag), Some(e)) = (
            self.cache.tags.get_mut(slot),
            self.cache.entries.get_mut(slot),
        ) {
            *tag = u32::from(i);
            *e = Transformed { code, win };
        }
    }
}
