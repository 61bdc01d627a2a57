//! `fixel-sim render`: one textured OBJ mesh with OpenGL's semantics.
//!
//! Projection gluPerspective(fovy, W/H, near, far), view gluLookAt(eye,
//! target, up), model identity, viewport (0, 0, W, H), black background,
//! colour = texel colour, depth test less-than, `--cull back` skips faces
//! clockwise in the y-up window. The frame goes band by band through a
//! `SimulatorDisplay` (a real `DrawTarget`) into the PNG, row 0 the top.

use std::time::Instant;

use embedded_graphics::prelude::{RgbColor, Size};
use embedded_graphics_core::pixelcolor::{PixelColor, Rgb565, Rgb888};
use embedded_graphics_simulator::{OutputSettings, SimulatorDisplay};
use fixel::MAX_SCREEN;
use fixel::material::{Bilinear, Hermite, Sampler, Texel, Texture, Textured, Unfiltered, Wrap};
use fixel::{Camera, Cull, DrawOptions, Mat4, Mesh, Shader, Stats, draw};

use crate::cli::{CullArg, FilterArg, FormatArg, OnOff, RenderArgs, WrapArg};
use crate::error::{CliError, Result, say};
use crate::files;
use crate::frame::{FrameSpec, draw_frame};
use crate::obj;

/// Runs `render`.
pub fn run(a: &RenderArgs) -> Result<()> {
    check_args(a)?;
    let obj = obj::load(&a.mesh)?;
    let mesh = obj
        .mesh()
        .map_err(|e| CliError::file(&a.mesh, format!("not a drawable mesh: {e}")))?;
    let camera = Camera::look_at_perspective(
        a.eye,
        a.target,
        a.up,
        a.fovy,
        a.width as f32 / a.height as f32,
        a.near,
        a.far,
    )
    .map_err(|e| CliError::flag("--eye/--target/--up", e))?;
    let mvp = camera.view_projection();
    // One copy of the texture: decoded straight into the texel format.
    let rgb888 = |p: [u8; 3]| Rgb888::new(p[0], p[1], p[2]);
    let (start, stats, png);
    match a.format {
        FormatArg::Rgb888 => {
            let t = files::load_texels(&a.texture, rgb888)?;
            start = Instant::now();
            (stats, png) = with_texture(a, &mesh, &mvp, &t)?;
        }
        FormatArg::Rgb565 => {
            let t = files::load_texels(&a.texture, |p| Rgb565::from(rgb888(p)))?;
            start = Instant::now();
            (stats, png) = with_texture(a, &mesh, &mvp, &t)?;
        }
    }
    let ms = start.elapsed().as_secs_f64() * 1e3;
    files::write_png(&a.out, a.width as u32, a.height as u32, &png)?;
    say(format!(
        "wrote {} ({}x{}, {} triangles, {} pixels, {ms:.2} ms)",
        a.out.display(),
        a.width,
        a.height,
        stats.triangles,
        stats.pixels
    ))?;
    Ok(())
}

/// Checks the numeric flags, naming the flag.
fn check_args(a: &RenderArgs) -> Result<()> {
    for (flag, v) in [("--width", a.width), ("--height", a.height)] {
        if v == 0 || v > MAX_SCREEN {
            return Err(CliError::flag(
                flag,
                format!("{v} is outside the supported 1..={MAX_SCREEN} pixels"),
            ));
        }
    }
    if !(a.fovy > 0.0 && a.fovy < 180.0) {
        return Err(CliError::flag(
            "--fovy",
            format!("{} must be between 0 and 180 degrees (exclusive)", a.fovy),
        ));
    }
    if !(a.near > 0.0 && a.near.is_finite()) {
        return Err(CliError::flag(
            "--near",
            format!("{} must be greater than 0", a.near),
        ));
    }
    if !(a.far > a.near && a.far.is_finite()) {
        return Err(CliError::flag(
            "--far",
            format!("{} must be greater than --near {}", a.far, a.near),
        ));
    }
    if a.band == Some(0) {
        return Err(CliError::flag("--band", "must be at least 1 row"));
    }
    check_camera(a.eye, a.target, a.up)
}

