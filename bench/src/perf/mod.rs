//! Speed against error: the benchmark scenes (`sphere_floor` of
//! `docs/sphere_floor.md`, a textured cube, a full-screen
//! perspective quad), every mode (filter x interpolation x format) drawn by
//! the core, frame timing, the error of each mode against the float
//! reference ([`error`]) and the peers on the same scene ([`peers`]).
//! Used by the criterion benchmarks (`cargo bench -p fixel-bench`)
//! and the report (`cargo run --release -p fixel-bench --bin report`).

pub mod error;
pub mod peers;

use embedded_graphics_core::pixelcolor::{PixelColor, Rgb565, Rgb888, RgbColor};
use fixel::material::{Bilinear, Filtered, Hermite, Nearest, Texture, Textured, Unfiltered};
use fixel::{
    Cull, DrawOptions, Framebuffer, Interp, Mat4, MeshBuf, Perspective, Shader, Stats, draw,
};
use fixel_scenes::sphere_floor::{HEIGHT, SphereFloor, TEX, TEXTURE, WIDTH};
use std::time::Instant;

pub use fixel_scenes::frame::Filter;

/// Screen width of every benchmark scene.
pub const W: usize = WIDTH;
/// Screen height of every benchmark scene.
pub const H: usize = HEIGHT;

/// A benchmark scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SceneId {
    /// The standard scene, to the bit.
    SphereFloor,
    /// A rotated cube, the 128 x 128 texture once on every face.
    Cube,
    /// A ground quad seen from 2 above at 45 degrees down, filling the screen.
    Quad,
}

impl SceneId {
    /// Every scene.
    pub const ALL: [SceneId; 3] = [SceneId::SphereFloor, SceneId::Cube, SceneId::Quad];

    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            SceneId::SphereFloor => "sphere_floor",
            SceneId::Cube => "cube",
            SceneId::Quad => "quad",
        }
    }
}

/// Every filter.
pub const FILTERS: [Filter; 3] = [Filter::Nearest, Filter::Bilinear, Filter::Hermite];

/// Every interpolation mode, most exact first.
pub const INTERPS: [Interp; 5] = [
    Interp::Perspective,
    Interp::Span8,
    Interp::Span16,
    Interp::Span32,
    Interp::Affine,
];

/// Output colour format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// 16-bit.
    Rgb565,
    /// 24-bit.
    Rgb888,
}

/// Every format.
pub const FORMATS: [Format; 2] = [Format::Rgb565, Format::Rgb888];

/// Short name of a filter.
pub fn filter_name(f: Filter) -> &'static str {
    match f {
        Filter::Nearest => "nearest",
        Filter::Bilinear => "bilinear",
        Filter::Hermite => "hermite",
    }
}

/// Short name of a format.
pub fn format_name(f: Format) -> &'static str {
    match f {
        Format::Rgb565 => "rgb565",
        Format::Rgb888 => "rgb888",
    }
}

/// One mode of one scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Mode {
    /// Scene.
    pub scene: SceneId,
    /// Texture filter.
    pub filter: Filter,
    /// Interpolation.
    pub interp: Interp,
    /// Output format.
    pub format: Format,
}

impl Mode {
    /// `scene/filter/interp/format`.
    pub fn name(&self) -> String {
        format!(
            "{}/{}/{}/{}",
            self.scene.name(),
            filter_name(self.filter),
            self.interp.name(),
            format_name(self.format)
        )
    }
}

/// Every mode of every scene: scene x filter x interpolation x format.
pub fn all_modes() -> Vec<Mode> {
    let mut v = Vec::new();
    for scene in SceneId::ALL {
        for filter in FILTERS {
            for interp in INTERPS {
                for format in FORMATS {
                    v.push(Mode {
                        scene,
                        filter,
                        interp,
                        format,
                    });
                }
            }
        }
    }
    v
}

