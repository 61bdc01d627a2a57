//! Error of each benchmark mode against the `f64` reference drawn exactly
//! perspective-correct with the same filter (the ideal image, so a span
//! mode's error includes its interpolation error): colour statistics and
//! uv error from [`metrics::compare`](crate::metrics::compare), and for span
//! and affine modes the measured uv error against exact perspective beside
//! the analytic bound `d (sqrt(r) - 1) / (sqrt(r) + 1)` of the span each
//! pixel lies in (`d` the span's larger texel extent, `r >= 1` the ratio of
//! `h` at its ends; conventions §4).

use super::{DrawData, Filter, H, Mode, PerfScene, Runner, SceneId, W};
use crate::metrics::{Candidate, Comparison, TOL, Tolerances, compare, texel_diff};
use crate::reference::clip::{ClipVertex, NATTR, clip_polygon};
use crate::reference::raster::{is_top_left, orient, signed_area, to_window};
use crate::reference::{
    self, Cull, DrawCall, M4, RefImage, RefMaterial, RefScene, RefTexture, RefVertex, TriId, Wrap,
};
use embedded_graphics_core::pixelcolor::{PixelColor, Rgb888};
use fixel::material::{Bilinear, Hermite, Nearest, Textured};
use fixel::{Corner, Framebuffer, Interp, Shader};
use fixel_scenes::sphere_floor::{TEX, TEXTURE};
use image::RgbImage;
use std::collections::HashMap;

/// The reference's filter.
pub fn ref_filter(f: Filter) -> reference::Filter {
    match f {
        Filter::Nearest => reference::Filter::Nearest,
        Filter::Bilinear => reference::Filter::Bilinear,
        Filter::Hermite => reference::Filter::Hermite,
    }
}

/// The benchmark texture for the reference (Rgb565 widened as the core does), repeat.
pub fn ref_texture(f: Filter) -> RefTexture {
    let texels: Vec<[u8; 3]> = TEXTURE.iter().map(|&c| super::rgb8(c)).collect();
    RefTexture::from_rgb(TEX as u32, TEX as u32, &texels, ref_filter(f))
        .with_wrap(Wrap::Repeat, Wrap::Repeat)
}

fn ref_draw(d: &DrawData, f: Filter) -> DrawCall {
    let triangles = d
        .triangles
        .iter()
        .map(|t| {
            t.map(|k| {
                RefVertex::from(Corner {
                    position: d.positions[usize::from(k)],
                    uv: d.uvs[usize::from(k)],
                    color: [255; 3],
                })
            })
        })
        .collect();
    DrawCall::new(triangles, RefMaterial::Texture(ref_texture(f)))
        .with_view_projection(M4::from(&d.mvp))
        .with_cull(Cull::Back)
}

/// The reference frame of `scene` with `filter`, exactly perspective-correct
/// (the same `f32` matrices as the core, widened).
pub fn reference_frame(scene: &PerfScene, filter: Filter) -> RefImage {
    let mut s = RefScene::new(W as u32, H as u32)
        .with_depth(true)
        .with_interp(reference::Interp::Perspective)
        .with_clear([0; 3]);
    for d in &scene.draws {
        s = s.draw(ref_draw(d, filter));
    }
    s.render()
}

/// The span length of a mode (`None` per pixel, `u32::MAX` affine: the whole row).
pub fn span_len(i: Interp) -> Option<u32> {
    match i {
        Interp::Perspective => None,
        Interp::Affine => Some(u32::MAX),
        Interp::Span8 => Some(8),
        Interp::Span16 => Some(16),
        Interp::Span32 => Some(32),
    }
}

