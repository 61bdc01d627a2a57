//! Homogeneous clipping, before any divide.
//!
//! A triangle in clip coordinates is cut against the near plane `z >= -h`
//! and the far plane `z <= h` (the two together also guarantee `h >= 0`),
//! and against x/y planes of a guard band far outside the screen, so that
//! window coordinates always fit the fixed-point edge functions of the
//! set-up stage. The guard band never changes the image: it lies
//! [`GUARD_PX`] pixels beyond every side of the screen.
//!
//! New vertices are computed from the inside end of each cut edge, so two
//! triangles that share an edge get bit-identical new vertices on it and stay
//! watertight after clipping.

use crate::formats::mul_short;
use crate::target::MAX_SCREEN;
use heapless::Vec;

/// Distance of the guard-band planes beyond each side of the screen, in pixels.
pub const GUARD_PX: f32 = GUARD as f32;

/// [`GUARD_PX`] as an integer, for the integer vertex path's planes.
pub const GUARD: i32 = 8192;

/// A vertex in clip space with its varyings; `P` is its position `(x, y,
/// z, h)`: `[f32; 4]` on the float vertex path, `[i32; 4]` (in a scale
/// of the draw's choosing) on the integer one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipVertex<const N: usize, P = [f32; 4]> {
    /// `(x, y, z, h)`.
    pub pos: P,
    /// The shader's varyings at this vertex.
    pub var: [i32; N],
}

/// A clipped polygon: a triangle cut by up to six planes has at most nine corners.
pub type Polygon<const N: usize, P = [f32; 4]> = Vec<ClipVertex<N, P>, 9>;

/// The six planes as `(a, b, c, d)` with inside `a x + b y + c z + d h >= 0`.
#[derive(Debug, Clone, Copy)]
pub struct Planes {
    f: [[f32; 4]; 6],
    /// Per axis, `(s, g)` with the guard planes `g h +- s x >= 0`: the
    /// screen's size and that size plus both guard bands, in pixels.
    i: [(u16, u16); 2],
}

impl Planes {
    /// All zero: a cache's planes before its first draw (zero bytes, so a
    /// `static` cache is `.bss`, not flash).
    pub(crate) const ZERO: Planes = Planes {
        f: [[0.0; 4]; 6],
        i: [(0, 0); 2],
    };

    /// The near, far and guard-band planes of a `width x height` screen.
    pub const fn new(width: usize, height: usize) -> Planes {
        let w = if width > 1 { width } else { 1 };
        let h = if height > 1 { height } else { 1 };
        let gx = 1.0 + 2.0 * GUARD_PX / w as f32;
        let gy = 1.0 + 2.0 * GUARD_PX / h as f32;
        // Screens are at most MAX_SCREEN (4096) wide, so the sizes saturate
        // there and both factors of the integer planes fit 16 bits.
        let (w, h) = (
            if w > MAX_SCREEN {
                MAX_SCREEN as u16
            } else {
                w as u16
            },
            if h > MAX_SCREEN {
                MAX_SCREEN as u16
            } else {
                h as u16
            },
        );
        Planes {
            f: [
                [0.0, 0.0, 1.0, 1.0],
                [0.0, 0.0, -1.0, 1.0],
                [1.0, 0.0, 0.0, gx],
                [-1.0, 0.0, 0.0, gx],
                [0.0, 1.0, 0.0, gy],
                [0.0, -1.0, 0.0, gy],
            ],
            i: [(w, w + 2 * GUARD as u16), (h, h + 2 * GUARD as u16)],
        }
    }

    #[inline]
    fn dist(&self, plane: usize, p: &[f32; 4]) -> f32 {
        let k = &self.f[plane];
        k[0] * p[0] + k[1] * p[1] + k[2] * p[2] + k[3] * p[3]
    }

    /// Bit `i` set when `p` is outside plane `i`; [`NOT_FINITE`] (all bits)
    /// when a coordinate is NaN or infinite.
    #[inline]
    pub fn outcode(&self, p: &[f32; 4]) -> u8 {
        if p.iter().any(|c| !c.is_finite()) {
            return NOT_FINITE;
        }
        // The planes' distances with their zero coefficients left out:
        // `dist` adds products `0 * c` (signed zeros, `p` being finite), so
        // these differ from it at most in the sign of a zero, which
        // `>= 0` does not see. Two products and six sums instead of 24 and
        // 18 (each a library call on cores without FPU).
        let [x, y, z, h] = *p;
        let (gx, gy) = (self.f[2][3] * h, self.f[4][3] * h);
        let d = [z + h, h - z, x + gx, gx - x, y + gy, gy - y];
        let mut code = 0;
        for (i, d) in d.iter().enumerate() {
            if !(*d >= 0.0) {
                code |= 1 << i;
            }
        }
        code
    }

