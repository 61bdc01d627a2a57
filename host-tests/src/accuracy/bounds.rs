//! Per-pixel texture-coordinate bounds: the span bound of the contract, the
//! tolerances, and the uv and colour statistics measured against them.

use crate::core_frame::Geometry;
use crate::metrics::{Candidate, TOL, Tolerances, texel_diff};
use crate::reference::clip::{ClipVertex, NATTR, clip_polygon};
use crate::reference::raster::{is_top_left, orient, signed_area, to_window};
use crate::reference::{M4, RefImage, RefMaterial, TriId, Wrap};
use fixel::Cull;

/// Texture-coordinate error against the exact perspective reference, next
/// to the contract's bound for each pixel's span (0 in perspective mode).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UvStats {
    /// Pixels measured.
    pub samples: usize,
    /// Largest error in texels (core in this mode vs exact perspective).
    pub max_err: f64,
    /// The same over pixels where the texture is not minified (gradient at most 1 texel/px).
    pub max_err_magnified: f64,
    /// Largest bound `d (sqrt(r) - 1) / (sqrt(r) + 1)` over the measured pixels.
    pub max_bound: f64,
    /// Largest `error - bound - uv_tolerance` (the contract: at most 0).
    pub max_excess: f64,
    /// Pixel of the largest excess, with its error and bound plus tolerance.
    pub worst: Option<((u32, u32), f64, f64)>,
}

/// What the exact geometry says about a pixel: the texel-coordinate
/// gradient and, in a span mode, the contract's bound for its span.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelInfo {
    /// Largest over the two axes of `|grad s|` (texels per pixel, exact,
    /// at the pixel centre): above 1 the texture is minified there.
    pub grad: f64,
    /// Span modes: `d (sqrt(r) - 1) / (sqrt(r) + 1)` of the pixel's span
    /// (0 in perspective mode).
    pub bound: f64,
}

