//! The vertex stage: model-view-projection to clip coordinates, the
//! outcode against the clip planes and, for vertices inside them all, the
//! divide to snapped window coordinates — once per vertex while it stays in
//! a small post-transform cache.

use crate::clip::{ClipVertex, Planes, Polygon, clip_into};
use crate::fmath;
use crate::formats::{
    ATTR_ONE, AttrCoord, DEPTH_FRAC_BITS, DepthQ, PERSP_BITS, PerspKey, PerspWeight, Recip,
    SUBPIXEL_ONE, Subpixel, mul_ii, mul_iu, mul_uu, mul_wide_short, mul_wrapping, shr_short,
};
use crate::mode::{FloatVertices, VertexPath};
use crate::setup::SUBPIXEL_LIMIT;
use crate::target::MAX_SCREEN;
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
    /// What the vertex path keeps of `1/h` ([`PerspKey`]).
    pub persp: PerspKey,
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
            persp: self.persp,
            var,
        }
    }
}

/// Divides, maps to the window and snaps (float path); `None` if not finite
/// or out of range.
#[inline]
pub fn to_window<const N: usize>(v: &ClipVertex<N>, vp: &Viewport) -> Option<WinVertex<N>> {
    window(&v.pos, vp).map(|w| w.with(v.var))
}

/// [`to_window`] of a position. Out of line: once per vertex, from the
/// vertex stage and from clipping, for any number of varyings.
#[inline(never)]
pub(crate) fn window(pos: &[f32; 4], vp: &Viewport) -> Option<WinVertex<0>> {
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
    // (On the bits: `1/h` positive and finite is bits in [1, 0x7F7F_FFFF];
    // as `is_finite() && > 0.0` LLVM built the M4's test from 42
    // instructions. With the floors of [`fmath::floor_i32_fpu`], the M4's
    // vertex stage 393 -> 330 insns a vertex.)
    let nan = |v: f32| v.to_bits() & 0x7FFF_FFFF > 0x7F80_0000;
    let finite = |v: f32| v.to_bits() & 0x7FFF_FFFF < 0x7F80_0000;
    if !(sx.unsigned_abs() < lim
        && sy.unsigned_abs() < lim
        && !nan(vx)
        && !nan(vy)
        && inv_h.to_bits().wrapping_sub(1) < 0x7F7F_FFFF
        && finite(zw))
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
        persp: inv_h.to_bits(),
        var: [],
    })
}

/// Perspective weights from the float path's keys (the bits of `1/h`, all
/// positive and finite): each `1/h` over the largest, in 0.24.
#[inline(never)]
pub(crate) fn float_weights(keys: [PerspKey; 3]) -> [PerspWeight; 3] {
    let inv_h = keys.map(f32::from_bits);
    let full = (1u32 << PERSP_BITS) as f32;
    // The largest as the largest bits: positive finite floats order as
    // their bit patterns do ([`window`] makes no other key), so this is
    // `f32::max`'s value without its library call (on the M4F too: no
    // VMAXNM before ARMv8).
    let m = f32::from_bits(keys[0].max(keys[1]).max(keys[2]));
    inv_h.map(|c| ((c / m) * full + 0.5).clamp(1.0, full) as u32)
}

/// Perspective weights from the integer path's keys (`h` in clip units,
/// positive): `h_min / h` in 0.24, through one reciprocal per corner.
#[inline(never)]
pub(crate) fn int_weights(keys: [PerspKey; 3]) -> [PerspWeight; 3] {
    let m = keys[0].min(keys[1]).min(keys[2]);
    keys.map(|h| {
        if h == m {
            return 1 << PERSP_BITS;
        }
        let r = Recip::new32(h);
        // m r ~ 2^shift m / h, m < 2^30: under 2^62.
        let w = mul_uu(m, r.mant) >> (r.shift - PERSP_BITS);
        w.clamp(1, 1 << PERSP_BITS) as u32
    })
}

