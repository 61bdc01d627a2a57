//! Image metrics: a reference [`RefImage`] against a candidate frame (the
//! core's output), and failure images for test messages.

use crate::reference::{Filter, RefImage};
use image::{GrayImage, RgbImage};
use std::fmt;
use std::path::PathBuf;

/// 2^-8, the contract's tolerance for edges and texel boundaries.
pub const TOL: f64 = 1.0 / 256.0;

/// A frame to compare with the reference.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// Colours (pixels not covered are not compared).
    pub rgb: RgbImage,
    /// Coverage, row-major like [`RefImage::covered`].
    pub covered: Vec<bool>,
    /// Per pixel the uv the candidate sampled its 2-D texture at (before
    /// sampling), if it reports them.
    pub uv: Option<Vec<Option<[f64; 2]>>>,
}

impl Candidate {
    /// A candidate with coverage from a mask image (non-zero is covered) and no uv.
    pub fn from_mask(rgb: RgbImage, mask: &GrayImage) -> Self {
        Candidate {
            rgb,
            covered: mask.pixels().map(|p| p.0[0] != 0).collect(),
            uv: None,
        }
    }

    /// Adds per-pixel uv.
    pub fn with_uv(mut self, uv: Vec<Option<[f64; 2]>>) -> Self {
        self.uv = Some(uv);
        self
    }
}

/// What excuses a pixel (thresholds compared with `<`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Pixels whose centre is closer than this to an edge (pixels).
    pub edge: f64,
    /// Nearest-filtered pixels whose sample point is closer than this to a texel boundary (texels).
    pub texel: f64,
    /// Stripe pixels whose sine argument is closer than this to a multiple of pi (radians).
    pub stripe: f64,
    /// Pixels whose depth gap ([`RefImage::depth_gap`]) is below this (depth units of 1/65535).
    pub depth: f64,
}

impl Default for Tolerances {
    /// 2^-8 pixel, 2^-8 texel, 2^-8 radian, 1 depth unit.
    fn default() -> Self {
        Tolerances {
            edge: TOL,
            texel: TOL,
            stripe: TOL,
            depth: 1.0,
        }
    }
}

impl Tolerances {
    /// True if pixel `i`'s colour or uv is excused: near an edge, a depth tie,
    /// a nearest-filter texel boundary or a stripe boundary.
    pub fn excuses_color(&self, r: &RefImage, i: usize) -> bool {
        r.edge_dist[i] < self.edge
            || r.depth_gap[i] < self.depth
            || (r.filter(i) == Some(Filter::Nearest) && r.texel_dist[i] < self.texel)
            || r.stripe_dist[i] < self.stripe
    }
}

/// The result of comparing a candidate with the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Pixels in the frame.
    pub pixels: usize,
    /// Pixels where exactly one of reference and candidate is covered.
    pub coverage_mismatch: usize,
    /// Of those, the ones not within `edge` of an edge.
    pub coverage_mismatch_unexcused: usize,
    /// First unexcused coverage mismatch `(x, y)`.
    pub first_coverage_mismatch: Option<(u32, u32)>,
    /// Pixels covered in both (the colour statistics are over these).
    pub compared: usize,
    /// Of those, pixels with identical 8-bit colour.
    pub identical: usize,
    /// `100 * identical / compared` (100 when nothing is compared).
    pub identical_pct: f64,
    /// Max abs difference per channel against the rounded reference.
    pub max_abs: [u8; 3],
    /// The same over pixels not excused ([`Tolerances::excuses_color`]).
    pub max_abs_unexcused: [u8; 3],
    /// Unexcused pixel with the largest channel difference.
    pub worst: Option<(u32, u32)>,
    /// Mean abs difference per channel against the rounded reference.
    pub mean_abs: [f64; 3],
    /// Max abs difference per channel against the unrounded reference colour.
    pub max_abs_unrounded: [f64; 3],
    /// PSNR in dB over compared pixels and channels (infinite when identical).
    pub psnr: f64,
    /// Pixels with both uvs, a 2-D texture, not excused: the uv statistics are over these.
    pub uv_samples: usize,
    /// Max texture-coordinate error in texels (max over the two axes, modulo
    /// the period for repeat and mirror).
    pub uv_max_texels: f64,
    /// 99.9th percentile of the same.
    pub uv_p999_texels: f64,
    /// Pixel of the largest uv error.
    pub uv_worst: Option<(u32, u32)>,
}

