//! The accuracy scenes and the code that measures the core
//! against the reference on each (scene, filter, mode): used by the
//! contract tests (`tests/accuracy_contract.rs`), the figures table of
//! docs/accuracy.md (`cargo run --release -p fixel-host-tests --bin accuracy`)
//! and a speed-against-error report.

use crate::core::{Geometry, render, uv_from_texel_varyings};
use crate::metrics::{Candidate, Comparison, TOL, Tolerances, compare, texel_diff};
use crate::reference::clip::{ClipVertex, NATTR, clip_polygon};
use crate::reference::raster::{is_top_left, orient, signed_area, to_window};
use crate::reference::{
    Filter, M4, RefImage, RefMaterial, RefTexture, RefVolume, StripeKind, TriId, Wrap,
};
use embedded_graphics_core::pixelcolor::{Gray8, GrayColor, Rgb565, Rgb888, RgbColor};
use fixel::material::{
    self, Bilinear, Hermite, Marble, Nearest, Sampler, SmoothStripes, SphereMap, Stripes, Texture,
    Textured, ValueNoise, Volume, VolumeSampler, VolumeShader,
};
use fixel::{Camera, Cull, Interp, Mat4, MeshBuf, Shader};

/// Screen size of the accuracy scenes.
pub const SIZE: u32 = 128;

/// The accuracy scenes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Scene {
    /// A rotated cube, an 8x8 Rgb565 texture of random colours on every face, depth on.
    Cube,
    /// A 2x2 checker floor from 1 above it to the horizon (clipped by the near plane).
    Floor,
    /// A sphere-mapped globe (32x16 random colours, repeat u, clamp v).
    Globe,
    /// Hard stripes of width 0.23 on a sphere.
    Stripes,
    /// Smooth stripes of width 0.37 on a sphere.
    SmoothStripes,
    /// Marble (smooth stripes perturbed by value noise) on a sphere.
    Marble,
    /// The value-noise volume `NOISE_16` on a rotated cube.
    Noise,
    /// A tilted quad with uv in `[1000, 1003]^2`, 4x4 random colours.
    FarUv,
    /// A fan of 128 slivers (0.56 px wide at the rim), 4x4 checker.
    Slivers,
}

impl Scene {
    /// Every scene.
    pub const ALL: [Scene; 9] = [
        Scene::Cube,
        Scene::Floor,
        Scene::Globe,
        Scene::Stripes,
        Scene::SmoothStripes,
        Scene::Marble,
        Scene::Noise,
        Scene::FarUv,
        Scene::Slivers,
    ];

    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            Scene::Cube => "cube",
            Scene::Floor => "floor",
            Scene::Globe => "globe",
            Scene::Stripes => "stripes",
            Scene::SmoothStripes => "smooth-stripes",
            Scene::Marble => "marble",
            Scene::Noise => "noise",
            Scene::FarUv => "far-uv",
            Scene::Slivers => "slivers",
        }
    }

    /// True if the scene samples a table (and so comes in three filters).
    pub fn filtered(self) -> bool {
        !matches!(self, Scene::Stripes | Scene::SmoothStripes | Scene::Marble)
    }

    /// True if the scene samples a 2-D texture at interpolated uv (the uv
    /// and span contract lines apply).
    pub fn interpolated_uv(self) -> bool {
        matches!(
            self,
            Scene::Cube | Scene::Floor | Scene::FarUv | Scene::Slivers
        )
    }
}

/// The interpolation modes, in the order of the tables.
pub const MODES: [Interp; 5] = Interp::ALL;

/// Short name of a mode.
pub fn mode_name(i: Interp) -> &'static str {
    match i {
        Interp::Perspective => "perspective",
        Interp::Affine => "affine",
        Interp::Span8 => "span8",
        Interp::Span16 => "span16",
        Interp::Span32 => "span32",
    }
}

/// Short name of a filter.
pub fn filter_name(f: Option<Filter>) -> &'static str {
    match f {
        None => "-",
        Some(Filter::Nearest) => "nearest",
        Some(Filter::Bilinear) => "bilinear",
        Some(Filter::Hermite) => "hermite",
    }
}