/// The integer path's transform: the matrix in fixed point with one
/// exponent for all its linear coefficients, positions scaled by one
/// exponent of the mesh, clip coordinates in `i32`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IntTransform {
    /// Rows `x, y, z, h`: the three linear coefficients, `m 2^a`.
    m: [[i32; 3]; 4],
    /// The rows' translations, `t 2^(a + s)`.
    t: [i64; 4],
    /// Positions are taken as `p 2^s`.
    s: i32,
    /// False when the matrix is not finite: every vertex is then outside.
    ok: bool,
}

/// `c = ±M 2^(E - 150)` from the bits of `c`: its sign, its 24-bit
/// significand `M` and the shift `E - 150 + s` that takes `M` to `c 2^s`
/// (subnormals with `E = 1`).
#[inline(always)]
fn decode(c: f32, s: i32) -> (bool, u32, i32) {
    let b = c.to_bits();
    let e = ((b >> 23) & 0xFF) as i32;
    let m = b & 0x7F_FFFF;
    let (m, e) = if e == 0 { (m, 1) } else { (m | 0x80_0000, e) };
    (b >> 31 != 0, m, e - 150 + s)
}

/// `trunc(c 2^s)` on the bits of `c` (no float operation), for results
/// under `2^62` in magnitude; larger ones are not produced by the callers.
/// Unlike [`fmath::floor_fixed`] (0 to 62 fractional bits), the scale is
/// any power of two: a draw's exponents run from about 2^-100 to 2^186.
/// Out of line: 16 calls per draw.
#[inline(never)]
fn fixed_of(c: f32, s: i32) -> i64 {
    let (neg, m, sh) = decode(c, s);
    let mag = match sh {
        0.. => i64::from(m) << sh.min(38),
        -31..0 => i64::from(m >> -sh),
        _ => 0,
    };
    if neg { -mag } else { mag }
}

/// [`fixed_of`] for results under `2^31`, in 32-bit operations (called,
/// not inlined, when fixel is built for size).
#[cfg_attr(fixel_small, inline(never))]
#[cfg_attr(not(fixel_small), inline)]
fn fixed32_of(c: f32, s: i32) -> i32 {
    let (neg, m, sh) = decode(c, s);
    let mag = match sh {
        0.. => (m << sh.min(7)) as i32,
        -31..0 => (m >> -sh) as i32,
        _ => 0,
    };
    if neg { -mag } else { mag }
}

/// The largest biased exponent among `c` (as `Mesh::new` finds it for
/// the positions, in the same pass as its finiteness check).
fn max_exponent(c: impl IntoIterator<Item = f32>) -> i32 {
    c.into_iter()
        .fold(0, |m, c| m.max(((c.to_bits() >> 23) & 0xFF) as i32))
}

impl IntTransform {
    /// No transform: every vertex at the origin (`h` 0, so not drawn).
    pub const EMPTY: IntTransform = IntTransform {
        m: [[0; 3]; 4],
        t: [0; 4],
        s: 0,
        ok: false,
    };

    /// `mvp` for the positions of `mesh`. Every coordinate is under
    /// `2^(e - 126)` (`e` the mesh's largest exponent), so positions
    /// `p 2^s` with `s = 156 - e` are under `2^30`; coefficients `m 2^a`
    /// under `2^30` and translations `t 2^(a + s)` under `2^60`, so that
    /// each row's sum is under `2^62` and its high word, the clip
    /// coordinate, under `2^30`. Computed on the bits: the same integers on
    /// every target.
    #[inline(never)]
    pub fn new(mvp: &Mat4, mesh: &Mesh<'_>) -> IntTransform {
        let c = &mvp.cols;
        let ok = c.iter().flatten().all(|v| v.is_finite());
        let s = 156 - mesh.position_exponent() as i32;
        let em = max_exponent(c[..3].iter().flatten().copied());
        let et = max_exponent(c[3]);
        let a = (156 - em).min(186 - et - s);
        let mut m = [[0i32; 3]; 4];
        let mut t = [0i64; 4];
        for (r, (m, t)) in m.iter_mut().zip(&mut t).enumerate() {
            for (j, m) in m.iter_mut().enumerate() {
                *m = fixed_of(c[j][r], a) as i32;
            }
            *t = fixed_of(c[3][r], a + s);
        }
        IntTransform { m, t, s, ok }
    }

