//! Reading textures and images (PNG, JPEG, BMP, TIFF, TGA) and writing PNGs through the atomic-write
//! helper.

use std::io::Cursor;
use std::path::Path;

use ::image::{ImageFormat, ImageReader, RgbaImage};

use super::mesh::TextureSource;
use super::FileError;

/// The image file extensions `load_image` reads (lower case, without the dot), for file dialogs.
pub const IMAGE_EXTENSIONS: [&str; 7] = ["png", "jpg", "jpeg", "bmp", "tif", "tiff", "tga"];

/// The formats `load_image` reads, as its errors name them.
const EXPECTED: &str = "a PNG, JPEG, BMP, TIFF or TGA image";

/// Loads an image file as RGBA8. The format is recognised by content (a JPEG named `.png` loads), and
/// by extension for TGA, which has no signature. Anything else gives an error naming the file.
pub fn load_image(path: &Path) -> Result<RgbaImage, FileError> {
    let bytes =
        std::fs::read(path).map_err(|e| FileError::new(path, format!("cannot read: {e}")))?;
    let hint = path
        .extension()
        .and_then(|e| ImageFormat::from_extension(e.to_string_lossy().to_ascii_lowercase()))
        .filter(|f| *f == ImageFormat::Tga);
    decode(path, &bytes, hint)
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
                "image/bmp" => Some(ImageFormat::Bmp),
                "image/tiff" => Some(ImageFormat::Tiff),
                "image/x-tga" | "image/x-targa" | "image/tga" => Some(ImageFormat::Tga),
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
/// Only the formats of `EXPECTED` are accepted: the `image` crate recognises more signatures than this
/// build decodes.
fn decode(path: &Path, bytes: &[u8], hint: Option<ImageFormat>) -> Result<RgbaImage, FileError> {
    if bytes.is_empty() {
        return Err(FileError::new(path, "the image file is empty"));
    }
    let supported = |f: &ImageFormat| {
        matches!(
            f,
            ImageFormat::Png
                | ImageFormat::Jpeg
                | ImageFormat::Bmp
                | ImageFormat::Tiff
                | ImageFormat::Tga
        )
    };
    let format = ::image::guess_format(bytes)
        .ok()
        .filter(supported)
        .or(hint)
        .ok_or_else(|| {
            FileError::new(
                path,
                format!("is not {EXPECTED} (unrecognised file signature)"),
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
        assert!(e.message.contains("not a PNG, JPEG"), "{e}");
    }

    #[test]
    fn bmp_tiff_and_tga_load() {
        let dir = tempfile::tempdir().unwrap();
        let mut img = RgbaImage::from_pixel(4, 3, ::image::Rgba([200, 150, 100, 255]));
        img.put_pixel(1, 2, ::image::Rgba([10, 20, 30, 255]));
        for (name, format) in [
            ("t.bmp", ImageFormat::Bmp),
            ("t.tif", ImageFormat::Tiff),
            ("t.tga", ImageFormat::Tga),
        ] {
            let path = dir.path().join(name);
            let rgb = ::image::DynamicImage::ImageRgba8(img.clone()).to_rgb8();
            rgb.save_with_format(&path, format).unwrap();
            assert_eq!(load_image(&path).unwrap(), img, "{name}");
        }
    }
}
