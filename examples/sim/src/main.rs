//! `fixel-sim`: the host simulator of fixel.
//!
//! It draws with the same core, framebuffer types and fixed-point path as
//! firmware, into an embedded-graphics-simulator `SimulatorDisplay` (no SDL)
//! used as a real `DrawTarget`, and writes PNG and GIF files.
//!
//! * `demo [--out DIR]`: the demo pictures and the spinning cube GIF.
//! * `render --mesh M.obj --texture T.png ... --out OUT.png`: one textured
//!   mesh with OpenGL's semantics, driven by the same flags as other
//!   renderers for comparisons.
//! * `bake --texture T.png | --mesh M.obj [--out FILE.rs]`: Rust source of
//!   `static` tables for firmware (no parsing at run time); a texture's
//!   texels go to `FILE.bin` beside it (so `--out` is needed), brought in
//!   with `include_bytes!`.
//! * `crc [SCENE]`: the CRC lines of the built-in scenes, as the firmware
//!   prints them.
//!
//! Bad input gives one message naming the file, line or flag, and exit
//! code 2; outputs are written to a temporary file and renamed.

mod bake;
/// Made by `fixel-sim bake --mesh assets/quad.obj --texture assets/tile.png
/// --name example --out src/baked_example.rs` (with `baked_example.bin`); compiled in tests to show that baked output builds and
/// draws (and compared with a fresh bake by the integration tests).
#[cfg(test)]
#[rustfmt::skip]
mod baked_example;
mod cli;
mod crc;
mod demo;
mod error;
mod files;
mod frame;
mod obj;
mod render;
mod textures;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    let result = match &cli.command {
        cli::Command::Demo(a) => demo::run(a),
        cli::Command::Render(a) => render::run(a),
        cli::Command::Bake(a) => bake::run(a),
        cli::Command::Crc(a) => crc::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fixel-sim: error: {e}");
            ExitCode::from(2)
        }
    }
}