    /// Clip coordinates of `p`, each under `2^30` in magnitude; `h` 0 when
    /// the matrix is not finite.
    #[inline]
    pub fn apply(&self, p: [f32; 3]) -> [i32; 4] {
        if !self.ok {
            return [0; 4];
        }
        let p = p.map(|c| fixed32_of(c, self.s));
        let mut out = [0i32; 4];
        if cfg!(all(fixel_mul16, not(fixel_small))) {
            // On ARMv6-M from the 16-bit halves (`MULS` 32 x 32 -> 32), the
            // positions' split once for the four rows, and each row's
            // partial products summed by kind before one 64-bit sum: the
            // same value as the products below, where each product was
            // assembled in 64 bits (IntVertices stage 1,161 -> 1,131
            // insns a vertex, nearest span16 148.6 -> 148.3 insns/px).
            // Not when fixel is built for size: inlined, the four rows
            // took 392 B more there (177.7 -> 176.0 insns/px), and called,
            // 192 B more and slower (182.0).
            let ph = p.map(halves);
            for (r, o) in out.iter_mut().enumerate() {
                *o = dot3_high(self.m[r].map(halves), ph, self.t[r]);
            }
            return out;
        }
        for (r, o) in out.iter_mut().enumerate() {
            let m = &self.m[r];
            // |sum| < 3 2^60 + 2^60: its high word is under 2^30.
            let sum = mul_ii(m[0], p[0]) + mul_ii(m[1], p[1]) + mul_ii(m[2], p[2]) + self.t[r];
            *o = (sum >> 32) as i32;
        }
        out
    }
}

/// `v`'s 16-bit halves `(low, high)`, as [`dot3_high`] takes its factors.
#[inline(always)]
fn halves(v: i32) -> (u32, i32) {
    ((v & 0xFFFF) as u32, v >> 16)
}

/// `(sum_k m_k p_k + t) >> 32` from the factors' 16-bit [`halves`] (`m_k`,
/// `p_k` under `2^30` in magnitude, `t` under `2^60`: every partial sum
/// below is within its type): the four kinds of partial
/// product summed apart, the low ones in 64 bits, a term's two cross ones
/// in 32 (under 2^31) and their sums in 64, the high ones in 32. Wrapping
/// operations: within those bounds they are exact (a test compares the
/// sum with its 128-bit value).
#[inline(always)]
fn dot3_high(m: [(u32, i32); 3], p: [(u32, i32); 3], t: i64) -> i32 {
    let (mut ll, mut mid, mut hh) = (0u64, 0i64, 0i32);
    for ((ml, mh), (pl, ph)) in m.into_iter().zip(p) {
        // ml pl < 2^32; |ml ph|, |mh pl| < 2^30; |mh ph| <= 2^28.
        ll = ll.wrapping_add(u64::from(ml.wrapping_mul(pl)));
        let cross = (ml as i32)
            .wrapping_mul(ph)
            .wrapping_add(mh.wrapping_mul(pl as i32));
        mid = mid.wrapping_add(i64::from(cross));
        hh = hh.wrapping_add(mh.wrapping_mul(ph));
    }
    let sum = (i64::from(hh) << 32)
        .wrapping_add(mid << 16)
        .wrapping_add(ll as i64)
        .wrapping_add(t);
    (sum >> 32) as i32
}

/// `n / h` in 32.32 through `h`'s reciprocal, for `h >= 1`: `None` when
/// `|n / h| >= 2^15` (beyond any guard band).
#[inline]
fn ratio(n: i32, r: Recip) -> Option<i64> {
    // n r ~ 2^shift n / h with shift = 31 + bits(h): one shift to 2^32.
    let q = shr_short(mul_iu(n, r.mant), r.shift - 32);
    (q.unsigned_abs() < 1 << 47).then_some(q)
}

