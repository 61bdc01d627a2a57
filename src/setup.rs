//! Per-triangle set-up: divide, map to the window, snap to 1/256 pixel, cull,
//! and build the exact integer edge functions and the attribute weights that
//! the span stage steps. Everything that is fixed for a triangle is decided
//! here, once, so the inner loops stay small.
//!
//! Edge functions are exact `i64` integers over snapped coordinates, with
//! Direct3D's top-left rule, so triangles that share an edge never both draw
//! a pixel and never leave a gap, whatever their `h`. Attributes use the
//! notes' perspective-correct interpolation (11.4): `1/h` and `a/h` are
//! linear in screen space, so the set-up builds integer planes for
//! `q = w` (`w = 1/h` relative to the nearest corner) and, per varying,
//! `m = w (a - a_0)`, and the span stage divides: `a = a_0 + m / q`.
//! Planes are exact integer functions of the pixel (no accumulated
//! stepping error: stepping and direct evaluation give the same bits), with
//! gradients rounded once, in `i128`, at set-up.

use crate::clip::ClipVertex;
use crate::fmath;
use crate::formats::{
    DEPTH_FINE_BITS, DEPTH_FRAC_BITS, DepthFine, DepthQ, PERSP_BITS, Recip, SUBPIXEL_ONE, Subpixel,
    recip_norm,
};

/// Largest window coordinate (in [`Subpixel`] units) the set-up accepts.
/// The clip stage's guard band keeps every vertex well inside it.
pub const SUBPIXEL_LIMIT: i32 = 1 << 23;

/// Which faces to skip.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Cull {
    /// Draw both faces.
    #[default]
    None,
    /// Skip faces that are clockwise in OpenGL's y-up window (back faces).
    Back,
}

/// The screen as the set-up stage sees it.
#[derive(Debug, Clone, Copy)]
pub struct Viewport {
    half_w: f32,
    half_h: f32,
    width: i32,
    height: i32,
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

/// A vertex after the divide: snapped window position, depth, `1/h` and varyings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WinVertex<const N: usize> {
    /// Window x, 24.8.
    pub x: Subpixel,
    /// Window y (down), 24.8.
    pub y: Subpixel,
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
    Some(WinVertex {
        x: sx as i32,
        y: sy as i32,
        z: zq as i32,
        inv_h,
        var: v.var,
    })
}

/// An edge function `E(px, py) = a px + b py + c` over pixel indices, whose
/// value at the centre of pixel `(px, py)` is the exact cross product of the
/// edge with the centre, and the top-left bias: covered iff `E + bias >= 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Edge {
    /// Change per pixel to the right.
    pub a: i64,
    /// Change per row down.
    pub b: i64,
    /// Value at pixel (0, 0).
    pub c: i64,
    /// 0 on a top or left edge, -1 otherwise.
    pub bias: i64,
}

impl Edge {
    fn new(ax: i32, ay: i32, bx: i32, by: i32) -> Edge {
        let (dx, dy) = (i64::from(bx) - i64::from(ax), i64::from(by) - i64::from(ay));
        let half = i64::from(SUBPIXEL_ONE / 2);
        let one = i64::from(SUBPIXEL_ONE);
        let top_left = dy < 0 || (dy == 0 && dx > 0);
        Edge {
            a: -one * dy,
            b: one * dx,
            c: dx * (half - i64::from(ay)) - dy * (half - i64::from(ax)),
            bias: if top_left { 0 } else { -1 },
        }
    }

    /// The edge function at the centre of pixel `(px, py)`.
    #[inline(always)]
    pub fn at(&self, px: i32, py: i32) -> i64 {
        self.a * i64::from(px) + self.b * i64::from(py) + self.c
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

/// Fractional scale of the `q` plane: `1 << Q_BITS` is `q = 1` (the nearest corner).
const Q_BITS: u32 = 62;
/// Fractional bits of an `m` plane below one LSB of its varying.
const M_BITS: u32 = 30;
/// Fractional bits of the depth plane below one LSB of [`DepthQ`].
const Z_BITS: u32 = 24;

/// An attribute plane `v(px, py) = v0 + gx * ox + gy * oy` over subpixel
/// offsets `(ox, oy)` of the pixel centre from corner 0, in wrapping `i64`
/// arithmetic (exact modulo 2^64, so the in-range result is exact).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Plane {
    v0: i64,
    gx: i64,
    gy: i64,
}

impl Plane {
    /// Value at subpixel offset `(ox, oy)` from corner 0.
    #[inline(always)]
    pub fn at(&self, ox: i64, oy: i64) -> i64 {
        self.v0
            .wrapping_add(self.gx.wrapping_mul(ox))
            .wrapping_add(self.gy.wrapping_mul(oy))
    }