/// Per pixel of `exact` (the scene drawn exactly perspective-correct), the
/// analytic bound on the texel-coordinate error of its span, spans of `n`
/// pixels from the first covered pixel of each triangle row (knots at
/// `x_s, x_s + n, ..., x_e`), on the triangle that wins the pixel;
/// `NaN` where none does.
pub fn span_bounds(scene: &PerfScene, n: u32, exact: &RefImage) -> Vec<f64> {
    let (w, h) = (W as u32, H as u32);
    let mut out = vec![f64::NAN; exact.len()];
    for (k, d) in scene.draws.iter().enumerate() {
        let mvp = M4::from(&d.mvp);
        for (ti, t) in d.triangles.iter().enumerate() {
            let id = Some(TriId {
                draw: k,
                triangle: ti,
            });
            let poly = t.map(|v| {
                let v = usize::from(v);
                let p = d.positions[v].map(f64::from);
                let mut attr = [0.0; NATTR];
                attr[0] = f64::from(d.uvs[v][0]) * TEX as f64;
                attr[1] = f64::from(d.uvs[v][1]) * TEX as f64;
                ClipVertex {
                    clip: mvp.transform(p),
                    attr,
                }
            });
            let Some(win) = clip_polygon(&poly)
                .iter()
                .map(|v| to_window(v, w, h))
                .collect::<Option<Vec<_>>>()
            else {
                continue;
            };
            for f in 1..win.len().saturating_sub(1) {
                let mut v = [win[0], win[f], win[f + 1]];
                let a = signed_area(v.map(|v| [v.x, v.y]));
                // Front faces have negative area in window coordinates (y down).
                if a >= 0.0 || !a.is_finite() {
                    continue;
                }
                v.swap(1, 2);
                let pos = |k: usize| [v[k].x, v[k].y];
                let tl = [0, 1, 2].map(|k| is_top_left(pos((k + 1) % 3), pos((k + 2) % 3)));
                let edges =
                    |q: [f64; 2]| [0, 1, 2].map(|k| orient(pos((k + 1) % 3), pos((k + 2) % 3), q));
                let covers = |e: &[f64; 3]| (0..3).all(|k| e[k] > 0.0 || (e[k] == 0.0 && tl[k]));
                // (s, t, h) exactly at a pixel centre.
                let at = |x: u32, yc: f64| {
                    let e = edges([f64::from(x) + 0.5, yc]);
                    let wgt = [0, 1, 2].map(|k| e[k] * v[k].inv_h);
                    let sum = wgt[0] + wgt[1] + wgt[2];
                    let b = wgt.map(|x| x / sum);
                    let s = b[0] * v[0].attr[0] + b[1] * v[1].attr[0] + b[2] * v[2].attr[0];
                    let t = b[0] * v[0].attr[1] + b[1] * v[1].attr[1] + b[2] * v[2].attr[1];
                    [s, t, (e[0] + e[1] + e[2]) / sum]
                };
                let xs = v.map(|v| v.x);
                let ys = v.map(|v| v.y);
                let range = |lo: f64, hi: f64, n: u32| -> Option<(u32, u32)> {
                    let lo = (lo - 0.5).ceil().max(0.0);
                    let hi = (hi - 0.5).floor().min(f64::from(n) - 1.0);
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
                    let inside = |px: u32| covers(&edges([f64::from(px) + 0.5, yc]));
                    let Some(first) = (x0..=x1).find(|&px| inside(px)) else {
                        continue;
                    };
                    let last = (first..=x1).rev().find(|&px| inside(px)).unwrap_or(first);
                    let mut k0 = first;
                    loop {
                        let k1 = k0.saturating_add(n).min(last);
                        let (a0, a1) = (at(k0, yc), at(k1, yc));
                        let dd = (a1[0] - a0[0]).abs().max((a1[1] - a0[1]).abs());
                        let r = (a0[2] / a1[2]).max(a1[2] / a0[2]);
                        let sr = r.sqrt();
                        let bound = dd * (sr - 1.0) / (sr + 1.0);
                        for px in k0..=k1 {
                            let i = exact.index(px, py);
                            if exact.tri[i] == id {
                                // A knot belongs to two spans: keep the larger bound.
                                out[i] = if out[i].is_nan() {
                                    bound
                                } else {
                                    out[i].max(bound)
                                };
                            }
                        }
                        if k1 == last {
                            break;
                        }
                        k0 = k1;
                    }
                }
            }
        }
    }
    out
}