/// One (scene, filter, mode).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Case {
    /// The scene.
    pub scene: Scene,
    /// The filter (`None` for the stripe scenes).
    pub filter: Option<Filter>,
    /// The interpolation mode.
    pub mode: Interp,
}

impl Case {
    /// `scene-filter-mode`, for file names and messages.
    pub fn name(&self) -> String {
        format!(
            "{}-{}-{}",
            self.scene.name(),
            filter_name(self.filter),
            mode_name(self.mode)
        )
    }
}

/// Every case: each scene in each of its filters and each mode.
pub fn all_cases() -> Vec<Case> {
    let mut out = Vec::new();
    for scene in Scene::ALL {
        let filters: &[Option<Filter>] = if scene.filtered() {
            &[
                Some(Filter::Nearest),
                Some(Filter::Bilinear),
                Some(Filter::Hermite),
            ]
        } else {
            &[None]
        };
        for &filter in filters {
            for mode in MODES {
                out.push(Case {
                    scene,
                    filter,
                    mode,
                });
            }
        }
    }
    out
}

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

/// What a case measured.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The case.
    pub case: Case,
    /// Core against the reference in the same mode (coverage, colour, uv).
    pub comparison: Comparison,
    /// Perspective and span modes, 2-D textures: uv against exact
    /// perspective, with the span bound.
    pub uv: Option<UvStats>,
    /// Largest colour difference per channel against the same-mode
    /// reference over pixels not excused and (2-D textures) not minified.
    pub max_abs_contract: [f64; 3],
    /// Where it is.
    pub worst_contract: Option<(u32, u32)>,
    /// The reference frame in the same mode.
    pub reference: RefImage,
    /// The core's frame.
    pub candidate: Candidate,
    /// The core's draw statistics.
    pub stats: fixel::Stats,
}

/// Deterministic texel colours (SplitMix64).
pub fn random_colors(n: usize, seed: u64) -> Vec<[u8; 3]> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            [z as u8, (z >> 8) as u8, (z >> 16) as u8]
        })
        .collect()
}

/// A `w x h` checker of two colours, texel `(i, j)` is `a` when `i + j` is even.
pub fn checker(w: usize, h: usize, a: [u8; 3], b: [u8; 3]) -> Vec<[u8; 3]> {
    (0..w * h)
        .map(|k| {
            if (k % w + k / w).is_multiple_of(2) {
                a
            } else {
                b
            }
        })
        .collect()
}

fn camera(eye: [f32; 3], target: [f32; 3], fovy: f32, near: f32, far: f32) -> Mat4 {
    Camera::look_at_perspective(eye, target, [0.0, 1.0, 0.0], fovy, 1.0, near, far)
        .expect("camera")
        .view_projection()
}

fn sphere_geometry(seg_u: u16, seg_v: u16) -> Geometry {
    let sphere = MeshBuf::<1100, 2048>::uv_sphere(seg_u, seg_v).expect("sphere");
    let mvp = camera([0.0, 0.0, 3.0], [0.0; 3], 50.0, 0.5, 10.0)
        .mul(&Mat4::rotate_y(0.3))
        .mul(&Mat4::rotate_x(0.35));
    Geometry::new(SIZE, SIZE)
        .with_mesh_buf(&sphere)
        .with_mvp(mvp)
        .with_cull(Cull::Back)
}

fn cube_geometry() -> Geometry {
    let cube = MeshBuf::<24, 12>::cube().expect("cube");
    let mvp = camera([0.0, 0.0, 4.2], [0.0; 3], 50.0, 0.5, 20.0)
        .mul(&Mat4::rotate_y(0.7))
        .mul(&Mat4::rotate_x(0.45));
    Geometry::new(SIZE, SIZE)
        .with_mesh_buf(&cube)
        .with_mvp(mvp)
        .with_cull(Cull::Back)
        .with_depth(true)
}

