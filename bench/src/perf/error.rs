//! Error of each benchmark mode against the `f64` reference drawn exactly
//! perspective-correct with the same filter (the ideal image, so a span
//! mode's error includes its interpolation error): colour statistics and
//! uv error from [`metrics::compare`](fixel_host_tests::metrics::compare), and the
//! measured uv error against exact perspective beside the accuracy
//! contract's per-pixel bound, computed by the same code the contract tests
//! assert with ([`accuracy::pixel_info`] and [`accuracy::uv_stats`], per
//! draw call): in span modes `d (sqrt(r) - 1) / (sqrt(r) + 1)` of the span
//! each pixel lies in (`d` the span's larger texel extent, `r >= 1` the
//! ratio of `h` at its ends; conventions §4), plus 2^-8 texel.

use super::{DrawData, Filter, H, Mode, PerfScene, Runner, SceneId, W};
use embedded_graphics_core::pixelcolor::Rgb888;
use fixel::material::{Bilinear, Hermite, Nearest, Textured};
use fixel::{Corner, Framebuffer, Interp};
use fixel_host_tests::accuracy::{self, PixelInfo, UvStats};
use fixel_host_tests::core_frame::{Geometry, Probe, Varyings};
use fixel_host_tests::metrics::{Candidate, Comparison, Tolerances, compare};
use fixel_host_tests::reference::clip::NATTR;
use fixel_host_tests::reference::{
    self, Cull, DrawCall, M4, RefImage, RefMaterial, RefScene, RefTexture, RefVertex, TriId, Wrap,
};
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

/// One draw call of a benchmark scene as the accuracy code's [`Geometry`]
/// (same tables and `f32` matrix, back faces culled, depth on).
pub fn draw_geometry(d: &DrawData) -> Geometry {
    let mut g = Geometry::new(W as u32, H as u32)
        .with_mvp(d.mvp)
        .with_cull(fixel::Cull::Back)
        .with_depth(true);
    g.positions = d.positions.clone();
    g.uvs = d.uvs.clone();
    g.triangles = d.triangles.clone();
    g
}

/// Per pixel of `exact` (the draws drawn exactly perspective-correct, in
/// order, as one frame), what the accuracy contract knows about it
/// ([`accuracy::pixel_info`], the code `tests/accuracy_contract.rs` asserts
/// with): the texel gradient and, for spans
/// of `n` pixels (`Some(u32::MAX)`: one span per row), the bound
/// `d (sqrt(r) - 1) / (sqrt(r) + 1)` of the pixel's span on the triangle
/// that wins it. `pixel_info` reads one draw call, so each draw is measured
/// on a copy of `exact` whose winner labels keep only that draw's
/// triangles (as draw 0); a pixel takes the figures of the draw that wins
/// it. `size` and `wrap` describe the texture.
pub fn uv_info(
    draws: &[Geometry],
    n: Option<u32>,
    exact: &RefImage,
    size: [usize; 2],
    wrap: [Wrap; 2],
) -> Vec<Option<PixelInfo>> {
    let (w, h) = (size[0] as f64, size[1] as f64);
    let texel_of = move |a: &[f64; NATTR]| [a[0] * w, a[1] * h];
    let period = [0, 1].map(|k| wrap[k].period(size[k]));
    let mut out: Vec<Option<PixelInfo>> = vec![None; exact.len()];
    for (k, g) in draws.iter().enumerate() {
        let mut own = exact.clone();
        for t in &mut own.tri {
            *t = t.filter(|t| t.draw == k).map(|t| TriId { draw: 0, ..t });
        }
        let info = accuracy::pixel_info(g, n, &own, &texel_of, period);
        for (o, p) in out.iter_mut().zip(info) {
            if o.is_none() {
                *o = p;
            }
        }
    }
    out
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
    /// uv against exact perspective, by [`accuracy::uv_stats`] on the
    /// per-pixel figures of [`uv_info`]: in span modes beside the span bound
    /// (`max_excess` is the largest error - bound - 2^-8 texel; <= 0 meets line 3 of
    /// docs/accuracy.md), per pixel beside bound 0 (line 2); in affine mode
    /// only the error means something (no bound: the core's affine row ends
    /// are not exact).
    pub uv: UvStats,
}