/// Span error against the bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpanStats {
    /// Pixels measured (both uvs, not near an edge or a depth tie).
    pub samples: usize,
    /// Largest uv error in texels (core in this mode against exact perspective).
    pub max_err: f64,
    /// Largest analytic bound over the measured pixels.
    pub max_bound: f64,
    /// Largest `error - bound` over the measured pixels.
    pub max_excess: f64,
}

/// The core's uv error against `exact`, beside `bounds`.
pub fn span_stats(exact: &RefImage, cand: &Candidate, bounds: &[f64]) -> SpanStats {
    let mut st = SpanStats {
        samples: 0,
        max_err: 0.0,
        max_bound: 0.0,
        max_excess: f64::NEG_INFINITY,
    };
    let Some(cuv) = &cand.uv else { return st };
    let n = TEX as f64;
    for i in 0..exact.len() {
        let (Some(c), Some(r)) = (cuv[i], exact.uv[i]) else {
            continue;
        };
        if exact.edge_dist[i] < TOL || exact.depth_gap[i] < 1.0 || bounds[i].is_nan() {
            continue;
        }
        let e = (0..2)
            .map(|k| texel_diff(c[k] * n, r[k] * n, Some(n)).abs())
            .fold(0.0, f64::max);
        st.samples += 1;
        st.max_err = st.max_err.max(e);
        st.max_bound = st.max_bound.max(bounds[i]);
        st.max_excess = st.max_excess.max(e - bounds[i]);
    }
    st
}

/// A pixel of the probe target: the varyings the core interpolated there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Varyings(pub Option<[i32; 2]>);

impl PixelColor for Varyings {
    type Raw = ();
}

/// Wraps a texture shader: same varyings, each pixel records them.
#[derive(Debug, Clone, Copy)]
pub struct Probe<'a, S>(pub &'a S);

impl<S: Shader<2>> Shader<2> for Probe<'_, S> {
    type Color = Varyings;
    fn triangle(&self, corners: &[Corner; 3]) -> [[i32; 2]; 3] {
        self.0.triangle(corners)
    }
    fn shade(&self, v: &[i32; 2]) -> Varyings {
        Varyings(Some(*v))
    }
}

/// The uv the core interpolated per pixel in `interp` (texture varyings
/// are texel coordinates with 12 fractional bits, their origin at the texel
/// centre, half a texel off, for bilinear and Hermite).
pub fn core_uv(scene: &PerfScene, filter: Filter, interp: Interp) -> Vec<Option<[f64; 2]>> {
    let mut px = vec![Varyings(None); W * H];
    let mut depth = vec![0u16; W * H];
    let mut fb = Framebuffer::new(&mut px, W, H, W)
        .and_then(|fb| fb.with_depth(&mut depth))
        .expect("framebuffer");
    fb.clear(Varyings(None));
    let s = super::texture().into();
    match filter {
        Filter::Nearest => {
            let sh = Textured::<_, Nearest, Rgb888>::new(s);
            scene.draw_with(&mut fb, &Probe(&sh), interp)
        }
        Filter::Bilinear => {
            let sh = Textured::<_, Bilinear, Rgb888>::new(s);
            scene.draw_with(&mut fb, &Probe(&sh), interp)
        }
        Filter::Hermite => {
            let sh = Textured::<_, Hermite, Rgb888>::new(s);
            scene.draw_with(&mut fb, &Probe(&sh), interp)
        }
    };
    let shift = if filter == Filter::Nearest { 0.0 } else { 0.5 };
    let n = TEX as f64;
    px.iter()
        .map(|v| v.0.map(|v| v.map(|c| (f64::from(c) / 4096.0 + shift) / n)))
        .collect()
}

/// A frame (8-bit RGB, coverage, optional uv) as a candidate.
pub fn candidate(
    rgb: &[[u8; 3]],
    covered: Vec<bool>,
    uv: Option<Vec<Option<[f64; 2]>>>,
) -> Candidate {
    let img = RgbImage::from_fn(W as u32, H as u32, |x, y| {
        image::Rgb(rgb[x as usize + y as usize * W])
    });
    Candidate {
        rgb: img,
        covered,
        uv,
    }
}

