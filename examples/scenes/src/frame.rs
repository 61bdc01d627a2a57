//! The scene list shared by `fixel-sim crc` and the firmware: each scene is
//! geometry plus a material plus an interpolation mode, drawn at 320 x 240
//! Rgb565 with a `u16` depth buffer, full frame or band by band.

use crate::sphere_floor::{self, SceneBins, SceneCaches, SphereFloor, TEX, TEXTURE};
use embedded_graphics_core::pixelcolor::{IntoStorage, Rgb565};
use fixel::material::{Bilinear, Filtered, Hermite, Texture, Unfiltered};
use fixel::mode::{FloatVertices, IntVertices};
use fixel::{Framebuffer, Interp, Stats};

/// Screen width of every scene.
pub const WIDTH: usize = sphere_floor::WIDTH;
/// Screen height of every scene.
pub const HEIGHT: usize = sphere_floor::HEIGHT;

/// Texture filter of a scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Filter {
    /// Nearest texel.
    Nearest,
    /// Bilinear.
    Bilinear,
    /// Hermite-smoothed bilinear.
    Hermite,
}

/// One built-in scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Scene {
    /// Printed name.
    pub name: &'static str,
    /// Filter.
    pub filter: Filter,
    /// Interpolation mode.
    pub interp: Interp,
    /// The vertex stage in integers ([`IntVertices`]) rather than `f32`.
    pub int: bool,
}

impl Scene {
    /// Its printed name.
    pub fn name(&self) -> &'static str {
        self.name
    }
}

const fn sf(name: &'static str, filter: Filter, interp: Interp) -> Scene {
    Scene {
        name,
        filter,
        interp,
        int: false,
    }
}

/// [`sf`] with the integer vertex stage.
const fn sf_int(name: &'static str, filter: Filter, interp: Interp) -> Scene {
    Scene {
        int: true,
        ..sf(name, filter, interp)
    }
}

/// Every scene, in the order the firmware and `fixel-sim crc` print them.
pub const SCENES: &[Scene] = &[
    sf("sphere_floor", Filter::Nearest, Interp::Perspective),
    sf(
        "sphere_floor_nearest_span16",
        Filter::Nearest,
        Interp::Span16,
    ),
    sf("sphere_floor_nearest_span8", Filter::Nearest, Interp::Span8),
    sf(
        "sphere_floor_nearest_affine",
        Filter::Nearest,
        Interp::Affine,
    ),
    sf(
        "sphere_floor_bilinear",
        Filter::Bilinear,
        Interp::Perspective,
    ),
    sf(
        "sphere_floor_bilinear_span16",
        Filter::Bilinear,
        Interp::Span16,
    ),
    sf(
        "sphere_floor_hermite_span16",
        Filter::Hermite,
        Interp::Span16,
    ),
    sf_int("sphere_floor_int", Filter::Nearest, Interp::Perspective),
    sf_int(
        "sphere_floor_nearest_span16_int",
        Filter::Nearest,
        Interp::Span16,
    ),
    sf_int(
        "sphere_floor_bilinear_span16_int",
        Filter::Bilinear,
        Interp::Span16,
    ),
];

/// Looks a scene up by name.
pub fn find(name: &str) -> Option<Scene> {
    SCENES.iter().copied().find(|s| s.name == name)
}

/// Raw Rgb565 bits of a pixel (what the CRC is taken over, little-endian).
#[inline]
pub fn raw(c: Rgb565) -> u16 {
    c.into_storage()
}

/// The geometry of all scenes, built once.
#[derive(Debug, Clone, Default)]
pub struct Scenes {
    sphere_floor: SphereFloor,
}

impl Scenes {
    /// Builds every mesh.
    pub fn new() -> Scenes {
        Scenes {
            sphere_floor: SphereFloor::new(),
        }
    }

    /// Draws `scene` into `fb` (a whole screen or one band), which the caller
    /// has cleared.
    pub fn draw(&self, scene: Scene, fb: &mut Framebuffer<'_, Rgb565>) -> Stats {
        self.draw_with(scene, fb, None)
    }

    /// Bins the triangles of `scene` (its vertex path) for bands of
    /// `band_rows` rows, its vertices into `caches` for the bands' draws.
    pub fn bin<'s>(
        &self,
        scene: Scene,
        storage: &'s mut [u16],
        caches: &mut SceneCaches,
        band_rows: usize,
    ) -> Result<SceneBins<'s, '_>, fixel::Error> {
        if scene.int {
            self.sphere_floor
                .bin::<IntVertices>(storage, caches, band_rows)
        } else {
            self.sphere_floor
                .bin::<FloatVertices>(storage, caches, band_rows)
        }
    }

    /// Draws the band `fb` covers, walking only the triangles `bins` lists
    /// for it, with the vertices the binning left in `caches`.
    pub fn draw_band(
        &self,
        scene: Scene,
        fb: &mut Framebuffer<'_, Rgb565>,
        bins: &SceneBins<'_, '_>,
        caches: &mut SceneCaches,
    ) -> Stats {
        self.draw_with(scene, fb, Some((bins, caches)))
    }

    fn draw_with(
        &self,
        scene: Scene,
        fb: &mut Framebuffer<'_, Rgb565>,
        mut bins: Option<(&SceneBins<'_, '_>, &mut SceneCaches)>,
    ) -> Stats {
        let Ok(tex) = Texture::new(&TEXTURE[..], TEX, TEX) else {
            return Stats::default();
        };
        let sf = &self.sphere_floor;
        let i = scene.interp;
        macro_rules! go {
            ($shader:expr) => {
                match (&mut bins, scene.int) {
                    (Some((b, c)), false) => {
                        sf.draw_band::<_, _, FloatVertices>(fb, &$shader, i, b, c)
                    }
                    (Some((b, c)), true) => {
                        sf.draw_band::<_, _, IntVertices>(fb, &$shader, i, b, c)
                    }
                    (None, false) => sf.draw::<_, _, FloatVertices>(fb, &$shader, i),
                    (None, true) => sf.draw::<_, _, IntVertices>(fb, &$shader, i),
                }
            };
        }
        match scene.filter {
            Filter::Nearest => go!(Unfiltered::new(tex.into())),
            Filter::Bilinear => go!(Filtered::<_, Bilinear>::new(tex.into())),
            Filter::Hermite => go!(Filtered::<_, Hermite>::new(tex.into())),
        }
    }
}

/// CRC, covered pixels of a finished frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameSummary {
    /// CRC-32 of the frame's Rgb565 pixels, little-endian, row by row.
    pub crc: u32,
    /// Pixels whose depth is nearer than the far value.
    pub covered: u32,
}

/// Folds one band (or a whole frame) of pixels and depth into a running summary.
#[derive(Debug, Clone, Copy, Default)]
pub struct Summary {
    crc: crate::Crc32,
    covered: u32,
}

impl Summary {
    /// Nothing yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds rows of pixels and their depths (in screen order).
    pub fn add(&mut self, pixels: &[Rgb565], depth: &[u16]) {
        self.crc.update_u16(pixels.iter().map(|&c| raw(c)));
        self.covered += depth.iter().filter(|&&d| d != fixel::DEPTH_FAR).count() as u32;
    }

    /// The result.
    pub fn finish(&self) -> FrameSummary {
        FrameSummary {
            crc: self.crc.finish(),
            covered: self.covered,
        }
    }
}