type UvKey = (SceneId, u8, u8);

/// Caches the reference frames, uv and bound maps shared by modes.
#[derive(Debug, Default)]
pub struct ErrorCtx {
    scenes: HashMap<SceneId, PerfScene>,
    exact: HashMap<(SceneId, u8), RefImage>,
    info: HashMap<(SceneId, Option<u32>), Vec<Option<PixelInfo>>>,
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
        // Affine: no span bound (measured as per pixel, bound 0).
        let n = mode
            .interp
            .span_len()
            .filter(|_| mode.interp != Interp::Affine);
        self.exact(mode.scene, mode.filter);
        if !self.info.contains_key(&(mode.scene, n)) {
            // The winner labels do not depend on the filter.
            let exact = &self.exact[&(mode.scene, fkey(mode.filter))];
            let draws: Vec<Geometry> = self.scenes[&mode.scene]
                .draws
                .iter()
                .map(draw_geometry)
                .collect();
            let info = uv_info(&draws, n, exact, [TEX, TEX], [Wrap::Repeat; 2]);
            self.info.insert((mode.scene, n), info);
        }
        let exact = &self.exact[&(mode.scene, fkey(mode.filter))];
        let comparison = compare(exact, &cand, &Tolerances::default());
        let uv = accuracy::uv_stats(
            exact,
            &cand,
            &self.info[&(mode.scene, n)],
            [TEX, TEX],
            [Wrap::Repeat; 2],
        );
        ModeError { comparison, uv }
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

#[cfg(test)]
mod tests {
    use super::*;
    use fixel_host_tests::accuracy::{Case, Scene, geometry, ref_material, run};

    /// The report's uv figures equal the accuracy contract's on the
    /// contract's cube (nearest, span16), drawn as one call and split in two.
    #[test]
    fn uv_figures_equal_the_contract_on_the_cube() {
        let case = Case {
            scene: Scene::Cube,
            filter: Some(reference::Filter::Nearest),
            mode: Interp::Span16,
            int: false,
        };
        let o = run(&case);
        let want = o.uv.expect("cube has uv");
        let g = geometry(Scene::Cube);
        let mat = ref_material(Scene::Cube, case.filter);
        let size = [8, 8];
        let wrap = [Wrap::Repeat; 2];
        let one = g.ref_scene(mat.clone(), Interp::Perspective).render();
        let info = uv_info(std::slice::from_ref(&g), Some(16), &one, size, wrap);
        let got = accuracy::uv_stats(&one, &o.candidate, &info, size, wrap);
        assert_eq!(got, want);
        // Two draw calls (triangles 0..6 and 6..12) give the same figures.
        let (mut a, mut b) = (g.clone(), g.clone());
        a.triangles.truncate(6);
        b.triangles.drain(..6);
        let two = RefScene::new(g.width, g.height)
            .with_depth(true)
            .with_interp(reference::Interp::Perspective)
            .draw(a.ref_draw(mat.clone()))
            .draw(b.ref_draw(mat))
            .render();
        let info2 = uv_info(&[a, b], Some(16), &two, size, wrap);
        let got2 = accuracy::uv_stats(&two, &o.candidate, &info2, size, wrap);
        println!(
            "cube nearest span16: measured max {:.5} texel, largest span bound {:.5}, max over bound + 2^-8 {:+.5} (contract {:.5} / {:.5} / {:+.5})",
            got2.max_err,
            got2.max_bound,
            got2.max_excess,
            want.max_err,
            want.max_bound,
            want.max_excess
        );
        assert_eq!(got2.samples, want.samples);
        assert_eq!(got2.max_err, want.max_err);
        assert_eq!(got2.max_bound, want.max_bound);
        assert_eq!(got2.max_excess, want.max_excess);
    }
}
