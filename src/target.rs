//! Where pixels go: the caller's framebuffer slice (a whole screen or a band
//! of rows of a taller one), an optional `u16` depth buffer, and an adapter
//! that sends a finished band to any embedded-graphics `DrawTarget`.
//!
//! This is the only stage that writes memory, and it writes only inside the
//! slices it was given: every row it hands out is a checked sub-slice.

use core::convert::Infallible;

use crate::Error;
use embedded_graphics_core::{
    Pixel,
    draw_target::DrawTarget,
    geometry::OriginDimensions,
    pixelcolor::PixelColor,
    prelude::{Point, Size},
    primitives::Rectangle,
};

/// The largest screen width and height fixel draws (window coordinates
/// then fit its fixed-point edge functions with room for the guard band).
pub const MAX_SCREEN: usize = 4096;

/// The value a cleared depth buffer holds: the far plane.
pub const DEPTH_FAR: u16 = u16::MAX;

/// A framebuffer the caller owns: rows `y0 .. y0 + rows` of a screen
/// `width x screen_height` pixels, row `y` of the band starting at
/// `pixels[y * stride]`, with an optional depth buffer of `width x rows`.
///
/// ```
/// use embedded_graphics_core::pixelcolor::{Rgb565, RgbColor};
/// use fixel::Framebuffer;
/// let mut pixels = [Rgb565::BLACK; 320 * 16];
/// let mut depth = [0u16; 320 * 16];
/// // Rows 32..48 of a 320x240 screen.
/// let fb = Framebuffer::band(&mut pixels, 320, 240, 320, 32, 16).unwrap()
///     .with_depth(&mut depth).unwrap();
/// assert_eq!((fb.y0(), fb.rows()), (32, 16));
/// assert!(Framebuffer::new(&mut [Rgb565::BLACK; 10], 4, 4, 4).is_err());
/// ```
#[derive(Debug)]
pub struct Framebuffer<'a, C> {
    pixels: &'a mut [C],
    depth: Option<&'a mut [u16]>,
    width: usize,
    stride: usize,
    screen_height: usize,
    y0: usize,
    rows: usize,
}

impl<'a, C: PixelColor> Framebuffer<'a, C> {
    /// A whole screen of `width x height` with the given row `stride`.
    pub fn new(
        pixels: &'a mut [C],
        width: usize,
        height: usize,
        stride: usize,
    ) -> Result<Self, Error> {
        Self::band(pixels, width, height, stride, 0, height)
    }

    /// Rows `y0 .. y0 + rows` of a screen `width x screen_height` with row
    /// `stride`: the arguments of [`Framebuffer::new`], then the band's.
    ///
    /// ```
    /// use fixel::Framebuffer;
    /// use fixel::pixelcolor::{Rgb565, RgbColor};
    /// let mut band = [Rgb565::BLACK; 240 * 16];
    /// // Rows 32..48 of a portrait 240 x 320 screen.
    /// let fb = Framebuffer::band(&mut band, 240, 320, 240, 32, 16).unwrap();
    /// assert_eq!((fb.width(), fb.screen_height(), fb.y0(), fb.rows()), (240, 320, 32, 16));
    /// // Width and stride swapped: caught here, not at row 240.
    /// assert!(Framebuffer::band(&mut band, 320, 320, 240, 32, 16).is_err());
    /// ```
    pub fn band(
        pixels: &'a mut [C],
        width: usize,
        screen_height: usize,
        stride: usize,
        y0: usize,
        rows: usize,
    ) -> Result<Self, Error> {
        if width == 0 || screen_height == 0 || rows == 0 {
            return Err(Error::ZeroSize);
        }
        if width > MAX_SCREEN || screen_height > MAX_SCREEN {
            return Err(Error::TooLarge { max: MAX_SCREEN });
        }
        if stride < width {
            return Err(Error::StrideTooSmall { stride, width });
        }
        if y0 >= screen_height || rows > screen_height - y0 {
            return Err(Error::BandOutsideScreen {
                y0,
                rows,
                height: screen_height,
            });
        }
        // Checked: a huge stride must be an error, not a wrapped length
        // that lets two rows share pixels.
        let needed = (rows - 1)
            .checked_mul(stride)
            .and_then(|n| n.checked_add(width))
            .ok_or(Error::SliceTooShort {
                len: pixels.len(),
                needed: usize::MAX,
            })?;
        if pixels.len() < needed {
            return Err(Error::SliceTooShort {
                len: pixels.len(),
                needed,
            });
        }
        Ok(Framebuffer {
            pixels,
            depth: None,
            width,
            stride,
            screen_height,
            y0,
            rows,
        })
    }