/// The geometry of a scene.
pub fn geometry(scene: Scene) -> Geometry {
    match scene {
        Scene::Cube | Scene::Noise => cube_geometry(),
        Scene::Floor => {
            let floor = MeshBuf::<289, 512>::grid(
                16,
                16,
                [-400.0, -400.0],
                [400.0, 400.0],
                0.0,
                [400.0, 400.0],
            )
            .expect("grid");
            let mvp = camera([0.3, 1.0, 0.2], [2.0, 0.9, -10.0], 60.0, 0.1, 1000.0);
            Geometry::new(SIZE, SIZE)
                .with_mesh_buf(&floor)
                .with_mvp(mvp)
        }
        Scene::Globe => sphere_geometry(32, 16),
        Scene::Stripes | Scene::SmoothStripes | Scene::Marble => sphere_geometry(24, 12),
        Scene::FarUv => {
            let mut g = Geometry::new(SIZE, SIZE);
            g.positions = vec![
                [-1.0, -1.0, 0.0],
                [1.0, -1.0, 0.0],
                [1.0, 1.0, 0.0],
                [-1.0, 1.0, 0.0],
            ];
            g.uvs = vec![
                [1000.0, 1003.0],
                [1003.0, 1003.0],
                [1003.0, 1000.0],
                [1000.0, 1000.0],
            ];
            g.triangles = vec![[0, 1, 2], [0, 2, 3]];
            g.mvp = camera([0.0, -1.6, 2.2], [0.0; 3], 60.0, 0.1, 10.0);
            g
        }
        Scene::Slivers => {
            let mut g = Geometry::new(SIZE, SIZE);
            g.positions.push([0.0, -0.9, 0.0]);
            g.uvs.push([0.5, 0.05]);
            let n = 128;
            for k in 0..=n {
                let a = -0.6 + 1.2 * k as f32 / n as f32;
                let p = [1.7 * a.sin(), -0.9 + 1.7 * a.cos(), 0.0];
                g.positions.push(p);
                g.uvs.push([0.5 + p[0] * 0.8, 0.05 + (p[1] + 0.9) * 0.8]);
            }
            g.triangles = (0..n).map(|k| [0, k + 1, k + 2]).collect();
            g.mvp = camera([0.0, -1.2, 2.0], [0.0, 0.0, 0.0], 60.0, 0.1, 10.0);
            g
        }
    }
}

/// The 2-D texture of a scene (size, texels), if it has one.
pub fn texture(scene: Scene) -> Option<([usize; 2], Vec<[u8; 3]>)> {
    match scene {
        Scene::Cube => {
            // Rgb565 texels, widened as the core does.
            let t = random_colors(64, 7)
                .into_iter()
                .map(|c| {
                    let c = Rgb888::from(Rgb565::from(Rgb888::new(c[0], c[1], c[2])));
                    [c.r(), c.g(), c.b()]
                })
                .collect();
            Some(([8, 8], t))
        }
        Scene::Floor => Some(([2, 2], checker(2, 2, [235, 235, 220], [20, 40, 120]))),
        Scene::Globe => Some(([32, 16], random_colors(32 * 16, 11))),
        Scene::FarUv => Some(([4, 4], random_colors(16, 3))),
        Scene::Slivers => Some(([4, 4], checker(4, 4, [250, 250, 250], [0, 0, 0]))),
        _ => None,
    }
}

/// The wraps of a scene's texture.
pub fn wraps(scene: Scene) -> [Wrap; 2] {
    match scene {
        Scene::Globe => [Wrap::Repeat, Wrap::Clamp],
        _ => [Wrap::Repeat, Wrap::Repeat],
    }
}

fn core_wrap(w: Wrap) -> material::Wrap {
    match w {
        Wrap::Repeat => material::Wrap::Repeat,
        Wrap::Clamp => material::Wrap::Clamp,
        Wrap::Mirror => material::Wrap::Mirror,
    }
}

/// Stripe parameters shared by the core and reference materials.
const STRIPE_DIR: [f32; 3] = [1.0, 0.4, 0.2];
const C0: [u8; 3] = [220, 30, 40];
const C1: [u8; 3] = [20, 60, 210];
const NOISE_SCALE: [f32; 3] = [0.6, 0.6, 0.6];
const NOISE_OFFSET: [f32; 3] = [0.05, 0.1, 0.15];
const MARBLE_SCALE: [f32; 3] = [0.9, 0.9, 0.9];
const MARBLE_OFFSET: [f32; 3] = [0.1, 0.2, 0.3];