    /// Change per pixel to the right.
    #[inline(always)]
    pub fn step_x(&self) -> i64 {
        self.gx.wrapping_mul(i64::from(SUBPIXEL_ONE))
    }
}

/// `x / 2A` for `i128` numerators, by a normalised reciprocal (no divide).
struct AreaRecip(Recip);

impl AreaRecip {
    fn div(&self, n: i128) -> i64 {
        if let Ok(n64) = i64::try_from(n) {
            return self.div64(n64);
        }
        let mag = n.unsigned_abs();
        // Keep the top 64 bits of |n| so the product fits 128 bits.
        let bits = 128 - mag.leading_zeros();
        let drop = bits.saturating_sub(64);
        let m = (mag >> drop) as u64;
        let p = u128::from(m) * u128::from(self.0.mant);
        let shift = self.0.shift;
        let q = if shift >= drop {
            p >> (shift - drop).min(127)
        } else {
            p << (drop - shift).min(127)
        };
        let q = q.min(i64::MAX as u128) as i64;
        if n < 0 { -q } else { q }
    }
}

impl AreaRecip {
    /// `(d0 e0 + d1 e1) 2^extra / 2A`.
    #[inline]
    fn gradient(&self, d: [i64; 2], e: [i64; 2], extra: u32) -> i64 {
        let sum = d[0]
            .checked_mul(e[0])
            .and_then(|a| d[1].checked_mul(e[1]).and_then(|b| a.checked_add(b)));
        match sum {
            Some(n) => self.div64_scaled(n, extra),
            None => {
                let n = i128::from(d[0]) * i128::from(e[0]) + i128::from(d[1]) * i128::from(e[1]);
                self.div(n << extra)
            }
        }
    }

    /// `n / 2A` for an `i64` numerator.
    #[inline]
    fn div64(&self, n: i64) -> i64 {
        self.div64_scaled(n, 0)
    }

