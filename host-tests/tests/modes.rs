//! Modes chosen by type (`fixel::mode`) and the caller's vertex cache
//! (`draw_cached`) draw the same bits as the run-time options and `draw`;
//! `DepthTest` without a depth buffer draws nothing, `NoDepth` leaves the
//! depth buffer alone.

use embedded_graphics_core::pixelcolor::{Rgb565, RgbColor};
use fixel::VertexCache;
use fixel::material::{Texture, Unfiltered};
use fixel::mode::{Affine, AnyDepth, DepthMode, DepthTest, Interpolation, NoDepth, PerPixel};
use fixel::mode::{FloatVertices, Span8, Span16, Span32};
use fixel::{
    Camera, Cull, DrawOptions, Framebuffer, Interp, Mat4, MeshBuf, Stats, draw, draw_cached,
};

const W: usize = 96;
const H: usize = 72;

fn texels() -> Vec<Rgb565> {
    (0..64u32 * 64)
        .map(|i| {
            let (x, y) = (i % 64, i / 64);
            Rgb565::new((x / 2) as u8, ((x ^ y) & 63) as u8, (y / 2) as u8)
        })
        .collect()
}

/// A unit sphere cut by a floor at y = -0.2 that reaches behind the camera
/// (so the near plane clips it): every path (inside, clipped, culled) is
/// taken, and depth decides which of the two shows where they cross.
fn scene() -> (MeshBuf<289, 512>, MeshBuf<81, 128>, Mat4) {
    let mut sphere = MeshBuf::new();
    sphere.add_uv_sphere(16, 16, [2.0, 1.0]).unwrap();
    let mut floor = MeshBuf::new();
    floor
        .add_grid(8, 8, [-20.0, -20.0], [20.0, 20.0], -0.2, [8.0, 8.0])
        .unwrap();
    let cam = Camera::look_at_perspective(
        [0.5, 1.0, 2.2],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        70.0,
        W as f32 / H as f32,
        0.5,
        60.0,
    )
    .unwrap();
    (sphere, floor, cam.view_projection())
}

/// Pixels, depth (if any) and summed stats of the scene drawn by `f`.
fn render(
    with_depth: bool,
    mut f: impl FnMut(&mut Framebuffer<'_, Rgb565>, &fixel::Mesh<'_>, &Mat4) -> Stats,
) -> (Vec<Rgb565>, Vec<u16>, Stats) {
    let (sphere, floor, mvp) = scene();
    let mut px = vec![Rgb565::BLACK; W * H];
    let mut depth = vec![0u16; W * H];
    let mut stats = Stats::default();
    {
        let fb = Framebuffer::new(&mut px, W, H, W).unwrap();
        let mut fb = if with_depth {
            fb.with_depth(&mut depth).unwrap()
        } else {
            fb
        };
        fb.clear(Rgb565::BLACK);
        for m in [floor.mesh().unwrap(), sphere.mesh().unwrap()] {
            stats += f(&mut fb, &m, &mvp);
        }
    }
    (px, depth, stats)
}

/// Typed interpolation `I` and depth `D` against the run-time options.
fn same_as_runtime<I: Interpolation, D: DepthMode>(interp: I, depth: D, with_depth: bool) {
    let tex = texels();
    let shader = Unfiltered::new(Texture::new(&tex, 64, 64).unwrap().into());
    let runtime = DrawOptions::new(interp.get(), Cull::Back);
    let typed = DrawOptions {
        interp,
        cull: Cull::Back,
        depth,
        vertices: FloatVertices,
    };
    let a = render(with_depth, |fb, m, mvp| draw(fb, m, mvp, &shader, &runtime));
    let mut cache = VertexCache::<8>::new();
    let b = render(with_depth, |fb, m, mvp| {
        draw_cached(fb, &mut cache, m, mvp, &shader, &typed)
    });
    assert!(a.2.pixels > 3000 && a.2.rasterized > 100, "{:?}", a.2);
    assert!(
        a == b,
        "{:?} depth {with_depth}: {:?} vs {:?}",
        interp.get(),
        a.2,
        b.2
    );
}