fn rgb(c: [u8; 3]) -> Rgb888 {
    Rgb888::new(c[0], c[1], c[2])
}

fn noise_luma() -> Vec<u8> {
    material::NOISE_16.iter().map(|g| g.luma()).collect()
}

fn f64s(a: [f32; 3]) -> [f64; 3] {
    a.map(f64::from)
}

/// The reference material of a case.
pub fn ref_material(scene: Scene, filter: Option<Filter>) -> RefMaterial {
    let f = filter.unwrap_or(Filter::Nearest);
    if let Some((size, texels)) = texture(scene) {
        let [wu, wv] = wraps(scene);
        let t = RefTexture::from_rgb(size[0] as u32, size[1] as u32, &texels, f).with_wrap(wu, wv);
        return if scene == Scene::Globe {
            RefMaterial::SphereMap(t)
        } else {
            RefMaterial::Texture(t)
        };
    }
    match scene {
        Scene::Stripes => RefMaterial::Stripes {
            kind: StripeKind::Width,
            dir: f64s(STRIPE_DIR),
            w: f64::from(0.23f32),
            c0: C0,
            c1: C1,
        },
        Scene::SmoothStripes => RefMaterial::Stripes {
            kind: StripeKind::Smooth,
            dir: f64s(STRIPE_DIR),
            w: f64::from(0.37f32),
            c0: C0,
            c1: C1,
        },
        Scene::Marble => RefMaterial::Marble {
            dir: f64s(STRIPE_DIR),
            w: f64::from(0.3f32),
            amplitude: f64::from(0.8f32),
            noise: RefVolume::gray([16; 3], noise_luma(), Filter::Hermite)
                .with_transform(f64s(MARBLE_SCALE), f64s(MARBLE_OFFSET)),
            c0: C0,
            c1: C1,
        },
        Scene::Noise => RefMaterial::Volume(
            RefVolume::gray([16; 3], noise_luma(), f)
                .with_transform(f64s(NOISE_SCALE), f64s(NOISE_OFFSET)),
        ),
        _ => unreachable!("scene with a texture"),
    }
}