/// Per pixel of the winning triangles of `exact` (a perspective reference
/// frame of `g`): the texel gradient and, for spans of `n` pixels
/// (`Some(n)`, conventions §4), the contract's bound
/// `d (sqrt(r) - 1) / (sqrt(r) + 1)` on an affine span against exact
/// perspective, `d` the larger of the span's texel extents in s and t and
/// `r >= 1` the ratio of `h` at its ends. Because the core's row ends may
/// differ from the reference's at pixels within 2^-8 px of an edge (which
/// moves its knots), the bound is the largest over every choice of row ends
/// between the rows covered with edges moved 2^-8 px in and out.
/// `texel_of` maps the interpolated attributes `[u, v, r, g, b, px, py, pz]`
/// to texel space. `None` where no triangle wins.
pub fn pixel_info(
    g: &Geometry,
    n: Option<u32>,
    exact: &RefImage,
    texel_of: &dyn Fn(&[f64; NATTR]) -> [f64; 2],
    period: [Option<f64>; 2],
) -> Vec<Option<PixelInfo>> {
    let (w, h) = (g.width, g.height);
    let mut out: Vec<Option<PixelInfo>> = vec![None; (w * h) as usize];
    let mvp = M4::from(&g.mvp);
    let draw = g.ref_draw(RefMaterial::Flat([0; 3]));
    for (ti, corners) in draw.triangles.iter().enumerate() {
        let id = Some(TriId {
            draw: 0,
            triangle: ti,
        });
        let poly = corners.map(|c| ClipVertex::from_vertex(&mvp, &c));
        let clipped = clip_polygon(&poly);
        let Some(win) = clipped
            .iter()
            .map(|v| to_window(v, w, h))
            .collect::<Option<Vec<_>>>()
        else {
            continue;
        };
        if win.len() < 3 {
            continue;
        }
        for k in 1..win.len() - 1 {
            let mut v = [win[0], win[k], win[k + 1]];
            let p = v.map(|v| [v.x, v.y]);
            let a = signed_area(p);
            if a == 0.0 || !a.is_finite() || (g.cull == Cull::Back && a > 0.0) {
                continue;
            }
            if a < 0.0 {
                v.swap(1, 2);
            }
            let pos = |k: usize| [v[k].x, v[k].y];
            let tl = [0, 1, 2].map(|k| is_top_left(pos((k + 1) % 3), pos((k + 2) % 3)));
            let len = [0, 1, 2].map(|k| {
                let (a, b) = (pos((k + 1) % 3), pos((k + 2) % 3));
                (b[0] - a[0]).hypot(b[1] - a[1])
            });
            let edges =
                |q: [f64; 2]| [0, 1, 2].map(|k| orient(pos((k + 1) % 3), pos((k + 2) % 3), q));
            let covers = |e: &[f64; 3]| (0..3).all(|k| e[k] > 0.0 || (e[k] == 0.0 && tl[k]));
            // Smallest signed distance (px) to the three edge lines.
            let dist = |e: &[f64; 3]| (0..3).map(|k| e[k] / len[k]).fold(f64::INFINITY, f64::min);
            // Attributes (perspective-correct) and h at a point.
            let attrs = |q: [f64; 2]| {
                let e = edges(q);
                let wgt = [0, 1, 2].map(|k| e[k] * v[k].inv_h);
                let sum = wgt[0] + wgt[1] + wgt[2];
                let mut out = [0.0; NATTR];
                for (i, o) in out.iter_mut().enumerate() {
                    *o = (wgt[0] * v[0].attr[i] + wgt[1] * v[1].attr[i] + wgt[2] * v[2].attr[i])
                        / sum;
                }
                (out, (e[0] + e[1] + e[2]) / sum)
            };
            let texel = |q: [f64; 2]| texel_of(&attrs(q).0);
            let grad = |q: [f64; 2]| {
                // A small step, so that differences taken modulo the wrap
                // period do not alias below 2^11 periods per pixel (slivers
                // reach hundreds of texels per pixel across).
                let eps = 1.0 / 1024.0;
                let d = |a: [f64; 2], b: [f64; 2], k: usize| {
                    texel_diff(a[k], b[k], period[k]) / (2.0 * eps)
                };
                let (xp, xm) = (texel([q[0] + eps, q[1]]), texel([q[0] - eps, q[1]]));
                let (yp, ym) = (texel([q[0], q[1] + eps]), texel([q[0], q[1] - eps]));
                (0..2)
                    .map(|k| d(xp, xm, k).hypot(d(yp, ym, k)))
                    .fold(0.0, f64::max)
            };
            let xs = p.map(|q| q[0]);
            let ys = p.map(|q| q[1]);
            let margin = 1.0;
            let range = |lo: f64, hi: f64, n: u32| -> Option<(u32, u32)> {
                let lo = (lo - 0.5 - margin).ceil().max(0.0);
                let hi = (hi - 0.5 + margin).floor().min(f64::from(n) - 1.0);
                (lo <= hi).then_some((lo as u32, hi as u32))
            };
            let (Some((x0, x1)), Some((y0, y1))) = (
                range(xs[0].min(xs[1]).min(xs[2]), xs[0].max(xs[1]).max(xs[2]), w),
                range(ys[0].min(ys[1]).min(ys[2]), ys[0].max(ys[1]).max(ys[2]), h),
            ) else {
                continue;
            };
            for py in y0..=y1 {
                let yc = f64::from(py) + 0.5;
                // Row ends: strict (the reference), and with edges moved in / out by 2^-8 px.
                let (mut strict, mut tight, mut loose) = (None, None, None);
                for px in x0..=x1 {
                    let e = edges([f64::from(px) + 0.5, yc]);
                    let dd = dist(&e);
                    let upd = |r: &mut Option<(u32, u32)>| {
                        *r = Some(r.map_or((px, px), |(a, _)| (a, px)));
                    };
                    if covers(&e) {
                        upd(&mut strict);
                    }
                    if dd > TOL {
                        upd(&mut tight);
                    }
                    if dd > -TOL {
                        upd(&mut loose);
                    }
                }
                let Some((sx, sxe)) = strict else { continue };
                let (lf, ll) = loose.unwrap_or((sx, sxe));
                let (tf, tl2) = tight.unwrap_or((ll, lf));
                for px in sx..=sxe {
                    let i = exact.index(px, py);
                    if exact.tri[i] != id {
                        continue;
                    }
                    let q = [f64::from(px) + 0.5, yc];
                    let mut bound = 0.0f64;
                    if let Some(n) = n {
                        for xa in lf..=tf.min(px) {
                            for xb in tl2.max(px)..=ll {
                                // The span of row xa..=xb that holds px.
                                let k0 = xa + (px - xa) / n * n;
                                let k1 = k0.saturating_add(n).min(xb);
                                let (a0, h0) = attrs([f64::from(k0) + 0.5, yc]);
                                let (a1, h1) = attrs([f64::from(k1) + 0.5, yc]);
                                let (t0, t1) = (texel_of(&a0), texel_of(&a1));
                                let d = (0..2)
                                    .map(|k| texel_diff(t1[k], t0[k], None).abs())
                                    .fold(0.0, f64::max);
                                let r = (h0 / h1).max(h1 / h0);
                                let sr = r.sqrt();
                                bound = bound.max(d * (sr - 1.0) / (sr + 1.0));
                            }
                        }
                    }
                    out[i] = Some(PixelInfo {
                        grad: grad(q),
                        bound,
                    });
                }
            }
        }
    }
    out
}

/// How far the f32 vertex stage may place a window position from the f64
/// one: 2^-16 px each for x and y (the f32 rounding of coordinates under
/// 512 px, and the 16.16 attribute coordinates), so 2^-15 px in all.
pub const POSITION_TOL_PX: f64 = 1.0 / 32768.0;