    /// Distances of an integer position from the six planes, exact (in its
    /// scale times the screen's size in pixels for the guard planes).
    #[inline]
    fn dists_int(&self, p: &[i32; 4]) -> [i64; 6] {
        let [x, y, z, h] = *p;
        let (gx, sx) = (mul_short(h, self.i[0].1), mul_short(x, self.i[0].0));
        let (gy, sy) = (mul_short(h, self.i[1].1), mul_short(y, self.i[1].0));
        let (h, z) = (i64::from(h), i64::from(z));
        [z + h, h - z, gx + sx, gx - sx, gy + sy, gy - sy]
    }

    /// [`outcode`](Self::outcode) of an integer position: bit `i` set when
    /// `p` is outside plane `i`, from the same distances the clipper cuts at.
    #[inline]
    pub fn outcode_int(&self, p: &[i32; 4]) -> u8 {
        let mut code = 0;
        for (i, d) in self.dists_int(p).iter().enumerate() {
            if *d < 0 {
                code |= 1 << i;
            }
        }
        code
    }
}

/// A clip-space position the clipper can cut: distances from the planes,
/// and the point where an edge crosses one.
pub trait ClipPos: Copy + PartialEq + core::fmt::Debug {
    /// A signed distance from a plane (inside when not negative).
    type Dist: Copy;
    /// Distance of `self` from plane `plane` of `planes`.
    fn dist(&self, planes: &Planes, plane: usize) -> Self::Dist;
    /// True on the inside of the plane.
    fn inside(d: Self::Dist) -> bool;
    /// The point of edge `self -> outside` on the plane, from the inside end
    /// `self`, and its parameter along the edge in 2.30 (in `[0, 2^30]`),
    /// with which the varyings are interpolated.
    fn cut(&self, d_in: Self::Dist, outside: &Self, d_out: Self::Dist) -> (Self, i64);
}

impl ClipPos for [f32; 4] {
    type Dist = f32;
    #[inline]
    fn dist(&self, planes: &Planes, plane: usize) -> f32 {
        planes.dist(plane, self)
    }
    #[inline]
    fn inside(d: f32) -> bool {
        d >= 0.0
    }
    fn cut(&self, d_in: f32, outside: &Self, d_out: f32) -> (Self, i64) {
        let t = d_in / (d_in - d_out);
        let t = if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let mut pos = [0.0f32; 4];
        for (k, p) in pos.iter_mut().enumerate() {
            *p = self[k] + t * (outside[k] - self[k]);
        }
        (pos, (t * (1u32 << 30) as f32) as i64)
    }
}

impl ClipPos for [i32; 4] {
    type Dist = i64;
    #[inline]
    fn dist(&self, planes: &Planes, plane: usize) -> i64 {
        planes.dists_int(self).get(plane).copied().unwrap_or(0)
    }
    #[inline]
    fn inside(d: i64) -> bool {
        d >= 0
    }
    fn cut(&self, d_in: i64, outside: &Self, d_out: i64) -> (Self, i64) {
        // t = d_in / (d_in - d_out) in 2.30, both distances first brought
        // under 2^32 by one shift (d_in >= 0 > d_out, |d| < 2^47).
        let den = d_in.saturating_sub(d_out).max(1) as u64;
        let num = d_in.max(0) as u64;
        let s = 32u32.saturating_sub(den.leading_zeros());
        let (num, den) = (num >> s, (den >> s).max(1));
        let t = ((num.min(den) << 30) / den) as i64;
        let mut pos = [0i32; 4];
        for (k, p) in pos.iter_mut().enumerate() {
            let d = i64::from(outside[k]) - i64::from(self[k]);
            *p = (i64::from(self[k]) + ((d * t) >> 30)) as i32;
        }
        (pos, t)
    }
}

