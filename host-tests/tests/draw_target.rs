//! `Framebuffer` as an embedded-graphics `DrawTarget`: screen coordinates,
//! a band keeps only its own rows, the fast paths equal pixel-by-pixel
//! drawing, nothing is written outside the band's rectangle, depth is
//! untouched.

use embedded_graphics_core::Pixel;
use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{Dimensions, OriginDimensions, Point, Size};
use embedded_graphics_core::pixelcolor::{Rgb565, RgbColor};
use embedded_graphics_core::primitives::Rectangle;
use fixel::Framebuffer;

const W: usize = 13;
const H: usize = 11;
const STRIDE: usize = 16;
const GUARD: Rgb565 = Rgb565::new(1, 2, 3);

use fixel_host_tests::rng::Rng;

/// The colour the pattern gives the `k`-th pixel of an area.
fn color(k: usize) -> Rgb565 {
    Rgb565::new((k % 32) as u8, (k / 32 % 64) as u8, 9)
}

/// A random rectangle: mostly near the screen, sometimes at the ends of i32.
fn rect(r: &mut Rng) -> Rectangle {
    let (x, y) = match r.next() % 8 {
        0 => (i32::MIN, i32::MIN + r.range(0, 3) as i32),
        1 => (i32::MAX - r.range(0, 3) as i32, r.range(-3, 12) as i32),
        _ => (r.range(-20, 20) as i32, r.range(-20, 20) as i32),
    };
    let (w, h) = match r.next() % 8 {
        0 => (0, r.range(0, 20) as u32),
        1 => (r.range(0, 30) as u32, u32::MAX),
        _ => (r.range(0, 30) as u32, r.range(0, 30) as u32),
    };
    Rectangle::new(Point::new(x, y), Size::new(w, h))
}

/// The band's buffer: `rows` rows of `STRIDE` with guard cells after.
fn buffers(rows: usize) -> (Vec<Rgb565>, Vec<u16>) {
    (vec![GUARD; STRIDE * rows + 8], vec![0x5555; W * rows + 8])
}

/// Pixel-by-pixel: what the target must hold after filling `area`.
fn expected(area: &Rectangle, y0: usize, rows: usize, pattern: bool) -> Vec<Rgb565> {
    let (mut px, _) = buffers(rows);
    for y in 0..rows {
        for x in 0..W {
            px[y * STRIDE + x] = Rgb565::BLACK;
        }
    }
    let (ax, ay) = (i64::from(area.top_left.x), i64::from(area.top_left.y));
    let aw = i64::from(area.size.width);
    for y in (y0..y0 + rows).map(|y| y as i64) {
        for x in 0..W as i64 {
            let (dx, dy) = (x - ax, y - ay);
            if dx >= 0 && dy >= 0 && dx < aw && dy < i64::from(area.size.height) {
                let k = (dy * aw + dx) as usize;
                px[(y as usize - y0) * STRIDE + x as usize] =
                    if pattern { color(k) } else { Rgb565::RED };
            }
        }
    }
    px
}

#[test]
fn fast_paths_equal_pixel_by_pixel_drawing_in_every_band() {
    let mut r = Rng(15);
    for case in 0..3000 {
        let area = rect(&mut r);
        let rows = r.range(1, H as i64) as usize;
        let y0 = r.range(0, (H - rows) as i64) as usize;
        for mode in 0..3 {
            let (mut px, mut depth) = buffers(rows);
            {
                let fb = Framebuffer::band(&mut px, W, H, STRIDE, y0, rows).unwrap();
                let mut fb = fb.with_depth(&mut depth).unwrap();
                assert_eq!(fb.size(), Size::new(W as u32, H as u32));
                assert_eq!(fb.bounding_box().size, Size::new(W as u32, H as u32));
                // Black inside the rectangle, guards elsewhere (pixels only).
                DrawTarget::clear(&mut fb, Rgb565::BLACK).unwrap();
                let n = (area.size.width as usize).saturating_mul(area.size.height as usize);
                // Finite prefix of the pattern: past 4096 colours the iterator ends
                // early, which must be harmless too.
                let colors = (0..n.min(4096)).map(color);
                match mode {
                    0 => fb.fill_contiguous(&area, colors).unwrap(),
                    1 => fb.fill_solid(&area, Rgb565::RED).unwrap(),
                    _ => {
                        // Pixel by pixel through draw_iter, only where the pattern is defined.
                        let aw = area.size.width as i64;
                        let pts = (0..n.min(4096)).map(|k| {
                            let (dx, dy) = (k as i64 % aw.max(1), k as i64 / aw.max(1));
                            let p = Point::new(
                                (i64::from(area.top_left.x) + dx)
                                    .clamp(i32::MIN.into(), i32::MAX.into())
                                    as i32,
                                (i64::from(area.top_left.y) + dy)
                                    .clamp(i32::MIN.into(), i32::MAX.into())
                                    as i32,
                            );
                            Pixel(p, color(k))
                        });
                        fb.draw_iter(pts).unwrap();
                    }
                }
            }
            assert!(depth.iter().all(|&d| d == 0x5555), "depth touched");
            let n = (area.size.width as u64) * u64::from(area.size.height);
            if mode == 1 || n <= 4096 {
                let want = expected(&area, y0, rows, mode != 1);
                assert_eq!(
                    px, want,
                    "case {case} mode {mode} area {area:?} band {y0}+{rows}"
                );
            } else {
                // Truncated pattern: still nothing outside the rectangle.
                for (i, &p) in px.iter().enumerate() {
                    if !(i / STRIDE < rows && i % STRIDE < W) {
                        assert_eq!(p, GUARD, "case {case}: write outside at {i}");
                    }
                }
            }
        }
    }
}

#[test]
fn bands_assemble_the_overlay_of_the_whole_screen() {
    let area = Rectangle::new(Point::new(-2, 3), Size::new(9, 6));
    let mut full = vec![Rgb565::BLACK; W * H];
    {
        let mut fb = Framebuffer::new(&mut full, W, H, W).unwrap();
        fb.fill_contiguous(&area, (0..54).map(color)).unwrap();
    }
    let mut screen = vec![Rgb565::BLUE; W * H];
    {
        let mut display = Framebuffer::new(&mut screen, W, H, W).unwrap();
        for y0 in (0..H).step_by(4) {
            let rows = 4.min(H - y0);
            let mut band = vec![Rgb565::BLACK; W * rows];
            let mut fb = Framebuffer::band(&mut band, W, H, W, y0, rows).unwrap();
            fb.fill_contiguous(&area, (0..54).map(color)).unwrap();
            fb.flush_to(&mut display).unwrap();
        }
    }
    assert_eq!(screen, full);
    assert_eq!(full[3 * W], color(2));
}