/// Difference of two texel coordinates, reduced modulo `period` to `[-period/2, period/2]`.
pub fn texel_diff(a: f64, b: f64, period: Option<f64>) -> f64 {
    let d = a - b;
    match period {
        Some(p) if p > 0.0 => d - p * (d / p).round(),
        _ => d,
    }
}

/// Compares `cand` with `reference`. Panics if the sizes differ.
pub fn compare(reference: &RefImage, cand: &Candidate, tol: &Tolerances) -> Comparison {
    let (w, h) = (reference.width, reference.height);
    assert_eq!(cand.rgb.dimensions(), (w, h), "candidate image size");
    assert_eq!(
        cand.covered.len(),
        reference.len(),
        "candidate coverage length"
    );
    if let Some(uv) = &cand.uv {
        assert_eq!(uv.len(), reference.len(), "candidate uv length");
    }
    let mut c = Comparison {
        pixels: reference.len(),
        coverage_mismatch: 0,
        coverage_mismatch_unexcused: 0,
        first_coverage_mismatch: None,
        compared: 0,
        identical: 0,
        identical_pct: 100.0,
        max_abs: [0; 3],
        max_abs_unexcused: [0; 3],
        worst: None,
        mean_abs: [0.0; 3],
        max_abs_unrounded: [0.0; 3],
        psnr: f64::INFINITY,
        uv_samples: 0,
        uv_max_texels: 0.0,
        uv_p999_texels: 0.0,
        uv_worst: None,
    };
    let mut sum = [0.0f64; 3];
    let mut sq = 0.0f64;
    let mut worst_diff = 0u8;
    let mut uv_errs: Vec<f64> = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let i = reference.index(x, y);
            let (rc, cc) = (reference.covered[i], cand.covered[i]);
            if rc != cc {
                c.coverage_mismatch += 1;
                if reference.edge_dist[i] >= tol.edge {
                    c.coverage_mismatch_unexcused += 1;
                    c.first_coverage_mismatch.get_or_insert((x, y));
                }
                continue;
            }
            if !rc {
                continue;
            }
            c.compared += 1;
            let a = reference.rgb.get_pixel(x, y).0;
            let b = cand.rgb.get_pixel(x, y).0;
            let f = reference.color.get_pixel(x, y).0;
            if a == b {
                c.identical += 1;
            }
            let excused = tol.excuses_color(reference, i);
            for k in 0..3 {
                let d = a[k].abs_diff(b[k]);
                c.max_abs[k] = c.max_abs[k].max(d);
                sum[k] += f64::from(d);
                sq += f64::from(d) * f64::from(d);
                let du = (f64::from(f[k]) - f64::from(b[k])).abs();
                c.max_abs_unrounded[k] = c.max_abs_unrounded[k].max(du);
                if !excused {
                    c.max_abs_unexcused[k] = c.max_abs_unexcused[k].max(d);
                    if d > worst_diff {
                        worst_diff = d;
                        c.worst = Some((x, y));
                    }
                }
            }
            let (Some(cuv), Some(ruv), Some(info)) = (
                cand.uv.as_ref().and_then(|u| u[i]),
                reference.uv[i],
                reference.tex_info(i),
            ) else {
                continue;
            };
            if reference.edge_dist[i] < tol.edge || reference.depth_gap[i] < tol.depth {
                continue;
            }
            let mut e = 0.0f64;
            for k in 0..2 {
                let n = info.size[k] as f64;
                let d = texel_diff(cuv[k] * n, ruv[k] * n, info.wrap[k].period(info.size[k]));
                e = e.max(d.abs());
            }
            if e > c.uv_max_texels || e.is_nan() {
                c.uv_max_texels = e;
                c.uv_worst = Some((x, y));
            }
            uv_errs.push(e);
        }
    }
    if c.compared > 0 {
        let n = c.compared as f64;
        c.identical_pct = 100.0 * c.identical as f64 / n;
        c.mean_abs = sum.map(|s| s / n);
        let mse = sq / (3.0 * n);
        c.psnr = if mse > 0.0 {
            10.0 * (255.0 * 255.0 / mse).log10()
        } else {
            f64::INFINITY
        };
    }
    c.uv_samples = uv_errs.len();
    if !uv_errs.is_empty() {
        uv_errs.sort_by(f64::total_cmp);
        let k = ((uv_errs.len() as f64 * 0.999).ceil() as usize).clamp(1, uv_errs.len()) - 1;
        c.uv_p999_texels = uv_errs[k];
    }
    c
}

