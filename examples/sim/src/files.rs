//! Files in and out: PNG textures in, PNG/GIF/Rust source out, every output
//! written to a temporary file beside it and renamed into place, so a failed
//! run never leaves a half-written file at the output path (nor the
//! temporary file: it is removed on every error path, see [`Staged`]).

use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Seek};
use std::path::{Path, PathBuf};

use image::codecs::png::PngEncoder;
use image::{ImageEncoder, ImageReader, Limits};

use crate::error::{CliError, Result};

/// Largest texture side fixel samples (`fixel::material::texture::MAX_TEXTURE_SIZE`).
pub const MAX_TEXTURE: u32 = fixel::material::texture::MAX_TEXTURE_SIZE as u32;

/// The PNG file signature.
const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// A texture read from a file: `width * height` texels, row-major, row 0
/// the top.
#[derive(Debug, Clone)]
pub struct Texels<C> {
    /// The texels.
    pub texels: Vec<C>,
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
}

/// Fails naming the size if it is larger than fixel's textures.
fn check_side(path: &Path, w: u32, h: u32) -> Result<()> {
    if w > MAX_TEXTURE || h > MAX_TEXTURE {
        return Err(CliError::file(
            path,
            format!(
                "texture is {w}x{h}, larger than the {MAX_TEXTURE}x{MAX_TEXTURE} fixel supports"
            ),
        ));
    }
    Ok(())
}

/// The size of the image at `path`, read from its header (nothing is
/// decoded). Fails naming the file if it cannot be read, is not an image,
/// or is larger than fixel's textures.
pub fn dimensions(path: &Path) -> Result<(u32, u32)> {
    let reader = ImageReader::open(path)
        .and_then(|r| r.with_guessed_format())
        .map_err(|e| CliError::file(path, format!("cannot read: {e}")))?;
    if reader.format().is_none() {
        return Err(CliError::file(path, "not a PNG image"));
    }
    let (w, h) = reader
        .into_dimensions()
        .map_err(|e| CliError::file(path, format!("not a valid image: {e}")))?;
    check_side(path, w, h)?;
    Ok((w, h))
}

/// Reads the image at `path` (PNG, or GIF's first frame) as 8-bit RGB
/// (alpha dropped), each texel turned into `C` by `texel` as it is decoded.
///
/// One copy of the texture is held: a non-interlaced PNG of 8 bits or
/// fewer per channel is decoded row by row straight into the table. Other
/// images (interlaced or 16-bit PNG, GIF) are decoded whole by `image`,
/// converted, and the decoded image dropped before this returns. Any size
/// up to [`MAX_TEXTURE`] per side is accepted (the decoders' default
/// memory limits, which refuse a 16384 x 16384 RGB PNG, are raised to what
/// such an image needs). Fails naming the file if it cannot be read, is
/// not an image, or is larger than fixel's textures.
pub fn load_texels<C>(path: &Path, mut texel: impl FnMut([u8; 3]) -> C) -> Result<Texels<C>> {
    let cannot = |e: &dyn std::fmt::Display| CliError::file(path, format!("cannot read: {e}"));
    let invalid =
        |e: &dyn std::fmt::Display| CliError::file(path, format!("not a valid image: {e}"));
    let mut file = BufReader::new(File::open(path).map_err(|e| cannot(&e))?);
    let mut magic = [0u8; 8];
    let n = read_up_to(&mut file, &mut magic).map_err(|e| cannot(&e))?;
    file.rewind().map_err(|e| cannot(&e))?;
    if n == magic.len() && magic == PNG_SIGNATURE {
        let limits = png::Limits { bytes: 1 << 30 };
        let mut decoder = png::Decoder::new_with_limits(file, limits);
        decoder.set_transformations(png::Transformations::EXPAND);
        let mut reader = decoder.read_info().map_err(|e| invalid(&e))?;
        let (w, h, interlaced) = {
            let info = reader.info();
            (info.width, info.height, info.interlaced)
        };
        check_side(path, w, h)?;
        let (color, depth) = reader.output_color_type();
        if !interlaced && depth == png::BitDepth::Eight {
            let channels = color.samples();
            let mut texels = Vec::with_capacity(w as usize * h as usize);
            while let Some(row) = reader.next_row().map_err(|e| invalid(&e))? {
                for p in row.data().chunks_exact(channels) {
                    texels.push(texel(match channels {
                        1 | 2 => [p[0]; 3],
                        _ => [p[0], p[1], p[2]],
                    }));
                }
            }
            if texels.len() != w as usize * h as usize {
                return Err(invalid(&"the image data ends early"));
            }
            return Ok(Texels {
                texels,
                width: w,
                height: h,
            });
        }
    }
    // Everything else through `image`, whole.
    let (w, h) = dimensions(path)?;
    let mut reader = ImageReader::open(path)
        .and_then(|r| r.with_guessed_format())
        .map_err(|e| cannot(&e))?;
    let mut limits = Limits::default();
    limits.max_image_width = Some(MAX_TEXTURE);
    limits.max_image_height = Some(MAX_TEXTURE);
    // 16-bit RGBA, the largest decoded form, plus room for the decoder.
    limits.max_alloc = Some(u64::from(w) * u64::from(h) * 8 + (64 << 20));
    reader.limits(limits);
    let img = reader.decode().map_err(|e| invalid(&e))?.into_rgb8();
    let texels = img.pixels().map(|p| texel(p.0)).collect();
    Ok(Texels {
        texels,
        width: w,
        height: h,
    })
}

