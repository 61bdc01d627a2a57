//! Per-triangle set-up: from snapped window vertices ([`WinVertex`], made by
//! the vertex stage), cull and build the exact integer edge functions and
//! the attribute weights that the span stage steps. Everything that is fixed for a triangle is decided
//! here, once, so the inner loops stay small.
//!
//! Edge functions are exact `i64` integers over snapped coordinates, with
//! Direct3D's top-left rule, so triangles that share an edge never both draw
//! a pixel and never leave a gap, whatever their `h`. Attributes use the
//! notes' perspective-correct interpolation (11.4) over the *unsnapped*
//! corners (as Mesa's llvmpipe does: coverage snapped, attributes not):
//! the set-up builds exact integer barycentric numerators `B_1`, `B_2`
//! ([`BaryFn`]) and from them exact integer planes of the mean's weights
//! and denominator, `P_k = w_k B_k` and `Q = sum_k w_k B_k` (`w = 1/h`),
//! and a depth plane; the span stage steps the planes exactly and takes,
//! at each knot, `a_0 + sum_k (P_k / Q) (a_k - a_0)` clamped to the
//! corners' range ([`Triangle::resolve`]). Stepping and direct evaluation
//! give the same bits, so bands equal the full frame.

use crate::formats::{
    ATTR_BITS, ATTR_ONE, BARY_BITS, Bary, DEPTH_FINE_BITS, DEPTH_FRAC_BITS, DepthFine, PERSP_BITS,
    PerspWeight, Recip, SUBPIXEL_BITS, SUBPIXEL_ONE, clz64, mix_short, mul_add_short, mul_ii,
    mul_iu, mul_short, mul_wrapping, mul_wrapping_short, recip_knot_quarter,
    recip_knot_quarter_pieces, sar64, shl64, shr_low32_short,
};
#[cfg(fixel_mul16)]
use crate::formats::{mix_convex, weight_near};
use crate::mode::{FloatVertices, VertexPath};
use crate::vertex::{Viewport, WinVertex};

/// Largest window coordinate (in [`Subpixel`](crate::formats::Subpixel) units, 2^14 px) the
/// set-up accepts. The clip stage's guard band keeps every vertex inside it,
/// and within it every product of the set-up has 32-bit factors.
pub const SUBPIXEL_LIMIT: i32 = 1 << 22;

// Window coordinates lie in [-GUARD_PX, MAX_SCREEN + GUARD_PX]: within both limits.
const _: () = assert!(
    (crate::target::MAX_SCREEN as f32 + crate::clip::GUARD_PX)
        < (SUBPIXEL_LIMIT / SUBPIXEL_ONE) as f32
        && SUBPIXEL_LIMIT << (ATTR_BITS - SUBPIXEL_BITS) == ATTR_FINE_LIMIT
);

/// Largest unsnapped window coordinate (in [`AttrCoord`](crate::formats::AttrCoord) units, 2^14 px)
/// the set-up accepts; the guard band keeps every vertex inside it.
pub const ATTR_FINE_LIMIT: i32 = 1 << 30;

/// Which faces to skip.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Cull {
    /// Draw both faces.
    #[default]
    None,
    /// Skip faces that are clockwise in OpenGL's y-up window (back faces).
    Back,
}

/// An edge function `E(px, py) = a px + b py + c` over pixel indices, whose
/// value at the centre of pixel `(px, py)` is the exact cross product of the
/// edge with the centre plus the top-left bias (0 on a top or left edge, -1
/// otherwise): covered iff `E >= 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Edge {
    /// Change per pixel to the right (an edge's rise in subpixels times
    /// 2^8: under 2^31 within [`SUBPIXEL_LIMIT`]).
    pub a: i32,
    /// Change per row down (likewise).
    pub b: i32,
    /// Value at pixel (0, 0), the bias included.
    pub c: i64,
}

impl Edge {
    /// The edge from `(ax, ay)` to `(bx, by)`, within [`SUBPIXEL_LIMIT`]:
    /// differences under 2^23, so every product has 32-bit factors.
    fn new(ax: i32, ay: i32, bx: i32, by: i32) -> Edge {
        let (dx, dy) = (bx.wrapping_sub(ax), by.wrapping_sub(ay));
        let half = SUBPIXEL_ONE / 2;
        let top_left = dy < 0 || (dy == 0 && dx > 0);
        let bias = if top_left { 0 } else { -1 };
        Edge {
            // (|dx|, |dy| < 2^23: each times 2^8 fits an i32.)
            a: dy.wrapping_neg() << SUBPIXEL_BITS,
            b: dx << SUBPIXEL_BITS,
            c: mul_ii(dx, half - ay) - mul_ii(dy, half - ax) + bias,
        }
    }

    /// The edge function at the centre of pixel 0 of row `py` (a row of the
    /// screen), the bias included: pixel `px` of the row is covered iff
    /// `a px + at_row(py) >= 0`. (On ARMv6-M the product is two 16-bit
    /// halves' where an `i64` one is a library call.)
    #[inline(always)]
    pub fn at_row(&self, py: u16) -> i64 {
        mul_short(self.b, py) + self.c
    }
}