/// The integer path's divide: window coordinates of clip position `p`
/// (`|x|, |y|, |z|, h < 2^30`), from one reciprocal of `h`; `None` when
/// `h <= 0` or out of range.
#[inline(never)]
pub(crate) fn window_int(p: &[i32; 4], vp: &Viewport) -> Option<WinVertex<0>> {
    let [x, y, z, h] = *p;
    if h <= 0 || h >= 1 << 30 {
        return None;
    }
    let r = Recip::new32(h as u32);
    // x/h + 1 and 1 - y/h in 32.32; times the screen's size in pixels,
    // shifted to 16.16 and 24.8 of half of it.
    let (nx, ny) = (ratio(x + h, r)?, ratio(h - y, r)?);
    let size = |s: i32| s.clamp(0, MAX_SCREEN as i32) as u16;
    let (px, py) = (
        mul_wide_short(nx, size(vp.width)),
        mul_wide_short(ny, size(vp.height)),
    );
    let (sx, sy) = (
        ((px + (1 << 24)) >> 25) as i32,
        ((py + (1 << 24)) >> 25) as i32,
    );
    let lim = SUBPIXEL_LIMIT;
    if !(sx.unsigned_abs() < lim as u32 && sy.unsigned_abs() < lim as u32) {
        return None;
    }
    let zmax = 65535 << DEPTH_FRAC_BITS;
    // (z/h + 1) / 2 in [0, 1] (inside the near and far planes).
    let nz = ratio(z.saturating_add(h), r)?.clamp(0, 1 << 33);
    let zq = ((mul_wrapping(nz, zmax) + (1 << 32)) >> 33).clamp(0, i64::from(zmax)) as i32;
    Some(WinVertex {
        x: sx,
        y: sy,
        fx: ((px + (1 << 16)) >> 17) as i32,
        fy: ((py + (1 << 16)) >> 17) as i32,
        z: zq,
        persp: h as u32,
        var: [],
    })
}

/// Divides the corners of a clipped polygon and hands `each` the triangles
/// of a fan from its first corner, in order. Every corner must divide, or
/// nothing is handed and the answer is false. The draw and the binning both
/// walk clipped triangles here.
pub(crate) fn fan<const N: usize, V: VertexPath>(
    poly: &Polygon<N, V::Clip>,
    vp: &Viewport,
    mut each: impl FnMut([&WinVertex<N>; 3]),
) -> bool {
    let mut win: heapless::Vec<WinVertex<N>, 9> = heapless::Vec::new();
    for v in poly {
        match V::window(&v.pos, vp) {
            Some(w) => {
                let w = w.with(v.var);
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
        fmath::floor_i32_fpu(x)
    } else {
        fmath::floor_i32(x)
    }
}

/// Entries of the post-transform cache [`draw`](crate::draw) keeps on its
/// stack: grid and sphere meshes reuse each vertex within about one row of
/// triangles, so 64 entries (36 bytes each; 2,600 bytes with the draw's transform,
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
/// clip planes, and the integer path's transform (296 bytes), which then stay off the stack too. A draw
/// resets it, so one cache serves any number of draws, one at a time.
///
/// In band rendering it is also a frame's vertex store: the bands' draws
/// ([`draw_binned_cached`](crate::draw_binned_cached)) with the cache that
/// made their [`Bins`](crate::Bins) ([`Bins::new_cached`](crate::Bins::new_cached))
/// reuse the vertices the binning transformed, when it is for the same
/// mesh, matrix, screen and vertex path. With `K` at least the mesh's
/// vertex count, each vertex is transformed once per frame.
///
/// ```
/// use fixel::VertexCache;
/// // 2,600 bytes of static RAM instead of stack, for `draw_cached`.
/// static CACHE: std::sync::Mutex<VertexCache<64>> = std::sync::Mutex::new(VertexCache::new());
/// assert_eq!(core::mem::size_of::<VertexCache<64>>(), 64 * 36 + 296);
/// ```
#[derive(Debug, Clone)]
pub struct VertexCache<const K: usize = CACHE> {
    state: CacheState,
    slots: [Slot; K],
}

/// What a [`VertexCache`] knows besides its entries.
#[derive(Debug, Clone)]
struct CacheState {
    mvp: Mat4,
    xf: IntTransform,
    vp: Viewport,
    planes: Planes,
    /// What the entries were made from: the mesh's position table (address
    /// and length) and whether by the integer path.
    key: [u32; 4],
    /// The binning pass that filled it (0: none), and the last one given.
    frame: u32,
    frames: u32,
}

/// A [`VertexCache`] of any size, as the pipeline works on it: one copy of
/// the pipeline serves every cache size.
pub struct CacheView<'c> {
    state: &'c mut CacheState,
    /// A power of two of them.
    slots: &'c mut [Slot],
}

/// One entry of a [`VertexCache`]: the vertex index it holds plus one (0:
/// none) and the vertex.
#[derive(Debug, Clone, Copy)]
struct Slot {
    tag: u32,
    v: Transformed,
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
            // All zero bytes, so that a `static` cache is `.bss` rather
            // than 36 bytes of flash per entry (a draw sets it all).
            state: CacheState {
                mvp: Mat4 {
                    cols: [[0.0; 4]; 4],
                },
                xf: IntTransform::EMPTY,
                vp: Viewport {
                    half_w: 0.0,
                    half_h: 0.0,
                    width: 0,
                    height: 0,
                },
                planes: Planes::ZERO,
                key: [0; 4],
                frame: 0,
                frames: 0,
            },
            slots: [EMPTY; K],
        }
    }

    /// The cache without its size, for the pipeline.
    pub(crate) fn view(&mut self) -> CacheView<'_> {
        CacheView {
            state: &mut self.state,
            slots: &mut self.slots,
        }
    }
}