/// What one mode measured.
#[derive(Debug, Clone)]
pub struct ModeError {
    /// Against the exact reference with the same filter.
    pub comparison: Comparison,
    /// Span and affine modes: measured uv error against exact perspective and the bound.
    pub span: Option<SpanStats>,
}

type UvKey = (SceneId, u8, u8);

/// Caches the reference frames, uv and bound maps shared by modes.
#[derive(Debug, Default)]
pub struct ErrorCtx {
    scenes: HashMap<SceneId, PerfScene>,
    exact: HashMap<(SceneId, u8), RefImage>,
    bounds: HashMap<(SceneId, u32), Vec<f64>>,
    uv: HashMap<UvKey, Vec<Option<[f64; 2]>>>,
}

fn fkey(f: Filter) -> u8 {
    f as u8
}

fn ikey(i: Interp) -> u8 {
    i as u8
}

impl ErrorCtx {
    /// Empty.
    pub fn new() -> Self {
        Self::default()
    }

    fn scene(&mut self, id: SceneId) -> &PerfScene {
        self.scenes.entry(id).or_insert_with(|| PerfScene::new(id))
    }

    /// Renders the exact reference of a scene and filter once.
    pub fn exact(&mut self, id: SceneId, f: Filter) -> &RefImage {
        if !self.exact.contains_key(&(id, fkey(f))) {
            let img = reference_frame(self.scene(id), f);
            self.exact.insert((id, fkey(f)), img);
        }
        &self.exact[&(id, fkey(f))]
    }

    /// Renders the reference frames of several (scene, filter) pairs, on
    /// up to `threads` threads.
    pub fn prepare(&mut self, pairs: &[(SceneId, Filter)], threads: usize) {
        let todo: Vec<(SceneId, Filter)> = pairs
            .iter()
            .copied()
            .filter(|&(s, f)| !self.exact.contains_key(&(s, fkey(f))))
            .collect();
        let next = std::sync::atomic::AtomicUsize::new(0);
        let done = std::sync::Mutex::new(Vec::new());
        std::thread::scope(|sc| {
            for _ in 0..threads.max(1) {
                sc.spawn(|| {
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(&(s, f)) = todo.get(i) else { break };
                        let img = reference_frame(&PerfScene::new(s), f);
                        done.lock().expect("lock").push(((s, fkey(f)), img));
                    }
                });
            }
        });
        self.exact.extend(done.into_inner().expect("lock"));
    }

    /// Measures a core mode.
    pub fn measure(&mut self, mode: Mode) -> ModeError {
        let mut r = Runner::new(mode);
        r.frame();
        let key = (mode.scene, fkey(mode.filter), ikey(mode.interp));
        if !self.uv.contains_key(&key) {
            let uv = core_uv(self.scene(mode.scene), mode.filter, mode.interp);
            self.uv.insert(key, uv);
        }
        let cand = candidate(&r.rgb(), r.coverage(), Some(self.uv[&key].clone()));
        let n = span_len(mode.interp);
        self.exact(mode.scene, mode.filter);
        if let Some(n) = n
            && !self.bounds.contains_key(&(mode.scene, n))
        {
            let exact = &self.exact[&(mode.scene, fkey(mode.filter))];
            let b = span_bounds(&self.scenes[&mode.scene], n, exact);
            self.bounds.insert((mode.scene, n), b);
        }
        let exact = &self.exact[&(mode.scene, fkey(mode.filter))];
        let comparison = compare(exact, &cand, &Tolerances::default());
        let span = n.map(|n| span_stats(exact, &cand, &self.bounds[&(mode.scene, n)]));
        ModeError { comparison, span }
    }

    /// Compares a peer's frame of `sphere_floor` (nearest) with the reference.
    pub fn measure_peer(&mut self, rgb: &[[u8; 3]], covered: Vec<bool>) -> Comparison {
        let exact = self.exact(SceneId::SphereFloor, Filter::Nearest);
        compare(
            exact,
            &candidate(rgb, covered, None),
            &Tolerances::default(),
        )
    }
}