/// One draw call of a scene: owned mesh tables and the transform the core gets.
#[derive(Debug, Clone)]
pub struct DrawData {
    /// Object-space positions.
    pub positions: Vec<[f32; 3]>,
    /// Texture coordinates.
    pub uvs: Vec<[f32; 2]>,
    /// Index triples (counter-clockwise front faces).
    pub triangles: Vec<[u16; 3]>,
    /// Object to world.
    pub model: Mat4,
    /// Projection * view * model, multiplied in `f32` (what `draw` gets).
    pub mvp: Mat4,
}

impl DrawData {
    fn from_buf<const V: usize, const T: usize>(m: &MeshBuf<V, T>, vp: &Mat4, model: Mat4) -> Self {
        DrawData {
            positions: m.positions.to_vec(),
            uvs: m.uvs.to_vec(),
            triangles: m.triangles.to_vec(),
            model,
            mvp: vp.mul(&model),
        }
    }

    /// The tables as a core mesh.
    pub fn mesh(&self) -> fixel::Mesh<'_> {
        fixel::Mesh::new(&self.positions, &self.triangles)
            .and_then(|m| m.with_uvs(&self.uvs))
            .expect("valid benchmark mesh")
    }
}

/// A benchmark scene: 320 x 240, depth buffer on, back faces culled, the
/// 128 x 128 Rgb565 texture of `sphere_floor` (repeat wrap), draws in order.
#[derive(Debug, Clone)]
pub struct PerfScene {
    /// Which scene.
    pub id: SceneId,
    /// Projection * view.
    pub view_projection: Mat4,
    /// Draw calls in order.
    pub draws: Vec<DrawData>,
}

/// The benchmark screen's camera (60 degrees, the screen's aspect).
fn camera(eye: [f32; 3], target: [f32; 3], near: f32, far: f32) -> Mat4 {
    let lens = Perspective {
        fovy_deg: 60.0,
        aspect: W as f32 / H as f32,
        near,
        far,
    };
    fixel_host_tests::core_frame::camera(eye, target, lens)
}

impl PerfScene {
    /// Builds a scene.
    pub fn new(id: SceneId) -> Self {
        match id {
            SceneId::SphereFloor => {
                let sf = SphereFloor::new();
                let vp = sf.view_projection;
                PerfScene {
                    id,
                    view_projection: vp,
                    draws: vec![
                        DrawData::from_buf(&sf.floor, &vp, Mat4::IDENTITY),
                        DrawData::from_buf(&sf.sphere, &vp, sf.sphere_model),
                    ],
                }
            }
            SceneId::Cube => {
                let vp = camera([0.0, 0.0, 3.6], [0.0; 3], 0.5, 20.0);
                let cube = MeshBuf::<24, 12>::cube().expect("cube");
                let model = Mat4::rotate_y(0.7).mul(&Mat4::rotate_x(0.45));
                PerfScene {
                    id,
                    view_projection: vp,
                    draws: vec![DrawData::from_buf(&cube, &vp, model)],
                }
            }
            SceneId::Quad => {
                let vp = camera([0.0, 2.0, 0.0], [0.0, 0.0, -2.0], 0.5, 100.0);
                let mut q = MeshBuf::<4, 2>::new();
                // Ground y = 0 over x in [-20, 20], z in [-20, 2], uv = (x, z) / 2.
                let corners = [[-20.0, 2.0], [20.0, 2.0], [20.0, -20.0], [-20.0, -20.0]];
                for [x, z] in corners {
                    q.push_vertex([x, 0.0, z], [x / 2.0, z / 2.0])
                        .expect("vertex");
                }
                // Counter-clockwise seen from above.
                q.push_triangle([0, 1, 2]).expect("triangle");
                q.push_triangle([0, 2, 3]).expect("triangle");
                PerfScene {
                    id,
                    view_projection: vp,
                    draws: vec![DrawData::from_buf(&q, &vp, Mat4::IDENTITY)],
                }
            }
        }
    }

