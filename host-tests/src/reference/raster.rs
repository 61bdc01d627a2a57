//! The f64 rasterizer: transform, clip, window mapping, coverage with the
//! top-left rule, culling, depth, interpolation (conventions §1 to §4).

use super::clip::{ClipVertex, NATTR, clip_polygon};
use super::image::{EDGE_DIST_CAP, RefImage, TexInfo};
use super::material::RefMaterial;
use super::scene::{Cull, DrawCall, Interp, RefScene, TriId};
use super::shade::shade;

/// A vertex after the divide, in window coordinates (y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WinVertex {
    /// Window x in pixels.
    pub x: f64,
    /// Window y in pixels, row 0 at the top.
    pub y: f64,
    /// `zw = (z/h + 1) / 2`.
    pub zw: f64,
    /// `1 / h`.
    pub inv_h: f64,
    /// Attributes, as in the clip vertex.
    pub attr: [f64; NATTR],
}

/// Window mapping of conventions §1. `None` if `h <= 0` or a result is not finite.
pub fn to_window(v: &ClipVertex, width: u32, height: u32) -> Option<WinVertex> {
    let [x, y, z, h] = v.clip;
    if h.is_nan() || h <= 0.0 {
        return None;
    }
    let out = WinVertex {
        x: (x / h + 1.0) * f64::from(width) / 2.0,
        y: (1.0 - y / h) * f64::from(height) / 2.0,
        zw: (z / h + 1.0) / 2.0,
        inv_h: 1.0 / h,
        attr: v.attr,
    };
    let finite = [out.x, out.y, out.zw, out.inv_h]
        .iter()
        .all(|c| c.is_finite());
    finite.then_some(out)
}

/// `(b - a) x (p - a)`: positive when `p` is clockwise of `a -> b` on the
/// y-down screen. Evaluated from the lexicographically smaller of `a`, `b`
/// so that an edge shared by two triangles gives exactly opposite values
/// (watertight coverage).
pub fn orient(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    let raw =
        |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
    if (a[1], a[0]) <= (b[1], b[0]) {
        raw(a, b)
    } else {
        -raw(b, a)
    }
}

/// The signed area (times two) of conventions §2:
/// `(x1-x0)(y2-y0) - (x2-x0)(y1-y0)`; positive is clockwise on the y-down screen.
pub fn signed_area(p: [[f64; 2]; 3]) -> f64 {
    (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1])
}

/// Is the edge `a -> b` (of a triangle with positive signed area) a top or left edge?
pub fn is_top_left(a: [f64; 2], b: [f64; 2]) -> bool {
    let d = [b[0] - a[0], b[1] - a[1]];
    (d[1] == 0.0 && d[0] > 0.0) || d[1] < 0.0
}

/// Distance from `p` to the segment `a b`.
pub fn segment_dist(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = [a[0] + t * d[0] - p[0], a[1] + t * d[1] - p[1]];
    q[0].hypot(q[1])
}

/// Pixel index range `lo..=hi` of centres `c + 0.5` with `min <= c + 0.5 <= max`, clamped to `0..n`.
fn centre_range(min: f64, max: f64, n: u32) -> Option<(u32, u32)> {
    if n == 0 || min.is_nan() || max.is_nan() || min > max {
        return None;
    }
    let lo = (min - 0.5).ceil().max(0.0);
    let hi = (max - 0.5).floor().min(f64::from(n) - 1.0);
    (lo <= hi).then_some((lo as u32, hi as u32))
}

struct Frame<'a> {
    scene: &'a RefScene,
    img: RefImage,
    /// Smallest and second smallest depth at each pixel (depth on).
    second: Vec<f64>,
    edges: Vec<[[f64; 2]; 2]>,
}

/// Screen-space barycentrics of a pixel centre, or `None` if not covered.
struct Tri {
    v: [WinVertex; 3],
    /// Top-left flag of edge k (opposite vertex k, from v[k+1] to v[k+2]).
    top_left: [bool; 3],
}

impl Tri {
    fn pos(&self, k: usize) -> [f64; 2] {
        [self.v[k].x, self.v[k].y]
    }

    /// Edge values `E_k` at `p`.
    fn edges(&self, p: [f64; 2]) -> [f64; 3] {
        [0, 1, 2].map(|k| orient(self.pos((k + 1) % 3), self.pos((k + 2) % 3), p))
    }

