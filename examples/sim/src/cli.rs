//! The command line (clap derive). Flag names and meanings of `render` are
//! shared with other renderers driven for comparisons: keep them.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

/// Host simulator of fixel: demo pictures, OpenGL-compatible renders,
/// baking models and images to const tables, and the scenes' CRCs.
#[derive(Debug, Parser)]
#[command(name = "fixel-sim", version, about, args_override_self = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The four commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render the demo scenes to PNG files and the spinning cube to a GIF.
    Demo(DemoArgs),
    /// Render one textured OBJ mesh with OpenGL's semantics to a PNG.
    Render(RenderArgs),
    /// Turn a PNG texture and/or an OBJ mesh into Rust source of static tables.
    Bake(BakeArgs),
    /// Print `scene=NAME crc32=XXXXXXXX covered=N` for the built-in scenes.
    Crc(CrcArgs),
}

/// `demo` flags.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Directory for the pictures (created if missing).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

/// Texture filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FilterArg {
    /// Nearest texel.
    Nearest,
    /// Bilinear, samples at texel centres.
    Bilinear,
    /// Bilinear with Hermite-smoothed weights.
    Hermite,
}

/// Texture wrap, both axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum WrapArg {
    /// GL_REPEAT.
    Repeat,
    /// GL_CLAMP_TO_EDGE.
    Clamp,
    /// GL_MIRRORED_REPEAT.
    Mirror,
}

/// Face culling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CullArg {
    /// Draw every face.
    None,
    /// Skip faces clockwise in the (y-up) window.
    Back,
}

/// On or off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OnOff {
    /// On.
    On,
    /// Off.
    Off,
}

/// Attribute interpolation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum InterpArg {
    /// Perspective-correct at every pixel.
    Perspective,
    /// Screen-space (affine).
    Affine,
    /// Exact every 8 pixels, linear between.
    Span8,
    /// Exact every 16 pixels, linear between.
    Span16,
    /// Exact every 32 pixels, linear between.
    Span32,
}

impl InterpArg {
    /// The core's mode.
    pub fn interp(self) -> fixel::Interp {
        match self {
            InterpArg::Perspective => fixel::Interp::Perspective,
            InterpArg::Affine => fixel::Interp::Affine,
            InterpArg::Span8 => fixel::Interp::Span8,
            InterpArg::Span16 => fixel::Interp::Span16,
            InterpArg::Span32 => fixel::Interp::Span32,
        }
    }
}

/// Framebuffer (and texture) colour format of `render`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// 24-bit texture and framebuffer.
    Rgb888,
    /// 16-bit texture and framebuffer, as on most MCU displays.
    Rgb565,
}

/// Texel format of `bake`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BakeFormat {
    /// 16 bits per texel.
    Rgb565,
    /// 24 bits per texel.
    Rgb888,
    /// 8-bit luma.
    Gray8,
}