/// Reads until `buf` is full or the input ends; the number of bytes read.
fn read_up_to(r: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match r.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}

/// An output file being written: a temporary file beside the destination,
/// renamed onto it by [`Staged::commit`]. Dropped without a commit (any
/// error, any early return), the temporary file is removed.
///
/// If the destination is a symbolic link, the file it points to is
/// written (the link itself stays); a link to a missing file is refused.
#[derive(Debug)]
pub struct Staged {
    dest: PathBuf,
    shown: PathBuf,
    tmp: PathBuf,
    done: bool,
}

impl Staged {
    /// Creates the temporary file for `path`; returns it and its writer.
    pub fn new(path: &Path) -> Result<(Staged, BufWriter<File>)> {
        let dest = resolve_output(path)?;
        let dir = match dest.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = dest
            .file_name()
            .ok_or_else(|| CliError::file(path, "not a file name"))?;
        let mut tmp_name = std::ffi::OsString::from(".");
        tmp_name.push(name);
        tmp_name.push(format!(".{}.tmp", std::process::id()));
        let tmp = dir.join(tmp_name);
        let file =
            File::create(&tmp).map_err(|e| CliError::file(path, format!("cannot write: {e}")))?;
        let staged = Staged {
            dest,
            shown: path.to_path_buf(),
            tmp,
            done: false,
        };
        Ok((staged, BufWriter::new(file)))
    }

    /// An error about this output.
    pub fn error(&self, e: impl std::fmt::Display) -> CliError {
        CliError::file(&self.shown, format!("cannot write: {e}"))
    }

    /// Flushes and syncs `w` (this output's writer) and closes it.
    pub fn finish(&self, w: BufWriter<File>) -> Result<()> {
        w.into_inner()
            .map_err(|e| e.into_error())
            .and_then(|f| f.sync_all())
            .map_err(|e| self.error(e))
    }

    /// Renames the temporary file (written and [`finish`](Self::finish)ed)
    /// onto the destination.
    pub fn commit(mut self) -> Result<()> {
        std::fs::rename(&self.tmp, &self.dest).map_err(|e| self.error(e))?;
        self.done = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Where writing `path` must go: `path` itself, or for a symbolic link the
/// file it points to. Refuses directories and dangling links.
pub fn resolve_output(path: &Path) -> Result<PathBuf> {
    let meta = std::fs::symlink_metadata(path);
    let dest = match meta {
        Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(path).map_err(|e| {
            CliError::file(
                path,
                format!("is a symbolic link to a file that cannot be reached ({e}): not written"),
            )
        })?,
        _ => path.to_path_buf(),
    };
    if dest.is_dir() {
        return Err(CliError::file(path, "is a directory"));
    }
    Ok(dest)
}

/// Writes a file through `write` into a temporary file beside `path`, then
/// renames it to `path`. On any error the temporary file is removed and
/// `path` is left as it was.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<()> {
    let (out, mut w) = Staged::new(path)?;
    write(&mut w).map_err(|e| out.error(e))?;
    out.finish(w)?;
    out.commit()
}

/// Writes an 8-bit RGB PNG of `width x height` pixels (`rgb` row-major, row
/// 0 the top) to `path`.
pub fn write_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<()> {
    write_atomic(path, |w| {
        PngEncoder::new(w)
            .write_image(rgb, width, height, image::ExtendedColorType::Rgb8)
            .map_err(std::io::Error::other)
    })
}