impl<const K: usize> Default for VertexCache<K> {
    fn default() -> Self {
        Self::new()
    }
}

/// A slot that holds no vertex.
const EMPTY: Slot = Slot {
    tag: 0,
    v: Transformed { code: 0, win: None },
};

/// What a cache's entries are made from: the mesh's position table (its
/// address and length) and the vertex path.
fn mesh_key<V: VertexPath>(mesh: &Mesh<'_>) -> [u32; 4] {
    let p = mesh.positions();
    let a = p.as_ptr() as usize as u64;
    // (A mesh has at most 65536 vertices.)
    [
        a as u32,
        (a >> 32) as u32,
        p.len() as u32,
        u32::from(V::INTEGER),
    ]
}

/// The vertex stage of one draw call, over a caller's [`VertexCache`], in
/// the arithmetic of `V`.
pub struct VertexStage<'m, 'c, V: VertexPath = FloatVertices> {
    positions: &'m [[f32; 3]],
    cache: CacheView<'c>,
    path: core::marker::PhantomData<V>,
}

impl<'m, 'c, V: VertexPath> VertexStage<'m, 'c, V> {
    /// The stage for `mesh` under `mvp` on a `width x height` screen,
    /// emptying `cache`.
    ///
    /// ```
    /// use fixel::{VertexCache, internal::vertex::VertexStage};
    /// use fixel::{Mat4, Mesh};
    /// let mesh = Mesh::new(&[[0.0, 0.0, 0.5], [100.0, 0.0, 0.5], [0.0, 1.0, 0.5]], &[[0, 1, 2]]).unwrap();
    /// let mut cache = VertexCache::<16>::new();
    /// let mut stage = VertexStage::<fixel::mode::FloatVertices>::new(&mesh, &Mat4::IDENTITY, 320, 240, &mut cache);
    /// assert!(stage.get(0).win.is_some());
    /// assert_eq!(stage.get(1).win, None); // outside the guard band
    /// ```
    pub fn new<const K: usize>(
        mesh: &Mesh<'m>,
        mvp: &Mat4,
        width: usize,
        height: usize,
        cache: &'c mut VertexCache<K>,
    ) -> Self {
        Self::start(mesh, mvp, width, height, cache.view(), 0)
    }

    /// [`VertexStage::new`] for a binning pass: the cache is marked with a
    /// new frame number (never 0), returned for the bins.
    pub(crate) fn for_frame(
        mesh: &Mesh<'m>,
        mvp: &Mat4,
        width: usize,
        height: usize,
        cache: CacheView<'c>,
    ) -> (Self, u32) {
        let frame = cache.state.frames.wrapping_add(1).max(1);
        cache.state.frames = frame;
        (Self::start(mesh, mvp, width, height, cache, frame), frame)
    }