    /// Adds a depth buffer of `width x rows` (stride `width`); draws then
    /// test less-than against it.
    pub fn with_depth(mut self, depth: &'a mut [u16]) -> Result<Self, Error> {
        let needed = self.depth_len();
        if depth.len() < needed {
            return Err(Error::SliceTooShort {
                len: depth.len(),
                needed,
            });
        }
        self.depth = Some(depth);
        Ok(self)
    }

    /// Screen width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }
    /// Height of the whole screen the band belongs to.
    pub fn screen_height(&self) -> usize {
        self.screen_height
    }
    /// First screen row of the band.
    pub fn y0(&self) -> usize {
        self.y0
    }
    /// Rows in the band.
    pub fn rows(&self) -> usize {
        self.rows
    }
    /// Whether a depth buffer is attached.
    pub fn has_depth(&self) -> bool {
        self.depth.is_some()
    }

    /// Elements of the depth buffer in use: `width * rows` (both at most
    /// [`MAX_SCREEN`], so at most 2^24; saturating all the same).
    fn depth_len(&self) -> usize {
        self.width.saturating_mul(self.rows)
    }

    /// Fills the band's pixels with `color` and its depth (if any) with
    /// [`DEPTH_FAR`]; only the band's rectangle is written (a longer depth
    /// slice keeps its elements past `width * rows`).
    pub fn clear(&mut self, color: C) {
        for y in 0..self.rows {
            if let Some(row) = self
                .pixels
                .get_mut(y * self.stride..y * self.stride + self.width)
            {
                row.fill(color);
            }
        }
        let n = self.depth_len();
        if let Some(d) = self.depth.as_deref_mut().and_then(|d| d.get_mut(..n)) {
            d.fill(DEPTH_FAR);
        }
    }

    /// Moves the band to start at screen row `y0` (same size), e.g. to
    /// draw a tall screen band by band through one small buffer.
    pub fn set_y0(&mut self, y0: usize) -> Result<(), Error> {
        if y0 >= self.screen_height || self.rows > self.screen_height - y0 {
            return Err(Error::BandOutsideScreen {
                y0,
                rows: self.rows,
                height: self.screen_height,
            });
        }
        self.y0 = y0;
        Ok(())
    }

    /// Pixel at screen coordinates `(x, y)`, if it lies in the band.
    pub fn pixel(&self, x: usize, y: usize) -> Option<C> {
        if x >= self.width || y < self.y0 || y >= self.y0 + self.rows {
            return None;
        }
        self.pixels.get((y - self.y0) * self.stride + x).copied()
    }

    /// Depth at screen coordinates `(x, y)`, if there is a depth buffer and the pixel is in the band.
    pub fn depth_at(&self, x: usize, y: usize) -> Option<u16> {
        if x >= self.width || y < self.y0 || y >= self.y0 + self.rows {
            return None;
        }
        self.depth
            .as_deref()?
            .get((y - self.y0) * self.width + x)
            .copied()
    }

