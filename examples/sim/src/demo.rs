//! `fixel-sim demo`: the demo pictures.
//!
//! Every picture is drawn the way firmware draws: 320 x 240 Rgb565 with a
//! `u16` depth buffer, through the core's `draw`, flushed with
//! `Framebuffer::flush_to` into an embedded-graphics-simulator
//! `SimulatorDisplay` (a real `DrawTarget`), which then gives the PNG. The
//! render time printed is the best of three runs of the whole frame
//! (clear, draw, flush), in this build's profile.

use std::f32::consts::PI;
use std::path::Path;
use std::time::Instant;

use embedded_graphics::draw_target::DrawTargetExt;
use embedded_graphics::mono_font::MonoTextStyleBuilder;
use embedded_graphics::mono_font::ascii::FONT_6X10;
use embedded_graphics::prelude::*;
use embedded_graphics::text::{Baseline, Text};
use embedded_graphics_core::pixelcolor::{Rgb565, Rgb888};
use embedded_graphics_simulator::{OutputSettings, SimulatorDisplay};
use fixel::material::{
    Bilinear, Hermite, Marble, NOISE_16, Nearest, NoiseShader, Sampler, SmoothStripes, SphereMap,
    Stripes, Texture, Textured, ValueNoise, Volume, Wrap,
};
use fixel::{
    Camera, Cull, DrawOptions, Framebuffer, Interp, Mat4, Mesh, MeshBuf, Perspective, Stats, draw,
};
use image::codecs::gif::{GifEncoder, Repeat};
use image::{Delay, Frame, RgbaImage};

use crate::cli::DemoArgs;
use crate::error::{CliError, Result, say};
use crate::files;
use crate::frame::{FrameSpec, draw_frame};
use crate::textures::{self, Table};

/// Width of the pictures.
pub const W: usize = 320;
/// Height of the pictures.
pub const H: usize = 240;
/// Size of the GIF.
const GIF_W: usize = 240;
const GIF_H: usize = 180;
/// Frames of the GIF (one turn).
const GIF_FRAMES: usize = 36;

type Sphere = MeshBuf<{ 49 * 25 }, { 2 * 48 * 24 }>;

/// Runs `demo`.
pub fn run(a: &DemoArgs) -> Result<()> {
    std::fs::create_dir_all(&a.out)
        .map_err(|e| CliError::file(&a.out, format!("cannot create the directory: {e}")))?;
    let assets = Assets::new()?;
    let started = Instant::now();

    let (d, s, ms) = picture(W, H, Rgb565::new(2, 4, 6), |fb| assets.cube(fb, W, H, 0.6))?;
    save(&a.out, "cube.png", &d, &s, ms)?;
    let (d, s, ms) = picture(W, H, Rgb565::new(16, 40, 28), |fb| assets.floor(fb))?;
    save(&a.out, "floor.png", &d, &s, ms)?;
    let (d, s, ms) = picture(W, H, Rgb565::BLACK, |fb| assets.globe(fb))?;
    save(&a.out, "globe.png", &d, &s, ms)?;
    let (d, s, ms) = picture(W, H, Rgb565::new(4, 8, 4), |fb| assets.stripes(fb))?;
    save(&a.out, "stripes.png", &d, &s, ms)?;
    let (d, s, ms) = picture(W, H, Rgb565::new(6, 4, 10), |fb| assets.noise(fb))?;
    save(&a.out, "noise.png", &d, &s, ms)?;
    let (d, s, ms) = assets.comparison()?;
    save(&a.out, "affine_vs_perspective.png", &d, &s, ms)?;
    let (d, s, ms) = assets.filters()?;
    save(&a.out, "filters.png", &d, &s, ms)?;
    assets.gif(&a.out.join("cube.gif"))?;
    say(format!(
        "demo done in {:.2} s",
        started.elapsed().as_secs_f64()
    ))?;
    Ok(())
}