    fn covers(&self, e: &[f64; 3]) -> bool {
        (0..3).all(|k| e[k] > 0.0 || (e[k] == 0.0 && self.top_left[k]))
    }

    /// Perspective-correct attributes at screen barycentrics `e`.
    fn perspective(&self, e: &[f64; 3]) -> [f64; NATTR] {
        let w = [0, 1, 2].map(|k| e[k] * self.v[k].inv_h);
        let sum = w[0] + w[1] + w[2];
        self.mix(&w.map(|x| x / sum))
    }

    fn mix(&self, b: &[f64; 3]) -> [f64; NATTR] {
        let mut out = [0.0; NATTR];
        for (i, o) in out.iter_mut().enumerate() {
            *o = b[0] * self.v[0].attr[i] + b[1] * self.v[1].attr[i] + b[2] * self.v[2].attr[i];
        }
        out
    }
}

fn bary(e: [f64; 3]) -> [f64; 3] {
    let s = e[0] + e[1] + e[2];
    e.map(|x| x / s)
}

impl Frame<'_> {
    /// Rasterizes one triangle; returns whether it was drawn (passed cull and area tests).
    fn triangle(&mut self, v: [WinVertex; 3], id: TriId, draw: &DrawCall) -> bool {
        let p = v.map(|v| [v.x, v.y]);
        let a = signed_area(p);
        if a == 0.0 || !a.is_finite() {
            return false;
        }
        if draw.cull == Cull::Back && a > 0.0 {
            return false;
        }
        let v = if a < 0.0 { [v[0], v[2], v[1]] } else { v };
        let mut tri = Tri {
            v,
            top_left: [false; 3],
        };
        for k in 0..3 {
            tri.top_left[k] = is_top_left(tri.pos((k + 1) % 3), tri.pos((k + 2) % 3));
        }
        let (w, h) = (self.scene.width, self.scene.height);
        let xs = p.map(|q| q[0]);
        let ys = p.map(|q| q[1]);
        let min = |a: [f64; 3]| a[0].min(a[1]).min(a[2]);
        let max = |a: [f64; 3]| a[0].max(a[1]).max(a[2]);
        let (Some((x0, x1)), Some((y0, y1))) = (
            centre_range(min(xs), max(xs), w),
            centre_range(min(ys), max(ys), h),
        ) else {
            return true;
        };
        let mut row: Vec<(u32, [f64; 3])> = Vec::new();
        for py in y0..=y1 {
            row.clear();
            let yc = f64::from(py) + 0.5;
            for px in x0..=x1 {
                let e = tri.edges([f64::from(px) + 0.5, yc]);
                if tri.covers(&e) {
                    row.push((px, bary(e)));
                }
            }
            let (Some(&(xs, _)), Some(&(xe, _))) = (row.first(), row.last()) else {
                continue;
            };
            let knot = |x: u32| tri.perspective(&bary(tri.edges([f64::from(x) + 0.5, yc])));
            for &(px, b) in &row {
                let attr = match self.scene.interp {
                    Interp::Perspective => tri.perspective(&b),
                    Interp::Affine => tri.mix(&b),
                    Interp::Span(n) => {
                        let n = n.max(1);
                        let k0 = xs + (px - xs) / n * n;
                        let k1 = (k0 + n).min(xe);
                        if px == k0 || px == k1 {
                            knot(px)
                        } else {
                            let (a0, a1) = (knot(k0), knot(k1));
                            let t = f64::from(px - k0) / f64::from(k1 - k0);
                            let mut out = [0.0; NATTR];
                            for i in 0..NATTR {
                                out[i] = a0[i] + t * (a1[i] - a0[i]);
                            }
                            out
                        }
                    }
                };
                let d = (b[0] * tri.v[0].zw + b[1] * tri.v[1].zw + b[2] * tri.v[2].zw) * 65535.0;
                self.fragment(px, py, d, &attr, id, &draw.material);
            }
        }
        true
    }

    fn fragment(
        &mut self,
        x: u32,
        y: u32,
        d: f64,
        attr: &[f64; NATTR],
        id: TriId,
        m: &RefMaterial,
    ) {
        let i = self.img.index(x, y);
        self.img.coverage_count[i] += 1;
        if self.scene.depth {
            let stored = self.img.depth[i];
            let pass = d < stored;
            if pass {
                self.second[i] = stored;
            } else if d < self.second[i] {
                self.second[i] = d;
            }
            if !pass {
                return;
            }
        }
        let s = shade(m, attr);
        let img = &mut self.img;
        img.covered[i] = true;
        img.tri[i] = Some(id);
        img.depth[i] = d;
        img.uv[i] = s.uv;
        img.texel[i] = s.texel;
        img.texel_dist[i] = s.texel_dist;
        img.stripe_dist[i] = s.stripe_dist;
        img.color
            .put_pixel(x, y, image::Rgb(s.color.map(|c| c as f32)));
        img.rgb.put_pixel(x, y, image::Rgb(s.rgb));
    }

    fn edge_field(&mut self) {
        let (w, h) = (self.scene.width, self.scene.height);
        let m = EDGE_DIST_CAP;
        for &[a, b] in &self.edges {
            let Some((y0, y1)) = centre_range(a[1].min(b[1]) - m, a[1].max(b[1]) + m, h) else {
                continue;
            };
            for py in y0..=y1 {
                let yc = f64::from(py) + 0.5;
                let (xa, xb) = if b[1] == a[1] {
                    (a[0].min(b[0]), a[0].max(b[0]))
                } else {
                    let ta = ((yc - m - a[1]) / (b[1] - a[1])).clamp(0.0, 1.0);
                    let tb = ((yc + m - a[1]) / (b[1] - a[1])).clamp(0.0, 1.0);
                    let xa = a[0] + ta * (b[0] - a[0]);
                    let xb = a[0] + tb * (b[0] - a[0]);
                    (xa.min(xb), xa.max(xb))
                };
                let Some((x0, x1)) = centre_range(xa - m, xb + m, w) else {
                    continue;
                };
                for px in x0..=x1 {
                    let dist = segment_dist(a, b, [f64::from(px) + 0.5, yc]);
                    let i = self.img.index(px, py);
                    if dist < self.img.edge_dist[i] {
                        self.img.edge_dist[i] = dist;
                    }
                }
            }
        }
    }
}