/// `render` flags: OpenGL semantics (gluPerspective, gluLookAt, model
/// identity, viewport (0, 0, W, H), black background, colour = texel,
/// depth test less-than). PNG row 0 is the top of the window.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// OBJ mesh (v, vt, f; OBJ's vt with v = 0 at the bottom of the image).
    #[arg(long, value_name = "M.obj")]
    pub mesh: PathBuf,
    /// PNG texture.
    #[arg(long, value_name = "T.png")]
    pub texture: PathBuf,
    /// Window width in pixels.
    #[arg(long, value_name = "W", default_value_t = 320)]
    pub width: usize,
    /// Window height in pixels.
    #[arg(long, value_name = "H", default_value_t = 240)]
    pub height: usize,
    /// Eye position (gluLookAt).
    #[arg(long, value_name = "x,y,z", allow_hyphen_values = true, value_parser = parse_vec3, default_value = "0,0,3")]
    pub eye: [f32; 3],
    /// Point looked at (gluLookAt).
    #[arg(long, value_name = "x,y,z", allow_hyphen_values = true, value_parser = parse_vec3, default_value = "0,0,0")]
    pub target: [f32; 3],
    /// Up direction (gluLookAt).
    #[arg(long, value_name = "x,y,z", allow_hyphen_values = true, value_parser = parse_vec3, default_value = "0,1,0")]
    pub up: [f32; 3],
    /// Vertical field of view in degrees (gluPerspective).
    #[arg(
        long,
        value_name = "DEG",
        allow_negative_numbers = true,
        default_value_t = 60.0
    )]
    pub fovy: f32,
    /// Near plane distance, > 0.
    #[arg(
        long,
        value_name = "N",
        allow_negative_numbers = true,
        default_value_t = 0.1
    )]
    pub near: f32,
    /// Far plane distance, > near.
    #[arg(
        long,
        value_name = "F",
        allow_negative_numbers = true,
        default_value_t = 100.0
    )]
    pub far: f32,
    /// Texture filter.
    #[arg(long, value_enum, default_value_t = FilterArg::Nearest)]
    pub filter: FilterArg,
    /// Texture wrap (both axes).
    #[arg(long, value_enum, default_value_t = WrapArg::Repeat)]
    pub wrap: WrapArg,
    /// Output PNG.
    #[arg(long, value_name = "OUT.png")]
    pub out: PathBuf,
    /// Face culling.
    #[arg(long, value_enum, default_value_t = CullArg::None)]
    pub cull: CullArg,
    /// Depth buffer (u16, less-than).
    #[arg(long, value_enum, default_value_t = OnOff::On)]
    pub depth: OnOff,
    /// Attribute interpolation.
    #[arg(long, value_enum, default_value_t = InterpArg::Perspective)]
    pub interp: InterpArg,
    /// Texture and framebuffer colour format.
    #[arg(long, value_enum, default_value_t = FormatArg::Rgb888)]
    pub format: FormatArg,
    /// Draw in bands of this many rows (default: the whole frame at once).
    #[arg(long, value_name = "ROWS")]
    pub band: Option<usize>,
}

/// `bake` flags.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("input").required(true).multiple(true).args(["texture", "mesh"])))]
pub struct BakeArgs {
    /// PNG texture to bake.
    #[arg(long, value_name = "T.png")]
    pub texture: Option<PathBuf>,
    /// Texel format of the baked texture.
    #[arg(long, value_enum, default_value_t = BakeFormat::Rgb565)]
    pub format: BakeFormat,
    /// OBJ mesh to bake (same conventions as `render`).
    #[arg(long, value_name = "M.obj")]
    pub mesh: Option<PathBuf>,
    /// Prefix of the generated names (default: each input's file stem).
    #[arg(long)]
    pub name: Option<String>,
    /// Downscale the texture (Lanczos-3) so its longer side is at most N
    /// texels, keeping its aspect ratio; smaller textures are unchanged.
    #[arg(long, value_name = "N")]
    pub max_size: Option<u32>,
    /// Output Rust file; a texture's texels go to FILE.bin beside it
    /// (default, a mesh only: standard output).
    #[arg(long, value_name = "FILE.rs")]
    pub out: Option<PathBuf>,
}

/// `crc` flags.
#[derive(Debug, Args)]
pub struct CrcArgs {
    /// One scene (default: all, in the firmware's order).
    pub scene: Option<String>,
}

/// Parses `x,y,z` (three finite numbers, negative ones allowed).
pub fn parse_vec3(s: &str) -> Result<[f32; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected three numbers x,y,z, found {} comma-separated values",
            parts.len()
        ));
    }
    let mut v = [0.0f32; 3];
    for (out, p) in v.iter_mut().zip(&parts) {
        *out = match p.parse::<f32>() {
            Ok(x) if x.is_finite() => x,
            _ => return Err(format!("'{p}' is not a finite number")),
        };
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn vec3() {
        assert_eq!(parse_vec3("-1,2,3.5"), Ok([-1.0, 2.0, 3.5]));
        assert!(parse_vec3("1,2").is_err());
        assert!(parse_vec3("1,2,x").is_err());
        assert!(parse_vec3("1,2,inf").is_err());
    }
}
