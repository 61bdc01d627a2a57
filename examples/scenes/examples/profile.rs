//! Renders one scene a few times, for profilers (callgrind, perf).
//! `cargo run --release -p fixel-scenes --example profile -- SCENE [FRAMES]`
use embedded_graphics_core::pixelcolor::Rgb565;
use fixel::Framebuffer;
use fixel_scenes::frame::{self, Scenes, Summary};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map(String::as_str).unwrap_or("sphere_floor");
    let frames: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let scene = frame::find(name).expect("unknown scene");
    let scenes = Scenes::new();
    let (w, h) = (frame::WIDTH, frame::HEIGHT);
    let mut px = vec![Rgb565::new(0, 0, 0); w * h];
    let mut depth = vec![0u16; w * h];
    let mut stats = fixel::Stats::default();
    for _ in 0..frames {
        let mut fb = Framebuffer::new(&mut px, w, h, w)
            .unwrap()
            .with_depth(&mut depth)
            .unwrap();
        fb.clear(Rgb565::new(0, 0, 0));
        stats = scenes.draw(scene, &mut fb);
    }
    let mut s = Summary::new();
    s.add(&px, &depth);
    let s = s.finish();
    println!(
        "scene={} crc32={:08X} covered={} {:?}",
        name, s.crc, s.covered, stats
    );
}