/// The core's frame of a case as a candidate (uv from the probe where the
/// material samples a 2-D texture; the sphere map's uv from `sphere_uv` of
/// the interpolated point).
pub fn core_candidate(case: &Case) -> (Candidate, fixel::Stats) {
    let g = geometry(case.scene);
    let f = case.filter.unwrap_or(Filter::Nearest);
    let mode = case.mode;
    if let Some((size, texels)) = texture(case.scene) {
        let texels: Vec<Rgb888> = texels.into_iter().map(rgb).collect();
        let [wu, wv] = wraps(case.scene);
        let s = Sampler::new(Texture::new(&texels, size[0], size[1]).expect("texture"))
            .wrap(core_wrap(wu), core_wrap(wv));
        if case.scene == Scene::Globe {
            let uv = |v: &[i32; 3]| material::sphere_uv(v.map(|c| c as f32)).map(f64::from);
            return match f {
                Filter::Nearest => {
                    run_core(&g, &SphereMap::<_, Nearest, Rgb888>::new(s), mode, &uv)
                }
                Filter::Bilinear => {
                    run_core(&g, &SphereMap::<_, Bilinear, Rgb888>::new(s), mode, &uv)
                }
                Filter::Hermite => {
                    run_core(&g, &SphereMap::<_, Hermite, Rgb888>::new(s), mode, &uv)
                }
            };
        }
        let shift = if f == Filter::Nearest { 0.0 } else { 0.5 };
        let uv = move |v: &[i32; 2]| uv_from_texel_varyings(v, size, shift);
        return match f {
            Filter::Nearest => run_core(&g, &Textured::<_, Nearest, Rgb888>::new(s), mode, &uv),
            Filter::Bilinear => run_core(&g, &Textured::<_, Bilinear, Rgb888>::new(s), mode, &uv),
            Filter::Hermite => run_core(&g, &Textured::<_, Hermite, Rgb888>::new(s), mode, &uv),
        };
    }
    match case.scene {
        Scene::Stripes => {
            let st = Stripes::new(STRIPE_DIR, 0.23, rgb(C0), rgb(C1)).expect("stripes");
            run_core_plain(&g, &st, mode)
        }
        Scene::SmoothStripes => {
            let st =
                SmoothStripes::<Rgb888>::new(STRIPE_DIR, 0.37, rgb(C0), rgb(C1)).expect("stripes");
            run_core_plain(&g, &st, mode)
        }
        Scene::Marble => {
            let noise = ValueNoise::new(Volume::new(&material::NOISE_16, 16, 16, 16).expect("vol"))
                .transform(MARBLE_SCALE, MARBLE_OFFSET)
                .expect("noise");
            let m = Marble::<Rgb888>::new(STRIPE_DIR, 0.3, 0.8, noise, rgb(C0), rgb(C1))
                .expect("marble");
            run_core_plain(&g, &m, mode)
        }
        Scene::Noise => {
            let v: Volume<'_, Gray8> = Volume::new(&material::NOISE_16, 16, 16, 16).expect("vol");
            let s = VolumeSampler::new(v)
                .transform(NOISE_SCALE, NOISE_OFFSET)
                .expect("volume");
            match f {
                Filter::Nearest => {
                    run_core_plain(&g, &VolumeShader::<_, Nearest, Rgb888>::new(s), mode)
                }
                Filter::Bilinear => {
                    run_core_plain(&g, &VolumeShader::<_, Bilinear, Rgb888>::new(s), mode)
                }
                Filter::Hermite => {
                    run_core_plain(&g, &VolumeShader::<_, Hermite, Rgb888>::new(s), mode)
                }
            }
        }
        _ => unreachable!(),
    }
}

fn run_core<S: Shader<N, Color = Rgb888>, const N: usize>(
    g: &Geometry,
    shader: &S,
    mode: Interp,
    uv: &dyn Fn(&[i32; N]) -> [f64; 2],
) -> (Candidate, fixel::Stats) {
    let f = render(g, shader, mode);
    (f.candidate(g.width, g.height, Some(uv)), f.stats)
}

fn run_core_plain<S: Shader<N, Color = Rgb888>, const N: usize>(
    g: &Geometry,
    shader: &S,
    mode: Interp,
) -> (Candidate, fixel::Stats) {
    let f = render(g, shader, mode);
    (f.candidate(g.width, g.height, None), f.stats)
}

/// A map from the interpolated attributes `[u, v, r, g, b, px, py, pz]` to
/// texel space.
pub type TexelFn = Box<dyn Fn(&[f64; NATTR]) -> [f64; 2] + Send + Sync>;

/// Texel-space coordinates of a scene's 2-D texture (the sphere map's from
/// the point), see [`TexelFn`].
pub fn texel_fn(scene: Scene) -> Option<TexelFn> {
    let (size, _) = texture(scene)?;
    let (w, h) = (size[0] as f64, size[1] as f64);
    Some(if scene == Scene::Globe {
        Box::new(move |a: &[f64; NATTR]| {
            let uv = crate::reference::solid::sphere_uv([a[5], a[6], a[7]]);
            [uv[0] * w, uv[1] * h]
        })
    } else {
        Box::new(move |a: &[f64; NATTR]| [a[0] * w, a[1] * h])
    })
}

/// For the noise-based solids, the interpolated point in noise texels (x and
/// y of the volume): lets [`pixel_info`] measure how far the 1/256 px snap
/// moves the point, as it does for uv on textured scenes.
fn solid_texel_fn(scene: Scene) -> Option<TexelFn> {
    let (scale, offset) = match scene {
        Scene::Noise => (NOISE_SCALE, NOISE_OFFSET),
        Scene::Marble => (MARBLE_SCALE, MARBLE_OFFSET),
        _ => return None,
    };
    let (s, o) = (f64s(scale), f64s(offset));
    Some(Box::new(move |a: &[f64; NATTR]| {
        [(a[5] * s[0] + o[0]) * 16.0, (a[6] * s[1] + o[1]) * 16.0]
    }))
}