    /// Columns `a..b` of band row `y` (0-based in the band) as pixel and
    /// depth slices, or `None` unless `a <= b <= width`, the row is in the
    /// band and, with `DEPTH`, there is a depth buffer; without `DEPTH` the
    /// depth slice is empty. (The products cannot overflow: the buffers'
    /// sizes were checked.) The draw loop's one call, specialised by
    /// `DEPTH` as it is (one test fewer a row: M4 nearest span16 75.8 ->
    /// 74.2 insns/px).
    #[inline]
    pub(crate) fn span_mut<const DEPTH: bool>(
        &mut self,
        y: usize,
        a: usize,
        b: usize,
    ) -> Option<(&mut [C], &mut [u16])> {
        if b > self.width {
            return None;
        }
        let start = y * self.stride;
        let pixels = self.pixels.get_mut(start + a..start + b)?;
        let depth: &mut [u16] = if DEPTH {
            // (Without one: on ARMv6-M an empty slice, whose range check
            // then fails, fewer registers to juggle than the branch:
            // nearest span16 220.9 -> 219.3 insns/px; on the M4 the branch,
            // where the empty slice took 73.5 against 73.4.)
            let d = match self.depth.as_deref_mut() {
                Some(d) => d,
                None if cfg!(fixel_mul16) => &mut [],
                None => return None,
            };
            d.get_mut(y * self.width + a..y * self.width + b)?
        } else {
            &mut []
        };
        Some((pixels, depth))
    }

    /// Sends the band to `display` at its place on the screen, with one
    /// `fill_contiguous` call.
    pub fn flush_to<D: DrawTarget<Color = C>>(&self, display: &mut D) -> Result<(), D::Error> {
        let area = Rectangle::new(
            Point::new(0, self.y0 as i32),
            Size::new(self.width as u32, self.rows as u32),
        );
        let (w, s) = (self.width, self.stride);
        let colors = (0..self.rows).flat_map(move |y| {
            self.pixels
                .get(y * s..y * s + w)
                .unwrap_or(&[])
                .iter()
                .copied()
        });
        display.fill_contiguous(&area, colors)
    }

    /// The columns `x0 .. x1` and band rows `r0 .. r1` (0-based in the
    /// band) where `area` (screen coordinates) meets the band; empty ranges
    /// if it misses. Computed in `i64`, so no rectangle can overflow it.
    fn clip(&self, area: &Rectangle) -> (usize, usize, usize, usize) {
        let (ax, ay) = (i64::from(area.top_left.x), i64::from(area.top_left.y));
        let (aw, ah) = (i64::from(area.size.width), i64::from(area.size.height));
        let (w, y0, rows) = (self.width as i64, self.y0 as i64, self.rows as i64);
        let x0 = ax.clamp(0, w);
        let x1 = (ax + aw).clamp(x0, w);
        let r0 = (ay - y0).clamp(0, rows);
        let r1 = (ay + ah - y0).clamp(r0, rows);
        (x0 as usize, x1 as usize, r0 as usize, r1 as usize)
    }
}

/// The whole screen, `width x screen_height`: a band reports the size of
/// the screen it belongs to, so embedded-graphics lays out text and shapes
/// in screen coordinates.
impl<C: PixelColor> OriginDimensions for Framebuffer<'_, C> {
    fn size(&self) -> Size {
        Size::new(self.width as u32, self.screen_height as u32)
    }
}