    /// The stage of a band's draw for the bins of frame `frame`: the cache
    /// as the binning left it if it holds that frame's vertices of this
    /// mesh, matrix (to the bit), screen and path; else emptied
    /// ([`VertexStage::new`]).
    pub(crate) fn resume(
        mesh: &Mesh<'m>,
        mvp: &Mat4,
        width: usize,
        height: usize,
        cache: CacheView<'c>,
        frame: u32,
    ) -> Self {
        let bits = |m: &Mat4| m.cols.map(|c| c.map(f32::to_bits));
        let st = &cache.state;
        let keep = frame != 0
            && st.frame == frame
            && st.key == mesh_key::<V>(mesh)
            && bits(&st.mvp) == bits(mvp)
            && (st.vp.width, st.vp.height) == (width as i32, height as i32);
        if keep {
            Self::over(mesh, cache)
        } else {
            Self::start(mesh, mvp, width, height, cache, 0)
        }
    }

    /// The stage over `cache` as it is.
    fn over(mesh: &Mesh<'m>, cache: CacheView<'c>) -> Self {
        VertexStage {
            positions: mesh.positions(),
            cache,
            path: core::marker::PhantomData,
        }
    }

    fn start(
        mesh: &Mesh<'m>,
        mvp: &Mat4,
        width: usize,
        height: usize,
        cache: CacheView<'c>,
        frame: u32,
    ) -> Self {
        for slot in cache.slots.iter_mut() {
            slot.tag = 0;
        }
        let st = &mut *cache.state;
        st.mvp = *mvp;
        st.vp = Viewport::new(width, height);
        st.planes = Planes::new(width, height);
        st.key = mesh_key::<V>(mesh);
        st.frame = frame;
        V::prepare(&mut st.xf, mvp, mesh);
        Self::over(mesh, cache)
    }

    /// The viewport.
    pub fn viewport(&self) -> &Viewport {
        &self.cache.state.vp
    }

    /// The clip planes.
    pub fn planes(&self) -> &Planes {
        &self.cache.state.planes
    }

    /// Triangle `idx` (outcodes `codes`, varyings `var`) clipped into
    /// `poly`: false when nothing is left to draw (outside a plane, or
    /// inside every plane yet not divisible, `h` 0 or huge).
    pub(crate) fn clip<const N: usize>(
        &self,
        idx: [u16; 3],
        codes: [u8; 3],
        var: [[i32; N]; 3],
        poly: &mut Polygon<N, V::Clip>,
    ) -> bool {
        poly.clear();
        for (i, var) in idx.into_iter().zip(var) {
            let _ = poly.push(ClipVertex {
                pos: self.clip_pos(i),
                var,
            });
        }
        clip_into(&self.cache.state.planes, codes, poly)
    }

    /// Clip coordinates `(x, y, z, h)` of vertex `i` (computed anew: only
    /// clipping needs them, and the same bits come out every time).
    #[inline(never)]
    pub fn clip_pos(&self, i: u16) -> V::Clip {
        let p = self
            .positions
            .get(usize::from(i))
            .copied()
            .unwrap_or_default();
        V::clip_pos(&self.cache.state.mvp, &self.cache.state.xf, p)
    }

    /// Vertex `i`, transformed (from the cache when it is there).
    #[inline]
    pub fn get(&mut self, i: u16) -> Transformed {
        // (The length is a power of two, so the slot is in range.)
        let slot = usize::from(i) & (self.cache.slots.len().wrapping_sub(1));
        match self.cache.slots.get(slot) {
            Some(s) if s.tag == u32::from(i) + 1 => s.v,
            _ => self.miss(i, slot),
        }
    }