/// Draws one picture `w x h` (full frame, depth on) three times and keeps
/// the last, with the best time in milliseconds.
fn picture(
    w: usize,
    h: usize,
    clear: Rgb565,
    mut scene: impl FnMut(&mut Framebuffer<'_, Rgb565>) -> Stats,
) -> Result<(SimulatorDisplay<Rgb565>, Stats, f64)> {
    let mut display = SimulatorDisplay::with_default_color(Size::new(w as u32, h as u32), clear);
    let spec = FrameSpec {
        width: w,
        height: h,
        band: h,
        depth: true,
        clear,
    };
    let mut best = f64::INFINITY;
    let mut stats = Stats::default();
    for _ in 0..3 {
        let t = Instant::now();
        stats = draw_frame(&mut display, &spec, &mut scene)?;
        best = best.min(t.elapsed().as_secs_f64() * 1e3);
    }
    Ok((display, stats, best))
}

/// Writes `display` as `dir/name` and prints the line for it.
fn save(
    dir: &Path,
    name: &str,
    display: &SimulatorDisplay<Rgb565>,
    s: &Stats,
    ms: f64,
) -> Result<()> {
    let path = dir.join(name);
    let img = display.to_rgb_output_image(&OutputSettings::default());
    let size = display.size();
    files::write_png(
        &path,
        size.width,
        size.height,
        img.as_image_buffer().as_raw(),
    )?;
    say(format!(
        "wrote {:<36} {}x{}  {:>5} triangles  {:>6} pixels  render {ms:7.2} ms",
        path.display(),
        size.width,
        size.height,
        s.triangles,
        s.pixels
    ))?;
    Ok(())
}

/// Everything the scenes share: meshes and textures, built once.
struct Assets {
    cube: MeshBuf<24, 12>,
    sphere: Box<Sphere>,
    floor: Box<MeshBuf<{ 33 * 33 }, { 2 * 32 * 32 }>>,
    atlas: Table,
    tile: Table,
    globe: Table,
    checker: Table,
}

fn core_err(what: &str) -> impl Fn(fixel::Error) -> CliError + '_ {
    move |e| CliError::new(format!("demo {what}: {e}"))
}

/// The view-projection of a camera at `eye` looking at `target` (y up,
/// near plane 0.1).
fn camera(eye: [f32; 3], target: [f32; 3], fovy: f32, aspect: f32, far: f32) -> Result<Mat4> {
    let lens = Perspective {
        fovy_deg: fovy,
        aspect,
        near: 0.1,
        far,
    };
    Camera::new(eye, target, [0.0, 1.0, 0.0], lens)
        .map(|c| c.view_projection())
        .map_err(core_err("camera"))
}

const BACK: DrawOptions = DrawOptions::new(Interp::Perspective, Cull::Back);

impl Assets {
    fn new() -> Result<Assets> {
        let mut cube = MeshBuf::<24, 12>::cube().map_err(core_err("cube"))?;
        // Face k shows atlas column k.
        for (i, uv) in cube.uvs.iter_mut().enumerate() {
            uv[0] = ((i / 4) as f32 + uv[0]) / 6.0;
        }
        let mut sphere = Box::new(Sphere::new());
        sphere
            .add_uv_sphere(48, 24, [1.0, 1.0])
            .map_err(core_err("sphere"))?;
        let mut floor = Box::new(MeshBuf::new());
        floor
            .add_grid(
                32,
                32,
                [-160.0, -160.0],
                [160.0, 160.0],
                0.0,
                [160.0, 160.0],
            )
            .map_err(core_err("floor"))?;
        Ok(Assets {
            cube,
            sphere,
            floor,
            atlas: textures::cube_atlas(),
            tile: textures::floor_tile(),
            globe: textures::globe(256, 128),
            checker: textures::checker(64, 2, Rgb888::new(240, 240, 240), Rgb888::new(200, 40, 40)),
        })
    }

