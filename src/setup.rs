//! Per-triangle set-up: divide, map to the window, snap to 1/256 pixel, cull,
//! and build the exact integer edge functions and the attribute weights that
//! the span stage steps. Everything that is fixed for a triangle is decided
//! here, once, so the inner loops stay small.
//!
//! Edge functions are exact `i64` integers over snapped coordinates, with
//! Direct3D's top-left rule, so triangles that share an edge never both draw
//! a pixel and never leave a gap, whatever their `h`. Attributes use the
//! notes' perspective-correct barycentrics (11.4):
//! `b_k = (e_k / h_k) / sum_j (e_j / h_j)` from the exact screen barycentrics
//! `e_k`, then `a = a_0 + b_1 (a_1 - a_0) + b_2 (a_2 - a_0)`.

use crate::clip::ClipVertex;
use crate::fmath;
use crate::formats::{
    BARY_BITS, Bary, DEPTH_FRAC_BITS, DepthQ, PERSP_BITS, PerspWeight, Recip, SUBPIXEL_ONE,
    Subpixel, recip_norm,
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

/// A triangle ready for the span stage.
#[derive(Debug, Clone, PartialEq)]
pub struct Triangle<const N: usize> {
    /// Edge functions; edge `k` is opposite corner `k`, so `E_k / 2A` is the
    /// screen barycentric of corner `k`.
    pub edges: [Edge; 3],
    /// First and last pixel row of the bounding box, inside the screen.
    pub rows: (i32, i32),
    /// First and last pixel column of the bounding box, inside the screen.
    pub cols: (i32, i32),
    /// Right shift that brings `2A` (and every edge value inside) under `2^30`.
    shift: u32,
    /// `2A >> shift`.
    area: i64,
    inv_area: Recip,
    /// Perspective weights `1/h_k` over the largest, 0.24.
    w: [PerspWeight; 3],
    var0: [i32; N],
    d1: [i64; N],
    d2: [i64; N],
    z0: i64,
    dz1: i64,
    dz2: i64,
}

/// Values at one pixel: varyings and depth (16.8, rounding offset included).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sample<const N: usize> {
    /// The shader's varyings.
    pub var: [i32; N],
    /// Depth in 16.8, so `z >> 8` is the rounded `u16` depth.
    pub z: DepthQ,
}

/// Sets up one triangle. `v` in the order the mesh gives it.
pub fn setup<const N: usize>(
    v: [&WinVertex<N>; 3],
    cull: Cull,
    vp: &Viewport,
) -> Result<Triangle<N>, Skip> {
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
    let one = SUBPIXEL_ONE;
    let half = one / 2;
    // Pixel centres 256 p + 128 inside [min, max]: p in ceil((min-128)/256) ..= floor((max-128)/256).
    let span = |lo: i32, hi: i32, n: i32| {
        let first = (lo - half + one - 1).div_euclid(one).max(0);
        let last = (hi - half).div_euclid(one).min(n - 1);
        (first, last)
    };
    let xs = [v0.x, v1.x, v2.x];
    let ys = [v0.y, v1.y, v2.y];
    let extent = |a: [i32; 3]| (a[0].min(a[1]).min(a[2]), a[0].max(a[1]).max(a[2]));
    let ((x_lo, x_hi), (y_lo, y_hi)) = (extent(xs), extent(ys));
    let cols = span(x_lo, x_hi, vp.width);
    let rows = span(y_lo, y_hi, vp.height);
    if cols.0 > cols.1 || rows.0 > rows.1 {
        return Err(Skip::Offscreen);
    }
    let edges = [
        Edge::new(v1.x, v1.y, v2.x, v2.y),
        Edge::new(v2.x, v2.y, v0.x, v0.y),
        Edge::new(v0.x, v0.y, v1.x, v1.y),
    ];
    let bits = 64 - area2.leading_zeros();
    let shift = bits.saturating_sub(30);
    let area = area2 >> shift;
    // Perspective weights relative to the largest 1/h (the nearest corner).
    let m = v0.inv_h.max(v1.inv_h).max(v2.inv_h);
    let full = (1u32 << PERSP_BITS) as f32;
    let w = [v0, v1, v2].map(|c| ((c.inv_h / m) * full + 0.5).clamp(1.0, full) as u32);
    let mut d1 = [0i64; N];
    let mut d2 = [0i64; N];
    for k in 0..N {
        d1[k] = i64::from(v1.var[k]) - i64::from(v0.var[k]);
        d2[k] = i64::from(v2.var[k]) - i64::from(v0.var[k]);
    }
    Ok(Triangle {
        edges,
        rows,
        cols,
        shift,
        area,
        inv_area: Recip::new(area as u64),
        w,
        var0: v0.var,
        d1,
        d2,
        z0: i64::from(v0.z) + (1 << (DEPTH_FRAC_BITS - 1)),
        dz1: i64::from(v1.z) - i64::from(v0.z),
        dz2: i64::from(v2.z) - i64::from(v0.z),
    })
}