#[test]
fn typed_modes_and_a_small_cache_draw_the_same_bits() {
    same_as_runtime(PerPixel, DepthTest, true);
    same_as_runtime(Span8, DepthTest, true);
    same_as_runtime(Span16, DepthTest, true);
    same_as_runtime(Span32, AnyDepth, true);
    same_as_runtime(Affine, DepthTest, true);
    same_as_runtime(Span16, NoDepth, false);
    same_as_runtime(Interp::Span16, AnyDepth, false);
}

#[test]
fn the_scene_is_clipped_by_the_near_plane() {
    // The comparisons above cover the clipped path only if there is one.
    let (_, floor, mvp) = scene();
    let mesh = floor.mesh().unwrap();
    let near_cut = (0..mesh.len()).any(|t| {
        let c = mesh.triangle(t).unwrap().corners();
        let h = c.map(|c| mvp.transform(c.position)[3]);
        h.iter().any(|&h| h < 0.5) && h.iter().any(|&h| h > 0.5)
    });
    assert!(near_cut);
}

#[test]
fn depth_test_without_a_depth_buffer_draws_nothing() {
    let tex = texels();
    let shader = Unfiltered::new(Texture::new(&tex, 64, 64).unwrap().into());
    let opts = DrawOptions {
        interp: Span16,
        cull: Cull::Back,
        depth: DepthTest,
        vertices: FloatVertices,
    };
    let (px, _, stats) = render(false, |fb, m, mvp| draw(fb, m, mvp, &shader, &opts));
    assert!(stats == Stats::default(), "{stats:?}");
    assert!(px.iter().all(|&c| c == Rgb565::BLACK));
}

#[test]
fn no_depth_ignores_the_depth_buffer() {
    let tex = texels();
    let shader = Unfiltered::new(Texture::new(&tex, 64, 64).unwrap().into());
    let typed = DrawOptions {
        interp: Span16,
        cull: Cull::Back,
        depth: NoDepth,
        vertices: FloatVertices,
    };
    // With a depth buffer attached, NoDepth draws what a draw without one
    // draws (painter's order) and leaves the buffer cleared.
    let (px, depth, stats) = render(true, |fb, m, mvp| draw(fb, m, mvp, &shader, &typed));
    let plain = DrawOptions::new(Interp::Span16, Cull::Back);
    let (px0, _, stats0) = render(false, |fb, m, mvp| draw(fb, m, mvp, &shader, &plain));
    assert!(px == px0 && stats == stats0, "{stats:?} vs {stats0:?}");
    assert!(depth.iter().all(|&d| d == fixel::DEPTH_FAR));
    // And it differs from the depth-tested frame: below the floor, the
    // sphere is hidden with depth and painted over the floor without.
    let (px1, _, _) = render(true, |fb, m, mvp| draw(fb, m, mvp, &shader, &plain));
    let differ = px.iter().zip(&px1).filter(|(a, b)| a != b).count();
    assert!(differ > 50, "{differ} pixels differ");
}

