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
    /// The plane through values `v` at the corners, given `n_x = sum v_k (-dy_k)`
    /// and `n_y = sum v_k dx_k` over the edges, divided by `2A` with `inv`.
    fn new(v0: i64, n: [i128; 2], inv: &AreaRecip) -> Plane {
        Plane {
            v0,
            gx: inv.div(n[0]),
            gy: inv.div(n[1]),
        }
    }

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
    /// `n / 2A` for an `i64` numerator: a 64 x 32 bit product in two
    /// 32 x 32 multiplies.
    #[inline]
    fn div64(&self, n: i64) -> i64 {
        let mag = n.unsigned_abs();
        let m = u64::from(self.0.mant);
        let lo = (mag & 0xFFFF_FFFF) * m;
        let hi = (mag >> 32) * m; // product = hi 2^32 + lo, < 2^96
        let shift = self.0.shift;
        let q = if shift >= 32 {
            let top = hi + (lo >> 32); // product >> 32
            let s = shift - 32;
            if s >= 64 { 0 } else { top >> s }
        } else {
            // shift < 32 only for 2A < 1, which does not happen; keep it total.
            (hi << (32 - shift)).saturating_add(lo >> shift)
        };
        let q = q.min(i64::MAX as u64) as i64;
        if n < 0 { -q } else { q }
    }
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
    /// Screen-space change per pixel to the right of the varyings (exact
    /// for affine interpolation) and of the depth (always affine).
    pub linear: Linear<N>,
}

/// Per-pixel steps along a row of a screen-linear interpolation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Linear<const N: usize> {
    /// Varyings' change per pixel (valid when the triangle was set up affine).
    pub dv: [i32; N],
    /// Depth's change per pixel, in [`DepthFine`] units.
    pub dz: i32,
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
pub fn setup<const N: usize>(
    v: [&WinVertex<N>; 3],
    cull: Cull,
    perspective: bool,
    vp: &Viewport,
    band: (i32, i32),
) -> Result<Triangle<N>, Skip> {
    let extent = |a: [i32; 3]| (a[0].min(a[1]).min(a[2]), a[0].max(a[1]).max(a[2]));
    let one = SUBPIXEL_ONE;
    let half = one / 2;
    // Pixel centres 256 p + 128 inside [min, max]: p in ceil((min-128)/256) ..= floor((max-128)/256).
    let span = |lo: i32, hi: i32, first: i32, last: i32| {
        let a = (lo - half + one - 1).div_euclid(one).max(first);
        let b = (hi - half).div_euclid(one).min(last);
        (a, b)
    };
    let (y_lo, y_hi) = extent([v[0].y, v[1].y, v[2].y]);
    let rows = span(y_lo, y_hi, 0, vp.height - 1);
    if rows.0 > rows.1 || rows.1 < band.0 || rows.0 > band.1 {
        return Err(Skip::Offscreen);
    }
    let cross = |a: &WinVertex<N>, b: &WinVertex<N>, c: &WinVertex<N>| {
        (i64::from(b.x) - i64::from(a.x)) * (i64::from(c.y) - i64::from(a.y))
            - (i64::from(c.x) - i64::from(a.x)) * (i64::from(b.y) - i64::from(a.y))
    };
    let mut area2 = cross(v[0], v[1], v[2]);
    if area2 == 0 {
        return Err(Skip::Degenerate);
    }
    // y down: counter-clockwise in GL's y-up window is area2 < 0 here.
    if cull == Cull::Back && area2 > 0 {
        return Err(Skip::Culled);
    }
    let [v0, mut v1, mut v2] = v;
    if area2 < 0 {
        core::mem::swap(&mut v1, &mut v2);
        area2 = -area2;
    }
    let (x_lo, x_hi) = extent([v0.x, v1.x, v2.x]);
    let cols = span(x_lo, x_hi, 0, vp.width - 1);
    if cols.0 > cols.1 {
        return Err(Skip::Offscreen);
    }
    let edges = [
        Edge::new(v1.x, v1.y, v2.x, v2.y),
        Edge::new(v2.x, v2.y, v0.x, v0.y),
        Edge::new(v0.x, v0.y, v1.x, v1.y),
    ];
    let inv = AreaRecip(Recip::new(area2 as u64));
    // Edge k's change per subpixel: -dy_k in x, dx_k in y. Corner k's
    // barycentric is E_k / 2A, so a plane through values v_k has gradient
    // sum_k v_k (-dy_k, dx_k) / 2A; with v relative to v_0 only k = 1, 2 count.
    let d = |e: &Edge| {
        (
            i128::from(e.a / i64::from(one)),
            i128::from(e.b / i64::from(one)),
        )
    };
    let (g1, g2) = (d(&edges[1]), d(&edges[2]));
    let plane = |v0: i64, d1: i128, d2: i128| {
        Plane::new(v0, [d1 * g1.0 + d2 * g2.0, d1 * g1.1 + d2 * g2.1], &inv)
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
    let q = plane(
        w[0] << qs,
        i128::from(w[1] - w[0]) << qs,
        i128::from(w[2] - w[0]) << qs,
    );
    let mut m = [Plane::default(); N];
    // m at corner j is w_j (a_j - a_0) in 2^-30 LSB: W_j (2^24 scale) * d * 2^6.
    let mscale = 1i128 << (M_BITS - PERSP_BITS);
    for k in 0..N {
        let d1 = i128::from(v1.var[k]) - i128::from(v0.var[k]);
        let d2 = i128::from(v2.var[k]) - i128::from(v0.var[k]);
        m[k] = plane(
            0,
            i128::from(w[1]) * d1 * mscale,
            i128::from(w[2]) * d2 * mscale,
        );
    }
    let zr = (1i64 << (DEPTH_FRAC_BITS - 1)) << Z_BITS;
    let z = plane(
        (i64::from(v0.z) << Z_BITS) + zr,
        i128::from(v1.z - v0.z) << Z_BITS,
        i128::from(v2.z - v0.z) << Z_BITS,
    );
    // Affine steps: with q = 1 (2^62), a - a_0 = m >> 30.
    let fine = Z_BITS + DEPTH_FRAC_BITS - DEPTH_FINE_BITS;
    let round = |v: i64, bits: u32| {
        (v.wrapping_add(1 << (bits - 1)) >> bits).clamp(i64::from(i32::MIN), i64::from(i32::MAX))
            as i32
    };
    let linear = Linear {
        dv: m.map(|p| round(p.step_x(), M_BITS)),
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
            let q = p.q.max(1);
            let l = q.leading_zeros() - 1; // q << l has its top bit at 62
            let qs = ((q << l) >> 31) as u32; // in [2^31, 2^32)
            let r = i64::from(recip_norm(qs)); // ~ 2^63 / qs
            for k in 0..N {
                let ms = (p.m[k].wrapping_shl(l) >> 32) as i32;
                let da = (i64::from(ms) * r) >> 30;
                var[k] = (i64::from(self.var0[k]) + da)
                    .clamp(i64::from(i32::MIN), i64::from(i32::MAX))
                    as i32;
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
