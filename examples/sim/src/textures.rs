//! Procedural textures of the demo, made on the host (with embedded-graphics
//! for the lettering) and handed to fixel as plain Rgb565 tables, as
//! firmware would hold them in flash.

use embedded_graphics::mono_font::MonoTextStyle;
use embedded_graphics::mono_font::ascii::{FONT_6X10, FONT_10X20};
use embedded_graphics::pixelcolor::BinaryColor;
use embedded_graphics::prelude::*;
use embedded_graphics::text::{Alignment, Baseline, Text, TextStyleBuilder};
use embedded_graphics_core::pixelcolor::{Rgb565, Rgb888};
use embedded_graphics_simulator::SimulatorDisplay;

/// A row-major Rgb565 table and its size.
#[derive(Debug, Clone)]
pub struct Table {
    /// Texels, row 0 first.
    pub texels: Vec<Rgb565>,
    /// Width.
    pub width: usize,
    /// Height.
    pub height: usize,
}

impl Table {
    fn from_fn(width: usize, height: usize, f: impl Fn(usize, usize) -> Rgb888) -> Table {
        let texels = (0..width * height)
            .map(|i| Rgb565::from(f(i % width, i / width)))
            .collect();
        Table {
            texels,
            width,
            height,
        }
    }

    fn from_display(d: &SimulatorDisplay<Rgb565>) -> Table {
        let size = d.size();
        let (w, h) = (size.width as usize, size.height as usize);
        let texels = (0..w * h)
            .map(|i| d.get_pixel(Point::new((i % w) as i32, (i / w) as i32)))
            .collect();
        Table {
            texels,
            width: w,
            height: h,
        }
    }
}

/// Side of one cube face in the atlas.
pub const FACE: usize = 64;

/// The cube's atlas: six 64 x 64 faces side by side, each a two-tone
/// checker in its own colour with a border, a large digit 1-6 and the word
/// "fixel" (so orientation and filtering are easy to judge).
pub fn cube_atlas() -> Table {
    const COLORS: [Rgb888; 6] = [
        Rgb888::new(220, 60, 50),
        Rgb888::new(60, 170, 70),
        Rgb888::new(50, 100, 220),
        Rgb888::new(230, 180, 40),
        Rgb888::new(170, 70, 200),
        Rgb888::new(40, 190, 190),
    ];
    let f = FACE as u32;
    let mut d = SimulatorDisplay::<Rgb565>::with_default_color(Size::new(6 * f, f), Rgb565::BLACK);
    for (k, &c) in COLORS.iter().enumerate() {
        let x0 = k as i32 * FACE as i32;
        let dark = Rgb888::new(c.r() / 2, c.g() / 2, c.b() / 2);
        for y in 0..FACE as i32 {
            for x in 0..FACE as i32 {
                let border = x < 3 || y < 3 || x >= FACE as i32 - 3 || y >= FACE as i32 - 3;
                let cell = ((x / 8) + (y / 8)) % 2 == 0;
                let color = match (border, cell) {
                    (true, _) => Rgb888::WHITE,
                    (false, true) => c,
                    (false, false) => dark,
                };
                let _ = Pixel(Point::new(x0 + x, y), Rgb565::from(color)).draw(&mut d);
            }
        }
        let digit = char::from(b'1' + k as u8).to_string();
        big_text(&mut d, &digit, Point::new(x0 + 32, 27), 2, Rgb565::WHITE);
        let style = MonoTextStyle::new(&FONT_6X10, Rgb565::WHITE);
        let centred = TextStyleBuilder::new()
            .alignment(Alignment::Center)
            .baseline(Baseline::Middle)
            .build();
        let _ =
            Text::with_text_style("fixel", Point::new(x0 + 32, 54), style, centred).draw(&mut d);
    }
    Table::from_display(&d)
}

/// Draws `text` in the 10 x 20 font scaled `scale` times, centred on `at`,
/// with a one-pixel black outline.
fn big_text(d: &mut SimulatorDisplay<Rgb565>, text: &str, at: Point, scale: i32, color: Rgb565) {
    let (gw, gh) = (10 * text.len() as u32, 20);
    let mut glyph = SimulatorDisplay::<BinaryColor>::new(Size::new(gw, gh));
    let style = MonoTextStyle::new(&FONT_10X20, BinaryColor::On);
    let _ = Text::with_baseline(text, Point::zero(), style, Baseline::Top).draw(&mut glyph);
    let origin = at - Point::new(gw as i32 * scale / 2, gh as i32 * scale / 2);
    let on = |x: i32, y: i32| {
        x >= 0
            && y >= 0
            && (x as u32) < gw
            && (y as u32) < gh
            && glyph.get_pixel(Point::new(x, y)) == BinaryColor::On
    };
    for y in -1..gh as i32 * scale + 1 {
        for x in -1..gw as i32 * scale + 1 {
            let (gx, gy) = (x.div_euclid(scale), y.div_euclid(scale));
            let p = origin + Point::new(x, y);
            if on(gx, gy) {
                let _ = Pixel(p, color).draw(d);
            } else {
                let near = (-1..=1).any(|dy| {
                    (-1..=1).any(|dx| on((x + dx).div_euclid(scale), (y + dy).div_euclid(scale)))
                });
                if near {
                    let _ = Pixel(p, Rgb565::BLACK).draw(d);
                }
            }
        }
    }
}

