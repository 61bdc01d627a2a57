//! The reference's own material descriptions (conventions §5 to §8), in plain data.

use image::RgbImage;

/// Texture filter (conventions §5, §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Filter {
    /// The texel containing the sample point.
    Nearest,
    /// Bilinear (trilinear for volumes), weights `f`.
    Bilinear,
    /// Hermite weights `3f^2 - 2f^3` (notes' `u''`).
    Hermite,
}

/// Where texel values sit for the bilinear and Hermite filters (conventions §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    /// At texel centres, `s' = s - 0.5` (as GPUs).
    Centre,
    /// At texel corners, `s' = s` (the notes' formula as written).
    Corner,
}

/// Wrap of an integer texel index (conventions §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wrap {
    /// `i mod n`, Euclidean.
    Repeat,
    /// `min(max(i, 0), n - 1)`.
    Clamp,
    /// GL's mirrored repeat.
    Mirror,
}

impl Wrap {
    /// The wrapped index of `i` in a table `n` wide (`n >= 1`).
    pub fn apply(self, i: i64, n: usize) -> usize {
        let n = n.max(1) as i64;
        let w = match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::Clamp => i.clamp(0, n - 1),
            Wrap::Mirror => {
                let m = i.rem_euclid(2 * n);
                if m >= n { 2 * n - 1 - m } else { m }
            }
        };
        w as usize
    }

    /// The period in texels of this wrap on a table `n` wide, if it is
    /// periodic (`n` for repeat, `2n` for mirror, none for clamp).
    pub fn period(self, n: usize) -> Option<f64> {
        match self {
            Wrap::Repeat => Some(n as f64),
            Wrap::Mirror => Some(2.0 * n as f64),
            Wrap::Clamp => None,
        }
    }
}

/// A 2-D texture (conventions §5): 8-bit RGB texels (already widened from
/// Rgb565 or Gray8 by the caller), filter, origin, wraps, modulation.
#[derive(Debug, Clone, PartialEq)]
pub struct RefTexture {
    /// The texels; pixel `(i, j)` of the image is texel column `i`, row `j`.
    pub texels: RgbImage,
    /// The filter.
    pub filter: Filter,
    /// Texel origin for bilinear and Hermite.
    pub origin: Origin,
    /// Wrap along u (columns).
    pub wrap_u: Wrap,
    /// Wrap along v (rows).
    pub wrap_v: Wrap,
    /// Multiply by the interpolated vertex colour: `round(tex * k / 255)`.
    pub modulate: bool,
}

impl RefTexture {
    /// A texture with the given filter, centre origin, repeat both ways, no modulation.
    pub fn new(texels: RgbImage, filter: Filter) -> Self {
        RefTexture {
            texels,
            filter,
            origin: Origin::Centre,
            wrap_u: Wrap::Repeat,
            wrap_v: Wrap::Repeat,
            modulate: false,
        }
    }

    /// Texels widened from a table of `[u8; 3]`, `w` by `h`, row-major.
    /// Panics if the table's length is not `w * h`.
    pub fn from_rgb(w: u32, h: u32, texels: &[[u8; 3]], filter: Filter) -> Self {
        assert_eq!(texels.len(), (w * h) as usize, "texel table length");
        let img = RgbImage::from_fn(w, h, |x, y| image::Rgb(texels[(y * w + x) as usize]));
        Self::new(img, filter)
    }

    /// A Gray8 table widened to `(l, l, l)`.
    pub fn from_gray(w: u32, h: u32, texels: &[u8], filter: Filter) -> Self {
        let rgb: Vec<[u8; 3]> = texels.iter().map(|&l| [l; 3]).collect();
        Self::from_rgb(w, h, &rgb, filter)
    }

    /// Sets the origin.
    pub fn with_origin(mut self, origin: Origin) -> Self {
        self.origin = origin;
        self
    }

    /// Sets both wraps.
    pub fn with_wrap(mut self, wrap_u: Wrap, wrap_v: Wrap) -> Self {
        self.wrap_u = wrap_u;
        self.wrap_v = wrap_v;
        self
    }

    /// Sets modulation by the vertex colour.
    pub fn with_modulate(mut self, modulate: bool) -> Self {
        self.modulate = modulate;
        self
    }

    /// Width and height in texels.
    pub fn size(&self) -> (usize, usize) {
        (self.texels.width() as usize, self.texels.height() as usize)
    }
}