/// A frame drawn band by band, `rows` rows each: `draw(fb, y0)` draws the
/// band that starts at row `y0` into `fb` (cleared, with depth).
fn in_bands(
    rows: usize,
    mut draw: impl FnMut(&mut Framebuffer<'_, Rgb565>, usize),
) -> (Vec<Rgb565>, Vec<u16>) {
    let mut px = vec![Rgb565::BLACK; W * H];
    let mut depth = vec![0u16; W * H];
    for y0 in (0..H).step_by(rows) {
        let n = rows.min(H - y0);
        let (p, d) = (
            &mut px[y0 * W..(y0 + n) * W],
            &mut depth[y0 * W..(y0 + n) * W],
        );
        let mut fb = Framebuffer::band(p, W, H, W, y0, n)
            .unwrap()
            .with_depth(d)
            .unwrap();
        fb.clear(Rgb565::BLACK);
        draw(&mut fb, y0);
    }
    (px, depth)
}

#[test]
fn bands_with_near_clipped_triangles_equal_the_full_frame() {
    // Binning clips a triangle that needs it and lists it only in the bands
    // its pieces reach; band by band, the frame must still be the same.
    let tex = texels();
    let shader = Unfiltered::new(Texture::new(&tex, 64, 64).unwrap().into());
    let opts = DrawOptions::new(Interp::Span16, Cull::Back);
    let (full, full_depth, _) = render(true, |fb, m, mvp| draw(fb, m, mvp, &shader, &opts));
    let (sphere, floor, mvp) = scene();
    for rows in [1, 5, 8, 16] {
        let meshes = [floor.mesh().unwrap(), sphere.mesh().unwrap()];
        let mut storage = vec![0u16; 8192];
        let (a, b) = storage.split_at_mut(4096);
        // Odd band heights bin and draw with a small cache of the caller's.
        let mut cache = VertexCache::<4>::new();
        let cached = rows % 2 == 1;
        let mut bin = |s, m| {
            if cached {
                fixel::Bins::<72>::new_cached(s, &mut cache, m, &mvp, &opts, W, H, rows).unwrap()
            } else {
                fixel::Bins::<72>::new(s, m, &mvp, &opts, W, H, rows).unwrap()
            }
        };
        let bins = [bin(a, &meshes[0]), bin(b, &meshes[1])];
        let (px, depth) = in_bands(rows, |fb, _| {
            for (m, bins) in meshes.iter().zip(&bins) {
                if cached {
                    fixel::draw_binned_cached(fb, &mut cache, m, &mvp, &shader, &opts, bins);
                } else {
                    fixel::draw_binned(fb, m, &mvp, &shader, &opts, bins);
                }
            }
        });
        assert!(px == full && depth == full_depth, "bands of {rows} rows");
    }
}

/// Bands drawn with the caches that binned them (one per mesh) reuse the
/// binning's vertices: large caches (every vertex kept), small ones (some
/// kept, the rest transformed again) and a cache another draw used in
/// between (emptied, so transformed again) all give the full frame, on
/// both vertex paths.
#[test]
fn bands_reusing_the_binning_caches_equal_the_full_frame() {
    fn run<V: fixel::mode::VertexPath, const K: usize>(rows: usize, interleave: bool) {
        let tex = texels();
        let shader = Unfiltered::new(Texture::new(&tex, 64, 64).unwrap().into());
        let opts = DrawOptions::new(Interp::Span16, Cull::Back).with_vertices(V::default());
        let (full, full_depth, _) = render(true, |fb, m, mvp| draw(fb, m, mvp, &shader, &opts));
        let (sphere, floor, mvp) = scene();
        let meshes = [floor.mesh().unwrap(), sphere.mesh().unwrap()];
        let mut caches = [VertexCache::<K>::new(), VertexCache::<K>::new()];
        let mut storage = vec![0u16; 8192];
        let (a, b) = storage.split_at_mut(4096);
        let [ca, cb] = &mut caches;
        let bins = [
            fixel::Bins::<72>::new_cached(a, ca, &meshes[0], &mvp, &opts, W, H, rows).unwrap(),
            fixel::Bins::<72>::new_cached(b, cb, &meshes[1], &mvp, &opts, W, H, rows).unwrap(),
        ];
        let (px, depth) = in_bands(rows, |fb, y0| {
            if interleave && y0 == 2 * rows {
                // Another draw with the sphere's cache: the floor, elsewhere.
                let mut other = vec![Rgb565::BLACK; W * H];
                let mut fb = Framebuffer::new(&mut other, W, H, W).unwrap();
                draw_cached(&mut fb, &mut caches[1], &meshes[0], &mvp, &shader, &opts);
            }
            for ((m, bins), cache) in meshes.iter().zip(&bins).zip(&mut caches) {
                fixel::draw_binned_cached(fb, cache, m, &mvp, &shader, &opts, bins);
            }
        });
        assert!(
            px == full && depth == full_depth,
            "bands of {rows} rows, {K}-entry caches, interleaved {interleave}"
        );
    }
    for rows in [1, 7, 16] {
        run::<FloatVertices, 512>(rows, false);
        run::<fixel::mode::IntVertices, 512>(rows, false);
        run::<FloatVertices, 16>(rows, false);
        run::<FloatVertices, 512>(rows, true);
        run::<fixel::mode::IntVertices, 16>(rows, true);
    }
}
