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
use fixel::material::{Bilinear, Hermite, Sampler, Texel, Texture, Textured, Unfiltered, Wrap};
use fixel::target::MAX_SCREEN;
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
    let image = files::load_texture(&a.texture)?;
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
    let (w, h) = (image.width() as usize, image.height() as usize);
    let rgb: Vec<Rgb888> = image
        .pixels()
        .map(|p| Rgb888::new(p.0[0], p.0[1], p.0[2]))
        .collect();
    let start = Instant::now();
    let (stats, png) = match a.format {
        FormatArg::Rgb888 => with_texture(a, &mesh, &mvp, &rgb, w, h)?,
        FormatArg::Rgb565 => {
            let t: Vec<Rgb565> = rgb.iter().map(|&c| Rgb565::from(c)).collect();
            with_texture(a, &mesh, &mvp, &t, w, h)?
        }
    };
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
    Ok(())
}

/// Builds the texture and the shader of `--filter` in texel type `C`, draws,
/// and returns the statistics and the frame as 8-bit RGB bytes.
fn with_texture<C>(
    a: &RenderArgs,
    mesh: &Mesh<'_>,
    mvp: &Mat4,
    texels: &[C],
    w: usize,
    h: usize,
) -> Result<(Stats, Vec<u8>)>
where
    C: Texel + RgbColor + From<Rgb888> + Into<Rgb888>,
{
    let texture =
        Texture::new(texels, w, h).map_err(|e| CliError::file(&a.texture, format!("{e}")))?;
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
    let opts = DrawOptions {
        interp: a.interp.interp(),
        cull: match a.cull {
            CullArg::None => Cull::None,
            CullArg::Back => Cull::Back,
        },
    };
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