/// Why a triangle was not set up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Skip {
    /// Zero area after snapping.
    Degenerate,
    /// A back face, culled.
    Culled,
    /// No pixel centre of the screen in its bounding box.
    Offscreen,
}

/// What the set-up knows from a triangle's three window positions alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bounds {
    /// Twice the area in subpixels squared, made positive.
    pub area2: i64,
    /// First and last pixel row covered by the bounding box, inside the screen.
    pub rows: (i32, i32),
    /// First and last pixel column, likewise.
    pub cols: (i32, i32),
    /// Whether corners 1 and 2 must swap to make the area positive.
    pub swap: bool,
}

/// The bounding rows and columns, area and orientation of a triangle at
/// snapped positions `p`, or why it draws nothing: no pixel row of the band
/// or column of the screen in its box, zero area, or a culled back face.
/// Positions beyond [`SUBPIXEL_LIMIT`] (which the vertex stage never
/// produces) are skipped as off-screen.
pub fn bounds(
    p: [(i32, i32); 3],
    cull: Cull,
    vp: &Viewport,
    band: (i32, i32),
) -> Result<Bounds, Skip> {
    let mag = p
        .iter()
        .fold(0, |m, &(x, y)| m | x.unsigned_abs() | y.unsigned_abs());
    if mag >= SUBPIXEL_LIMIT as u32 {
        return Err(Skip::Offscreen);
    }
    bounds_unchecked(p, cull, vp, band)
}

/// [`bounds`] for positions the vertex stage made (within the subpixel
/// range). Out of line: once per triangle, from the clipped path and
/// binning ([`bounds_inline`] in the draw loop).
#[inline(never)]
pub(crate) fn bounds_unchecked(
    p: [(i32, i32); 3],
    cull: Cull,
    vp: &Viewport,
    band: (i32, i32),
) -> Result<Bounds, Skip> {
    bounds_inline(p, cull, vp, band)
}

/// [`bounds_unchecked`] inlined: the draw loop's one call, where it reads
/// the corners from where the vertex cache put them.
#[inline(always)]
pub(crate) fn bounds_inline(
    p: [(i32, i32); 3],
    cull: Cull,
    vp: &Viewport,
    band: (i32, i32),
) -> Result<Bounds, Skip> {
    let extent = |a: [i32; 3]| (a[0].min(a[1]).min(a[2]), a[0].max(a[1]).max(a[2]));
    let one = SUBPIXEL_ONE;
    let half = one / 2;
    // Pixel centres 256 p + 128 inside [min, max]: p in ceil((min-128)/256) ..= floor((max-128)/256).
    // (Floors by the arithmetic shift: `div_euclid` by the constant took
    // more than four instructions more each on the M4.)
    let span = |lo: i32, hi: i32, first: i32, last: i32| {
        let a = ((lo - half + one - 1) >> SUBPIXEL_BITS).max(first);
        let b = ((hi - half) >> SUBPIXEL_BITS).min(last);
        (a, b)
    };
    let (y_lo, y_hi) = extent(p.map(|c| c.1));
    let rows = span(y_lo, y_hi, 0, vp.height - 1);
    if rows.0 > rows.1 || rows.1 < band.0 || rows.0 > band.1 {
        return Err(Skip::Offscreen);
    }
    // Differences under 2^23 (positions within the limit): 32-bit factors.
    let [(x0, y0), (x1, y1), (x2, y2)] = p;
    let area2 = mul_ii(x1 - x0, y2 - y0) - mul_ii(x2 - x0, y1 - y0);
    if area2 == 0 {
        return Err(Skip::Degenerate);
    }
    // y down: counter-clockwise in GL's y-up window is area2 < 0 here.
    if cull == Cull::Back && area2 > 0 {
        return Err(Skip::Culled);
    }
    let (x_lo, x_hi) = extent(p.map(|c| c.0));
    let cols = span(x_lo, x_hi, 0, vp.width - 1);
    if cols.0 > cols.1 {
        return Err(Skip::Offscreen);
    }
    Ok(Bounds {
        area2: area2.abs(),
        rows,
        cols,
        swap: area2 < 0,
    })
}

/// An integer plane `F(px, py) = a px + b py + c` over pixel indices, in
/// wrapping arithmetic: a barycentric numerator (the exact cross product of
/// the pixel centre with an edge of the attribute triangle, in
/// (2^-16 px)^2), or one of the planes built from them. Stepping it is
/// exact, and gives the same value as evaluating it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BaryFn {
    /// Change per pixel to the right.
    pub a: i64,
    /// Change per row down.
    pub b: i64,
    /// Value at pixel (0, 0).
    pub c: i64,
}

impl BaryFn {
    /// The function times `2^k` (wrapping).
    fn scaled(self, k: u32) -> BaryFn {
        BaryFn {
            a: shl64(self.a, k),
            b: shl64(self.b, k),
            c: shl64(self.c, k),
        }
    }