impl<const N: usize> Triangle<N> {
    /// Normalised screen barycentrics `(e0, e1, e2)` at a pixel, summing to `area`.
    #[inline(always)]
    fn bary(&self, px: i32, py: i32) -> [i64; 3] {
        let e1 = (self.edges[1].at(px, py) >> self.shift).clamp(0, self.area);
        let e2 = (self.edges[2].at(px, py) >> self.shift).clamp(0, self.area - e1);
        [self.area - e1 - e2, e1, e2]
    }

    /// Varyings and depth at the centre of pixel `(px, py)`, exactly
    /// perspective-correct (`PERSPECTIVE`) or affine in screen space.
    #[inline]
    pub fn sample<const PERSPECTIVE: bool>(&self, px: i32, py: i32) -> Sample<N> {
        let e = self.bary(px, py);
        // Screen barycentrics in 1.30 (depth is affine in screen space).
        let s1 = self.inv_area.ratio30(e[1] as u32) as Bary;
        let s2 = self.inv_area.ratio30(e[2] as u32) as Bary;
        let z = self.z0 + ((s1 * self.dz1 + s2 * self.dz2) >> BARY_BITS);
        let (b1, b2) = if PERSPECTIVE && N > 0 {
            perspective_bary(e, self.w)
        } else {
            (s1, s2)
        };
        let mut var = self.var0;
        for k in 0..N {
            let a = i64::from(self.var0[k]) + ((b1 * self.d1[k] + b2 * self.d2[k]) >> BARY_BITS);
            var[k] = a.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32;
        }
        Sample {
            var,
            z: z.clamp(0, 65535 << DEPTH_FRAC_BITS) as i32,
        }
    }
}

/// `b_k = e_k w_k / sum_j e_j w_j` for k = 1, 2, in 1.30, without a divide instruction.
#[inline(always)]
fn perspective_bary(e: [i64; 3], w: [PerspWeight; 3]) -> (Bary, Bary) {
    let n0 = e[0] as u64 * u64::from(w[0]);
    let n1 = e[1] as u64 * u64::from(w[1]);
    let n2 = e[2] as u64 * u64::from(w[2]);
    let q = n0 + n1 + n2; // < 2^56, and > 0 since the e_k sum to area >= 1 and w_k >= 1
    let bits = 64 - q.leading_zeros();
    let (qn, n1, n2) = if bits > 32 {
        let s = bits - 32;
        (q >> s, n1 >> s, n2 >> s)
    } else {
        let s = 32 - bits;
        (q << s, n1 << s, n2 << s)
    };
    let r = u64::from(recip_norm(qn as u32)); // ~ 2^63 / qn
    (((n1 * r) >> 33) as Bary, ((n2 * r) >> 33) as Bary)
}