/// Height below which an undrawn polygon's edges still count for [`RefImage::edge_dist`].
const THIN: f64 = 1.0 / 64.0;

/// Renders `scene` in `f64`.
pub fn render(scene: &RefScene) -> RefImage {
    let n = scene.width as usize * scene.height as usize;
    let mut f = Frame {
        scene,
        img: RefImage::new(scene.width, scene.height, scene.clear, scene.draws.len()),
        second: vec![f64::INFINITY; n],
        edges: Vec::new(),
    };
    for (di, draw) in scene.draws.iter().enumerate() {
        f.img.textures[di] = draw.material.texture().map(|t| {
            let (w, h) = t.size();
            TexInfo {
                size: [w, h],
                wrap: [t.wrap_u, t.wrap_v],
            }
        });
        f.img.filters[di] = super::shade::material_filter(&draw.material);
        let mvp = draw.view_projection.mul(&draw.model);
        for (ti, corners) in draw.triangles.iter().enumerate() {
            let poly = corners.map(|c| ClipVertex::from_vertex(&mvp, &c));
            let clipped = clip_polygon(&poly);
            let Some(win) = clipped
                .iter()
                .map(|v| to_window(v, scene.width, scene.height))
                .collect::<Option<Vec<_>>>()
            else {
                continue;
            };
            if win.len() < 3 {
                continue;
            }
            let id = TriId {
                draw: di,
                triangle: ti,
            };
            let mut drawn = false;
            for k in 1..win.len() - 1 {
                drawn |= f.triangle([win[0], win[k], win[k + 1]], id, draw);
            }
            let pts: Vec<[f64; 2]> = win.iter().map(|v| [v.x, v.y]).collect();
            let ring = || (0..pts.len()).map(|k| [pts[k], pts[(k + 1) % pts.len()]]);
            if !drawn {
                let area2: f64 = ring()
                    .map(|[a, b]| a[0] * b[1] - a[1] * b[0])
                    .sum::<f64>()
                    .abs();
                let longest = ring()
                    .map(|[a, b]| (b[0] - a[0]).hypot(b[1] - a[1]))
                    .fold(0.0, f64::max);
                if area2.is_nan() || area2 >= THIN * longest {
                    continue;
                }
            }
            f.edges.extend(ring());
        }
    }
    f.edge_field();
    if scene.depth {
        for i in 0..n {
            f.img.depth_gap[i] = f.second[i] - f.img.depth[i];
        }
    }
    f.img
}