/// Renders a case with the core and with the reference (in the same mode,
/// and for span modes also exactly perspective-correct) and measures it.
pub fn run(case: &Case) -> Outcome {
    let g = geometry(case.scene);
    let material = ref_material(case.scene, case.filter);
    let reference = g.ref_scene(material.clone(), case.mode).render();
    let (candidate, stats) = core_candidate(case);
    let comparison = compare(&reference, &candidate, &Tolerances::default());
    let mut uv = None;
    let mut info = None;
    if let (Some((size, _)), Some(texel_of)) = (texture(case.scene), texel_fn(case.scene)) {
        let exact = if case.mode == Interp::Perspective {
            reference.clone()
        } else {
            g.ref_scene(material, Interp::Perspective).render()
        };
        let n = match case.mode {
            Interp::Perspective | Interp::Affine => None,
            m => m.span_len(),
        };
        let wr = wraps(case.scene);
        let period = [0, 1].map(|k| wr[k].period(size[k]));
        let pi = pixel_info(&g, n, &exact, &*texel_of, period);
        if case.mode != Interp::Affine {
            uv = Some(uv_stats(&exact, &candidate, &pi, size, wr));
        }
        info = Some(pi);
    } else if let Some(texel_of) = solid_texel_fn(case.scene) {
        // Solids: the colour line applies where the noise is not minified
        // (at most 1 noise texel per pixel), as for textures.
        if case.mode == Interp::Perspective {
            info = Some(pixel_info(&g, None, &reference, &*texel_of, [None, None]));
        }
    }
    let (max_abs_contract, worst_contract) =
        max_abs_magnified(&reference, &candidate, info.as_deref(), false);
    Outcome {
        case: *case,
        comparison,
        uv,
        max_abs_contract,
        worst_contract,
        reference,
        candidate,
        stats,
    }
}

/// A 2-D texture draw measured like a [`Case`]: `g` drawn with a
/// `size` texture of `texels`, wraps `wrap`, filter `filter`, in `mode`, by
/// the core (`Textured`, Rgb888) and the reference; `name` labels it.
pub fn run_texture(
    name: &str,
    g: &Geometry,
    size: [usize; 2],
    texels: &[[u8; 3]],
    wrap: [Wrap; 2],
    filter: Filter,
    mode: Interp,
) -> (Outcome, Vec<Option<PixelInfo>>) {
    let t: Vec<Rgb888> = texels.iter().copied().map(rgb).collect();
    let s = Sampler::new(Texture::new(&t, size[0], size[1]).expect("texture"))
        .wrap(core_wrap(wrap[0]), core_wrap(wrap[1]));
    let shift = if filter == Filter::Nearest { 0.0 } else { 0.5 };
    let uvf = move |v: &[i32; 2]| uv_from_texel_varyings(v, size, shift);
    let (candidate, stats) = match filter {
        Filter::Nearest => run_core(g, &Textured::<_, Nearest, Rgb888>::new(s), mode, &uvf),
        Filter::Bilinear => run_core(g, &Textured::<_, Bilinear, Rgb888>::new(s), mode, &uvf),
        Filter::Hermite => run_core(g, &Textured::<_, Hermite, Rgb888>::new(s), mode, &uvf),
    };
    let material = RefMaterial::Texture(
        RefTexture::from_rgb(size[0] as u32, size[1] as u32, texels, filter)
            .with_wrap(wrap[0], wrap[1]),
    );
    let reference = g.ref_scene(material.clone(), mode).render();
    let exact = if mode == Interp::Perspective {
        reference.clone()
    } else {
        g.ref_scene(material, Interp::Perspective).render()
    };
    let n = match mode {
        Interp::Perspective | Interp::Affine => None,
        m => m.span_len(),
    };
    let period = [0, 1].map(|k| wrap[k].period(size[k]));
    let (w, h) = (size[0] as f64, size[1] as f64);
    let texel_of = move |a: &[f64; NATTR]| [a[0] * w, a[1] * h];
    let info = pixel_info(g, n, &exact, &texel_of, period);
    let uv = (mode != Interp::Affine).then(|| uv_stats(&exact, &candidate, &info, size, wrap));
    let comparison = compare(&reference, &candidate, &Tolerances::default());
    let (max_abs_contract, worst_contract) =
        max_abs_magnified(&reference, &candidate, Some(&info), false);
    let _ = name;
    let o = Outcome {
        case: Case {
            scene: Scene::FarUv,
            filter: Some(filter),
            mode,
        },
        comparison,
        uv,
        max_abs_contract,
        worst_contract,
        reference,
        candidate,
        stats,
    };
    (o, info)
}

