//! Baked modules in a crate of their own that depends on fixel alone: two
//! baked files `include!`d into one module compile side by side (absolute
//! paths, no `use` lines, names by prefix), and a 1024 x 1024 Rgb565
//! texture builds for Cortex-M4F quickly and in little memory.
//!
//! The crates are made under Cargo's per-test temporary directory and
//! built with the workspace's `Cargo.lock`, offline, in a target directory
//! of their own that is kept between runs.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// The repository root (fixel's manifest).
fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

fn sim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fixel-sim"))
}

fn bake(args: &[&str]) {
    let o = sim().arg("bake").args(args).output().unwrap();
    assert!(
        o.status.success(),
        "bake {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A fresh crate `name` (its own workspace) depending on fixel alone, with
/// `lib` as `src/lib.rs`.
fn make_crate(name: &str, lib: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(dir.join("src"));
    std::fs::create_dir_all(dir.join("src/assets")).unwrap();
    let fixel = repo();
    std::fs::write(
        dir.join("Cargo.toml"),
        format!(
            "[package]\nname = \"{name}\"\nversion = \"0.0.0\"\nedition = \"2024\"\npublish = false\n\n\
             [dependencies]\nfixel = {{ path = {:?} }}\n\n[profile.release]\ndebug = 1\n\n[workspace]\n",
            fixel.display().to_string()
        ),
    )
    .unwrap();
    std::fs::copy(fixel.join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();
    std::fs::write(dir.join("src/lib.rs"), lib).unwrap();
    dir
}

/// `cargo build` of the crate at `dir` with `args`; the wall time and, if
/// GNU time is at `/usr/bin/time`, the largest resident set of any process
/// of the build (the compiler's) in KiB.
fn cargo_build(dir: &Path, args: &[&str]) -> (Duration, Option<u64>) {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let gnu_time = Path::new("/usr/bin/time").exists();
    let mut cmd = if gnu_time {
        let mut c = Command::new("/usr/bin/time");
        c.arg("-v").arg(&cargo);
        c
    } else {
        Command::new(&cargo)
    };
    cmd.current_dir(dir)
        .args(["build", "--offline", "-j1"])
        .args(args)
        .env("CARGO_TARGET_DIR", dir.join("target"))
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS");
    let start = Instant::now();
    let o = cmd.output().unwrap();
    let took = start.elapsed();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success(),
        "cargo build {args:?} in {dir:?}:\n{err}"
    );
    assert!(
        !err.contains("warning"),
        "warnings building {dir:?}:\n{err}"
    );
    let rss = err
        .lines()
        .find_map(|l| {
            l.trim()
                .strip_prefix("Maximum resident set size (kbytes): ")
        })
        .and_then(|v| v.trim().parse().ok());
    (took, rss)
}

const TWO_MODULES: &str = "#![no_std]\n\
//! Two baked files in one module.\n\
#![deny(warnings)]\n\
\n\
/// The baked tables.\n\
pub mod assets {\n\
    include!(\"assets/first.rs\");\n\
    include!(\"assets/second.rs\");\n\
}\n\
\n\
/// Every table validates.\n\
pub fn check() -> bool {\n\
    assets::first_texture().is_ok()\n\
        && assets::first_mesh().is_ok()\n\
        && assets::second_texture().is_ok()\n\
        && assets::second_mesh().is_ok()\n\
        && assets::SECOND_TEXELS[0][0] == fixel::pixelcolor::Gray8::new(54)\n\
        // tile.png: red, green on top; blue, white below (little-endian .bin).\n\
        && assets::FIRST_TEXELS[0][0] == fixel::pixelcolor::Rgb565::new(31, 0, 0)\n\
        && assets::FIRST_TEXELS[0][3] == fixel::pixelcolor::Rgb565::new(0, 63, 0)\n\
        && assets::FIRST_TEXELS[3][0] == fixel::pixelcolor::Rgb565::new(0, 0, 31)\n\
        && assets::FIRST_TEXELS[3][3] == fixel::pixelcolor::Rgb565::new(31, 63, 31)\n\
}\n\
\n\
#[test]\n\
fn tables_validate() {\n\
    assert!(check());\n\
}\n";

#[test]
fn two_baked_files_share_one_module() {
    let dir = make_crate("baked-two", TWO_MODULES);
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let (tex, mesh) = (assets.join("tile.png"), assets.join("quad.obj"));
    let out = |n: &str| dir.join("src/assets").join(n);
    let (first, second) = (out("first.rs"), out("second.rs"));
    let (tex, mesh) = (tex.to_str().unwrap(), mesh.to_str().unwrap());
    bake(&[
        "--texture",
        tex,
        "--mesh",
        mesh,
        "--name",
        "first",
        "--out",
        first.to_str().unwrap(),
    ]);
    bake(&[
        "--texture",
        tex,
        "--format",
        "gray8",
        "--mesh",
        mesh,
        "--name",
        "second",
        "--out",
        second.to_str().unwrap(),
    ]);
    cargo_build(&dir, &[]);
    // And its test passes: the tables validate, the texels are the file's.
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let o = Command::new(cargo)
        .current_dir(&dir)
        .args(["test", "--offline", "-j1", "-q"])
        .env("CARGO_TARGET_DIR", dir.join("target"))
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

const BIG: &str = "#![no_std]\n\
//! A 1024 x 1024 Rgb565 texture.\n\
#![deny(warnings)]\n\
\n\
/// The baked tables.\n\
pub mod assets {\n\
    include!(\"assets/big.rs\");\n\
}\n\
\n\
/// The texture's first texel, so the table is linked.\n\
pub fn first() -> Option<fixel::pixelcolor::Rgb565> {\n\
    assets::big_texture().ok()?.texel(0, 0)\n\
}\n";

/// Run by CI (`--ignored`; needs the thumbv7em-none-eabihf target): a
/// 1024 x 1024 Rgb565 texture (2 MiB of texels) builds for Cortex-M4F in
/// release in under a minute and under 1 GB of compiler memory. The
/// dependencies are built first, so the time is the baked crate's own.
#[test]
#[ignore = "builds a crate for thumbv7em (tens of seconds); CI runs it with --ignored"]
fn big_texture_builds_for_thumbv7em() {
    let dir = make_crate("baked-big", BIG);
    let target = ["--release", "--target", "thumbv7em-none-eabihf"];
    // Dependencies first, with a 1x1 texture.
    let png = dir.join("big.png");
    image::RgbImage::from_fn(1, 1, |_, _| image::Rgb([1, 2, 3]))
        .save(&png)
        .unwrap();
    let rs = dir.join("src/assets/big.rs");
    let (png_s, rs_s) = (png.to_str().unwrap(), rs.to_str().unwrap());
    bake(&["--texture", png_s, "--out", rs_s]);
    cargo_build(&dir, &target);
    // Then the real one: noise, so nothing about it is special.
    let mut x = 0x1234_5678u32;
    image::RgbImage::from_fn(1024, 1024, |_, _| {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        image::Rgb([x as u8, (x >> 8) as u8, (x >> 16) as u8])
    })
    .save(&png)
    .unwrap();
    bake(&["--texture", png_s, "--out", rs_s]);
    assert_eq!(
        std::fs::metadata(dir.join("src/assets/big.bin"))
            .unwrap()
            .len(),
        2 * 1024 * 1024
    );
    let (took, rss) = cargo_build(&dir, &target);
    println!(
        "1024 x 1024 Rgb565 baked crate, thumbv7em release: {:.1} s, max RSS {}",
        took.as_secs_f64(),
        rss.map_or("not measured (no /usr/bin/time)".into(), |k| format!(
            "{} MB",
            k / 1024
        ))
    );
    assert!(took < Duration::from_secs(60), "{took:?}");
    if let Some(k) = rss {
        assert!(k < 1_000_000, "{k} KiB");
    }
}