    /// Each coefficient over `2^k`, rounded down: `floor(F / 2^k)` exactly
    /// while `k <= 16` (a barycentric numerator's `a` and `b` are
    /// multiples of 2^16).
    fn floor_shr(self, k: u32) -> BaryFn {
        BaryFn {
            a: sar64(self.a, k),
            b: sar64(self.b, k),
            c: sar64(self.c, k),
        }
    }

    /// `w F`, wrapping.
    fn times(self, w: i32) -> BaryFn {
        BaryFn {
            a: mul_wrapping(self.a, w),
            b: mul_wrapping(self.b, w),
            c: mul_wrapping(self.c, w),
        }
    }

    /// `F + G`, wrapping.
    fn plus(self, g: BaryFn) -> BaryFn {
        BaryFn {
            a: self.a.wrapping_add(g.a),
            b: self.b.wrapping_add(g.b),
            c: self.c.wrapping_add(g.c),
        }
    }

    /// `F - G`, wrapping.
    fn minus(self, g: BaryFn) -> BaryFn {
        BaryFn {
            a: self.a.wrapping_sub(g.a),
            b: self.b.wrapping_sub(g.b),
            c: self.c.wrapping_sub(g.c),
        }
    }

    /// The value at the centre of pixel `(px, py)` (wrapping: exact whenever
    /// the result is in range, as it is near the triangle).
    #[inline(always)]
    pub fn at(&self, px: i32, py: i32) -> i64 {
        mul_wrapping(self.a, px)
            .wrapping_add(mul_wrapping(self.b, py))
            .wrapping_add(self.c)
    }
}

/// The perspective planes `P_1`, `P_2`, `Q` at one pixel (see [`Triangle`]).
pub type Planes = [i64; 3];

/// `p + d`, wrapping (exact whenever the result is near the triangle).
#[inline(always)]
pub fn planes_add(p: Planes, d: Planes) -> Planes {
    [
        p[0].wrapping_add(d[0]),
        p[1].wrapping_add(d[1]),
        p[2].wrapping_add(d[2]),
    ]
}

/// Bit length of the doubled area `D'` the perspective planes are built
/// on: `D'` in `[2^36, 2^37)`, so that `1/h` (24 bits) times a barycentric
/// numerator stays under 2^62 near the triangle.
const AREA_BITS: u32 = 37;

/// Fractional bits of the depth plane below [`DepthFine`]: those of an
/// [`AttrCoord`](crate::formats::AttrCoord), so that its change per pixel
/// is the depth step exactly, shifted.
const Z_PLANE_BITS: u32 = ATTR_BITS;

/// A triangle ready for the span stage.
///
/// Coverage comes from the snapped corners ([`Edge`]); attributes from the
/// unsnapped ones, through exact integer barycentric numerators `B_k`
/// ([`BaryFn`]) over the doubled area `D`: `b_k = B_k / D`. Depth is
/// screen-linear, `z = z_0 + b_1 (z_1 - z_0) + b_2 (z_2 - z_0)`, a plane
/// with rounded gradients; a varying is the notes' perspective-correct
/// mean (11.4) `a = sum_k b_k w_k a_k / sum_k b_k w_k` with `w_k = 1/h_k`.
/// Its numerator and denominator are planes too: with `B_k` scaled so
/// that the area `D'` has 37 bits, `P_k = w_k B_k` (`k` = 1, 2)
/// and `Q = w_0 D' + (w_1 - w_0) B_1 + (w_2 - w_0) B_2` are exact integer
/// planes, stepped exactly, and at a pixel
/// `a = a_0 + (P_1 (a_1 - a_0) + P_2 (a_2 - a_0)) / Q`: one reciprocal
/// and two 32-bit products per varying ([`Triangle::resolve`]).
/// A pixel the snap adds just outside the unsnapped edges gets the same
/// formula's extension, clamped to the corners' range: no varying leaves
/// its triangle's range, thin triangles included.
#[derive(Debug, Clone, PartialEq)]
pub struct Triangle<const N: usize> {
    /// Edge functions; edge `k` is opposite corner `k`.
    pub edges: [Edge; 3],
    /// The corners' snapped heights (subpixels), for the row walk's choice
    /// of bounds.
    pub(crate) ys: [i32; 3],
    /// First and last pixel row of the bounding box, inside the screen.
    pub rows: (i32, i32),
    /// First and last pixel column of the bounding box, inside the screen.
    pub cols: (i32, i32),
    /// `P_1`, `P_2`, `Q`.
    pub planes: [BaryFn; 3],
    /// Depth in 2^-16 [`DepthFine`] units, half a `u16` unit added for
    /// rounding; its change per pixel to the right is exactly
    /// [`dz_dx`](Self::dz_dx).
    pub zplane: BaryFn,
    /// Varyings at corner 0 and the differences of corners 1, 2 from it.
    var0: [i32; N],
    dvar: [[i32; N]; 2],
    /// Per varying, the corners' range.
    lo: [i32; N],
    hi: [i32; N],
    /// Depth's change per pixel to the right, in [`DepthFine`] units.
    pub dz_dx: i32,
    /// On ARMv6-M, every difference in `dvar` is under 2^15 in magnitude,
    /// so the knot's sums can take [`mix_short`] (elsewhere `false`).
    short: bool,
    /// On ARMv6-M, every difference in `dvar` is under 2^29 in magnitude,
    /// so a knot inside the triangle can take [`mix_convex`].
    #[cfg(fixel_mul16)]
    convex: bool,
}