    /// `n 2^extra / 2A`, without forming `n 2^extra`: a 64 x 32 bit product
    /// in two 32 x 32 multiplies, shifted; saturating.
    #[inline]
    fn div64_scaled(&self, n: i64, extra: u32) -> i64 {
        let q = mul_shr(
            n.unsigned_abs(),
            u64::from(self.0.mant),
            self.0.shift as i32 - extra as i32,
        );
        let q = q.min(i64::MAX as u64) as i64;
        if n < 0 { -q } else { q }
    }
}

/// `(a m) >> s` for `m < 2^32`, saturating at `u64::MAX`.
#[inline]
fn mul_shr(a: u64, m: u64, s: i32) -> u64 {
    let lo = (a & 0xFFFF_FFFF) * m;
    let hi = (a >> 32) * m; // a m = hi 2^32 + lo, < 2^96
    if s >= 32 {
        let top = hi + (lo >> 32); // (a m) >> 32
        let s = (s - 32) as u32;
        if s >= 64 { 0 } else { top >> s }
    } else if s >= 0 {
        let s = s as u32;
        if hi >> (32 + s) != 0 {
            return u64::MAX;
        }
        (hi << (32 - s)).saturating_add(lo >> s)
    } else if a == 0 {
        0
    } else {
        u64::MAX
    }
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
pub fn bounds(
    p: [(i32, i32); 3],
    cull: Cull,
    vp: &Viewport,
    band: (i32, i32),
) -> Result<Bounds, Skip> {
    let extent = |a: [i32; 3]| (a[0].min(a[1]).min(a[2]), a[0].max(a[1]).max(a[2]));
    let one = SUBPIXEL_ONE;
    let half = one / 2;
    // Pixel centres 256 p + 128 inside [min, max]: p in ceil((min-128)/256) ..= floor((max-128)/256).
    let span = |lo: i32, hi: i32, first: i32, last: i32| {
        let a = (lo - half + one - 1).div_euclid(one).max(first);
        let b = (hi - half).div_euclid(one).min(last);
        (a, b)
    };
    let (y_lo, y_hi) = extent(p.map(|c| c.1));
    let rows = span(y_lo, y_hi, 0, vp.height - 1);
    if rows.0 > rows.1 || rows.1 < band.0 || rows.0 > band.1 {
        return Err(Skip::Offscreen);
    }
    let [(x0, y0), (x1, y1), (x2, y2)] = p.map(|(x, y)| (i64::from(x), i64::from(y)));
    let area2 = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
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

/// A triangle ready for the span stage.
#[derive(Debug, Clone, PartialEq)]
pub struct Triangle<const N: usize> {
    /// Edge functions; edge `k` is opposite corner `k`.
    pub edges: [Edge; 3],
    /// First and last pixel row of the bounding box, inside the screen.
    pub rows: (i32, i32),
    /// First and last pixel column of the bounding box, inside the screen.
    pub cols: (i32, i32),
    /// Corner 0 in subpixels, the origin of the planes.
    origin: (i64, i64),
    /// `q = w` in `2^-62` (perspective) or `q = 1` (affine).
    q: Plane,
    /// `m_k = w (a_k - a_k0)` in `2^-30` LSB of varying `k`.
    m: [Plane; N],
    /// Depth in 16.8 with 24 more fractional bits, rounding offset included.
    z: Plane,
    /// Varyings at corner 0.
    var0: [i32; N],
    /// Per varying, extra bits kept in the perspective divide: the largest
    /// corner difference `D` leaves `32 - log2 D` bits of headroom.
    headroom: [u32; N],
    /// Screen-space change per pixel to the right of the varyings (exact
    /// for affine interpolation) and of the depth (always affine).
    pub linear: Linear<N>,
}

/// Per-pixel steps along a row of a screen-linear interpolation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Linear<const N: usize> {
    /// Varyings' change per pixel (valid when the triangle was set up affine).
    pub dv: [Step; N],
    /// Depth's change per pixel, in [`DepthFine`] units.
    pub dz: i32,
}

/// A per-pixel step of a varying in 32.32 fixed point (whole units in the
/// high word, a fraction in the low word), added pixel to pixel so linear
/// interpolation stays within half a unit over any number of pixels.
pub type Step = i64;

/// The [`Step`] of `v` units per pixel given with `bits` fractional bits
/// (`bits <= 32`), its whole part saturated to the `i32` range.
pub fn step_from_fixed(v: i64, bits: u32) -> Step {
    let whole = (v >> bits).clamp(i64::from(i32::MIN), i64::from(i32::MAX));
    (whole << 32) | ((v << (32 - bits)) & 0xFFFF_FFFF)
}

/// Values at one pixel: varyings and depth (rounding offset included).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sample<const N: usize> {
    /// The shader's varyings.
    pub var: [i32; N],
    /// Depth, so `z >> 16` is the rounded `u16` depth.
    pub z: DepthFine,
}

/// The planes of a triangle evaluated at one pixel, ready to step right.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlaneValues<const N: usize> {
    q: i64,
    m: [i64; N],
    z: i64,
}

