//! Reading textures and images (PNG, JPEG) and writing PNGs through the atomic-write helper.

use std::io::Cursor;
use std::path::Path;

use ::image::{ImageFormat, ImageReader, RgbaImage};

use super::mesh::TextureSource;
use super::FileError;

/// Loads an image file as RGBA8. A file that is not a PNG or JPEG (whatever its extension says) gives
/// an error naming the file.
pub fn load_image(path: &Path) -> Result<RgbaImage, FileError> {
    let bytes =
        std::fs::read(path).map_err(|e| FileError::new(path, format!("cannot read: {e}")))?;
    decode(path, &bytes, None)
}

/// Loads a mesh's texture, from its file or from the bytes embedded in the mesh file. Errors about
/// embedded textures name the MIME type in place of a path.
pub fn load_texture(source: &TextureSource) -> Result<RgbaImage, FileError> {
    match source {
        TextureSource::File(path) => load_image(path),
        TextureSource::Embedded { bytes, mime } => {
            let label = format!("<embedded {mime} texture>");
            let format = match mime.as_str() {
                "image/png" => Some(ImageFormat::Png),
                "image/jpeg" | "image/jpg" => Some(ImageFormat::Jpeg),
                _ => None,
            };
            decode(Path::new(&label), bytes, format)
        }
    }
}

/// Writes `image` as a PNG at `path`, atomically.
pub fn save_png(path: &Path, image: &RgbaImage) -> Result<(), FileError> {
    let mut encoded = Vec::new();
    image
        .write_to(&mut Cursor::new(&mut encoded), ImageFormat::Png)
        .map_err(|e| FileError::new(path, format!("cannot encode PNG: {e}")))?;
    super::atomic::write_atomic_bytes(path, &encoded)
        .map_err(|e| FileError::new(path, format!("cannot write: {e}")))
}

/// Decodes by content (magic bytes), falling back to `hint`, so a JPEG named `.png` still loads.
fn decode(path: &Path, bytes: &[u8], hint: Option<ImageFormat>) -> Result<RgbaImage, FileError> {
    if bytes.is_empty() {
        return Err(FileError::new(path, "the image file is empty"));
    }
    let format = ::image::guess_format(bytes).ok().or(hint).ok_or_else(|| {
        FileError::new(
            path,
            "is not a PNG or JPEG image (unrecognised file signature)",
        )
    })?;
    let mut reader = ImageReader::with_format(Cursor::new(bytes), format);
    // Refuse absurd dimensions in a header instead of allocating for them.
    let mut limits = ::image::Limits::default();
    limits.max_alloc = Some(1 << 30);
    reader.limits(limits);
    let image = reader
        .decode()
        .map_err(|e| FileError::new(path, format!("cannot decode the {format:?} image: {e}")))?;
    Ok(image.to_rgba8())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip_and_non_image_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.png");
        let mut img = RgbaImage::new(3, 2);
        img.put_pixel(2, 1, ::image::Rgba([10, 20, 30, 255]));
        save_png(&path, &img).unwrap();
        assert_eq!(load_image(&path).unwrap(), img);
        let bytes = std::fs::read(&path).unwrap();
        let embedded = TextureSource::Embedded {
            bytes,
            mime: "image/png".into(),
        };
        assert_eq!(load_texture(&embedded).unwrap(), img);

        let bad = dir.path().join("bad.png");
        std::fs::write(&bad, "hello, not a picture").unwrap();
        let e = load_image(&bad).unwrap_err();
        assert!(e.to_string().contains("bad.png"), "{e}");
        assert!(e.message.contains("not a PNG or JPEG"), "{e}");
    }
}