/// Values at one pixel: varyings and depth (rounding offset included).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sample<const N: usize> {
    /// The shader's varyings.
    pub var: [i32; N],
    /// Depth, so `z >> 16` is the rounded `u16` depth.
    pub z: DepthFine,
}

/// The barycentric numerator of corner 1 of the triangle `p` (2^-16 px), as
/// a function of the pixel: `(P - P0) x (P2 - P0)`.
/// Coordinates under 2^30 in magnitude (within [`ATTR_FINE_LIMIT`]), so
/// differences and products have 32-bit factors.
/// With `neg`, the function negated (exactly: the edge's differences are
/// negated in 32 bits, |.| < 2^31).
fn bary_fn(p0: (i32, i32), p2: (i32, i32), neg: bool) -> BaryFn {
    let (ex, ey) = (p2.0.wrapping_sub(p0.0), p2.1.wrapping_sub(p0.1));
    let (ex, ey) = if neg {
        (ex.wrapping_neg(), ey.wrapping_neg())
    } else {
        (ex, ey)
    };
    let half = ATTR_ONE / 2;
    // B = (P.x - x0) ey - (P.y - y0) ex at the centre P = (px + 1/2, py + 1/2).
    BaryFn {
        a: i64::from(ey) << ATTR_BITS,
        b: i64::from(ex.wrapping_neg()) << ATTR_BITS, // |ex| < 2^31: exact
        c: mul_ii(half - p0.0, ey) - mul_ii(half - p0.1, ex),
    }
}

/// Sets up one triangle. `v` in the order the mesh gives it; `perspective`
/// false gives screen-space (affine) interpolation.
/// `band` is the range of screen rows being drawn: a triangle outside it is
/// skipped before anything else is computed.
///
/// The render stage calls [`bounds`] first, on positions alone, so that a
/// triangle that will be skipped costs no varyings. Vertices the vertex
/// stage cannot produce (positions beyond [`SUBPIXEL_LIMIT`], unsnapped
/// ones beyond [`ATTR_FINE_LIMIT`], depth outside the `u16` range) are
/// skipped as off-screen; the pipeline itself calls an unchecked twin.
pub fn setup<const N: usize>(
    v: [&WinVertex<N>; 3],
    cull: Cull,
    perspective: bool,
    vp: &Viewport,
    band: (i32, i32),
) -> Result<Triangle<N>, Skip> {
    let mag = v
        .iter()
        .fold(0, |m, c| m | c.x.unsigned_abs() | c.y.unsigned_abs());
    // Beyond what the vertex stage produces (the guard band keeps window
    // positions under 2^14 px, depth is a u16 in 16.8): skipped, so that no
    // product below can overflow whoever calls this stage.
    let fine = v
        .iter()
        .fold(0, |m, c| m | c.fx.unsigned_abs() | c.fy.unsigned_abs());
    let z = v.iter().fold(0, |m, c| m.max(c.z as u32)); // negative: huge
    if mag >= SUBPIXEL_LIMIT as u32
        || fine >= ATTR_FINE_LIMIT as u32
        || z > 65535 << DEPTH_FRAC_BITS
    {
        return Err(Skip::Offscreen);
    }
    let b = bounds_unchecked([v[0], v[1], v[2]].map(|c| (c.x, c.y)), cull, vp, band)?;
    Ok(setup_unchecked(
        v,
        b,
        weights::<N, FloatVertices>(v, perspective),
    ))
}

/// The perspective weights of corners `v` made by the vertex path `V`:
/// each corner's `1/h` over the largest, or all one when not
/// `perspective` (screen-space interpolation).
#[inline(always)]
pub(crate) fn weights<const N: usize, V: VertexPath>(
    v: [&WinVertex<N>; 3],
    perspective: bool,
) -> [PerspWeight; 3] {
    if perspective {
        V::weights(v.map(|c| c.persp))
    } else {
        [1 << PERSP_BITS; 3]
    }
}