/// Names the real cause of a camera the core would refuse (its f32
/// `look_at` needs the squared eye-target distance finite and above
/// 1e-30, and `up` not parallel to the view direction): worked out in
/// f64, so an eye 2e19 away is "too far", not "eye equals target".
fn check_camera(eye: [f32; 3], target: [f32; 3], up: [f32; 3]) -> Result<()> {
    let d: [f64; 3] = std::array::from_fn(|i| f64::from(target[i]) - f64::from(eye[i]));
    let dist2 = d.iter().map(|x| x * x).sum::<f64>();
    // As f32 for messages: 2e19, not 1.9999999961012896e19.
    let dist = dist2.sqrt() as f32;
    if dist2 == 0.0 {
        return Err(CliError::flag("--eye/--target", "eye equals target"));
    }
    if (dist2 as f32) <= 1e-30 {
        return Err(CliError::flag(
            "--eye/--target",
            format!("eye and target are {dist:e} apart: too close (at least 1e-15)"),
        ));
    }
    // The core computes target - eye and its squared length in f32.
    let df: [f32; 3] = std::array::from_fn(|i| target[i] - eye[i]);
    let len2 = df.iter().map(|x| x * x).sum::<f32>();
    if !len2.is_finite() {
        return Err(CliError::flag(
            "--eye/--target",
            format!(
                "eye and target are {dist:e} apart: too far, the squared distance overflows \
                 f32 (keep it under 1e19)"
            ),
        ));
    }
    let u: [f64; 3] = up.map(f64::from);
    let f = d.map(|x| x / dist2.sqrt());
    let c = [
        f[1] * u[2] - f[2] * u[1],
        f[2] * u[0] - f[0] * u[2],
        f[0] * u[1] - f[1] * u[0],
    ];
    let c2 = c.iter().map(|x| x * x).sum::<f64>();
    if u == [0.0; 3] {
        return Err(CliError::flag("--up", "is the zero vector"));
    }
    if (c2 as f32) <= 1e-30 {
        return Err(CliError::flag(
            "--up",
            "is parallel to the view direction (eye to target)",
        ));
    }
    Ok(())
}

/// Builds the texture and the shader of `--filter` in texel type `C`, draws,
/// and returns the statistics and the frame as 8-bit RGB bytes.
fn with_texture<C>(
    a: &RenderArgs,
    mesh: &Mesh<'_>,
    mvp: &Mat4,
    t: &files::Texels<C>,
) -> Result<(Stats, Vec<u8>)>
where
    C: Texel + RgbColor + From<Rgb888> + Into<Rgb888>,
{
    let texture = Texture::new(&t.texels, t.width as usize, t.height as usize)
        .map_err(|e| CliError::file(&a.texture, format!("{e}")))?;
    let wrap = match a.wrap {
        WrapArg::Repeat => Wrap::Repeat,
        WrapArg::Clamp => Wrap::Clamp,
        WrapArg::Mirror => Wrap::Mirror,
    };
    let sampler = Sampler::new(texture).wrap(wrap, wrap);
    match a.filter {
        FilterArg::Nearest => frame(a, mesh, mvp, &Unfiltered::new(sampler)),
        FilterArg::Bilinear => frame(a, mesh, mvp, &Textured::<C, Bilinear, C>::new(sampler)),
        FilterArg::Hermite => frame(a, mesh, mvp, &Textured::<C, Hermite, C>::new(sampler)),
    }
}

/// Draws the frame through a `SimulatorDisplay`.
fn frame<C, S>(a: &RenderArgs, mesh: &Mesh<'_>, mvp: &Mat4, shader: &S) -> Result<(Stats, Vec<u8>)>
where
    C: PixelColor + RgbColor + Into<Rgb888>,
    S: Shader<2, Color = C>,
{
    let opts = DrawOptions::new(
        a.interp.interp(),
        match a.cull {
            CullArg::None => Cull::None,
            CullArg::Back => Cull::Back,
        },
    );
    let spec = FrameSpec {
        width: a.width,
        height: a.height,
        band: a.band.unwrap_or(a.height),
        depth: a.depth == OnOff::On,
        clear: C::BLACK,
    };
    let mut display =
        SimulatorDisplay::with_default_color(Size::new(a.width as u32, a.height as u32), C::BLACK);
    let stats = draw_frame(&mut display, &spec, |fb| draw(fb, mesh, mvp, shader, &opts))?;
    let out = display.to_rgb_output_image(&OutputSettings::default());
    Ok((stats, out.as_image_buffer().into_raw().to_vec()))
}