/// The texels of a volume, index `x + y W + z W H`.
#[derive(Debug, Clone, PartialEq)]
pub enum VolumeTexels {
    /// Gray8, read as `(l, l, l)`.
    Gray(Vec<u8>),
    /// RGB 8-bit.
    Rgb(Vec<[u8; 3]>),
}

/// A 3-D texture array (conventions §6), always repeat, origin centre.
#[derive(Debug, Clone, PartialEq)]
pub struct RefVolume {
    /// Size `[W, H, D]`.
    pub size: [usize; 3],
    /// The texels.
    pub texels: VolumeTexels,
    /// `q = p * scale + offset`, per axis.
    pub scale: [f64; 3],
    /// See `scale`.
    pub offset: [f64; 3],
    /// The filter (nearest, trilinear or tri-Hermite).
    pub filter: Filter,
}

impl RefVolume {
    /// A gray volume. Panics if the table's length is not `w h d`.
    pub fn gray(size: [usize; 3], texels: Vec<u8>, filter: Filter) -> Self {
        assert_eq!(texels.len(), size[0] * size[1] * size[2], "volume length");
        RefVolume {
            size,
            texels: VolumeTexels::Gray(texels),
            scale: [1.0; 3],
            offset: [0.0; 3],
            filter,
        }
    }

    /// A gray volume of pseudo-random values from `seed` (a SplitMix64
    /// stream, for tests of the reference; to compare with the core, pass
    /// the core's own noise table to [`RefVolume::gray`]).
    pub fn random_gray(size: [usize; 3], seed: u64, filter: Filter) -> Self {
        let mut state = seed;
        let texels = (0..size[0] * size[1] * size[2])
            .map(|_| {
                state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
                let mut z = state;
                z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
                z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
                (z ^ (z >> 31)) as u8
            })
            .collect();
        Self::gray(size, texels, filter)
    }

    /// Sets scale and offset.
    pub fn with_transform(mut self, scale: [f64; 3], offset: [f64; 3]) -> Self {
        self.scale = scale;
        self.offset = offset;
        self
    }

    /// The texel at wrapped integer coordinates, as RGB.
    pub fn texel(&self, x: usize, y: usize, z: usize) -> [u8; 3] {
        let i = x + y * self.size[0] + z * self.size[0] * self.size[1];
        match &self.texels {
            VolumeTexels::Gray(t) => [t[i]; 3],
            VolumeTexels::Rgb(t) => t[i],
        }
    }
}

/// The three stripe functions of notes 11.1 (conventions §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StripeKind {
    /// `c0` if `sin(x_p) > 0` else `c1` (w unused).
    Hard,
    /// `c0` if `sin(pi x_p / w) > 0` else `c1`.
    Width,
    /// `t = (1 + sin(pi x_p / w)) / 2`, `(1 - t) c0 + t c1`.
    Smooth,
}

/// A material of the reference renderer.
#[derive(Debug, Clone, PartialEq)]
pub enum RefMaterial {
    /// One colour.
    Flat([u8; 3]),
    /// The interpolated per-vertex colour.
    VertexColor,
    /// A 2-D texture at the interpolated uv.
    Texture(RefTexture),
    /// A 3-D texture array at the interpolated object-space point.
    Volume(RefVolume),
    /// Solid stripes along `dir` (not normalised).
    Stripes {
        /// Which stripe function.
        kind: StripeKind,
        /// `x_p = dot(p, dir)`.
        dir: [f64; 3],
        /// Stripe width.
        w: f64,
        /// Colour where the sine is positive (or at `t = 0`).
        c0: [u8; 3],
        /// The other colour.
        c1: [u8; 3],
    },
    /// Smooth stripes with `x_p + amplitude (noise(p) - 0.5)`.
    Marble {
        /// `x_p = dot(p, dir)`.
        dir: [f64; 3],
        /// Stripe width.
        w: f64,
        /// Noise amplitude, in units of `x_p`.
        amplitude: f64,
        /// The value noise volume; sampled tri-Hermite whatever its `filter`.
        noise: RefVolume,
        /// Colour at `t = 0`.
        c0: [u8; 3],
        /// Colour at `t = 1`.
        c1: [u8; 3],
    },
    /// A 2-D texture at the sphere map of the interpolated object-space point.
    SphereMap(RefTexture),
}

impl RefMaterial {
    /// The 2-D texture of a texture or sphere-map material.
    pub fn texture(&self) -> Option<&RefTexture> {
        match self {
            RefMaterial::Texture(t) | RefMaterial::SphereMap(t) => Some(t),
            _ => None,
        }
    }
}