/// [`setup`] for vertices the vertex stage made (within the ranges it
/// checks), whose [`bounds`] the caller has found, with their perspective
/// weights `w` ([`weights`]).
///
/// Out of line: one copy per varying count serves every shader and mode.
/// (Inlined into the draw loop's call, the triangle built where the row
/// walk reads it, the M4's nearest 16-px frame took 73.9 insns/px, not
/// 74.2, for 13.7 KB more of fixel's code in the firmware, whose draw
/// variants then each held a copy of its 2.9 KB; on ARMv6-M, 223.0
/// against 221.8.)
pub(crate) fn setup_unchecked<const N: usize>(
    v: [&WinVertex<N>; 3],
    b: Bounds,
    mut w: [PerspWeight; 3],
) -> Triangle<N> {
    let Bounds {
        area2,
        rows,
        cols,
        swap,
    } = b;
    let [v0, mut v1, mut v2] = v;
    if swap {
        core::mem::swap(&mut v1, &mut v2);
        w.swap(1, 2);
    }
    let edges = [
        Edge::new(v1.x, v1.y, v2.x, v2.y),
        Edge::new(v2.x, v2.y, v0.x, v0.y),
        Edge::new(v0.x, v0.y, v1.x, v1.y),
    ];
    // The attribute triangle: the unsnapped corners, unless snapping changed
    // the triangle so much (a sliver far under a pixel) that they no longer
    // describe it: then the snapped ones, in the same units.
    // Both under 2^30 (the snapped ones within SUBPIXEL_LIMIT 2^8 = 2^30).
    let fine = |c: &WinVertex<N>| (c.fx, c.fy);
    let snapped = |c: &WinVertex<N>| {
        let k = ATTR_BITS - SUBPIXEL_BITS;
        (c.x << k, c.y << k)
    };
    let cross = |p: [(i32, i32); 3]| {
        let d = |a: i32, b: i32| a.wrapping_sub(b);
        mul_ii(d(p[1].0, p[0].0), d(p[2].1, p[0].1)) - mul_ii(d(p[2].0, p[0].0), d(p[1].1, p[0].1))
    };
    let mut p = [fine(v0), fine(v1), fine(v2)];
    let mut d = cross(p);
    let snapped_area = area2 << (2 * (ATTR_BITS - SUBPIXEL_BITS));
    if d.saturating_mul(2) < snapped_area {
        p = [snapped(v0), snapped(v1), snapped(v2)];
        d = snapped_area;
    }
    // B_1 = (P - P0) x (P2 - P0), B_2 = (P1 - P0) x (P - P0).
    let f1 = bary_fn(p[0], p[2], false);
    let f2 = bary_fn(p[0], p[1], true);
    // The perspective planes: B_k, D scaled so that D' has AREA_BITS bits
    // (up exactly; down rounding each coefficient down, exact for the
    // areas of triangles under about 2^20 px^2), then P_k = w_k B_k and
    // Q = w_0 D' + (w_1 - w_0) B_1 + (w_2 - w_0) B_2: under 2^62 near the
    // triangle (each b_k w_k <= 1 there), so their wrapping coefficients
    // give exact values wherever a pixel is drawn.
    let bits = 64 - clz64(d as u64);
    let (g1, g2, dp) = if bits <= AREA_BITS {
        let up = AREA_BITS - bits;
        (f1.scaled(up), f2.scaled(up), shl64(d, up))
    } else {
        let down = bits - AREA_BITS;
        (f1.floor_shr(down), f2.floor_shr(down), sar64(d, down))
    };
    let w = w.map(|w| w as i32); // 1..=2^24
    let unit = BaryFn { a: 0, b: 0, c: dp };
    let (p1, p2) = (g1.times(w[1]), g2.times(w[2]));
    // B_0 = D' - B_1 - B_2, so Q = w_0 B_0 + P_1 + P_2.
    let g0 = unit.minus(g1).minus(g2);
    let planes = [p1, p2, g0.times(w[0]).plus(p1).plus(p2)];
    let mut dvar = [[0i32; N]; 2];
    let (mut lo, mut hi) = (v0.var, v0.var);
    for k in 0..N {
        // Corners of one triangle differ by less than 2^31 (the Shader
        // contract); beyond, the difference saturates to [-(2^31 - 1),
        // 2^31 - 1] (in 32 bits: one `qsub` and a `max` on the M4).
        let sat = |a: i32| a.saturating_sub(v0.var[k]).max(i32::MIN + 1);
        dvar[0][k] = sat(v1.var[k]);
        dvar[1][k] = sat(v2.var[k]);
        lo[k] = v0.var[k].min(v1.var[k]).min(v2.var[k]);
        hi[k] = v0.var[k].max(v1.var[k]).max(v2.var[k]);
    }
    let short = cfg!(fixel_mul16) && dvar.iter().flatten().all(|d| d.unsigned_abs() < 1 << 15);
    #[cfg(fixel_mul16)]
    let convex = dvar.iter().flatten().all(|d| d.unsigned_abs() < 1 << 29);
    // Depth's gradients through one reciprocal of the area: D scaled into
    // [2^60, 2^62) (up exactly, or its top 29 bits), D' = D >> (32 + extra).
    let up = 61u32.saturating_sub(bits);
    let extra = bits.saturating_sub(61);
    let d_small = sar64(shl64(d, up), 32 + extra) as u32; // in [2^28, 2^29)
    let inv_area = Recip::new32(d_small);
    let zk = DEPTH_FINE_BITS - DEPTH_FRAC_BITS;
    let dz = [v1.z - v0.z, v2.z - v0.z];
    // a_k 2^up mant >> (shift + 32 + extra - 30): the 2^up folded into the shift.
    let rs = (inv_area.shift + 32 + extra - BARY_BITS) as i32 - up as i32;
    let dz_dx = depth_step([f1.a, f2.a], dz, inv_area.mant, rs);
    let dz_dy = depth_step([f1.b, f2.b], dz, inv_area.mant, rs);
    // From corner 0 (its depth, half a u16 unit for rounding), by the
    // gradients times the distance of each pixel centre from the corner.
    let half = ATTR_ONE / 2; // |p| < 2^30: the differences fit an i32
    let z0 = ((i64::from(v0.z) << zk) + (1i64 << (DEPTH_FINE_BITS - 1))) << Z_PLANE_BITS;
    let zplane = BaryFn {
        a: i64::from(dz_dx) << Z_PLANE_BITS,
        b: i64::from(dz_dy) << Z_PLANE_BITS,
        c: z0
            .wrapping_add(mul_ii(dz_dx, half - p[0].0))
            .wrapping_add(mul_ii(dz_dy, half - p[0].1)),
    };
    Triangle {
        edges,
        ys: [v0.y, v1.y, v2.y],
        rows,
        cols,
        planes,
        zplane,
        var0: v0.var,
        dvar,
        lo,
        hi,
        dz_dx,
        short,
        #[cfg(fixel_mul16)]
        convex,
    }
}