/// A `size x size` checker of `cells x cells` squares in `c0` and `c1`.
pub fn checker(size: usize, cells: usize, c0: Rgb888, c1: Rgb888) -> Table {
    let cell = (size / cells).max(1);
    Table::from_fn(size, size, |x, y| {
        if ((x / cell) + (y / cell)).is_multiple_of(2) {
            c0
        } else {
            c1
        }
    })
}

/// The floor tile: a light/dark checker of 2 x 2 squares with thin grout
/// lines, one period per uv unit.
pub fn floor_tile() -> Table {
    Table::from_fn(64, 64, |x, y| {
        let grout = x.is_multiple_of(32) || y.is_multiple_of(32);
        let light = ((x / 32) + (y / 32)).is_multiple_of(2);
        match (grout, light) {
            (true, _) => Rgb888::new(90, 90, 100),
            (false, true) => Rgb888::new(235, 230, 215),
            (false, false) => Rgb888::new(40, 60, 110),
        }
    })
}

/// An equirectangular (sphere-map) picture of an invented planet: oceans
/// and continents from 3-D value noise sampled on the sphere (so there is
/// no seam), ice caps, and a graticule every 30 degrees. `u` is the
/// longitude `theta = atan2(z, x)`, `v` the polar angle from +y
/// (conventions §8).
pub fn globe(width: usize, height: usize) -> Table {
    use std::f64::consts::PI;
    Table::from_fn(width, height, |i, j| {
        let u = (i as f64 + 0.5) / width as f64;
        let v = (j as f64 + 0.5) / height as f64;
        let (theta, phi) = (2.0 * PI * u, PI * v);
        let p = [phi.sin() * theta.cos(), phi.cos(), phi.sin() * theta.sin()];
        let n = fbm([p[0] * 1.8 + 5.0, p[1] * 1.8 + 3.0, p[2] * 1.8 + 1.0]);
        let lat = 90.0 - v * 180.0;
        let lon = u * 360.0;
        let line_lat = (lat / 30.0 - (lat / 30.0).round()).abs() * 30.0 < 0.7;
        let line_lon = (lon / 30.0 - (lon / 30.0).round()).abs() * 30.0 * phi.sin() < 0.7;
        let ice = lat.abs() > 72.0 + 8.0 * n;
        let base = if ice {
            Rgb888::new(240, 245, 250)
        } else if n > 0.53 {
            let t = ((n - 0.53) / 0.25).clamp(0.0, 1.0);
            mix(Rgb888::new(60, 140, 60), Rgb888::new(150, 120, 70), t)
        } else {
            let t = (n / 0.53).clamp(0.0, 1.0);
            mix(Rgb888::new(10, 30, 90), Rgb888::new(40, 110, 190), t)
        };
        if line_lat || line_lon {
            mix(base, Rgb888::new(255, 240, 160), 0.6)
        } else {
            base
        }
    })
}

fn mix(a: Rgb888, b: Rgb888, t: f64) -> Rgb888 {
    let m = |x: u8, y: u8| (f64::from(x) * (1.0 - t) + f64::from(y) * t).round() as u8;
    Rgb888::new(m(a.r(), b.r()), m(a.g(), b.g()), m(a.b(), b.b()))
}

/// Fractal value noise in `[0, 1]` (5 octaves).
fn fbm(p: [f64; 3]) -> f64 {
    let (mut sum, mut amp, mut norm, mut f) = (0.0, 1.0, 0.0, 1.0);
    for _ in 0..5 {
        sum += amp * value_noise([p[0] * f, p[1] * f, p[2] * f]);
        norm += amp;
        amp *= 0.5;
        f *= 2.0;
    }
    sum / norm
}

fn value_noise(p: [f64; 3]) -> f64 {
    let i = p.map(|x| x.floor());
    let t = [p[0] - i[0], p[1] - i[1], p[2] - i[2]].map(|t| t * t * (3.0 - 2.0 * t));
    let at = |dx: i64, dy: i64, dz: i64| hash(i[0] as i64 + dx, i[1] as i64 + dy, i[2] as i64 + dz);
    let lerp = |a: f64, b: f64, t: f64| a + (b - a) * t;
    let x00 = lerp(at(0, 0, 0), at(1, 0, 0), t[0]);
    let x10 = lerp(at(0, 1, 0), at(1, 1, 0), t[0]);
    let x01 = lerp(at(0, 0, 1), at(1, 0, 1), t[0]);
    let x11 = lerp(at(0, 1, 1), at(1, 1, 1), t[0]);
    lerp(lerp(x00, x10, t[1]), lerp(x01, x11, t[1]), t[2])
}

fn hash(x: i64, y: i64, z: i64) -> f64 {
    let mut h = (x as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (y as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ (z as u64).wrapping_mul(0x1656_67B1_9E37_79F9);
    h ^= h >> 31;
    h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h ^= h >> 29;
    (h >> 11) as f64 / (1u64 << 53) as f64
}
