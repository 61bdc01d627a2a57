//! Integration tests of the `fixel-sim` binary: every command on small
//! inputs written by the tests themselves, every kind of bad input, the OBJ
//! conventions, and bands against the full frame.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

use image::{Rgb, RgbImage};

const RED: [u8; 3] = [255, 0, 0];
const GREEN: [u8; 3] = [0, 255, 0];
const BLUE: [u8; 3] = [0, 0, 255];
const WHITE: [u8; 3] = [255, 255, 255];
const BLACK: [u8; 3] = [0, 0, 0];

/// A temporary directory removed when dropped.
struct Tmp(PathBuf);

impl Tmp {
    fn new(name: &str) -> Tmp {
        static N: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "fixel-sim-test-{}-{}-{name}",
            std::process::id(),
            N.fetch_add(1, Ordering::SeqCst)
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Tmp(dir)
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    fn write(&self, name: &str, text: &str) -> PathBuf {
        let p = self.path(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    /// A PNG of `w x h` from `f(x, y)`.
    fn png(&self, name: &str, w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 3]) -> PathBuf {
        let p = self.path(name);
        RgbImage::from_fn(w, h, |x, y| Rgb(f(x, y)))
            .save(&p)
            .unwrap();
        p
    }

    /// The 2 x 2 orientation texture: red, green on top; blue, white below.
    fn tile(&self) -> PathBuf {
        self.png("tile.png", 2, 2, |x, y| {
            [[RED, GREEN], [BLUE, WHITE]][y as usize][x as usize]
        })
    }

    /// Names of the files in the directory.
    fn files(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for Tmp {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fixel-sim"))
        .args(args)
        .output()
        .unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn assert_ok(o: &Output) {
    assert!(o.status.success(), "failed: {}\n{}", stderr(o), stdout(o));
}

/// Exit code 2, `want` in the message, no panic or backtrace.
fn assert_bad(o: &Output, want: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert!(err.contains(want), "expected {want:?} in: {err}");
    assert!(
        !err.contains("panicked") && !err.contains("backtrace"),
        "{err}"
    );
}

fn pixel(img: &RgbImage, x: u32, y: u32) -> [u8; 3] {
    img.get_pixel(x, y).0
}

/// The unit quad `[-1, 1]^2` at z = 0 facing +z, texture upright by OBJ's
/// vt convention (v = 0 at the bottom of the image).
const QUAD: &str = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n\
                    vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n";

/// Render flags for a `w x h` window looking at the origin from +z.
fn render_args<'a>(
    mesh: &'a str,
    tex: &'a str,
    out: &'a str,
    w: &'a str,
    h: &'a str,
) -> Vec<&'a str> {
    vec![
        "render",
        "--mesh",
        mesh,
        "--texture",
        tex,
        "--width",
        w,
        "--height",
        h,
        "--eye",
        "0,0,3",
        "--target",
        "0,0,0",
        "--up",
        "0,1,0",
        "--fovy",
        "60",
        "--near",
        "0.5",
        "--far",
        "10",
        "--filter",
        "nearest",
        "--wrap",
        "repeat",
        "--out",
        out,
    ]
}

fn render(t: &Tmp, obj: &str, extra: &[&str]) -> (Output, PathBuf) {
    let mesh = t.write("m.obj", obj);
    let tex = t.tile();
    let out = t.path("out.png");
    let mut args = render_args(s(&mesh), s(&tex), s(&out), "64", "48");
    args.extend_from_slice(extra);
    (run(&args), out)
}

fn read(p: &Path) -> RgbImage {
    image::open(p).unwrap().to_rgb8()
}

// The quad covers rows ~10..38 and columns ~18..46 of the 64 x 48 window.
const TL: (u32, u32) = (25, 17);
const TR: (u32, u32) = (39, 17);
const BL: (u32, u32) = (25, 31);
const BR: (u32, u32) = (39, 31);

fn quadrants(img: &RgbImage) -> [[u8; 3]; 5] {
    [TL, TR, BL, BR, (2, 2)].map(|(x, y)| pixel(img, x, y))
}

#[test]
fn render_quad_texture_is_upright() {
    let t = Tmp::new("upright");
    let (o, out) = render(&t, QUAD, &[]);
    assert_ok(&o);
    assert!(stdout(&o).contains("wrote"), "{}", stdout(&o));
    let img = read(&out);
    assert_eq!(img.dimensions(), (64, 48));
    // PNG row 0 is the top of the window; the image's top row is at the top.
    assert_eq!(quadrants(&img), [RED, GREEN, BLUE, WHITE, BLACK]);
    assert_eq!(
        t.files(),
        ["m.obj", "out.png", "tile.png"],
        "no temporary files left"
    );
}

#[test]
fn render_obj_corner_forms_negative_indices_and_polygons() {
    // The same quad written with v//vn and plain v corners (uv 0) for a
    // first face, then negative indices and a 5-gon fanned.
    let obj = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nv 0 1 0\nvn 0 0 1\n\
               vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 1\n\
               f -5/-5/-1 -4/-4/-1 -3/-3/-1 -1/-1/-1 -2/-2/-1\n";
    let t = Tmp::new("forms");
    let (o, out) = render(&t, obj, &[]);
    assert_ok(&o);
    assert_eq!(quadrants(&read(&out)), [RED, GREEN, BLUE, WHITE, BLACK]);
    // v//vn and v corners: no uv, so texel (0, 0) (red) everywhere.
    let obj = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1 3 4\n";
    let (o, out) = render(&t, obj, &[]);
    assert_ok(&o);
    assert_eq!(quadrants(&read(&out)), [RED, RED, RED, RED, BLACK]);
}

#[test]
fn render_every_option_value() {
    let t = Tmp::new("options");
    let sets: &[&[&str]] = &[
        &["--format", "rgb565"],
        &["--format", "rgb888", "--filter", "bilinear"],
        &["--filter", "hermite", "--wrap", "clamp"],
        &["--wrap", "mirror", "--interp", "affine"],
        &["--interp", "span8", "--cull", "back"],
        &["--interp", "span16", "--depth", "off"],
        &["--interp", "span32", "--cull", "none", "--depth", "on"],
        &["--interp", "perspective", "--band", "5"],
    ];
    for extra in sets {
        let (o, out) = render(&t, QUAD, extra);
        assert_ok(&o);
        let img = read(&out);
        // Filters blend towards the neighbours; the texel still dominates.
        let [r, g, b] = pixel(&img, TL.0, TL.1);
        assert!(r >= 200 && g <= 60 && b <= 60, "{extra:?}: {:?}", [r, g, b]);
        assert_eq!(pixel(&img, 2, 2), BLACK, "{extra:?}");
    }
}

#[test]
fn render_negative_first_number_parses() {
    let t = Tmp::new("negative");
    let (o, out) = render(&t, QUAD, &["--eye", "-1,0.5,3", "--up", "-0,1,0"]);
    assert_ok(&o);
    assert!(out.exists());
    let (o, _) = render(&t, QUAD, &["--eye=-1,-2,3"]);
    assert_ok(&o);
}

#[test]
fn cull_back_skips_clockwise_faces() {
    let t = Tmp::new("cull");
    let cw = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 4/4 3/3 2/2 1/1\n";
    let (o, out) = render(&t, cw, &["--cull", "back"]);
    assert_ok(&o);
    assert_eq!(quadrants(&read(&out)), [BLACK; 5]);
    let (o, out) = render(&t, cw, &["--cull", "none"]);
    assert_ok(&o);
    assert_eq!(quadrants(&read(&out)), [RED, GREEN, BLUE, WHITE, BLACK]);
    let (o, out) = render(&t, QUAD, &["--cull", "back"]);
    assert_ok(&o);
    assert_eq!(quadrants(&read(&out)), [RED, GREEN, BLUE, WHITE, BLACK]);
}

#[test]
fn depth_test_first_drawn_wins_a_tie() {
    // Two coplanar quads, the first all red (vt at the red texel), the
    // second all green.
    let obj = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0.25 0.75\nvt 0.75 0.75\n\
               f 1/1 2/1 3/1 4/1\nf 1/2 2/2 3/2 4/2\n";
    let t = Tmp::new("depth");
    let (o, out) = render(&t, obj, &["--depth", "on"]);
    assert_ok(&o);
    assert_eq!(quadrants(&read(&out)), [RED, RED, RED, RED, BLACK]);
    let (o, out) = render(&t, obj, &["--depth", "off"]);
    assert_ok(&o);
    assert_eq!(quadrants(&read(&out)), [GREEN, GREEN, GREEN, GREEN, BLACK]);
}

#[test]
fn band_16_is_identical_to_the_full_frame() {
    // A tilted, depth-tested scene: a quad cut through by a second one.
    let obj = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nv -1 0 -1\nv 1 0 1\nv 1 1 1\nv -1 1 -1\n\
               vt 0 0\nvt 3 0\nvt 3 2\nvt 0 2\nf 1/1 2/2 3/3 4/4\nf 5/1 6/2 7/3 8/4\n";
    let t = Tmp::new("band");
    let mesh = t.write("m.obj", obj);
    let tex = t.png("t.png", 16, 8, |x, y| {
        [(x * 16) as u8, (y * 32) as u8, ((x ^ y) * 20) as u8]
    });
    for (format, filter, interp) in [
        ("rgb888", "nearest", "perspective"),
        ("rgb565", "bilinear", "span16"),
        ("rgb888", "hermite", "affine"),
    ] {
        let mut images = Vec::new();
        for band in [None, Some("16"), Some("7")] {
            let out = t.path("b.png");
            let mut args = render_args(s(&mesh), s(&tex), s(&out), "80", "61");
            args.extend_from_slice(&["--eye", "1.5,1,2.5", "--format", format, "--filter", filter]);
            args.extend_from_slice(&["--interp", interp]);
            if let Some(b) = band {
                args.extend_from_slice(&["--band", b]);
            }
            let o = run(&args);
            assert_ok(&o);
            images.push(read(&out));
        }
        assert!(images[0].pixels().filter(|p| p.0 != BLACK).count() > 1000);
        assert!(
            images[0] == images[1],
            "{format} {filter} {interp}: --band 16 differs"
        );
        assert!(
            images[0] == images[2],
            "{format} {filter} {interp}: --band 7 differs"
        );
    }
}

#[test]
fn bad_files_are_reported_with_exit_2_and_no_output() {
    let t = Tmp::new("badfiles");
    let tex = t.tile();
    let mesh = t.write("m.obj", QUAD);
    let out = t.path("out.png");
    let missing = t.path("missing.obj");
    let o = run(&render_args(s(&missing), s(&tex), s(&out), "32", "32"));
    assert_bad(&o, "missing.obj: cannot read");
    let o = run(&render_args(
        s(&mesh),
        s(&t.path("missing.png")),
        s(&out),
        "32",
        "32",
    ));
    assert_bad(&o, "missing.png: cannot read");
    let junk = t.write("junk.png", "this is not an image");
    let o = run(&render_args(s(&mesh), s(&junk), s(&out), "32", "32"));
    assert_bad(&o, "junk.png: ");
    let wide = t.png("wide.png", 16385, 1, |_, _| RED);
    let o = run(&render_args(s(&mesh), s(&wide), s(&out), "32", "32"));
    assert_bad(
        &o,
        "wide.png: texture is 16385x1, larger than the 16384x16384",
    );
    let o = run(&render_args(
        s(&mesh),
        s(&tex),
        s(&t.path("no/such/dir/out.png")),
        "32",
        "32",
    ));
    assert_bad(&o, "out.png: cannot write");
    assert!(!out.exists(), "nothing written");
    assert_eq!(t.files(), ["junk.png", "m.obj", "tile.png", "wide.png"]);
}

#[test]
fn malformed_obj_is_reported_with_file_and_line() {
    let t = Tmp::new("badobj");
    let tex = t.tile();
    let out = t.path("out.png");
    let v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let cases = [
        ("v 0 0 0\nv 1 zero 0\n", "m.obj:2: bad number 'zero'"),
        ("v 0 0\n", "m.obj:1: a vertex needs 3 coordinates"),
        ("vt 0 x\n", "m.obj:1: bad number 'x'"),
        (
            &format!("{v}f 1 2\n"),
            "m.obj:4: a face needs at least 3 corners, found 2",
        ),
        (
            &format!("{v}f\n"),
            "m.obj:4: a face needs at least 3 corners, found 0",
        ),
        (
            &format!("{v}f /1 2 3\n"),
            "m.obj:4: face corner '/1' is missing its vertex index",
        ),
        (
            &format!("{v}f 1/ 2 3\n"),
            "m.obj:4: face corner '1/' has an empty texture index",
        ),
        (
            &format!("{v}f 1 2 4\n"),
            "m.obj:4: vertex index 4 is out of range: 3 defined so far",
        ),
        (
            &format!("{v}f 1 2 -4\n"),
            "m.obj:4: vertex index -4 is out of range",
        ),
        (
            &format!("{v}f 0 1 2\n"),
            "m.obj:4: vertex index 0 in face corner '0': OBJ indices start at 1",
        ),
        (
            &format!("{v}vt 0 0\nf 1/2 2/1 3/1\n"),
            "m.obj:5: texture coordinate index 2 is out of range",
        ),
        (
            &format!("{v}f 1//1 2 3\n"),
            "m.obj:4: normal index 1 is out of range",
        ),
        (
            &format!("{v}f 1.5 2 3\n"),
            "m.obj:4: bad vertex index '1.5'",
        ),
    ];
    for (obj, want) in cases {
        let mesh = t.write("m.obj", obj);
        let o = run(&render_args(s(&mesh), s(&tex), s(&out), "32", "32"));
        assert_bad(&o, want);
        assert!(!out.exists(), "{want}: nothing written");
    }
}

#[test]
fn more_vertices_than_u16_indices_hold() {
    let t = Tmp::new("big");
    let tex = t.tile();
    let out = t.path("out.png");
    let n = 65537;
    let mut obj = String::with_capacity(n * 24);
    for i in 0..n {
        obj.push_str(&format!("v {} {} 0\n", i % 256, i / 256));
    }
    for i in (0..n).step_by(3) {
        let (a, b, c) = (i + 1, (i + 1) % n + 1, (i + 2) % n + 1);
        obj.push_str(&format!("f {a} {b} {c}\n"));
    }
    let mesh = t.write("big.obj", &obj);
    let o = run(&render_args(s(&mesh), s(&tex), s(&out), "32", "32"));
    assert_bad(&o, "big.obj:");
    assert_bad(&o, "more than 65536 distinct vertices");
    assert!(!out.exists());
    let o = run(&["bake", "--mesh", s(&mesh), "--out", s(&t.path("big.rs"))]);
    assert_bad(&o, "more than 65536 distinct vertices");
    assert!(!t.path("big.rs").exists());
}

#[test]
fn bad_flags_name_the_flag() {
    let t = Tmp::new("badflags");
    let tex = t.tile();
    let mesh = t.write("m.obj", QUAD);
    let out = t.path("out.png");
    let base = render_args(s(&mesh), s(&tex), s(&out), "32", "32");
    let cases: &[(&[&str], &str)] = &[
        (&["--near", "0"], "--near: 0 must be greater than 0"),
        (&["--near", "-1"], "--near: -1 must be greater than 0"),
        (
            &["--far", "0.5"],
            "--far: 0.5 must be greater than --near 0.5",
        ),
        (&["--far", "0.1"], "--far: 0.1 must be greater than --near"),
        (&["--fovy", "180"], "--fovy"),
        (&["--fovy", "0"], "--fovy"),
        (
            &["--width", "0"],
            "--width: 0 is outside the supported 1..=4096",
        ),
        (&["--width", "4097"], "--width: 4097 is outside"),
        (&["--height", "100000"], "--height: 100000 is outside"),
        (&["--band", "0"], "--band: must be at least 1 row"),
        (&["--eye", "1,2"], "--eye"),
        (&["--target", "1,2,x"], "--target"),
        (&["--up", "nan,1,0"], "--up"),
        (&["--eye", "0,0,0"], "eye equals target"),
        (&["--up", "0,0,1"], "parallel"),
        (&["--filter", "trilinear"], "--filter"),
        (&["--wrap", "border"], "--wrap"),
        (&["--interp", "span4"], "--interp"),
        (&["--format", "rgb555"], "--format"),
        (&["--cull", "front"], "--cull"),
        (&["--depth", "maybe"], "--depth"),
        (&["--width", "many"], "--width"),
        (&["--no-such-flag"], "--no-such-flag"),
    ];
    for (extra, want) in cases {
        let mut args = base.clone();
        args.extend_from_slice(extra);
        assert_bad(&run(&args), want);
        assert!(!out.exists(), "{extra:?}: nothing written");
    }
    // A failed render leaves an existing output as it was.
    std::fs::write(&out, "old").unwrap();
    let mut args = base.clone();
    args.extend_from_slice(&["--near", "0"]);
    assert_bad(&run(&args), "--near");
    let mut args = base.clone();
    args[2] = "missing.obj";
    assert_bad(&run(&args), "missing.obj");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old");
    assert_eq!(t.files(), ["m.obj", "out.png", "tile.png"]);
}

#[test]
fn crc_prints_one_line_per_scene() {
    let o = run(&["crc"]);
    assert_ok(&o);
    let text = stdout(&o);
    let lines: Vec<&str> = text.lines().collect();
    let names: Vec<&str> = fixel_scenes::frame::SCENES
        .iter()
        .map(|s| s.name())
        .collect();
    assert_eq!(lines.len(), names.len(), "{text}");
    assert!(names.contains(&"sphere_floor"));
    for (line, name) in lines.iter().zip(&names) {
        let rest = line
            .strip_prefix(&format!("scene={name} crc32="))
            .unwrap_or_else(|| panic!("{line}"));
        let (hex, covered) = rest.split_once(" covered=").unwrap();
        assert_eq!(hex.len(), 8, "{line}");
        assert!(
            hex.chars()
                .all(|c| c.is_ascii_digit() || c.is_ascii_uppercase()),
            "{line}"
        );
        assert!(u32::from_str_radix(hex, 16).is_ok(), "{line}");
        assert!(covered.parse::<u32>().unwrap() > 1000, "{line}");
    }
    // One scene by name: the same line.
    let o = run(&["crc", "sphere_floor_nearest_span8"]);
    assert_ok(&o);
    let i = names
        .iter()
        .position(|&n| n == "sphere_floor_nearest_span8")
        .unwrap();
    assert_eq!(stdout(&o), format!("{}\n", lines[i]));
    assert_bad(&run(&["crc", "teapot"]), "unknown scene 'teapot'");
}

#[test]
fn crc_of_bands_matches_the_full_frame_line() {
    use embedded_graphics_core::pixelcolor::{Rgb565, RgbColor};
    use fixel_scenes::frame::{HEIGHT, Scenes, Summary, WIDTH, find};
    let scene = find("sphere_floor").unwrap();
    let scenes = Scenes::new();
    let mut px = vec![Rgb565::BLACK; WIDTH * 16];
    let mut depth = vec![0u16; WIDTH * 16];
    let mut sum = Summary::new();
    for y0 in (0..HEIGHT).step_by(16) {
        let mut fb = fixel::Framebuffer::band(&mut px, WIDTH, HEIGHT, WIDTH, y0, 16)
            .unwrap()
            .with_depth(&mut depth)
            .unwrap();
        fb.clear(Rgb565::BLACK);
        scenes.draw(scene, &mut fb);
        sum.add(&px, &depth);
    }
    let f = sum.finish();
    let o = run(&["crc", "sphere_floor"]);
    assert_ok(&o);
    assert_eq!(
        stdout(&o),
        format!(
            "scene=sphere_floor crc32={:08X} covered={}\n",
            f.crc, f.covered
        )
    );
}

#[test]
fn bake_texture_formats_and_mesh() {
    let t = Tmp::new("bake");
    let tex = t.tile();
    let mesh = t.write("quad.obj", QUAD);
    let out = t.path("baked.rs");
    let o = run(&["bake", "--texture", s(&tex), "--out", s(&out)]);
    assert_ok(&o);
    let src = std::fs::read_to_string(&out).unwrap();
    assert!(
        src.contains(
            "pub static TILE_TEXELS: [[::fixel::pixelcolor::Rgb565; TILE_WIDTH]; TILE_HEIGHT] = {"
        ),
        "{src}"
    );
    assert!(
        src.contains("::core::include_bytes!(\"baked.bin\")"),
        "{src}"
    );
    assert!(src.contains("pub const TILE_WIDTH: usize = 2;"));
    assert!(src.contains("pub fn tile_texture()"));
    assert!(!src.contains("\nuse "), "no use lines: {src}");
    // Rgb565 little-endian: red 0xf800, green 0x07e0, blue 0x001f, white 0xffff.
    let bin = std::fs::read(t.path("baked.bin")).unwrap();
    assert_eq!(bin, [0x00, 0xf8, 0xe0, 0x07, 0x1f, 0x00, 0xff, 0xff]);
    let out888 = t.path("rgb.rs");
    let o = run(&[
        "bake",
        "--texture",
        s(&tex),
        "--format",
        "rgb888",
        "--out",
        s(&out888),
    ]);
    assert_ok(&o);
    let src = std::fs::read_to_string(&out888).unwrap();
    assert!(src.contains("[[::fixel::pixelcolor::Rgb888; TILE_WIDTH]; TILE_HEIGHT]"));
    let bin = std::fs::read(t.path("rgb.bin")).unwrap();
    assert_eq!(bin, [RED, GREEN, BLUE, WHITE].concat());
    let lum = t.path("lum.rs");
    let o = run(&[
        "bake",
        "--texture",
        s(&tex),
        "--format",
        "gray8",
        "--name",
        "lum",
        "--out",
        s(&lum),
    ]);
    assert_ok(&o);
    let src = std::fs::read_to_string(&lum).unwrap();
    assert!(
        src.contains(
            "pub static LUM_TEXELS: [[::fixel::pixelcolor::Gray8; LUM_WIDTH]; LUM_HEIGHT]"
        ),
        "{src}"
    );
    // Rec. 709 luma, as `image` computes it.
    assert_eq!(
        std::fs::read(t.path("lum.bin")).unwrap(),
        [54, 182, 18, 255]
    );
    let o = run(&["bake", "--mesh", s(&mesh)]);
    assert_ok(&o);
    let src = stdout(&o);
    assert!(
        src.contains("pub static QUAD_POSITIONS: [[f32; 3]; 4] = ["),
        "{src}"
    );
    assert!(src.contains("    [-1.0, -1.0, 0.0],"), "{src}");
    // OBJ vt (0, 0) is the table's (0, 1): v flipped.
    assert!(
        src.contains("pub static QUAD_UVS: [[f32; 2]; 4] = [\n    [0.0, 1.0],"),
        "{src}"
    );
    assert!(src.contains(
        "pub static QUAD_TRIANGLES: [[u16; 3]; 2] = [\n    [0, 1, 2],\n    [0, 2, 3],\n];"
    ));
    assert!(src.contains(
        "pub fn quad_mesh() -> ::core::result::Result<::fixel::Mesh<'static>, ::fixel::Error>"
    ));
    // Bad input: message, exit 2, nothing written.
    assert_bad(&run(&["bake"]), "--texture");
    assert_bad(
        &run(&["bake", "--texture", s(&tex)]),
        "--out: a texture bakes to two files",
    );
    assert_bad(
        &run(&["bake", "--texture", s(&tex), "--out", s(&t.path("x.bin"))]),
        "x.bin ends in .bin",
    );
    let missing = t.path("missing.png");
    let out3 = t.path("m3.rs");
    assert_bad(
        &run(&["bake", "--texture", s(&missing), "--out", s(&out3)]),
        "missing.png",
    );
    let bad = t.write("bad.obj", "v 0 0 0\nf 1 1\n");
    let out2 = t.path("bad.rs");
    assert_bad(
        &run(&[
            "bake",
            "--mesh",
            s(&bad),
            "--texture",
            s(&tex),
            "--out",
            s(&out2),
        ]),
        "bad.obj:2:",
    );
    assert!(!out2.exists() && !t.path("bad.bin").exists() && !out3.exists());
    assert_bad(
        &run(&["bake", "--texture", s(&tex), "--format", "rgb332"]),
        "--format",
    );
    assert_bad(
        &run(&[
            "bake",
            "--texture",
            s(&tex),
            "--out",
            s(&out2),
            "--name",
            "--",
        ]),
        "--name",
    );
    assert_bad(
        &run(&[
            "bake",
            "--texture",
            s(&tex),
            "--max-size",
            "0",
            "--out",
            s(&out2),
        ]),
        "--max-size: must be at least 1",
    );
}

#[test]
fn bake_refuses_huge_textures_and_downscales() {
    let t = Tmp::new("bake-big");
    // 4096 x 1025 = 4,198,400 texels: just over the 2048 x 2048 limit.
    let big = t.png("big.png", 4096, 1025, |x, y| {
        [(x / 16) as u8, (y / 8) as u8, 128]
    });
    let out = t.path("big.rs");
    let o = run(&["bake", "--texture", s(&big), "--out", s(&out)]);
    assert_bad(
        &o,
        "big.png: texture is 4096x1025 = 4198400 texels, more than bake's limit of 4194304 (2048x2048)",
    );
    assert!(!out.exists() && !t.path("big.bin").exists());
    let o = run(&[
        "bake",
        "--texture",
        s(&big),
        "--max-size",
        "1024",
        "--out",
        s(&out),
    ]);
    assert_ok(&o);
    let src = std::fs::read_to_string(&out).unwrap();
    assert!(src.contains("pub const BIG_WIDTH: usize = 1024;"), "{src}");
    assert!(src.contains("pub const BIG_HEIGHT: usize = 256;"), "{src}");
    let bin = std::fs::read(t.path("big.bin")).unwrap();
    assert_eq!(bin.len(), 1024 * 256 * 2);
    // A smooth gradient stays smooth: texel (x, y) near the source's
    // (4x, 4y) colour, red x/4 (5 bits: >> 3), blue 128 (>> 3 = 16).
    for (x, y) in [(10usize, 10usize), (500, 100), (1000, 250)] {
        let v = u16::from_le_bytes([bin[2 * (y * 1024 + x)], bin[2 * (y * 1024 + x) + 1]]);
        let (r, b) = (i32::from(v >> 11), i32::from(v & 31));
        let want_r = ((4 * x + 2) / 16) as i32 >> 3;
        assert!(
            (r - want_r).abs() <= 1,
            "({x}, {y}): red {r}, want {want_r}"
        );
        assert_eq!(b, 16, "({x}, {y})");
    }
    // Smaller textures are left alone by --max-size.
    let tile = t.tile();
    let o = run(&[
        "bake",
        "--texture",
        s(&tile),
        "--max-size",
        "1024",
        "--out",
        s(&t.path("tile.rs")),
    ]);
    assert_ok(&o);
    assert_eq!(std::fs::read(t.path("tile.bin")).unwrap().len(), 8);
}

#[test]
fn bake_of_the_assets_matches_the_committed_module() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let t = Tmp::new("bake-assets");
    let out = t.path("baked_example.rs");
    let o = run(&[
        "bake",
        "--mesh",
        s(&dir.join("assets/quad.obj")),
        "--texture",
        s(&dir.join("assets/tile.png")),
        "--name",
        "example",
        "--out",
        s(&out),
    ]);
    assert_ok(&o);
    let fresh = std::fs::read_to_string(&out).unwrap();
    let committed = std::fs::read_to_string(dir.join("src/baked_example.rs")).unwrap();
    assert_eq!(
        fresh, committed,
        "bake output changed: bake assets/ again into src/baked_example.rs"
    );
    assert_eq!(
        std::fs::read(t.path("baked_example.bin")).unwrap(),
        std::fs::read(dir.join("src/baked_example.bin")).unwrap(),
        "bake output changed: bake assets/ again into src/baked_example.rs"
    );
}

#[test]
fn demo_writes_every_picture() {
    let t = Tmp::new("demo");
    let out = t.path("pictures");
    let o = run(&["demo", "--out", s(&out)]);
    assert_ok(&o);
    let text = stdout(&o);
    let pngs = [
        "cube.png",
        "floor.png",
        "globe.png",
        "stripes.png",
        "noise.png",
        "affine_vs_perspective.png",
        "filters.png",
    ];
    for name in pngs {
        let p = out.join(name);
        let line = text
            .lines()
            .find(|l| l.contains(name))
            .unwrap_or_else(|| panic!("{text}"));
        assert!(line.starts_with("wrote ") && line.contains(" ms"), "{line}");
        let img = read(&p);
        assert_eq!(img.dimensions(), (320, 240), "{name}");
        let lit = img.pixels().filter(|p| p.0.iter().any(|&c| c > 40)).count();
        assert!(lit > 5000, "{name}: {lit} lit pixels");
    }
    let gif = out.join("cube.gif");
    assert!(text.contains("cube.gif"), "{text}");
    let frames = {
        use image::AnimationDecoder;
        let f = std::io::BufReader::new(std::fs::File::open(&gif).unwrap());
        image::codecs::gif::GifDecoder::new(f)
            .unwrap()
            .into_frames()
            .count()
    };
    assert_eq!(frames, 36);
    // The affine and perspective halves differ.
    let cmp = read(&out.join("affine_vs_perspective.png"));
    let differ = (20..240)
        .flat_map(|y| (0..160).map(move |x| (x, y)))
        .filter(|&(x, y)| pixel(&cmp, x, y) != pixel(&cmp, x + 160, y))
        .count();
    assert!(differ > 2000, "{differ}");
    // Nearest is constant over a magnified texel; bilinear and Hermite are not,
    // and Hermite is flatter than bilinear near texel centres.
    let f = read(&out.join("filters.png"));
    let third = 320 / 3;
    let row_changes = |x0: u32| {
        (x0 + 10..x0 + third - 10)
            .filter(|&x| pixel(&f, x, 120) != pixel(&f, x + 1, 120))
            .count()
    };
    let (n, b, h) = (row_changes(0), row_changes(third), row_changes(2 * third));
    assert!(
        n <= 4 && b > 20 && h > 10,
        "changes along a row: nearest {n}, bilinear {b}, hermite {h}"
    );
    let bad = t.write("file", "x");
    assert_bad(
        &run(&["demo", "--out", s(&bad.join("sub"))]),
        "cannot create the directory",
    );
}

#[test]
fn obj_quirks_are_answered() {
    let t = Tmp::new("quirks");
    let tex = t.tile();
    let out = t.path("out.png");
    // No vt: drawn, with a warning on stderr.
    let mesh = t.write("novt.obj", "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n");
    let o = run(&render_args(s(&mesh), s(&tex), s(&out), "32", "32"));
    assert_ok(&o);
    assert!(
        stderr(&o).contains("warning: ")
            && stderr(&o).contains("novt.obj: has no texture coordinates (vt)"),
        "{}",
        stderr(&o)
    );
    let o = run(&["bake", "--mesh", s(&mesh)]);
    assert_ok(&o);
    assert!(stderr(&o).contains("has no texture coordinates"));
    // With vt: no warning.
    let quad = t.write("quad.obj", QUAD);
    let o = run(&render_args(s(&quad), s(&tex), s(&out), "32", "32"));
    assert_ok(&o);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    // v x y z w: divided by w (the quad at w = 2 is half the size).
    let homo = t.write(
        "w.obj",
        "v -2 -2 0 2\nv 2 -2 0 2\nv 2 2 0 2\nv -2 2 0 2\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
         f 1/1 2/2 3/3 4/4\n",
    );
    let o = run(&["bake", "--mesh", s(&homo)]);
    assert_ok(&o);
    assert!(
        stdout(&o).contains("    [-1.0, -1.0, 0.0],\n    [1.0, -1.0, 0.0],"),
        "{}",
        stdout(&o)
    );
    let o = run(&render_args(s(&homo), s(&tex), s(&out), "64", "48"));
    assert_ok(&o);
    let a = read(&out);
    let o = run(&render_args(s(&quad), s(&tex), s(&out), "64", "48"));
    assert_ok(&o);
    assert!(a == read(&out), "v x y z w differs from v x/w y/w z/w");
    std::fs::remove_file(&out).unwrap();
    // No faces, binary files, index 0: exit 2, a message, nothing written.
    let cases: [(&str, &[u8], &str); 5] = [
        (
            "nofaces.obj",
            b"v 0 0 0\nv 1 0 0\nvt 0 0\n",
            "nofaces.obj: no faces",
        ),
        ("empty.obj", b"", "empty.obj: no faces"),
        (
            "bin.obj",
            b"v 0 0 0\n\x00\x01\x02\xff",
            "bin.obj: not a text OBJ file (binary data: a NUL byte at byte 8)",
        ),
        (
            "stl.obj",
            b"solid\x00\x00\x00\x00",
            "stl.obj: not a text OBJ file",
        ),
        (
            "zero.obj",
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
            "zero.obj:4: vertex index 0 in face corner '0': OBJ indices start at 1",
        ),
    ];
    for (name, bytes, want) in cases {
        let p = t.path(name);
        std::fs::write(&p, bytes).unwrap();
        assert_bad(
            &run(&render_args(s(&p), s(&tex), s(&out), "32", "32")),
            want,
        );
        assert_bad(&run(&["bake", "--mesh", s(&p)]), want);
        assert!(!out.exists(), "{want}");
    }
}

/// The `wrote ...` line's triangle and pixel counts.
fn counts(o: &Output) -> (u64, u64) {
    let line = stdout(o);
    let num = |word: &str| -> u64 {
        let i = line.find(word).unwrap_or_else(|| panic!("{line}"));
        line[..i]
            .trim_end()
            .rsplit([' ', '('])
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    (num(" triangles"), num(" pixels"))
}

#[test]
fn band_statistics_are_counted_once() {
    let t = Tmp::new("bandstats");
    let tex = t.tile();
    let mesh = t.write("m.obj", QUAD);
    let out = t.path("out.png");
    let args = render_args(s(&mesh), s(&tex), s(&out), "64", "48");
    let o = run(&args);
    assert_ok(&o);
    let full = counts(&o);
    assert_eq!(full.0, 2, "{}", stdout(&o));
    assert!(full.1 > 300, "{}", stdout(&o));
    for band in ["1", "7", "16"] {
        let mut a = args.clone();
        a.extend_from_slice(&["--band", band]);
        let o = run(&a);
        assert_ok(&o);
        assert_eq!(counts(&o), full, "--band {band}: {}", stdout(&o));
    }
}

#[test]
fn degenerate_cameras_name_the_real_cause() {
    let t = Tmp::new("camera");
    let tex = t.tile();
    let mesh = t.write("m.obj", QUAD);
    let out = t.path("out.png");
    let base = render_args(s(&mesh), s(&tex), s(&out), "32", "32");
    let cases: &[(&[&str], &str)] = &[
        (
            &["--eye", "0,0,2e19"],
            "--eye/--target: eye and target are 2e19 apart: too far",
        ),
        (&["--eye", "1e-20,0,0", "--target", "0,0,0"], "too close"),
        (&["--eye", "0,0,0"], "--eye/--target: eye equals target"),
        (
            &["--eye", "5,5,5", "--target", "5,5,5"],
            "eye equals target",
        ),
        (&["--up", "0,0,0"], "--up: is the zero vector"),
        (
            &["--up", "0,0,-4"],
            "--up: is parallel to the view direction",
        ),
    ];
    for (extra, want) in cases {
        let mut args = base.clone();
        args.extend_from_slice(extra);
        let o = run(&args);
        assert_bad(&o, want);
        if !want.contains("equals") {
            assert!(!stderr(&o).contains("equals"), "{extra:?}: {}", stderr(&o));
        }
        assert!(!out.exists());
    }
    // Far but fine.
    let mut args = base.clone();
    args.extend_from_slice(&["--eye", "0,0,1e18", "--far", "2e18"]);
    assert_ok(&run(&args));
}

#[test]
fn failed_runs_leave_no_temporary_files() {
    let t = Tmp::new("tmpfiles");
    let tex = t.tile();
    let mesh = t.write("m.obj", QUAD);
    // The Rust file's path is a directory: refused after the .bin was staged.
    std::fs::create_dir(t.path("tex.rs")).unwrap();
    let o = run(&[
        "bake",
        "--texture",
        s(&tex),
        "--mesh",
        s(&mesh),
        "--out",
        s(&t.path("tex.rs")),
    ]);
    assert_bad(&o, "tex.rs: is a directory");
    // The .bin path is a directory.
    std::fs::create_dir(t.path("b.bin")).unwrap();
    let o = run(&["bake", "--texture", s(&tex), "--out", s(&t.path("b.rs"))]);
    assert_bad(&o, "b.bin: is a directory");
    // The PNG's path is a directory.
    std::fs::create_dir(t.path("o.png")).unwrap();
    let o = run(&render_args(
        s(&mesh),
        s(&tex),
        s(&t.path("o.png")),
        "32",
        "32",
    ));
    assert_bad(&o, "o.png: is a directory");
    // A demo directory that is a file.
    let o = run(&["demo", "--out", s(&t.path("m.obj"))]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(t.files(), ["b.bin", "m.obj", "o.png", "tex.rs", "tile.png"]);
    for d in ["b.bin", "o.png", "tex.rs"] {
        assert_eq!(std::fs::read_dir(t.path(d)).unwrap().count(), 0, "{d}");
    }
}

#[cfg(unix)]
#[test]
fn out_through_a_symlink_writes_its_target() {
    use std::os::unix::fs::symlink;
    let t = Tmp::new("symlink");
    let tex = t.tile();
    let mesh = t.write("m.obj", QUAD);
    std::fs::create_dir(t.path("real")).unwrap();
    let real = t.path("real/picture.png");
    std::fs::write(&real, "old").unwrap();
    let link = t.path("link.png");
    symlink(&real, &link).unwrap();
    let o = run(&render_args(s(&mesh), s(&tex), s(&link), "32", "32"));
    assert_ok(&o);
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read_link(&link).unwrap(), real);
    assert_eq!(read(&real).dimensions(), (32, 32));
    // bake through a link: the link's target written, its .bin beside the
    // target (where the target's include_bytes! looks), the link kept.
    let rs = t.path("real/assets.rs");
    std::fs::write(&rs, "old").unwrap();
    symlink(&rs, t.path("tex.rs")).unwrap();
    let o = run(&[
        "bake",
        "--mesh",
        s(&mesh),
        "--texture",
        s(&tex),
        "--out",
        s(&t.path("tex.rs")),
    ]);
    assert_ok(&o);
    let src = std::fs::read_to_string(&rs).unwrap();
    assert!(src.contains("pub static M_POSITIONS"), "{src}");
    assert!(src.contains("include_bytes!(\"assets.bin\")"), "{src}");
    assert_eq!(std::fs::read(t.path("real/assets.bin")).unwrap().len(), 8);
    assert!(!t.path("tex.bin").exists());
    assert!(
        std::fs::symlink_metadata(t.path("tex.rs"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    // A dangling link is refused and left alone.
    let dangling = t.path("dangling.png");
    symlink(t.path("nowhere/x.png"), &dangling).unwrap();
    let o = run(&render_args(s(&mesh), s(&tex), s(&dangling), "32", "32"));
    assert_bad(
        &o,
        "dangling.png: is a symbolic link to a file that cannot be reached",
    );
    assert!(
        std::fs::symlink_metadata(&dangling)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(!t.path("nowhere").exists());
    let mut names = t.files();
    names.retain(|n| n.starts_with('.'));
    assert!(names.is_empty(), "{names:?}");
    assert_eq!(
        std::fs::read_dir(t.path("real")).unwrap().count(),
        3,
        "no temporary files left beside the targets"
    );
}

#[test]
fn control_characters_in_messages_are_escaped() {
    let t = Tmp::new("escape");
    let tex = t.tile();
    let out = t.path("out.png");
    let mesh = t.write("m.obj", "v 0 0 0\x1b[31m\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let o = run(&render_args(s(&mesh), s(&tex), s(&out), "32", "32"));
    assert_bad(&o, "m.obj:1: bad number '0\\u{1b}[31m'");
    let mesh = t.write("n.obj", "v 0 0 0\nvt 0 0\x07\n");
    let o = run(&render_args(s(&mesh), s(&tex), s(&out), "32", "32"));
    assert_bad(&o, "n.obj:2: bad number '0\\u{7}'");
    // A file name with a newline and an escape character.
    let odd = t.path("a\nb\x1b.obj");
    let o = run(&render_args(s(&odd), s(&tex), s(&out), "32", "32"));
    assert_bad(&o, "a\\nb\\u{1b}.obj: cannot read");
    let err = &o.stderr;
    assert_eq!(err.iter().filter(|&&b| b == b'\n').count(), 1, "one line");
    assert!(!err.contains(&0x1b), "no raw escape character");
}

/// Writes a `w x h` 8-bit RGB PNG row by row (no image held in memory).
fn stream_png(path: &Path, w: u32, h: u32, row: impl Fn(u32, &mut [u8])) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut enc = png::Encoder::new(file, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Fast);
    let mut writer = enc.write_header().unwrap();
    let mut stream = writer.stream_writer().unwrap();
    let mut buf = vec![0u8; w as usize * 3];
    for y in 0..h {
        row(y, &mut buf);
        std::io::Write::write_all(&mut stream, &buf).unwrap();
    }
    stream.finish().unwrap();
}

#[test]
fn textures_up_to_the_documented_maximum_decode() {
    // 16384 x 11000 RGB: 540 MB decoded, past `image`'s default 512 MiB
    // limit but inside fixel's 16384 x 16384.
    let t = Tmp::new("hugetex");
    let (w, h) = (16384u32, 11000u32);
    let tex = t.path("huge.png");
    stream_png(&tex, w, h, |y, row| {
        for (x, px) in row.chunks_exact_mut(3).enumerate() {
            let left = (x as u32) < w / 2;
            px.copy_from_slice(if y < h / 2 {
                if left { &RED } else { &GREEN }
            } else if left {
                &BLUE
            } else {
                &WHITE
            });
        }
    });
    let mesh = t.write("m.obj", QUAD);
    let out = t.path("out.png");
    let mut args = render_args(s(&mesh), s(&tex), s(&out), "64", "48");
    args.extend_from_slice(&["--format", "rgb565"]);
    let o = run(&args);
    assert_ok(&o);
    let img = read(&out);
    assert_eq!(quadrants(&img), [RED, GREEN, BLUE, WHITE, BLACK]);
}
