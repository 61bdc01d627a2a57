//! `fixel-sim crc [SCENE]`: the identity lines the firmware also prints.
//!
//! Each built-in scene is drawn full frame at 320 x 240 Rgb565 with a `u16`
//! depth buffer, cleared to black and [`DEPTH_FAR`](fixel::DEPTH_FAR),
//! and summarised by `fixel_scenes::frame::Summary`:
//! `scene=NAME crc32=XXXXXXXX covered=N`.

use embedded_graphics_core::pixelcolor::{Rgb565, RgbColor};
use fixel::DEPTH_FAR;
use fixel::Framebuffer;
use fixel_scenes::frame::{self, HEIGHT, SCENES, Scene, Scenes, Summary, WIDTH};

use crate::cli::CrcArgs;
use crate::error::{CliError, Result, say};

/// Runs `crc`.
pub fn run(a: &CrcArgs) -> Result<()> {
    let scenes: Vec<Scene> = match &a.scene {
        None => SCENES.to_vec(),
        Some(name) => vec![frame::find(name).ok_or_else(|| {
            let names: Vec<&str> = SCENES.iter().map(|s| s.name()).collect();
            CliError::new(format!(
                "unknown scene '{name}'; the scenes are: {}",
                names.join(", ")
            ))
        })?],
    };
    let all = Scenes::new();
    for scene in scenes {
        say(line(&all, scene)?)?;
    }
    Ok(())
}

/// The CRC line of one scene.
pub fn line(all: &Scenes, scene: Scene) -> Result<String> {
    let mut pixels = vec![Rgb565::BLACK; WIDTH * HEIGHT];
    let mut depth = vec![DEPTH_FAR; WIDTH * HEIGHT];
    let core = |e: fixel::Error| CliError::new(format!("cannot make the framebuffer: {e}"));
    let mut fb = Framebuffer::new(&mut pixels, WIDTH, HEIGHT, WIDTH)
        .map_err(core)?
        .with_depth(&mut depth)
        .map_err(core)?;
    fb.clear(Rgb565::BLACK);
    all.draw(scene, &mut fb);
    let mut s = Summary::new();
    s.add(&pixels, &depth);
    let s = s.finish();
    Ok(format!(
        "scene={} crc32={:08X} covered={}",
        scene.name(),
        s.crc,
        s.covered
    ))
}