/// The contract's uv tolerance at a pixel: 2^-8 texel, plus what the f32
/// vertex positions' own precision ([`POSITION_TOL_PX`]) moves uv there
/// (the exact texel gradient times it: 3e-5 texel where the texture is not
/// minified; it matters only where one pixel spans hundreds of texels).
pub fn uv_tolerance(info: &PixelInfo) -> f64 {
    TOL + info.grad * POSITION_TOL_PX
}

/// True if the colour lines apply at the pixel: the texture is not minified
/// (gradient at most 1 texel/px).
pub fn colour_applies(info: &PixelInfo) -> bool {
    info.grad <= 1.0
}

/// The core's uv error against the exact perspective frame, beside the
/// bound of each pixel.
pub fn uv_stats(
    exact: &RefImage,
    cand: &Candidate,
    info: &[Option<PixelInfo>],
    size: [usize; 2],
    wrap: [Wrap; 2],
) -> UvStats {
    let mut st = UvStats {
        samples: 0,
        max_err: 0.0,
        max_err_magnified: 0.0,
        max_bound: 0.0,
        max_excess: f64::NEG_INFINITY,
        worst: None,
    };
    let Some(cuv) = &cand.uv else { return st };
    for y in 0..exact.height {
        for x in 0..exact.width {
            let i = exact.index(x, y);
            let (Some(c), Some(r), Some(pi)) = (cuv[i], exact.uv[i], info[i]) else {
                continue;
            };
            if exact.edge_dist[i] < TOL || exact.depth_gap[i] < 1.0 {
                continue;
            }
            let mut e = 0.0f64;
            for k in 0..2 {
                let n = size[k] as f64;
                e = e.max(texel_diff(c[k] * n, r[k] * n, wrap[k].period(size[k])).abs());
            }
            st.samples += 1;
            st.max_err = st.max_err.max(e);
            if colour_applies(&pi) {
                st.max_err_magnified = st.max_err_magnified.max(e);
            }
            st.max_bound = st.max_bound.max(pi.bound);
            let excess = e - pi.bound - uv_tolerance(&pi);
            if excess > st.max_excess || excess.is_nan() {
                st.max_excess = excess;
                st.worst = Some(((x, y), e, pi.bound + uv_tolerance(&pi)));
            }
        }
    }
    st
}

/// Largest colour difference per channel over pixels compared, not excused
/// ([`Tolerances::excuses_color`]) and not minified (texel gradient at most
/// 1 texel per pixel where the material samples a 2-D texture).
pub fn max_abs_magnified(
    reference: &RefImage,
    cand: &Candidate,
    info: Option<&[Option<PixelInfo>]>,
    unrounded: bool,
) -> ([f64; 3], Option<(u32, u32)>) {
    let tol = Tolerances::default();
    let mut m = [0.0f64; 3];
    let mut worst = None;
    let mut wd = 0.0;
    for y in 0..reference.height {
        for x in 0..reference.width {
            let i = reference.index(x, y);
            if !(reference.covered[i] && cand.covered[i]) || tol.excuses_color(reference, i) {
                continue;
            }
            if let Some(info) = info {
                match info[i] {
                    Some(p) if colour_applies(&p) => {}
                    _ => continue,
                }
            }
            let b = cand.rgb.get_pixel(x, y).0;
            for k in 0..3 {
                let a = if unrounded {
                    f64::from(reference.color.get_pixel(x, y).0[k])
                } else {
                    f64::from(reference.rgb.get_pixel(x, y).0[k])
                };
                let d = (a - f64::from(b[k])).abs();
                m[k] = m[k].max(d);
                if d > wd {
                    wd = d;
                    worst = Some((x, y));
                }
            }
        }
    }
    (m, worst)
}

/// The texel-coordinate statistics under their first name.
pub type SpanStats = UvStats;

/// Per pixel of `exact`'s winning triangles, the span bound of
/// [`pixel_info`] for a `size` texture at the mesh's uv (`NaN` where no
/// triangle wins).
pub fn span_bounds(g: &Geometry, size: [usize; 2], n: u32, exact: &RefImage) -> Vec<f64> {
    let (w, h) = (size[0] as f64, size[1] as f64);
    let texel_of = move |a: &[f64; NATTR]| [a[0] * w, a[1] * h];
    pixel_info(g, Some(n), exact, &texel_of, [None, None])
        .into_iter()
        .map(|p| p.map_or(f64::NAN, |p| p.bound))
        .collect()
}

/// [`uv_stats`] with per-pixel span bounds only (no gradient): pixels with a `NaN` bound are skipped.
pub fn span_stats(
    exact: &RefImage,
    cand: &Candidate,
    bounds: &[f64],
    size: [usize; 2],
    wrap: [Wrap; 2],
) -> UvStats {
    let info: Vec<Option<PixelInfo>> = bounds
        .iter()
        .map(|&b| {
            (!b.is_nan()).then_some(PixelInfo {
                grad: 0.0,
                bound: b,
            })
        })
        .collect();
    uv_stats(exact, cand, &info, size, wrap)
}