    /// Draws every call with `shader` into `fb` (which the caller has cleared).
    pub fn draw_with<S: Shader<N>, const N: usize>(
        &self,
        fb: &mut Framebuffer<'_, S::Color>,
        shader: &S,
        interp: Interp,
    ) -> Stats {
        let opts = DrawOptions::new(interp, Cull::Back);
        let mut stats = Stats::default();
        for d in &self.draws {
            stats += draw(fb, &d.mesh(), &d.mvp, shader, &opts);
        }
        stats
    }
}

/// The benchmark texture.
pub fn texture() -> Texture<'static, Rgb565> {
    Texture::new(&TEXTURE[..], TEX, TEX).expect("texture")
}

/// Draws `scene` with `filter` and `interp` into an Rgb565 target, with
/// the shaders the firmware uses: [`Unfiltered`] (the texel itself) and
/// [`Filtered`] (the filter in Rgb565's own channels).
pub fn draw565(
    scene: &PerfScene,
    filter: Filter,
    interp: Interp,
    fb: &mut Framebuffer<'_, Rgb565>,
) -> Stats {
    let s = texture().into();
    match filter {
        Filter::Nearest => scene.draw_with(fb, &Unfiltered::new(s), interp),
        Filter::Bilinear => scene.draw_with(fb, &Filtered::<_, Bilinear>::new(s), interp),
        Filter::Hermite => scene.draw_with(fb, &Filtered::<_, Hermite>::new(s), interp),
    }
}

/// Draws `scene` with `filter` and `interp` into an Rgb888 target.
pub fn draw888(
    scene: &PerfScene,
    filter: Filter,
    interp: Interp,
    fb: &mut Framebuffer<'_, Rgb888>,
) -> Stats {
    let s = texture().into();
    match filter {
        Filter::Nearest => scene.draw_with(fb, &Textured::<_, Nearest, Rgb888>::new(s), interp),
        Filter::Bilinear => scene.draw_with(fb, &Textured::<_, Bilinear, Rgb888>::new(s), interp),
        Filter::Hermite => scene.draw_with(fb, &Textured::<_, Hermite, Rgb888>::new(s), interp),
    }
}

/// Colour and depth buffers of one format, reused frame after frame.
#[derive(Debug, Clone)]
pub struct Buffers<C> {
    /// Pixels, row-major.
    pub pixels: Vec<C>,
    /// Depth.
    pub depth: Vec<u16>,
}

impl<C: PixelColor + RgbColor> Buffers<C> {
    /// Black, far.
    pub fn new() -> Self {
        Buffers {
            pixels: vec![C::BLACK; W * H],
            depth: vec![fixel::DEPTH_FAR; W * H],
        }
    }

    /// Clears (black, far) and draws one frame with `f`; returns the draw's
    /// statistics and the nanoseconds of the clear and of the draw.
    pub fn frame(&mut self, f: impl FnOnce(&mut Framebuffer<'_, C>) -> Stats) -> (Stats, u64, u64) {
        let mut fb = Framebuffer::new(&mut self.pixels, W, H, W)
            .and_then(|fb| fb.with_depth(&mut self.depth))
            .expect("framebuffer");
        let t0 = Instant::now();
        fb.clear(C::BLACK);
        let t1 = Instant::now();
        let stats = f(&mut fb);
        let t2 = Instant::now();
        (stats, nanos(t1 - t0), nanos(t2 - t1))
    }

    /// Pixels whose depth is not the far value.
    pub fn covered(&self) -> usize {
        self.depth
            .iter()
            .filter(|&&d| d != fixel::DEPTH_FAR)
            .count()
    }
}

impl<C: PixelColor + RgbColor> Default for Buffers<C> {
    fn default() -> Self {
        Self::new()
    }
}

fn nanos(d: std::time::Duration) -> u64 {
    u64::try_from(d.as_nanos()).unwrap_or(u64::MAX)
}

/// A mode ready to draw frame after frame (for benchmarks and timing).
#[derive(Debug, Clone)]
pub struct Runner {
    /// The mode.
    pub mode: Mode,
    scene: PerfScene,
    b565: Buffers<Rgb565>,
    b888: Buffers<Rgb888>,
}

impl Runner {
    /// Builds the scene and buffers of `mode`.
    pub fn new(mode: Mode) -> Self {
        Runner {
            mode,
            scene: PerfScene::new(mode.scene),
            b565: Buffers::new(),
            b888: Buffers::new(),
        }
    }

