//! Files in and out: PNG textures in, PNG/GIF/Rust source out, every output
//! written to a temporary file beside it and renamed into place, so a failed
//! run never leaves a half-written file at the output path.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use image::codecs::png::PngEncoder;
use image::{ImageEncoder, ImageReader, RgbImage};

use crate::error::{CliError, Result};

/// Largest texture side fixel samples (`fixel::material::texture::MAX_TEXTURE_SIZE`).
pub const MAX_TEXTURE: u32 = fixel::material::texture::MAX_TEXTURE_SIZE as u32;

/// Reads the image at `path` (PNG, or GIF's first frame) as 8-bit RGB
/// (alpha dropped), row 0 the top. Fails naming the file if it cannot be
/// read, is not an image, or is larger than fixel's textures.
pub fn load_texture(path: &Path) -> Result<RgbImage> {
    let bad = |e: &dyn std::fmt::Display| CliError::file(path, e);
    let reader = ImageReader::open(path)
        .map_err(|e| CliError::file(path, format!("cannot read: {e}")))?
        .with_guessed_format()
        .map_err(|e| CliError::file(path, format!("cannot read: {e}")))?;
    if reader.format().is_none() {
        return Err(bad(&"not a PNG image"));
    }
    let (w, h) = reader
        .into_dimensions()
        .map_err(|e| bad(&format!("not a valid image: {e}")))?;
    if w > MAX_TEXTURE || h > MAX_TEXTURE {
        return Err(bad(&format!(
            "texture is {w}x{h}, larger than the {MAX_TEXTURE}x{MAX_TEXTURE} fixel supports"
        )));
    }
    let img = ImageReader::open(path)
        .and_then(|r| r.with_guessed_format())
        .map_err(|e| CliError::file(path, format!("cannot read: {e}")))?
        .decode()
        .map_err(|e| bad(&format!("not a valid image: {e}")))?;
    Ok(img.to_rgb8())
}

/// Writes a file through `write` into a temporary file beside `path`, then
/// renames it to `path`. On any error the temporary file is removed and
/// `path` is left as it was.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| CliError::file(path, "not a file name"))?;
    if path.is_dir() {
        return Err(CliError::file(path, "is a directory"));
    }
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}.tmp", std::process::id()));
    let tmp = dir.join(tmp_name);
    let result = (|| {
        let file = File::create(&tmp)?;
        let mut w = BufWriter::new(file);
        write(&mut w)?;
        w.flush()?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        CliError::file(path, format!("cannot write: {e}"))
    })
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