/// What clipping made of a triangle.
#[derive(Debug, PartialEq)]
pub enum Clipped<const N: usize> {
    /// Entirely inside every plane: draw as it is.
    Inside,
    /// Entirely outside one plane (or not finite): nothing to draw.
    Outside,
    /// Cut: draw this convex polygon as a fan from its first corner.
    Polygon(Polygon<N>),
}

/// The outcode of a vertex with a NaN or infinite coordinate.
pub const NOT_FINITE: u8 = 0xFF;

/// Clips a triangle against `planes`.
pub fn clip_triangle<const N: usize>(planes: &Planes, tri: &[ClipVertex<N>; 3]) -> Clipped<N> {
    let codes = tri.each_ref().map(|v| planes.outcode(&v.pos));
    clip_coded(planes, tri, codes)
}

/// Clips a triangle whose corners' outcodes ([`Planes::outcode`]) are known.
pub fn clip_coded<const N: usize>(
    planes: &Planes,
    tri: &[ClipVertex<N>; 3],
    codes: [u8; 3],
) -> Clipped<N> {
    if codes[0] | codes[1] | codes[2] == 0 {
        return Clipped::Inside;
    }
    let mut poly = Vec::new();
    for v in tri {
        let _ = poly.push(*v);
    }
    if clip_into(planes, codes, &mut poly) {
        Clipped::Polygon(poly)
    } else {
        Clipped::Outside
    }
}

/// [`clip_coded`] in place, for the triangle in `poly` (its corners'
/// outcodes `codes`): false when nothing is left, or when no corner is
/// outside any plane (nothing to clip). Out of line: its polygon buffer
/// lives on the stack only while it runs.
#[inline(never)]
pub(crate) fn clip_into<const N: usize, P: ClipPos>(
    planes: &Planes,
    codes: [u8; 3],
    out: &mut Polygon<N, P>,
) -> bool {
    let any = codes[0] | codes[1] | codes[2];
    if any == 0 || codes.contains(&NOT_FINITE) || codes[0] & codes[1] & codes[2] != 0 {
        return false;
    }
    for plane in 0..6 {
        if any & (1 << plane) == 0 {
            continue;
        }
        let input = out.clone();
        clip_polygon_into(planes, plane, &input, out);
        if out.len() < 3 {
            return false;
        }
    }
    true
}

/// One Sutherland-Hodgman pass, from `poly` into `out`.
fn clip_polygon_into<const N: usize, P: ClipPos>(
    planes: &Planes,
    plane: usize,
    poly: &Polygon<N, P>,
    out: &mut Polygon<N, P>,
) {
    out.clear();
    let n = poly.len();
    for i in 0..n {
        let a = &poly[i];
        let b = &poly[(i + 1) % n];
        let da = a.pos.dist(planes, plane);
        let db = b.pos.dist(planes, plane);
        let (ain, bin) = (P::inside(da), P::inside(db));
        if ain {
            let _ = out.push(*a);
        }
        if ain != bin {
            // One call site, from the inside end.
            let (i, di, o, dout) = if ain { (a, da, b, db) } else { (b, db, a, da) };
            let _ = out.push(intersect(i, di, o, dout));
        }
    }
}