    /// Clears and draws one frame: (stats, clear ns, draw ns).
    pub fn frame(&mut self) -> (Stats, u64, u64) {
        let Mode { filter, interp, .. } = self.mode;
        let scene = &self.scene;
        match self.mode.format {
            Format::Rgb565 => self.b565.frame(|fb| draw565(scene, filter, interp, fb)),
            Format::Rgb888 => self.b888.frame(|fb| draw888(scene, filter, interp, fb)),
        }
    }

    /// Covered pixels of the last frame.
    pub fn covered(&self) -> usize {
        match self.mode.format {
            Format::Rgb565 => self.b565.covered(),
            Format::Rgb888 => self.b888.covered(),
        }
    }

    /// The last frame as 8-bit RGB (Rgb565 widened as embedded-graphics does).
    pub fn rgb(&self) -> Vec<[u8; 3]> {
        match self.mode.format {
            Format::Rgb565 => self.b565.pixels.iter().map(|&c| rgb8(c)).collect(),
            Format::Rgb888 => self
                .b888
                .pixels
                .iter()
                .map(|c| [c.r(), c.g(), c.b()])
                .collect(),
        }
    }

    /// Covered mask of the last frame.
    pub fn coverage(&self) -> Vec<bool> {
        let d = match self.mode.format {
            Format::Rgb565 => &self.b565.depth,
            Format::Rgb888 => &self.b888.depth,
        };
        d.iter().map(|&d| d != fixel::DEPTH_FAR).collect()
    }
}

/// An Rgb565 colour widened to 8 bits per channel (embedded-graphics' conversion).
pub fn rgb8(c: Rgb565) -> [u8; 3] {
    let c = Rgb888::from(c);
    [c.r(), c.g(), c.b()]
}

/// Timing of a mode over several frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Frames timed (after one warm-up frame).
    pub frames: usize,
    /// Median draw time per frame (render only), ns.
    pub draw_ns: f64,
    /// Median clear time per frame, ns.
    pub clear_ns: f64,
    /// Covered pixels of the frame.
    pub covered: usize,
}

impl Timing {
    /// Median draw ns per covered pixel.
    pub fn ns_per_px(&self) -> f64 {
        self.draw_ns / self.covered.max(1) as f64
    }
}

/// Median of `v` (sorted in place); 0 when empty.
pub fn median(v: &mut [u64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_unstable();
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2] as f64
    } else {
        (v[n / 2 - 1] as f64 + v[n / 2] as f64) / 2.0
    }
}

/// Times `frames` frames of `frame` (clear ns, draw ns, covered) after one warm-up.
pub fn time_frames(frames: usize, mut frame: impl FnMut() -> (u64, u64, usize)) -> Timing {
    let (_, _, covered) = frame();
    let mut clear = Vec::with_capacity(frames);
    let mut drawn = Vec::with_capacity(frames);
    for _ in 0..frames {
        let (c, d, _) = frame();
        clear.push(c);
        drawn.push(d);
    }
    Timing {
        frames,
        draw_ns: median(&mut drawn),
        clear_ns: median(&mut clear),
        covered,
    }
}

/// Times `frames` frames of a core mode.
pub fn time_mode(mode: Mode, frames: usize) -> Timing {
    let mut r = Runner::new(mode);
    time_frames(frames, || {
        let (_, c, d) = r.frame();
        (c, d, 0)
    })
    .with_covered(r.covered())
}

impl Timing {
    fn with_covered(mut self, covered: usize) -> Self {
        self.covered = covered;
        self
    }
}