impl fmt::Display for Comparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "coverage mismatches {} ({} unexcused, first {:?}); {} compared, {:.3}% identical; \
             max abs {:?} ({:?} unexcused, worst {:?}), mean abs [{:.4}, {:.4}, {:.4}], \
             max vs unrounded [{:.3}, {:.3}, {:.3}], PSNR {:.2} dB; \
             uv over {} px: max {:.6} texel (at {:?}), p99.9 {:.6}",
            self.coverage_mismatch,
            self.coverage_mismatch_unexcused,
            self.first_coverage_mismatch,
            self.compared,
            self.identical_pct,
            self.max_abs,
            self.max_abs_unexcused,
            self.worst,
            self.mean_abs[0],
            self.mean_abs[1],
            self.mean_abs[2],
            self.max_abs_unrounded[0],
            self.max_abs_unrounded[1],
            self.max_abs_unrounded[2],
            self.psnr,
            self.uv_samples,
            self.uv_max_texels,
            self.uv_worst,
            self.uv_p999_texels,
        )
    }
}

/// Paths of the images written for a failure.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FailurePaths {
    /// The reference's rounded image.
    pub reference: PathBuf,
    /// The candidate's image.
    pub candidate: PathBuf,
    /// The amplified difference.
    pub diff: PathBuf,
}

impl fmt::Display for FailurePaths {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "reference {}, candidate {}, diff {}",
            self.reference.display(),
            self.candidate.display(),
            self.diff.display()
        )
    }
}

/// The folder failure images go to: `target/fixel-failures` of the workspace.
pub fn failure_dir() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../target/fixel-failures"
    ))
}

/// The difference image: per channel `min(255, 32 |ref - cand|)` where both
/// are covered; magenta at unexcused coverage mismatches, dark blue at
/// excused ones; black elsewhere.
pub fn diff_image(reference: &RefImage, cand: &Candidate, tol: &Tolerances) -> RgbImage {
    RgbImage::from_fn(reference.width, reference.height, |x, y| {
        let i = reference.index(x, y);
        let (rc, cc) = (reference.covered[i], cand.covered[i]);
        if rc != cc {
            return image::Rgb(if reference.edge_dist[i] < tol.edge {
                [0, 0, 96]
            } else {
                [255, 0, 255]
            });
        }
        let a = reference.rgb.get_pixel(x, y).0;
        let b = cand.rgb.get_pixel(x, y).0;
        image::Rgb([0, 1, 2].map(|k| (u32::from(a[k].abs_diff(b[k])) * 32).min(255) as u8))
    })
}

/// Writes `NAME-reference.png`, `NAME-candidate.png` and `NAME-diff.png`
/// (see [`diff_image`]) under [`failure_dir`]; returns their paths.
pub fn write_failure(
    name: &str,
    reference: &RefImage,
    cand: &Candidate,
    tol: &Tolerances,
) -> Result<FailurePaths, image::ImageError> {
    let dir = failure_dir();
    std::fs::create_dir_all(&dir).map_err(image::ImageError::IoError)?;
    let paths = FailurePaths {
        reference: dir.join(format!("{name}-reference.png")),
        candidate: dir.join(format!("{name}-candidate.png")),
        diff: dir.join(format!("{name}-diff.png")),
    };
    reference.rgb.save(&paths.reference)?;
    cand.rgb.save(&paths.candidate)?;
    diff_image(reference, cand, tol).save(&paths.diff)?;
    Ok(paths)
}

/// Compares and, if `accept` rejects the comparison, writes the failure
/// images and returns a message naming them.
pub fn check(
    name: &str,
    reference: &RefImage,
    cand: &Candidate,
    tol: &Tolerances,
    accept: impl FnOnce(&Comparison) -> bool,
) -> Result<Comparison, String> {
    let c = compare(reference, cand, tol);
    if accept(&c) {
        return Ok(c);
    }
    let files = match write_failure(name, reference, cand, tol) {
        Ok(p) => p.to_string(),
        Err(e) => format!("(could not write images: {e})"),
    };
    Err(format!("{name}: {c}; images: {files}"))
}