/// The point where edge `inside -> outside` crosses the plane, computed from
/// the inside end so that both triangles sharing the edge get the same bits.
#[inline(never)]
fn intersect<const N: usize, P: ClipPos>(
    inside: &ClipVertex<N, P>,
    d_in: P::Dist,
    outside: &ClipVertex<N, P>,
    d_out: P::Dist,
) -> ClipVertex<N, P> {
    let (pos, tq) = inside.pos.cut(d_in, &outside.pos, d_out);
    let mut var = [0i32; N];
    for (k, v) in var.iter_mut().enumerate() {
        let a = i64::from(inside.var[k]);
        let d = i64::from(outside.var[k]) - a;
        *v = (a + ((d * tq) >> 30)) as i32;
    }
    ClipVertex { pos, var }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f32, y: f32, z: f32, h: f32) -> ClipVertex<1> {
        ClipVertex {
            pos: [x, y, z, h],
            var: [(z * 1000.0) as i32],
        }
    }

    #[test]
    fn near_plane_one_vertex_behind_gives_quad() {
        let p = Planes::new(320, 240);
        let tri = [
            v(0.0, 0.0, 0.5, 1.0),
            v(0.5, 0.0, 0.5, 1.0),
            v(0.0, 0.5, -3.0, 1.0),
        ];
        match clip_triangle(&p, &tri) {
            Clipped::Polygon(poly) => {
                assert_eq!(poly.len(), 4);
                for c in &poly {
                    assert!(c.pos[2] + c.pos[3] >= -1e-6);
                }
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn near_plane_two_vertices_behind_gives_triangle() {
        let p = Planes::new(320, 240);
        let tri = [
            v(0.0, 0.0, 0.5, 1.0),
            v(0.5, 0.0, -2.0, 1.0),
            v(0.0, 0.5, -3.0, 1.0),
        ];
        match clip_triangle(&p, &tri) {
            Clipped::Polygon(poly) => assert_eq!(poly.len(), 3),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn shared_edge_gives_identical_intersections() {
        let p = Planes::new(320, 240);
        let a = v(0.1, 0.2, 0.5, 1.0);
        let b = v(0.3, -0.1, -5.0, 1.0);
        let t1 = [a, b, v(0.9, 0.9, 0.2, 1.0)];
        let t2 = [b, a, v(-0.9, 0.1, 0.1, 1.0)];
        let (Clipped::Polygon(p1), Clipped::Polygon(p2)) =
            (clip_triangle(&p, &t1), clip_triangle(&p, &t2))
        else {
            panic!("both must be cut");
        };
        // a itself and the cut point on edge a-b are common, to the bit.
        let common = p1.iter().filter(|c| p2.contains(c)).count();
        assert!(common >= 2, "{p1:?}\n{p2:?}");
    }

    #[test]
    fn integer_clipping_shares_cut_points_and_agrees_with_outcodes() {
        let p = Planes::new(320, 240);
        let v = |x: i32, y: i32, z: i32, h: i32| ClipVertex::<1, [i32; 4]> {
            pos: [x, y, z, h],
            var: [z],
        };
        let a = v(1 << 20, 2 << 20, 1 << 22, 1 << 24);
        let b = v(3 << 20, -(1 << 20), -(5 << 26), 1 << 24);
        let (c1, c2) = (
            v(9 << 22, 9 << 22, 0, 1 << 24),
            v(-(9 << 22), 1 << 21, 0, 1 << 24),
        );
        let codes = |t: &[ClipVertex<1, [i32; 4]>; 3]| t.each_ref().map(|v| p.outcode_int(&v.pos));
        let cut = |t: [ClipVertex<1, [i32; 4]>; 3]| {
            let mut poly: Polygon<1, [i32; 4]> = t.iter().copied().collect();
            assert!(clip_into(&p, codes(&t), &mut poly));
            poly
        };
        let (p1, p2) = (cut([a, b, c1]), cut([b, a, c2]));
        // a itself and the cut point on edge a-b are common, to the bit,
        // and every corner left is inside the near plane.
        let common = p1.iter().filter(|c| p2.contains(c)).count();
        assert!(common >= 2, "{p1:?}\n{p2:?}");
        assert!(p1.iter().chain(&p2).all(|c| c.pos[2] + c.pos[3] >= -1));
        // Outcodes are the signs of the clipper's own distances.
        let mut r = crate::tests::Rng(5);
        for _ in 0..10_000 {
            let q = [0; 4].map(|_| (r.next() as i32) >> 2);
            let code = p.outcode_int(&q);
            for plane in 0..6 {
                let out = !<[i32; 4] as ClipPos>::inside(q.dist(&p, plane));
                assert_eq!(code >> plane & 1 == 1, out, "{q:?} plane {plane}");
            }
        }
    }

    #[test]
    fn nan_and_outside_are_rejected() {
        let p = Planes::new(320, 240);
        let nan = [
            v(f32::NAN, 0.0, 0.0, 1.0),
            v(0.0, 0.0, 0.0, 1.0),
            v(0.1, 0.0, 0.0, 1.0),
        ];
        assert_eq!(clip_triangle(&p, &nan), Clipped::Outside);
        let behind = [
            v(0.0, 0.0, -2.0, 1.0),
            v(1.0, 0.0, -2.0, 1.0),
            v(0.0, 1.0, -3.0, 1.0),
        ];
        assert_eq!(clip_triangle(&p, &behind), Clipped::Outside);
    }
}