/// Depth's change per pixel to the right (or down) in [`DepthFine`] units:
/// `sum_k dz_k f_k / D` (`f_k` the change of `B_k` per pixel that way) in 2^-30
/// through the reciprocal of `D'` (no division), `(f_k mant) >> rs` with
/// `rs` folding in `D`'s scaling, each term rounded down. Large only on
/// slivers (whose rows are a pixel or two), where it saturates.
///
/// In 64 bits, exactly: `f_k = e_k 2^16` (`e_k` an `i32`, a barycentric
/// numerator's change), so `s_k = (e_k mant) >> (rs - 16)` is an exact
/// `i64`, and `dz_k s_k / 2^30` is taken from `s_k`'s halves (|dz_k| <
/// 2^24, a `u16` depth difference in 16.8). `rs >= 16` because the
/// attribute triangle's doubled area `D` is at least 2^15 (in
/// (2^-16 px)^2); a smaller `rs` is taken as 16. (The tests compare it
/// with the same sum in 128-bit arithmetic.)
// (Twice per triangle: one copy when fixel is built for size.)
#[cfg_attr(fixel_small, inline(never))]
#[cfg_attr(not(fixel_small), inline(always))]
pub(crate) fn depth_step(f: [i64; 2], dz: [i32; 2], mant: u32, rs: i32) -> i32 {
    let zk = DEPTH_FINE_BITS - DEPTH_FRAC_BITS;
    let sh = (rs - ATTR_BITS as i32).clamp(0, 63) as u32;
    let term = |f: i64, dz: i32| {
        let s = sar64(mul_iu((f >> ATTR_BITS) as i32, mant), sh);
        // floor(dz s / 2^30) = 4 dz hi + floor(dz lo / 2^30) for
        // s = hi 2^32 + lo: under 2^58 in magnitude (wrapping only beyond
        // the depth range).
        let (lo, hi) = (s as u32, (s >> 32) as i32);
        mul_ii(dz, hi)
            .wrapping_mul(4)
            .wrapping_add(mul_iu(dz, lo) >> BARY_BITS)
    };
    let t = term(f[0], dz[0]).wrapping_add(term(f[1], dz[1]));
    // `t << zk` saturated to the `i32` range, tested before the shift: two
    // 64-bit comparisons where two 64-bit clamps took four, the same value
    // (M4 nearest span16 73.4 -> 72.1 insns/px, ARMv6-M 218.2 -> 218.0).
    let lim = 1i64 << (31 - zk);
    if t >= lim {
        i32::MAX
    } else if t < -lim {
        i32::MIN
    } else {
        (t as i32) << zk
    }
}

/// The shift that brings `Q`'s top bit to bit 29 at a knot
/// ([`Triangle::resolve`]): in 7..=31 on the triangle; beyond it, where
/// `Q` may be anything, the same formula, masked to 0..=31.
#[inline(always)]
pub fn knot_shift(q: i64) -> u32 {
    34u32.wrapping_sub(clz64(q as u64)) & 31
}

/// `Q`, `P_1`, `P_2` at a knot shifted alike ([`knot_shift`]) so that
/// `Q`'s top bit is bit 29, as [`knot_weights`] takes them: `Q` is in
/// `[2^36, 2^61)` on the triangle (`D' >= 2^36`, each `w_k >= 1`), so the
/// shift is in 7..=31, and `|P_1| + |P_2| <= Q` there. The den's bits 29
/// and 30 are forced (a no-op on the triangle; beyond, where a clamped
/// value is drawn, they keep every range below).
#[inline(always)]
pub fn shifted(p: &Planes) -> (u32, i32, i32) {
    let s = knot_shift(p[2]);
    let den = (shr_low32_short(p[2], s) as u32 & ((1 << 30) - 1)) | 1 << 29;
    (den, shr_low32_short(p[0], s), shr_low32_short(p[1], s))
}

