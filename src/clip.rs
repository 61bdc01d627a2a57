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

use heapless::Vec;

/// Distance of the guard-band planes beyond each side of the screen, in pixels.
pub const GUARD_PX: f32 = 8192.0;

/// A vertex in clip space with its varyings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipVertex<const N: usize> {
    /// `(x, y, z, h)`.
    pub pos: [f32; 4],
    /// The shader's varyings at this vertex.
    pub var: [i32; N],
}

/// A clipped polygon: a triangle cut by up to six planes has at most nine corners.
pub type Polygon<const N: usize> = Vec<ClipVertex<N>, 9>;

/// The six planes as `(a, b, c, d)` with inside `a x + b y + c z + d h >= 0`.
#[derive(Debug, Clone, Copy)]
pub struct Planes([[f32; 4]; 6]);

impl Planes {
    /// The near, far and guard-band planes of a `width x height` screen.
    pub const fn new(width: usize, height: usize) -> Planes {
        let gx = 1.0 + 2.0 * GUARD_PX / (if width > 1 { width } else { 1 }) as f32;
        let gy = 1.0 + 2.0 * GUARD_PX / (if height > 1 { height } else { 1 }) as f32;
        Planes([
            [0.0, 0.0, 1.0, 1.0],
            [0.0, 0.0, -1.0, 1.0],
            [1.0, 0.0, 0.0, gx],
            [-1.0, 0.0, 0.0, gx],
            [0.0, 1.0, 0.0, gy],
            [0.0, -1.0, 0.0, gy],
        ])
    }

    #[inline]
    fn dist(&self, plane: usize, p: &[f32; 4]) -> f32 {
        let k = &self.0[plane];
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
        let (gx, gy) = (self.0[2][3] * h, self.0[4][3] * h);
        let d = [z + h, h - z, x + gx, gx - x, y + gy, gy - y];
        let mut code = 0;
        for (i, d) in d.iter().enumerate() {
            if !(*d >= 0.0) {
                code |= 1 << i;
            }
        }
        code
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
pub(crate) fn clip_into<const N: usize>(
    planes: &Planes,
    codes: [u8; 3],
    out: &mut Polygon<N>,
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
fn clip_polygon_into<const N: usize>(
    planes: &Planes,
    plane: usize,
    poly: &Polygon<N>,
    out: &mut Polygon<N>,
) {
    out.clear();
    let n = poly.len();
    for i in 0..n {
        let a = &poly[i];
        let b = &poly[(i + 1) % n];
        let da = planes.dist(plane, &a.pos);
        let db = planes.dist(plane, &b.pos);
        let (ain, bin) = (da >= 0.0, db >= 0.0);
        if ain {
            let _ = out.push(*a);
        }
        if ain != bin {
            let v = if ain {
                intersect(a, da, b, db)
            } else {
                intersect(b, db, a, da)
            };
            let _ = out.push(v);
        }
    }
}

/// The point where edge `inside -> outside` crosses the plane, computed from
/// the inside end so that both triangles sharing the edge get the same bits.
fn intersect<const N: usize>(
    inside: &ClipVertex<N>,
    d_in: f32,
    outside: &ClipVertex<N>,
    d_out: f32,
) -> ClipVertex<N> {
    let t = d_in / (d_in - d_out);
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut pos = [0.0f32; 4];
    for (k, p) in pos.iter_mut().enumerate() {
        *p = inside.pos[k] + t * (outside.pos[k] - inside.pos[k]);
    }
    let tq = (t * (1u32 << 30) as f32) as i64;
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
