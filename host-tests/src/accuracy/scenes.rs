//! The accuracy scenes: geometry, tables, wraps and materials per scene, and
//! the cases (scene, filter, mode) they come in.

use crate::core_frame::Geometry;
use crate::reference::{Filter, RefMaterial, RefTexture, RefVolume, StripeKind, Wrap};
use embedded_graphics_core::pixelcolor::{GrayColor, Rgb565, Rgb888, RgbColor};
use fixel::material;
use fixel::{Cull, Interp, Mat4, MeshBuf, Perspective};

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
    /// The core's vertex stage in integers ([`fixel::mode::IntVertices`]).
    pub int: bool,
}

impl Case {
    /// `scene-filter-mode`, and `-int` on the integer vertex path, for file
    /// names and messages.
    pub fn name(&self) -> String {
        format!(
            "{}-{}-{}{}",
            self.scene.name(),
            filter_name(self.filter),
            self.mode.name(),
            if self.int { "-int" } else { "" }
        )
    }
}

/// Every case: each scene in each of its filters and each mode, on the
/// float vertex path and then on the integer one.
pub fn all_cases() -> Vec<Case> {
    let float = float_cases();
    let int = float.iter().map(|c| Case { int: true, ..*c });
    float.iter().copied().chain(int).collect()
}

/// The cases on the float vertex path.
fn float_cases() -> Vec<Case> {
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
                    int: false,
                });
            }
        }
    }
    out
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

/// A square screen's camera (the accuracy scenes are 1:1).
fn camera(eye: [f32; 3], target: [f32; 3], fovy_deg: f32, near: f32, far: f32) -> Mat4 {
    let lens = Perspective {
        fovy_deg,
        aspect: 1.0,
        near,
        far,
    };
    crate::core_frame::camera(eye, target, lens)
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

pub(super) fn core_wrap(w: Wrap) -> material::Wrap {
    match w {
        Wrap::Repeat => material::Wrap::Repeat,
        Wrap::Clamp => material::Wrap::Clamp,
        Wrap::Mirror => material::Wrap::Mirror,
    }
}

/// Stripe parameters shared by the core and reference materials.
pub(super) const STRIPE_DIR: [f32; 3] = [1.0, 0.4, 0.2];
pub(super) const C0: [u8; 3] = [220, 30, 40];
pub(super) const C1: [u8; 3] = [20, 60, 210];
pub(super) const NOISE_SCALE: [f32; 3] = [0.6, 0.6, 0.6];
pub(super) const NOISE_OFFSET: [f32; 3] = [0.05, 0.1, 0.15];
pub(super) const MARBLE_SCALE: [f32; 3] = [0.9, 0.9, 0.9];
pub(super) const MARBLE_OFFSET: [f32; 3] = [0.1, 0.2, 0.3];

pub(super) fn rgb(c: [u8; 3]) -> Rgb888 {
    Rgb888::new(c[0], c[1], c[2])
}

fn noise_luma() -> Vec<u8> {
    material::NOISE_16.iter().map(|g| g.luma()).collect()
}

pub(super) fn f64s(a: [f32; 3]) -> [f64; 3] {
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