/// The weights `P_1 / Q`, `P_2 / Q` in 2.30 from `Q`, `P_1`, `P_2` shifted
/// alike ([`knot_shift`]): `den` the shifted `Q` with its bit 29 set and
/// bit 30 clear, `p1`, `p2` the low 32 bits of the shifted `P_k`. One
/// normalised reciprocal and two products.
#[inline(always)]
pub fn knot_weights(den: u32, p1: i32, p2: i32) -> [Bary; 2] {
    // 2^61 / (4 den) = 2^59 / den, in (2^29, 2^30] (within 3 units).
    // (The same value both ways: on ARMv6-M from two 32-bit products where
    // the last step's 64-bit one took four and its carries, IntVertices
    // per pixel 396.4 -> 389.2 insns/px, nearest 16-px spans 152.0 ->
    // 150.9.)
    let r = if cfg!(fixel_mul16) {
        recip_knot_quarter_pieces(den << 2) as i32
    } else {
        recip_knot_quarter(den << 2) as i32
    };
    // The weights P_k / Q in 2.30: p_k r / 2^29 (|p_k r| < 2^60 on the
    // triangle). (The constant 64-bit shift where products are native:
    // LLVM builds `shr_low32_short`'s halves with two instructions more
    // there; on ARMv6-M the halves are shorter.)
    let w = |p: i32| {
        if cfg!(fixel_mul16) {
            shr_low32_short(mul_ii(p, r), 29)
        } else {
            (mul_ii(p, r) >> 29) as i32
        }
    };
    // On ARMv6-M, both `p_k` in [0, 2^30) (a pixel near the triangle):
    // the same weights from 32-bit products.
    #[cfg(fixel_mul16)]
    if ((p1 | p2) as u32) < 1 << 30 {
        let w = |p: i32| weight_near(p as u32, r as u32) as i32;
        return [w(p1), w(p2)];
    }
    [w(p1), w(p2)]
}

impl<const N: usize> Triangle<N> {
    /// `P_1`, `P_2`, `Q` at the centre of pixel `(px, py)`.
    #[inline(always)]
    pub fn planes_at(&self, px: i32, py: i32) -> Planes {
        self.planes.map(|f| f.at(px, py))
    }

    /// The change of `P_1`, `P_2`, `Q` over `n` pixels to the right (`n`
    /// within the screen).
    #[inline(always)]
    pub fn planes_step(&self, n: u16) -> Planes {
        self.planes.map(|f| mul_wrapping_short(f.a, n))
    }

    /// The planes `p` moved `n` pixels to the right: `p` plus
    /// [`planes_step`](Self::planes_step)`(n)`, each plane's product
    /// accumulated into it ([`mul_add_short`]: on the M4 `UMLAL` and `MLA`,
    /// with the row's planes so built, nearest span16 74.2 -> 73.4
    /// insns/px; on 64-bit hosts nearest 16-px frames 43.47 M -> 43.07 M
    /// instructions). On ARMv6-M the step and the sum apart: in this form
    /// LLVM spilled more there (218.2 -> 224.4).
    #[inline(always)]
    pub(crate) fn planes_ahead(&self, p: &Planes, n: u16) -> Planes {
        if cfg!(fixel_mul16) {
            planes_add(*p, self.planes_step(n))
        } else {
            [0, 1, 2].map(|k| mul_add_short(p[k], self.planes[k].a, n))
        }
    }

    /// Depth at the centre of pixel `(px, py)`, half a `u16` unit added
    /// (under 2^32 near the triangle; not below 0 just beyond it).
    #[inline(always)]
    pub fn z_at(&self, px: i32, py: i32) -> DepthFine {
        z_of(self.zplane.at(px, py))
    }

    /// Varyings at a pixel where the planes are `p`: one normalisation, one
    /// reciprocal, two weights and, per varying, two 32 x 32-bit products.
    #[inline(always)]
    pub fn resolve(&self, p: &Planes) -> [i32; N] {
        if N == 0 {
            return self.var0;
        }
        // Q, P_1, P_2 shifted alike so that Q's top bit is bit 29
        // ([`shifted`]). Most knots have Q in [2^58, 2^61) (sphere_floor's
        // all: Q = D' w with D' in [2^36, 2^37) and w, the 1/h relative to
        // the corners' largest, over 1/4): Q's high word tells exactly
        // which power of two, and the shift is then a constant. (On 64-bit
        // hosts the shift counted, with no branch: nearest 16-px frames
        // 44.64 M -> 44.36 M instructions.)
        let at = |s: u32| {
            let den = shr_low32_short(p[2], s) as u32;
            (den, shr_low32_short(p[0], s), shr_low32_short(p[1], s))
        };
        let hi = (p[2] >> 32) as u32;
        let (den, p1, p2) = if cfg!(target_pointer_width = "64") {
            shifted(p)
        } else if hi >> 28 == 1 {
            at(31)
        } else if hi >> 27 == 1 {
            at(30)
        } else if hi >> 26 == 1 {
            at(29)
        } else {
            shifted(p)
        };
        self.mix(knot_weights(den, p1, p2))
    }