/// Sets up one triangle. `v` in the order the mesh gives it; `perspective`
/// false gives screen-space (affine) interpolation.
/// `band` is the range of screen rows being drawn: a triangle outside it is
/// skipped before anything else is computed.
///
/// The render stage calls [`bounds`] first, on positions alone, so that a
/// triangle that will be skipped costs no varyings.
pub fn setup<const N: usize>(
    v: [&WinVertex<N>; 3],
    cull: Cull,
    perspective: bool,
    vp: &Viewport,
    band: (i32, i32),
) -> Result<Triangle<N>, Skip> {
    let Bounds {
        area2,
        rows,
        cols,
        swap,
    } = bounds([v[0], v[1], v[2]].map(|c| (c.x, c.y)), cull, vp, band)?;
    let [v0, mut v1, mut v2] = v;
    if swap {
        core::mem::swap(&mut v1, &mut v2);
    }
    let one = SUBPIXEL_ONE;
    let edges = [
        Edge::new(v1.x, v1.y, v2.x, v2.y),
        Edge::new(v2.x, v2.y, v0.x, v0.y),
        Edge::new(v0.x, v0.y, v1.x, v1.y),
    ];
    let inv = AreaRecip(Recip::new(area2 as u64));
    // Edge k's change per subpixel: -dy_k in x, dx_k in y. Corner k's
    // barycentric is E_k / 2A, so a plane through values v_k has gradient
    // sum_k v_k (-dy_k, dx_k) / 2A; with v relative to v_0 only k = 1, 2 count.
    // Each plane value is `d_k * scale_k * 2^extra` with the `2^extra` applied
    // after the sum, so the sum nearly always fits `i64` (an `i128` fallback
    // keeps the rare large case exact).
    let e = |e: &Edge| [e.a / i64::from(one), e.b / i64::from(one)];
    let (g1, g2) = (e(&edges[1]), e(&edges[2]));
    let plane = |v0: i64, d: [i64; 2], extra: u32| Plane {
        v0,
        gx: inv.gradient([d[0], d[1]], [g1[0], g2[0]], extra),
        gy: inv.gradient([d[0], d[1]], [g1[1], g2[1]], extra),
    };
    // Perspective weights 1/h relative to the largest (the nearest corner).
    let full = (1u32 << PERSP_BITS) as f32;
    let w: [i64; 3] = if perspective {
        let m = v0.inv_h.max(v1.inv_h).max(v2.inv_h);
        [v0, v1, v2].map(|c| ((c.inv_h / m) * full + 0.5).clamp(1.0, full) as i64)
    } else {
        [1 << PERSP_BITS; 3]
    };
    let qs = Q_BITS - PERSP_BITS;
    let q = plane(w[0] << qs, [w[1] - w[0], w[2] - w[0]], qs);
    let mut m = [Plane::default(); N];
    let mut headroom = [0u32; N];
    // m at corner j is w_j (a_j - a_0) in 2^-30 LSB: W_j (2^24 scale) * d * 2^6.
    let mshift = M_BITS - PERSP_BITS;
    // Gradients of m: sum_k d_k (W_k e_k) 2^6 / 2A, with W_k e_k < 2^48.
    let (wg1, wg2) = ([w[1] * g1[0], w[1] * g1[1]], [w[2] * g2[0], w[2] * g2[1]]);
    for k in 0..N {
        let d1 = i64::from(v1.var[k]) - i64::from(v0.var[k]);
        let d2 = i64::from(v2.var[k]) - i64::from(v0.var[k]);
        let bits = 64 - (d1.unsigned_abs() | d2.unsigned_abs() | 1).leading_zeros();
        headroom[k] = 32u32.saturating_sub(bits).min(30);
        m[k] = Plane {
            v0: 0,
            gx: inv.gradient([d1, d2], [wg1[0], wg2[0]], mshift),
            gy: inv.gradient([d1, d2], [wg1[1], wg2[1]], mshift),
        };
    }
    let zr = (1i64 << (DEPTH_FRAC_BITS - 1)) << Z_BITS;
    let z = plane(
        (i64::from(v0.z) << Z_BITS) + zr,
        [i64::from(v1.z - v0.z), i64::from(v2.z - v0.z)],
        Z_BITS,
    );
    // Affine steps: with q = 1 (2^62), a - a_0 = m >> 30.
    let fine = Z_BITS + DEPTH_FRAC_BITS - DEPTH_FINE_BITS;
    let round = |v: i64, bits: u32| {
        (v.wrapping_add(1 << (bits - 1)) >> bits).clamp(i64::from(i32::MIN), i64::from(i32::MAX))
            as i32
    };
    let linear = Linear {
        dv: m.map(|p| step_from_fixed(p.step_x(), M_BITS)),
        dz: round(z.step_x(), fine),
    };
    Ok(Triangle {
        edges,
        rows,
        cols,
        origin: (i64::from(v0.x), i64::from(v0.y)),
        q,
        m,
        z,
        var0: v0.var,
        headroom,
        linear,
    })
}

