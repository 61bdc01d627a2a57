//! Clipping in homogeneous clip space (conventions §1), in `f64`.
//!
//! Polygons are clipped against the near plane `z >= -h`, the far plane
//! `z <= h`, and a guard band `|x|, |y| <= GUARD h` that only keeps window
//! coordinates finite (it is far outside any screen, so it does not change
//! the image). New vertices lie on the plane, with attributes linear in clip
//! space.

/// Number of interpolated attributes: u, v, r, g, b, and the object-space point.
pub const NATTR: usize = 8;

/// Guard band half-width in normalised device coordinates.
pub const GUARD: f64 = 16_777_216.0;

/// A vertex in clip space with its attributes `[u, v, r, g, b, px, py, pz]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipVertex {
    /// Clip coordinates `(x, y, z, h)`.
    pub clip: [f64; 4],
    /// Attributes.
    pub attr: [f64; NATTR],
}

impl ClipVertex {
    /// Vertex `c` transformed by `mvp`, its attributes packed in the order
    /// above.
    pub fn from_vertex(mvp: &super::matrix::M4, c: &super::scene::RefVertex) -> ClipVertex {
        ClipVertex {
            clip: mvp.transform(c.position),
            attr: [
                c.uv[0],
                c.uv[1],
                f64::from(c.color[0]),
                f64::from(c.color[1]),
                f64::from(c.color[2]),
                c.position[0],
                c.position[1],
                c.position[2],
            ],
        }
    }
}

/// Signed distances of `c` to the clip planes (inside when `>= 0`).
fn plane_dist(plane: usize, c: &[f64; 4]) -> f64 {
    let [x, y, z, h] = *c;
    match plane {
        0 => z + h,
        1 => h - z,
        2 => GUARD * h - x,
        3 => GUARD * h + x,
        4 => GUARD * h - y,
        _ => GUARD * h + y,
    }
}

fn lerp(a: &ClipVertex, b: &ClipVertex, t: f64) -> ClipVertex {
    let mut out = *a;
    for k in 0..4 {
        out.clip[k] = a.clip[k] + t * (b.clip[k] - a.clip[k]);
    }
    for k in 0..NATTR {
        out.attr[k] = a.attr[k] + t * (b.attr[k] - a.attr[k]);
    }
    out
}

/// Clips a convex polygon against all planes. Returns the clipped polygon
/// (empty, or at least 3 vertices). A polygon with a non-finite clip
/// coordinate is dropped whole.
pub fn clip_polygon(poly: &[ClipVertex]) -> Vec<ClipVertex> {
    if poly.iter().any(|v| v.clip.iter().any(|c| !c.is_finite())) {
        return Vec::new();
    }
    let mut cur: Vec<ClipVertex> = poly.to_vec();
    for plane in 0..6 {
        if cur.is_empty() {
            break;
        }
        if cur.iter().all(|v| plane_dist(plane, &v.clip) >= 0.0) {
            continue;
        }
        let mut next = Vec::with_capacity(cur.len() + 2);
        for i in 0..cur.len() {
            let a = &cur[i];
            let b = &cur[(i + 1) % cur.len()];
            let da = plane_dist(plane, &a.clip);
            let db = plane_dist(plane, &b.clip);
            if da >= 0.0 {
                next.push(*a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                // From the inside vertex, so both triangles sharing an edge
                // get the same new vertex.
                let (inside, outside, di, dout) = if da >= 0.0 {
                    (a, b, da, db)
                } else {
                    (b, a, db, da)
                };
                let t = di / (di - dout);
                let mut v = lerp(inside, outside, t);
                // Put it exactly on the plane where that is a simple assignment.
                match plane {
                    0 => v.clip[2] = -v.clip[3],
                    1 => v.clip[2] = v.clip[3],
                    _ => {}
                }
                next.push(v);
            }
        }
        cur = next;
    }
    if cur.len() < 3 { Vec::new() } else { cur }
}