    /// [`resolve`](Self::resolve) with the shift counted whatever `Q` is:
    /// the shortcuts' reference in the tests.
    #[cfg(test)]
    pub fn resolve_any(&self, p: &Planes) -> [i32; N] {
        if N == 0 {
            return self.var0;
        }
        let (den, p1, p2) = shifted(p);
        self.mix(knot_weights(den, p1, p2))
    }

    /// The varyings at a pixel whose weights `P_k / Q` are `[l1, l2]`
    /// ([`knot_weights`]), clamped to the corners' range.
    #[inline(always)]
    pub fn mix(&self, [l1, l2]: [Bary; 2]) -> [i32; N] {
        // Inside the attribute triangle (both weights at least 0 and their
        // sum under 1: `l1 + l2` in `u32`, as both are then under 2^31;
        // under rather than at most 1, so the bound is an immediate on the
        // M4), the sum below is a convex combination of 0 and the corners'
        // differences times 2^30, so its floor lies between the corners'
        // values and the clamp cannot act: skipped, the same value (a test
        // compares the two; M4 bilinear per pixel 237.2 -> 226.3 insns/px).
        // On ARMv6-M only for differences under 2^29, where the sum inside
        // takes [`mix_convex`]'s 32-bit products: with the 64-bit ones the
        // test cost more than the clamp there (bilinear per pixel 636.1 ->
        // 640.8), with these it pays (630.1 -> 610.9). (`#[cfg]` rather
        // than `cfg!`, with which the M4's per-pixel frames took 0.7 %
        // more.)
        #[cfg(fixel_mul16)]
        let convex = self.convex;
        #[cfg(not(fixel_mul16))]
        let convex = true;
        if convex && (l1 | l2) >= 0 && (l1 as u32).wrapping_add(l2 as u32) < 1 << BARY_BITS {
            return self.mix_inside([l1, l2]);
        }
        self.mix_clamped([l1, l2])
    }

    /// [`mix`](Self::mix) for weights inside the attribute triangle: no
    /// clamp. (On ARMv6-M for differences under 2^29, [`mix_convex`].)
    #[inline(always)]
    fn mix_inside(&self, [l1, l2]: [Bary; 2]) -> [i32; N] {
        let mut var = self.var0;
        for k in 0..N {
            #[cfg(fixel_mul16)]
            let q = if self.short {
                mix_short([l1, l2], [self.dvar[0][k], self.dvar[1][k]])
            } else {
                mix_convex([l1, l2], [self.dvar[0][k], self.dvar[1][k]])
            };
            #[cfg(not(fixel_mul16))]
            let q = self.weighted(k, [l1, l2]);
            var[k] = self.var0[k].wrapping_add(q);
        }
        var
    }

    /// `floor(sum_j l_j (a_j - a_0) / 2^30)` for varying `k`.
    #[inline(always)]
    fn weighted(&self, k: usize, [l1, l2]: [Bary; 2]) -> i32 {
        let d = [self.dvar[0][k], self.dvar[1][k]];
        // sum_k l_k (a_k - a_0) / 2^30: each product under 2^61 in
        // magnitude (|l_k| <= 2^30 and |a_k - a_0| < 2^31 on the
        // triangle; beyond it the sum wraps and is clamped by the caller).
        // On ARMv6-M, for differences under 2^15, the same value from
        // half the 32-bit products.
        if cfg!(fixel_mul16) && self.short {
            mix_short([l1, l2], d)
        } else {
            shr_low32_short(mul_ii(l1, d[0]).wrapping_add(mul_ii(l2, d[1])), 30)
        }
    }

    /// [`mix`](Self::mix) with the clamp to the corners' range: for any
    /// weights. Out of line where `mix` tests the weights first (few
    /// pixels lie outside the attribute triangle).
    #[cfg_attr(not(fixel_mul16), inline(never), cold)]
    #[cfg_attr(fixel_mul16, inline(always))]
    pub(crate) fn mix_clamped(&self, [l1, l2]: [Bary; 2]) -> [i32; N] {
        let mut var = self.var0;
        for k in 0..N {
            let q = self.weighted(k, [l1, l2]);
            // The clamp to the corners' range only acts beyond the
            // triangle's unsnapped edges (pixels the snap adds); max and
            // min rather than `clamp`, which has a panic path.
            // On the triangle q and var0 + q fit an i32 (beyond, the
            // wrapped value is clamped like any other).
            var[k] = self.var0[k].wrapping_add(q).max(self.lo[k]).min(self.hi[k]);
        }
        var
    }

    /// Varyings and depth at the centre of pixel `(px, py)`.
    #[inline]
    pub fn sample(&self, px: i32, py: i32) -> Sample<N> {
        Sample {
            var: self.resolve(&self.planes_at(px, py)),
            z: self.z_at(px, py),
        }
    }
}

/// The depth plane's value in [`DepthFine`] units (wrapping beyond the
/// triangle, not below 0).
#[inline(always)]
pub fn z_of(v: i64) -> DepthFine {
    (v >> Z_PLANE_BITS).max(0) as u32
}