impl<const N: usize> Triangle<N> {
    /// The planes at the centre of pixel `(px, py)`.
    #[inline(always)]
    pub fn planes_at(&self, px: i32, py: i32) -> PlaneValues<N> {
        // Pixel centres and corner 0 are within 2^23 subpixels: offsets fit i32.
        let ox =
            i64::from((px * SUBPIXEL_ONE + SUBPIXEL_ONE / 2).wrapping_sub(self.origin.0 as i32));
        let oy =
            i64::from((py * SUBPIXEL_ONE + SUBPIXEL_ONE / 2).wrapping_sub(self.origin.1 as i32));
        let mut m = [0i64; N];
        for k in 0..N {
            m[k] = self.m[k].at(ox, oy);
        }
        PlaneValues {
            q: self.q.at(ox, oy),
            m,
            z: self.z.at(ox, oy),
        }
    }

    /// Moves plane values `p` by `dx` pixels right and `dy` rows down
    /// (exact: the same bits as evaluating at the new pixel).
    #[inline(always)]
    pub fn advance(&self, p: &mut PlaneValues<N>, dx: i64, dy: i64) {
        let one = i64::from(SUBPIXEL_ONE);
        let mv = |v: i64, pl: &Plane| {
            v.wrapping_add(pl.gx.wrapping_mul(dx * one))
                .wrapping_add(pl.gy.wrapping_mul(dy * one))
        };
        p.q = mv(p.q, &self.q);
        for k in 0..N {
            p.m[k] = mv(p.m[k], &self.m[k]);
        }
        p.z = mv(p.z, &self.z);
    }

    /// The planes' change over `n` pixels to the right.
    #[inline(always)]
    pub fn steps(&self, n: i64) -> PlaneValues<N> {
        let mut m = [0i64; N];
        for k in 0..N {
            m[k] = self.m[k].step_x().wrapping_mul(n);
        }
        PlaneValues {
            q: self.q.step_x().wrapping_mul(n),
            m,
            z: self.z.step_x().wrapping_mul(n),
        }
    }

    /// Varyings and depth from plane values: the perspective division
    /// `a = a_0 + m / q`, by a normalised reciprocal (no divide instruction).
    #[inline(always)]
    pub fn resolve(&self, p: &PlaneValues<N>) -> Sample<N> {
        let fine = Z_BITS + DEPTH_FRAC_BITS - DEPTH_FINE_BITS;
        let z = (p.z >> fine).clamp(0, i64::from(u32::MAX)) as u32;
        let mut var = self.var0;
        if N > 0 {
            // q >= 2^38 inside the triangle (every weight is >= 1 in 0.24);
            // the floor keeps its high word non-zero whatever the rounding.
            let q = p.q.max(1 << 32);
            let (qh, ql) = ((q >> 32) as u32, q as u32);
            // Normalise with 32-bit shifts: q << l has its top bit at 62.
            let l = qh.leading_zeros() - 1; // 0 ..= 30
            let hi = (qh << l) | ((ql >> 1) >> (31 - l));
            let qs = (hi << 1) | ((ql << l) >> 31); // bits 62..31 of q << l, in [2^31, 2^32)
            let r = i64::from(recip_norm(qs)); // ~ 2^63 / qs
            for k in 0..N {
                // |m << l| <= D 2^30 for corner differences up to D, so keeping
                // `headroom` more bits than the high word still fits an i32.
                let h = self.headroom[k];
                let ms = (p.m[k].wrapping_shl(l) >> (32 - h)) as i32;
                let da = (i64::from(ms) * r) >> (30 + h);
                // |a - a_0| is bounded by the corners' differences: no clamp needed.
                var[k] = self.var0[k].wrapping_add(da as i32);
            }
        }
        Sample { var, z }
    }

    /// Varyings and depth at the centre of pixel `(px, py)`.
    #[inline]
    pub fn sample(&self, px: i32, py: i32) -> Sample<N> {
        self.resolve(&self.planes_at(px, py))
    }
}

impl<const N: usize> PlaneValues<N> {
    /// Adds `d` (from [`Triangle::steps`]).
    #[inline(always)]
    pub fn add(&mut self, d: &PlaneValues<N>) {
        self.q = self.q.wrapping_add(d.q);
        for k in 0..N {
            self.m[k] = self.m[k].wrapping_add(d.m[k]);
        }
        self.z = self.z.wrapping_add(d.z);
    }
}