    fn texture<'a>(&self, t: &'a Table) -> Result<Texture<'a, Rgb565>> {
        Texture::new(&t.texels, t.width, t.height).map_err(core_err("texture"))
    }

    /// The textured cube turned by `angle` about y (tilted towards the viewer).
    fn cube(&self, fb: &mut Framebuffer<'_, Rgb565>, w: usize, h: usize, angle: f32) -> Stats {
        let (Ok(mesh), Ok(tex), Ok(vp)) = (
            self.cube.mesh(),
            self.texture(&self.atlas),
            camera([0.0, 0.0, 5.0], [0.0; 3], 45.0, w as f32 / h as f32, 50.0),
        ) else {
            return Stats::default();
        };
        let sampler = Sampler::new(tex).wrap(Wrap::Clamp, Wrap::Clamp);
        let shader = Textured::<_, Bilinear, Rgb565>::new(sampler);
        let model = Mat4::rotate_x(0.45).mul(&Mat4::rotate_y(angle));
        draw(fb, &mesh, &vp.mul(&model), &shader, &BACK)
    }

    /// A checker floor to the horizon with the cube standing on it.
    fn floor(&self, fb: &mut Framebuffer<'_, Rgb565>) -> Stats {
        let (Ok(floor), Ok(cube), Ok(tile), Ok(atlas), Ok(vp)) = (
            self.floor.mesh(),
            self.cube.mesh(),
            self.texture(&self.tile),
            self.texture(&self.atlas),
            camera(
                [0.0, 1.6, 4.0],
                [0.0, 0.9, -6.0],
                60.0,
                W as f32 / H as f32,
                300.0,
            ),
        ) else {
            return Stats::default();
        };
        let floor_shader = Textured::<_, Bilinear, Rgb565>::new(Sampler::new(tile));
        let mut s = draw(fb, &floor, &vp, &floor_shader, &BACK);
        let cube_shader = Textured::<_, Bilinear, Rgb565>::new(
            Sampler::new(atlas).wrap(Wrap::Clamp, Wrap::Clamp),
        );
        let model = Mat4::translate([0.6, 1.0, -3.0]).mul(&Mat4::rotate_y(0.5));
        s += draw(fb, &cube, &vp.mul(&model), &cube_shader, &BACK);
        s
    }

    /// The sphere-mapped globe, axis tilted.
    fn globe(&self, fb: &mut Framebuffer<'_, Rgb565>) -> Stats {
        let (Ok(mesh), Ok(tex), Ok(vp)) = (
            self.sphere.mesh(),
            self.texture(&self.globe),
            camera([0.0, 0.0, 3.0], [0.0; 3], 50.0, W as f32 / H as f32, 50.0),
        ) else {
            return Stats::default();
        };
        let sampler = Sampler::new(tex).wrap(Wrap::Repeat, Wrap::Clamp);
        let shader = SphereMap::<_, Bilinear, Rgb565>::new(sampler);
        let model = Mat4::rotate_z(0.41) * Mat4::rotate_y(2.2);
        draw(fb, &mesh, &vp.mul(&model), &shader, &BACK)
    }

    /// Solid stripes (notes 11.1): hard stripes on a sphere, smooth stripes
    /// on a cube, marble (noise-perturbed stripes) on a sphere.
    fn stripes(&self, fb: &mut Framebuffer<'_, Rgb565>) -> Stats {
        let (Ok(sphere), Ok(cube), Ok(vp), Ok(vol)) = (
            self.sphere.mesh(),
            self.cube.mesh(),
            camera([0.0, 1.5, 6.5], [0.0; 3], 45.0, W as f32 / H as f32, 50.0),
            Volume::new(&NOISE_16[..], 16, 16, 16),
        ) else {
            return Stats::default();
        };
        let mut s = Stats::default();
        let at = |x: f32, m: Mat4| vp.mul(&Mat4::translate([x, 0.0, 0.0])).mul(&m);
        let scale = Mat4::scale([0.95; 3]);
        if let Ok(hard) = Stripes::<Rgb565>::new(
            [1.0, 0.6, 0.2],
            0.18,
            Rgb565::new(31, 50, 0),
            Rgb565::new(4, 10, 20),
        ) {
            s += draw(fb, &sphere, &at(-2.3, scale), &hard, &BACK);
        }
        if let Ok(smooth) = SmoothStripes::<Rgb565>::new(
            [0.2, 1.0, 0.4],
            0.3,
            Rgb888::new(250, 240, 220),
            Rgb888::new(30, 120, 200),
        ) {
            let m = scale.mul(&Mat4::rotate_x(0.5)).mul(&Mat4::rotate_y(0.7));
            s += draw(
                fb,
                &cube,
                &at(0.0, Mat4::scale([0.7; 3]).mul(&m)),
                &smooth,
                &BACK,
            );
        }
        let noise = ValueNoise::new(vol).transform([0.35; 3], [0.1, 0.2, 0.3]);
        if let Ok(marble) = noise.and_then(|n| {
            Marble::<Rgb565>::new(
                [1.0, 0.3, 0.1],
                0.25,
                1.6,
                n,
                Rgb888::new(40, 30, 25),
                Rgb888::new(240, 235, 225),
            )
        }) {
            s += draw(fb, &sphere, &at(2.3, scale), &marble, &BACK);
        }
        s
    }

    /// Value noise as a solid texture: a coarse sphere and a fine cube.
    fn noise(&self, fb: &mut Framebuffer<'_, Rgb565>) -> Stats {
        let (Ok(sphere), Ok(cube), Ok(vp), Ok(vol)) = (
            self.sphere.mesh(),
            self.cube.mesh(),
            camera([0.0, 1.0, 5.5], [0.0; 3], 45.0, W as f32 / H as f32, 50.0),
            Volume::new(&NOISE_16[..], 16, 16, 16),
        ) else {
            return Stats::default();
        };
        let mut s = Stats::default();
        if let Ok(coarse) = ValueNoise::new(vol).transform([0.25; 3], [0.5; 3]) {
            let m = vp.mul(&Mat4::translate([-1.3, 0.0, 0.0]));
            s += draw(fb, &sphere, &m, &NoiseShader::<Rgb565>::new(coarse), &BACK);
        }
        if let Ok(fine) = ValueNoise::new(vol).transform([0.6; 3], [0.0; 3]) {
            let m = vp
                .mul(&Mat4::translate([1.4, 0.0, 0.0]))
                .mul(&Mat4::scale([0.75; 3]))
                .mul(&Mat4::rotate_x(0.5))
                .mul(&Mat4::rotate_y(0.6));
            s += draw(fb, &cube, &m, &NoiseShader::<Rgb565>::new(fine), &BACK);
        }
        s
    }

    /// Notes 11.4: a checker plane of two triangles receding, screen-space
    /// (affine) on the left, perspective-correct on the right, labelled.
    fn comparison(&self) -> Result<(SimulatorDisplay<Rgb565>, Stats, f64)> {
        const POS: [[f32; 3]; 4] = [
            [-2.0, -1.0, 0.0],
            [2.0, -1.0, 0.0],
            [2.0, -1.0, -12.0],
            [-2.0, -1.0, -12.0],
        ];
        const UV: [[f32; 2]; 4] = [[0.0, 0.0], [2.0, 0.0], [2.0, 6.0], [0.0, 6.0]];
        const TRI: [[u16; 3]; 2] = [[0, 1, 2], [0, 2, 3]];
        let mesh = Mesh::new(&POS, &TRI)
            .and_then(|m| m.with_uvs(&UV))
            .map_err(core_err("plane"))?;
        let half = W / 2;
        let vp = camera(
            [0.0, 0.6, 2.2],
            [0.0, -1.0, -5.0],
            60.0,
            half as f32 / H as f32,
            100.0,
        )?;
        let shader =
            Textured::<_, Bilinear, Rgb565>::new(Sampler::new(self.texture(&self.checker)?));
        let clear = Rgb565::new(4, 8, 12);
        let mut display =
            SimulatorDisplay::with_default_color(Size::new(W as u32, H as u32), clear);
        let spec = FrameSpec {
            width: half,
            height: H,
            band: H,
            depth: true,
            clear,
        };
        let mut best = f64::INFINITY;
        let mut stats = Stats::default();
        for _ in 0..3 {
            let t = Instant::now();
            stats = Stats::default();
            for (k, interp) in [Interp::Affine, Interp::Perspective]
                .into_iter()
                .enumerate()
            {
                let opts = DrawOptions::new(interp, Cull::None);
                let mut target = display.translated(Point::new((k * half) as i32, 0));
                stats += draw_frame(&mut target, &spec, |fb| {
                    draw(fb, &mesh, &vp, &shader, &opts)
                })?;
            }
            best = best.min(t.elapsed().as_secs_f64() * 1e3);
        }
        let style = MonoTextStyleBuilder::new()
            .font(&FONT_6X10)
            .text_color(Rgb565::WHITE)
            .background_color(Rgb565::BLACK)
            .build();
        for (x, label) in [
            (4, " affine (screen space) "),
            (half as i32 + 4, " perspective-correct "),
        ] {
            let _ = Text::with_baseline(label, Point::new(x, 4), style, Baseline::Top)
                .draw(&mut display);
        }
        Ok((display, stats, best))
    }

    /// Notes 11.1: a 4 x 4 texture magnified about 24 times on three
    /// screen-facing quads, nearest (constant per tile), bilinear and
    /// Hermite (no Mach bands), side by side.
    fn filters(&self) -> Result<(SimulatorDisplay<Rgb565>, Stats, f64)> {
        const POS: [[f32; 3]; 4] = [
            [-1.0, 1.0, 0.0],
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        const UV: [[f32; 2]; 4] = [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]];
        const TRI: [[u16; 3]; 2] = [[0, 1, 2], [0, 2, 3]];
        let mesh = Mesh::new(&POS, &TRI)
            .and_then(|m| m.with_uvs(&UV))
            .map_err(core_err("quad"))?;
        let third = W / 3;
        let vp = camera(
            [0.0, 0.0, 7.0],
            [0.0, 0.0, 0.0],
            40.0,
            third as f32 / H as f32,
            20.0,
        )?;
        let texels: Vec<Rgb565> = (0..16)
            .map(|i| {
                let (x, y) = (i % 4, i / 4);
                Rgb565::from(Rgb888::new(
                    [20, 240, 60, 200][x],
                    [30, 90, 220, 250][(x + y) % 4],
                    [240, 40, 120, 10][y],
                ))
            })
            .collect();
        let tex = Texture::new(&texels, 4, 4).map_err(core_err("texture"))?;
        let sampler = Sampler::new(tex).wrap(Wrap::Clamp, Wrap::Clamp);
        let clear = Rgb565::new(4, 8, 12);
        let mut display =
            SimulatorDisplay::with_default_color(Size::new(W as u32, H as u32), clear);
        let spec = FrameSpec {
            width: third,
            height: H,
            band: H,
            depth: false,
            clear,
        };
        let opts = DrawOptions::default();
        let mut best = f64::INFINITY;
        let mut stats = Stats::default();
        for _ in 0..3 {
            let t = Instant::now();
            stats = Stats::default();
            for k in 0..3 {
                let mut target = display.translated(Point::new((k * third) as i32, 0));
                stats += draw_frame(&mut target, &spec, |fb| match k {
                    0 => draw(
                        fb,
                        &mesh,
                        &vp,
                        &Textured::<_, Nearest, Rgb565>::new(sampler),
                        &opts,
                    ),
                    1 => draw(
                        fb,
                        &mesh,
                        &vp,
                        &Textured::<_, Bilinear, Rgb565>::new(sampler),
                        &opts,
                    ),
                    _ => draw(
                        fb,
                        &mesh,
                        &vp,
                        &Textured::<_, Hermite, Rgb565>::new(sampler),
                        &opts,
                    ),
                })?;
            }
            best = best.min(t.elapsed().as_secs_f64() * 1e3);
        }
        let style = MonoTextStyleBuilder::new()
            .font(&FONT_6X10)
            .text_color(Rgb565::WHITE)
            .background_color(Rgb565::BLACK)
            .build();
        for (k, label) in [" nearest ", " bilinear ", " Hermite "].iter().enumerate() {
            let x = (k * third) as i32 + 4;
            let _ = Text::with_baseline(label, Point::new(x, 4), style, Baseline::Top)
                .draw(&mut display);
        }
        Ok((display, stats, best))
    }

    /// The spinning cube, one turn, as an animated GIF.
    fn gif(&self, path: &Path) -> Result<()> {
        let clear = Rgb565::new(2, 4, 6);
        let mut frames = Vec::with_capacity(GIF_FRAMES);
        let mut total = 0.0;
        for k in 0..GIF_FRAMES {
            let angle = 2.0 * PI * k as f32 / GIF_FRAMES as f32;
            let (d, _, ms) = picture(GIF_W, GIF_H, clear, |fb| self.cube(fb, GIF_W, GIF_H, angle))?;
            total += ms;
            let rgb = d.to_rgb_output_image(&OutputSettings::default());
            let rgba: Vec<u8> = rgb
                .as_image_buffer()
                .as_raw()
                .chunks_exact(3)
                .flat_map(|p| [p[0], p[1], p[2], 255])
                .collect();
            let img = RgbaImage::from_raw(GIF_W as u32, GIF_H as u32, rgba)
                .ok_or_else(|| CliError::new("demo gif: bad frame size"))?;
            frames.push(Frame::from_parts(
                img,
                0,
                0,
                Delay::from_numer_denom_ms(60, 1),
            ));
        }
        files::write_atomic(path, |w| {
            let mut enc = GifEncoder::new_with_speed(w, 10);
            enc.set_repeat(Repeat::Infinite)
                .map_err(std::io::Error::other)?;
            enc.encode_frames(frames).map_err(std::io::Error::other)
        })?;
        say(format!(
            "wrote {:<36} {GIF_W}x{GIF_H}  {GIF_FRAMES} frames, render {:.2} ms per frame",
            path.display(),
            total / GIF_FRAMES as f64
        ))?;
        Ok(())
    }
}