/// An embedded-graphics target in screen coordinates, for overlays (text,
/// shapes, images) drawn over or under a rendered frame: a band keeps the
/// pixels of its own rows and drops the rest, so the same overlay drawn
/// into every band assembles into the whole picture. No depth test, depth
/// untouched. `fill_contiguous` and `fill_solid` write whole row slices.
///
/// ```
/// use embedded_graphics::mono_font::{MonoTextStyle, ascii::FONT_6X10};
/// use embedded_graphics::pixelcolor::{Rgb565, RgbColor};
/// use embedded_graphics::prelude::*;
/// use embedded_graphics::primitives::{PrimitiveStyle, Rectangle};
/// use embedded_graphics::text::Text;
/// use fixel::Framebuffer;
///
/// // The screen the bands are sent to (here another framebuffer: it is a DrawTarget too).
/// let mut screen = [Rgb565::BLACK; 64 * 32];
/// let mut display = Framebuffer::new(&mut screen, 64, 32, 64).unwrap();
///
/// let mut band = [Rgb565::BLACK; 64 * 8];
/// for y0 in (0..32).step_by(8) {
///     let mut fb = Framebuffer::band(&mut band, 64, 32, 64, y0, 8).unwrap();
///     fb.clear(Rgb565::BLACK);
///     // ... draw the 3-D scene into the band, then the overlay on top:
///     Rectangle::new(Point::new(2, 2), Size::new(60, 28))
///         .into_styled(PrimitiveStyle::with_stroke(Rgb565::GREEN, 1))
///         .draw(&mut fb)
///         .unwrap();
///     Text::new("fixel", Point::new(8, 18), MonoTextStyle::new(&FONT_6X10, Rgb565::WHITE))
///         .draw(&mut fb)
///         .unwrap();
///     fb.flush_to(&mut display).unwrap();
/// }
/// assert_eq!(display.pixel(2, 2), Some(Rgb565::GREEN)); // the rectangle's corners,
/// assert_eq!(display.pixel(61, 29), Some(Rgb565::GREEN)); // from the first and last band
/// assert_eq!(display.pixel(30, 20), Some(Rgb565::BLACK)); // inside: not filled
/// let text = (8..38).flat_map(|x| (8..20).map(move |y| (x, y)));
/// assert!(text.filter(|&(x, y)| display.pixel(x, y) == Some(Rgb565::WHITE)).count() > 30);
/// ```
impl<C: PixelColor> DrawTarget for Framebuffer<'_, C> {
    type Color = C;
    type Error = Infallible;

    fn draw_iter<I>(&mut self, pixels: I) -> Result<(), Infallible>
    where
        I: IntoIterator<Item = Pixel<C>>,
    {
        for Pixel(p, c) in pixels {
            let (Ok(x), Ok(y)) = (usize::try_from(p.x), usize::try_from(p.y)) else {
                continue;
            };
            if x >= self.width || y < self.y0 || y - self.y0 >= self.rows {
                continue;
            }
            if let Some(px) = self.pixels.get_mut((y - self.y0) * self.stride + x) {
                *px = c;
            }
        }
        Ok(())
    }

    fn fill_contiguous<I>(&mut self, area: &Rectangle, colors: I) -> Result<(), Infallible>
    where
        I: IntoIterator<Item = C>,
    {
        let aw = area.size.width as usize;
        let (x0, x1, r0, r1) = self.clip(area);
        if aw == 0 || x0 >= x1 || r0 >= r1 {
            return Ok(());
        }
        // Colours come row by row over the whole `area`: skip those of rows
        // above the band and of columns left and right of the screen.
        let above = (self.y0 + r0) as i64 - i64::from(area.top_left.y);
        let lead = (x0 as i64 - i64::from(area.top_left.x)) as usize;
        let trail = aw - (x1 - x0) - lead;
        let mut colors = colors.into_iter();
        for _ in 0..above {
            if colors.nth(aw - 1).is_none() {
                return Ok(());
            }
        }
        for r in r0..r1 {
            if lead > 0 && colors.nth(lead - 1).is_none() {
                return Ok(());
            }
            let start = r * self.stride;
            let Some(row) = self.pixels.get_mut(start + x0..start + x1) else {
                return Ok(());
            };
            for (p, c) in row.iter_mut().zip(colors.by_ref()) {
                *p = c;
            }
            if trail > 0 && colors.nth(trail - 1).is_none() {
                return Ok(());
            }
        }
        Ok(())
    }

    fn fill_solid(&mut self, area: &Rectangle, color: C) -> Result<(), Infallible> {
        let (x0, x1, r0, r1) = self.clip(area);
        for r in r0..r1 {
            let start = r * self.stride;
            if let Some(row) = self.pixels.get_mut(start + x0..start + x1) {
                row.fill(color);
            }
        }
        Ok(())
    }
}