    /// The corners of triangle `idx` as the vertex stage sees them: the
    /// one trivial reject and pre-filter of the draw and the binning.
    #[inline(always)]
    pub fn corners(&mut self, idx: [u16; 3]) -> Corners {
        // (Three calls rather than `map`, which LLVM leaves out of line.)
        let v = [self.get(idx[0]), self.get(idx[1]), self.get(idx[2])];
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
    fn miss(&mut self, i: u16, slot: usize) -> Transformed {
        let pos = self.clip_pos(i);
        let code = V::outcode(&self.cache.state.planes, &pos);
        let win = if code == 0 {
            V::window(&pos, &self.cache.state.vp)
        } else {
            None
        };
        let v = Transformed { code, win };
        if let Some(s) = self.cache.slots.get_mut(slot) {
            *s = Slot {
                tag: u32::from(i) + 1,
                v,
            };
        }
        v
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    /// The conversions on the bits truncate `c 2^s` exactly, for every
    /// exponent and sign (against `f64`, where scaling by 2^s is exact).
    #[test]
    fn fixed_point_conversions_truncate_exactly() {
        let mut r = crate::tests::Rng(17);
        for _ in 0..200_000 {
            let c = f32::from_bits(r.next() as u32);
            if !c.is_finite() {
                continue;
            }
            let e = ((c.to_bits() >> 23) & 0xFF) as i32;
            // Scales that keep |c 2^s| under 2^62 (and 2^30 for the 32-bit one).
            let s = 186 - e - (r.next() % 200) as i32;
            let exact = (f64::from(c) * 2f64.powi(s)).trunc();
            assert_eq!(fixed_of(c, s) as f64, exact, "{c:e} 2^{s}");
            let s32 = 156 - e - (r.next() % 60) as i32;
            let exact32 = (f64::from(c) * 2f64.powi(s32)).trunc();
            assert_eq!(f64::from(fixed32_of(c, s32)), exact32, "{c:e} 2^{s32}");
        }
    }

    /// ARMv6-M's row sum from halves is the exact `(sum m_k p_k + t) >> 32`
    /// (in 128 bits) for factors under 2^30 and `t` under 2^60 in
    /// magnitude, the extremes included.
    #[test]
    fn dot3_high_is_the_exact_sum() {
        let mut r = crate::tests::Rng(0xd073);
        let edge = [-(1 << 30) + 1, -(1 << 16), -1, 0, 1, 0xFFFF, (1 << 30) - 1];
        let mut pick = |bits: u64| -> i64 {
            let v = (r.next() as i64) >> (64 - bits);
            match r.next() % 4 {
                0 => edge[(r.next() % 7) as usize] << (bits - 31),
                1 => v >> (r.next() % bits),
                _ => v,
            }
        };
        for i in 0..300_000 {
            let m = [0; 3].map(|_| pick(31) as i32);
            let p = [0; 3].map(|_| pick(31) as i32);
            let t = pick(61);
            let sum: i128 = (0..3).map(|k| i128::from(m[k]) * i128::from(p[k])).sum();
            let want = ((sum + i128::from(t)) >> 32) as i32;
            assert_eq!(
                dot3_high(m.map(halves), p.map(halves), t),
                want,
                "{i}: {m:?} {p:?} {t}"
            );
        }
    }

    /// The integer transform's clip coordinates stay under 2^30 for every
    /// position of the mesh, whatever the matrix.
    #[test]
    fn integer_clip_coordinates_stay_in_range() {
        let mut r = crate::tests::Rng(3);
        for _ in 0..2_000 {
            let scale = 2f32.powi((r.next() % 60) as i32 - 30);
            let pos: std::vec::Vec<[f32; 3]> = (0..8)
                .map(|_| [0; 3].map(|_| r.f(-1.0, 1.0) * scale))
                .collect();
            let tris = [[0u16, 1, 2]];
            let mesh = Mesh::new(&pos, &tris).unwrap();
            let mut m = Mat4::IDENTITY;
            for c in m.cols.iter_mut().flatten() {
                *c = r.f(-1.0, 1.0) * 2f32.powi((r.next() % 40) as i32 - 20);
            }
            let xf = IntTransform::new(&m, &mesh);
            for p in &pos {
                assert!(xf.apply(*p).iter().all(|c| c.unsigned_abs() < 1 << 30));
            }
        }
    }
}