/// The contract lines an outcome breaks (empty if none): unexcused coverage
/// mismatches; uv over bound + 2^-8 (perspective and span modes);
/// in perspective mode, colour over 0 (nearest) or 1 LSB (other filters and
/// materials) on the pixels the colour lines apply to.
pub fn contract_failures(o: &Outcome) -> Vec<String> {
    let mut f = Vec::new();
    let c = &o.comparison;
    if c.coverage_mismatch_unexcused > 0 {
        f.push(format!(
            "{} unexcused coverage mismatches, first {:?}",
            c.coverage_mismatch_unexcused, c.first_coverage_mismatch
        ));
    }
    if let Some(u) = o.uv
        && (u.max_excess > 0.0 || u.max_excess.is_nan())
    {
        f.push(format!(
            "uv {:.5} texel, {:+.5} over bound + 2^-8 at {:?}",
            u.max_err, u.max_excess, u.worst
        ));
    }
    if o.case.mode == Interp::Perspective {
        let bound = if o.case.filter == Some(Filter::Nearest) {
            0.0
        } else {
            1.0
        };
        let m = o.max_abs_contract.iter().copied().fold(0.0, f64::max);
        if m > bound {
            f.push(format!(
                "colour {m} > {bound} LSB at {:?}",
                o.worst_contract
            ));
        }
    }
    f
}

/// Runs every case (in parallel on the available cores).
pub fn run_all() -> Vec<Outcome> {
    let cases = all_cases();
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(4);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut out: Vec<Option<Outcome>> = vec![None; cases.len()];
    let results = std::sync::Mutex::new(&mut out);
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(c) = cases.get(i) else { break };
                    let o = run(c);
                    results.lock().expect("lock")[i] = Some(o);
                }
            });
        }
    });
    out.into_iter()
        .map(|o| o.expect("every case ran"))
        .collect()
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

/// The figures table (markdown) of docs/accuracy.md.
pub fn table(outcomes: &[Outcome]) -> String {
    let mut s = String::from(
        "| scene | filter | mode | coverage mismatches (unexcused) | identical % | max abs (unexcused; contract) | PSNR dB | uv max | uv p99.9 | vs exact: uv max / magnified / span bound / excess |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    for o in outcomes {
        let c = &o.comparison;
        let m = |a: [u8; 3]| a.iter().copied().max().unwrap_or(0);
        let uv = if c.uv_samples > 0 {
            (
                format!("{:.5}", c.uv_max_texels),
                format!("{:.5}", c.uv_p999_texels),
            )
        } else {
            ("-".into(), "-".into())
        };
        let span = o.uv.map_or("-".into(), |sp| {
            format!(
                "{:.4} / {:.4} / {:.4} / {:+.4}",
                sp.max_err, sp.max_err_magnified, sp.max_bound, sp.max_excess
            )
        });
        let mc = o.max_abs_contract.iter().copied().fold(0.0, f64::max);
        s.push_str(&format!(
            "| {} | {} | {} | {} ({}) | {:.2} | {} ({}; {}) | {:.1} | {} | {} | {} |\n",
            o.case.scene.name(),
            filter_name(o.case.filter),
            mode_name(o.case.mode),
            c.coverage_mismatch,
            c.coverage_mismatch_unexcused,
            c.identical_pct,
            m(c.max_abs),
            m(c.max_abs_unexcused),
            mc,
            c.psnr,
            uv.0,
            uv.1,
            span,
        ));
    }
    s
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
