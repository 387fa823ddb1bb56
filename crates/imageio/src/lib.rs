//! Image files (docs/model.md §9): what the renderer writes (a camera's 16-bit image, its floating-point scene
//! luminance, a label mask) and what the image-analysis stage reads (real pool images).
//!
//! Formats and their layouts:
//!
//! - **PNG**, grey, 8 bit (label masks) or 16 bit (camera images); written with fast
//!   compression and one fixed filter so that the same image always gives the same bytes.
//! - **TIFF**, grey 16 bit, uncompressed (every TIFF reader opens it; determinism is exact).
//! - **NumPy `.npy`** v1.0, little-endian `f64` (`'<f8'`), C order, shape `(height, width)`:
//!   the scene luminance in cd/m² at full precision. The header is laid out byte for byte as
//!   NumPy 2.x writes it.
//! - **OpenEXR**, one `f32` channel named `"Y"`, uncompressed scan lines, increasing line
//!   order, written on one thread so that the block order (and so the bytes) never varies.
//!
//! Every file is written atomically ([`write_atomic`]: a temporary file in the same
//! directory, flushed to disk, then renamed), so an interrupted run never leaves a
//! half-written file that looks complete.
//!
//! Reading ([`read_image`]) accepts 8- and 16-bit PNG and TIFF in grey, grey+alpha, RGB or
//! RGBA, recognised by their first bytes rather than by the extension, and returns the raw
//! sample values so that the caller chooses a channel or the Rec. 709 luminance and knows the
//! bit depth for saturation checks.
#![deny(missing_docs)]

pub mod mask;

use std::io::Cursor;
use std::path::{Path, PathBuf};

/// The largest decoded image, in bytes of samples, that [`read_image`] and [`read_mask`]
/// accept by default: 1 GiB, far above a 24-megapixel 16-bit RGB camera frame (144 MiB). The
/// limit keeps a corrupt header from asking for an absurd allocation.
pub const MAX_DECODED_BYTES: usize = 1 << 30;

/// The most pixels an image may have by default ([`ReadLimits`]): 2²⁶ ≈ 67 megapixels, above
/// any camera frame the analysis is meant for. Checked against the header before anything is
/// decoded; each pixel becomes up to four `f64` samples once read.
pub const DEFAULT_MAX_PIXELS: u64 = 1 << 26;

/// What an image file may ask for, checked before it is decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReadLimits {
    /// The most pixels (`width · height`) the header may declare.
    pub max_pixels: u64,
    /// The most bytes the file may hold (a bigger file is refused unread).
    pub max_file_bytes: u64,
    /// The size the image must have, `(width, height)`, refused from the header when it
    /// differs (e.g. an image that must match its mask).
    pub expected_size: Option<(u32, u32)>,
}

impl Default for ReadLimits {
    fn default() -> Self {
        ReadLimits::with_max_pixels(DEFAULT_MAX_PIXELS)
    }
}

impl ReadLimits {
    /// Limits for images of up to `max_pixels` pixels: the file may hold at most what such an
    /// image takes uncompressed (four 16-bit channels) plus 1 MiB of headers and metadata,
    /// and never less than [`MAX_DECODED_BYTES`].
    pub fn with_max_pixels(max_pixels: u64) -> Self {
        let max_file_bytes =
            max_pixels.saturating_mul(8).saturating_add(1 << 20).max(MAX_DECODED_BYTES as u64);
        ReadLimits { max_pixels, max_file_bytes, expected_size: None }
    }

    /// The most bytes a decoder may allocate for the samples: four 16-bit channels a pixel.
    fn decode_bytes(&self) -> usize {
        usize::try_from(self.max_pixels.saturating_mul(8)).unwrap_or(usize::MAX)
    }

    /// Checks a header's size against [`ReadLimits::max_pixels`].
    fn check(&self, width: u32, height: u32) -> Result<(), String> {
        let pixels = u64::from(width) * u64::from(height);
        if pixels > self.max_pixels {
            return Err(format!(
                "the header declares {width}×{height} px = {pixels} pixels, more than the limit of {} \
                 (raise it with --max-pixels)",
                self.max_pixels
            ));
        }
        Ok(())
    }
}

pub use uwllf_fsio::MAX_TEXT_BYTES;

/// Reads the whole file at `path` if it is a regular file of at most `max_bytes` bytes
/// ([`uwllf_fsio::read_regular_file`]: devices, FIFOs, sockets and directories are refused, and
/// so is a bigger file, unread). Errors are [`ImageError::Io`] naming the file.
pub fn read_regular_file(path: &Path, max_bytes: u64) -> Result<Vec<u8>, ImageError> {
    Ok(uwllf_fsio::read_regular_file(path, max_bytes)?)
}

/// Rec. 709 luminance weights for linear R, G, B: `Y = 0.2126 R + 0.7152 G + 0.0722 B`.
///
/// X-Val: ITU-R BT.709-6 (2015), item 3.2, "Derivation of luminance signal".
pub const REC709_WEIGHTS: [f64; 3] = [0.2126, 0.7152, 0.0722];

/// A grey image, row-major, `data[y * width + x]`; `x` runs left to right, `y` top to bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct Gray<T> {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The samples, row after row; `width · height` of them.
    pub data: Vec<T>,
}

impl<T: Copy + Default> Gray<T> {
    /// An image of `width × height` pixels, each `T::default()` (0 for numbers).
    ///
    /// # Panics
    ///
    /// If `width · height` samples do not fit in memory.
    pub fn new(width: u32, height: u32) -> Self {
        let n = pixel_count(width, height).expect("image size overflows usize");
        Gray { width, height, data: vec![T::default(); n] }
    }

    /// An image over existing samples; [`ImageError::Size`] unless
    /// `data.len() == width · height`.
    pub fn from_vec(width: u32, height: u32, data: Vec<T>) -> Result<Self, ImageError> {
        let img = Gray { width, height, data };
        img.check_len()?;
        Ok(img)
    }

    /// The sample at column `x`, row `y`.
    ///
    /// # Panics
    ///
    /// If `x ≥ width` or `y ≥ height` (or `data` is shorter than the size says).
    pub fn get(&self, x: u32, y: u32) -> T {
        self.data[self.index(x, y)]
    }

    /// Sets the sample at column `x`, row `y` to `v`.
    ///
    /// # Panics
    ///
    /// If `x ≥ width` or `y ≥ height` (or `data` is shorter than the size says).
    pub fn set(&mut self, x: u32, y: u32, v: T) {
        let i = self.index(x, y);
        self.data[i] = v;
    }

    fn index(&self, x: u32, y: u32) -> usize {
        // Without this check an x past the edge would silently land on the next row.
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) is outside the {}×{} px image",
            self.width,
            self.height
        );
        y as usize * self.width as usize + x as usize
    }
}

impl<T> Gray<T> {
    /// [`ImageError::Size`] unless `data` holds exactly `width · height` samples.
    pub fn check_len(&self) -> Result<(), ImageError> {
        if pixel_count(self.width, self.height) == Some(self.data.len()) {
            Ok(())
        } else {
            Err(ImageError::Size { width: self.width, height: self.height, len: self.data.len() })
        }
    }
}

/// `width · height`, or `None` where it overflows `usize`.
fn pixel_count(width: u32, height: u32) -> Option<usize> {
    usize::try_from(width).ok()?.checked_mul(usize::try_from(height).ok()?)
}

/// What can go wrong while encoding, writing or reading an image file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ImageError {
    /// The operating system refused to read or write a file; the message says what was being
    /// done and why it failed, e.g. `out.png: cannot write: Permission denied (os error 13)`.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file that was being read or written.
        path: PathBuf,
        /// What was being done, and the operating system's reason.
        message: String,
    },
    /// A file is not a valid image of a supported kind, or could not be encoded; the message
    /// names the layout found (e.g. `unsupported TIFF colour type CMYK(8)`).
    #[error("{}: {message}", path.display())]
    Format {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// An image's sample count does not match its size.
    #[error(
        "image data holds {len} samples, but {width}×{height} px needs {}",
        u64::from(*width) * u64::from(*height)
    )]
    Size {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
        /// The number of samples the data holds.
        len: usize,
    },
    /// An interleaved multi-channel sample buffer does not match its size and channel count.
    #[error(
        "image data holds {len} samples, but {width}×{height} px with {channels} channels needs {}",
        u64::from(*width) * u64::from(*height) * u64::from(*channels)
    )]
    Samples {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
        /// Samples per pixel.
        channels: u8,
        /// The number of samples the data holds.
        len: usize,
    },
    /// A sample layout outside what [`Decoded`] describes (1–4 channels of 8 or 16 bits).
    #[error(
        "unsupported sample layout: {channels} channels of {bit_depth} bits (expected 1 to 4 channels of 8 or 16 bits)"
    )]
    Layout {
        /// Samples per pixel.
        channels: u8,
        /// Bits per sample.
        bit_depth: u8,
    },
    /// A channel index past the image's channels.
    #[error("channel {channel} does not exist: the image has {channels} channels (0 to {})", channels.saturating_sub(1))]
    Channel {
        /// The channel asked for.
        channel: u8,
        /// The channels the image has.
        channels: u8,
    },
    /// A file name whose extension says no format this function writes.
    #[error("{}: {}, expected {expected}", path.display(), describe_extension(extension))]
    UnknownExtension {
        /// The file concerned.
        path: PathBuf,
        /// Its extension without the dot, as written; empty when it has none.
        extension: String,
        /// The extensions that would have been understood.
        expected: &'static str,
    },
    /// An image whose header declares another size than the one it must have
    /// ([`ReadLimits::expected_size`]), refused before it is decoded.
    #[error("{}: the image is {width} × {height} px, but {} × {} px is expected", path.display(), expected.0, expected.1)]
    UnexpectedSize {
        /// The file.
        path: PathBuf,
        /// Its width in pixels.
        width: u32,
        /// Its height in pixels.
        height: u32,
        /// The size it must have, `(width, height)`.
        expected: (u32, u32),
    },
    /// An in-memory encoder failed (a file writer turns this into [`ImageError::Format`]
    /// naming the file).
    #[error("encoding {format}: {message}")]
    Encode {
        /// The format being encoded (`"PNG"`, `"TIFF"`, `"OpenEXR"`).
        format: &'static str,
        /// The encoder's message.
        message: String,
    },
}

impl From<uwllf_fsio::FileError> for ImageError {
    fn from(e: uwllf_fsio::FileError) -> Self {
        ImageError::Io { message: e.message(), path: e.path }
    }
}

fn describe_extension(extension: &str) -> String {
    if extension.is_empty() {
        "the file name has no extension".to_string()
    } else {
        format!("unknown file extension \"{extension}\"")
    }
}

impl ImageError {
    /// Names `path` in an in-memory encoding error, so that a file writer's error says which
    /// file could not be written.
    fn at(self, path: &Path) -> Self {
        match self {
            ImageError::Encode { format, message } => ImageError::Format {
                path: path.to_path_buf(),
                message: format!("encoding {format}: {message}"),
            },
            other => other,
        }
    }
}

fn format_error(path: &Path, message: impl Into<String>) -> ImageError {
    ImageError::Format { path: path.to_path_buf(), message: message.into() }
}

// ---------------------------------------------------------------------------------------------
// Encoding
// ---------------------------------------------------------------------------------------------

/// Encodes a 16-bit grey PNG into bytes.
///
/// Deterministic: the same image always gives the same bytes (fixed `Sub` filter, the png
/// crate's fast deflate, no time stamp or other metadata). Errors: [`ImageError::Size`] when
/// the data length does not match the size, [`ImageError::Encode`] for a size PNG cannot
/// hold (0 or above 2³¹ − 1 px per side).
pub fn encode_png16(img: &Gray<u16>) -> Result<Vec<u8>, ImageError> {
    img.check_len()?;
    // PNG stores 16-bit samples big-endian.
    let mut raw = Vec::with_capacity(img.data.len() * 2);
    for v in &img.data {
        raw.extend_from_slice(&v.to_be_bytes());
    }
    encode_png(img.width, img.height, png::BitDepth::Sixteen, &raw)
}

/// Encodes an 8-bit grey PNG into bytes, for label masks (255 target, 128 background, 0
/// neither; the values are defined in the `mask` module).
///
/// Deterministic and with the same errors as [`encode_png16`].
pub fn encode_png8(img: &Gray<u8>) -> Result<Vec<u8>, ImageError> {
    img.check_len()?;
    encode_png(img.width, img.height, png::BitDepth::Eight, &img.data)
}

fn encode_png(width: u32, height: u32, depth: png::BitDepth, raw: &[u8]) -> Result<Vec<u8>, ImageError> {
    let err = |e: png::EncodingError| ImageError::Encode { format: "PNG", message: e.to_string() };
    // Header and chunk overhead is well under 1 KiB; fast deflate rarely exceeds the raw size.
    let mut out = Vec::with_capacity(raw.len() / 2 + 1024);
    let mut encoder = png::Encoder::new(&mut out, width, height);
    encoder.set_color(png::ColorType::Grayscale);
    encoder.set_depth(depth);
    // `Fast` is fdeflate: a few ms for 640×480×16 bit. The filter is pinned so that a change of
    // the crate's default cannot change the bytes.
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::FilterType::Sub);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::NonAdaptive);
    // The maker's mark, by which uwllf knows a file it may overwrite ([`written_by_uwllf`]).
    encoder.add_text_chunk("Software".into(), SOFTWARE.into()).map_err(err)?;
    let mut writer = encoder.write_header().map_err(err)?;
    writer.write_image_data(raw).map_err(err)?;
    writer.finish().map_err(err)?;
    Ok(out)
}

/// Encodes a 16-bit grey TIFF into bytes: little-endian, uncompressed strips, one image.
///
/// Deterministic (no date; the Software tag is [`SOFTWARE`]). Errors: [`ImageError::Size`] when the data length
/// does not match the size, [`ImageError::Encode`] for an empty image or one too large for
/// classic TIFF (4 GiB).
pub fn encode_tiff16(img: &Gray<u16>) -> Result<Vec<u8>, ImageError> {
    img.check_len()?;
    let err = |e: tiff::TiffError| ImageError::Encode { format: "TIFF", message: e.to_string() };
    let mut out = Cursor::new(Vec::with_capacity(img.data.len() * 2 + 1024));
    let mut encoder = tiff::encoder::TiffEncoder::new(&mut out).map_err(err)?;
    let mut image =
        encoder.new_image::<tiff::encoder::colortype::Gray16>(img.width, img.height).map_err(err)?;
    image.encoder().write_tag(tiff::tags::Tag::Software, SOFTWARE).map_err(err)?;
    image.write_data(&img.data).map_err(err)?;
    Ok(out.into_inner())
}

/// The Software text of the PNG and TIFF files uwllf writes.
pub const SOFTWARE: &str = "uwllf";

/// Whether `bytes` (a file's first bytes, 64 KiB are plenty) are a PNG or TIFF that uwllf
/// wrote: its Software text or tag is [`SOFTWARE`]. Used to refuse overwriting anyone else's
/// image without `--force`.
pub fn written_by_uwllf(bytes: &[u8]) -> bool {
    const PNG_SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";
    if let Some(mut rest) = bytes.strip_prefix(PNG_SIGNATURE) {
        // Chunks: length (4, big-endian), type (4), data, CRC (4); the text comes before IDAT.
        while rest.len() >= 8 {
            let len = u32::from_be_bytes([rest[0], rest[1], rest[2], rest[3]]) as usize;
            let (kind, data) = (&rest[4..8], &rest[8..]);
            if kind == b"IDAT" || data.len() < len {
                return false;
            }
            if kind == b"tEXt" && data[..len] == *format!("Software\0{SOFTWARE}").as_bytes() {
                return true;
            }
            rest = data.get(len + 4..).unwrap_or(&[]);
        }
        return false;
    }
    if bytes.starts_with(b"II*\0") || bytes.starts_with(b"MM\0*") {
        let mut decoder = match tiff::decoder::Decoder::new(Cursor::new(bytes)) {
            Ok(d) => d,
            Err(_) => return false,
        };
        return decoder
            .get_tag_ascii_string(tiff::tags::Tag::Software)
            .is_ok_and(|s| s.trim_end_matches('\0') == SOFTWARE);
    }
    false
}

/// Length of the fixed part of a `.npy` v1.0 preamble: magic (6), version (2), header length (2).
const NPY_PREAMBLE_LEN: usize = 10;
/// `.npy` headers are padded so that the data starts on a multiple of this (NumPy's
/// `ARRAY_ALIGN`).
const NPY_ALIGN: usize = 64;
/// NumPy ≥ 1.24 leaves room in the header for the growth axis to reach this many digits
/// (`GROWTH_AXIS_MAX_DIGITS`), so that appending rows can rewrite the header in place.
const NPY_GROWTH_AXIS_MAX_DIGITS: usize = 21;

/// Encodes a NumPy `.npy` v1.0 file: little-endian `f64` (`'<f8'`), C order, shape
/// `(rows, cols) = (height, width)`, so `np.load(path)[y, x] == img.get(x, y)`.
///
/// The header is `{'descr': '<f8', 'fortran_order': False, 'shape': (H, W), }`, padded with
/// spaces and ended with `'\n'` so that the preamble and header together are a multiple of 64
/// bytes. X-Val: byte for byte what `numpy.save` writes (NumPy 2.4.6; see the tests).
///
/// # Panics
///
/// If `img.data.len() ≠ width · height` ([`write_radiance`] checks this and returns
/// [`ImageError::Size`] instead).
pub fn encode_npy_f64(img: &Gray<f64>) -> Vec<u8> {
    if let Err(e) = img.check_len() {
        panic!("encode_npy_f64: {e}");
    }
    let header = npy_header("<f8", false, img.height, img.width);
    let mut out = Vec::with_capacity(header.len() + img.data.len() * 8);
    out.extend_from_slice(&header);
    for v in &img.data {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// The preamble and header of a `.npy` v1.0 file of a 2-D array, laid out as NumPy 2.x's
/// `_write_array_header` does.
fn npy_header(descr: &str, fortran_order: bool, rows: u32, cols: u32) -> Vec<u8> {
    let order = if fortran_order { "True" } else { "False" };
    let mut dict = format!("{{'descr': '{descr}', 'fortran_order': {order}, 'shape': ({rows}, {cols}), }}");
    let growth_axis = if fortran_order { cols } else { rows };
    let digits = growth_axis.to_string().len();
    dict.extend(std::iter::repeat_n(' ', NPY_GROWTH_AXIS_MAX_DIGITS.saturating_sub(digits)));
    // NumPy pads with a whole 64 bytes when the header would already be aligned.
    let pad = NPY_ALIGN - (NPY_PREAMBLE_LEN + dict.len() + 1) % NPY_ALIGN;
    let header_len = u16::try_from(dict.len() + pad + 1).expect("a 2-D .npy header is under 256 bytes");
    let mut out = Vec::with_capacity(NPY_PREAMBLE_LEN + usize::from(header_len));
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&header_len.to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out.extend(std::iter::repeat_n(b' ', pad));
    out.push(b'\n');
    out
}

/// Encodes an OpenEXR file with one `f32` channel named `"Y"` (luminance, cd/m²):
/// uncompressed scan lines in increasing order, no metadata beyond what the format requires.
///
/// Deterministic: blocks are written on one thread, so their order never varies. Errors:
/// [`ImageError::Size`] when the data length does not match the size, [`ImageError::Encode`]
/// when the exr crate refuses the image (e.g. an empty one).
pub fn encode_exr_f32(img: &Gray<f32>) -> Result<Vec<u8>, ImageError> {
    img.check_len()?;
    let width = img.width as usize;
    encode_exr(img.width, img.height, |x, y| img.data[y * width + x])
}

/// Encodes an OpenEXR file as [`encode_exr_f32`] does, taking each pixel from `sample(x, y)`
/// so that callers need not build an `f32` copy of their image.
fn encode_exr(
    width: u32,
    height: u32,
    sample: impl Fn(usize, usize) -> f32 + Sync,
) -> Result<Vec<u8>, ImageError> {
    use exr::prelude::{Encoding, Image, Layer, LayerAttributes, SpecificChannels, Vec2, WritableImage as _};
    let err = |e: exr::error::Error| ImageError::Encode { format: "OpenEXR", message: e.to_string() };
    let channels =
        SpecificChannels::build().with_channel("Y").with_pixel_fn(|p: Vec2<usize>| (sample(p.x(), p.y()),));
    let size = (width as usize, height as usize);
    let layer = Layer::new(size, LayerAttributes::default(), Encoding::UNCOMPRESSED, channels);
    let image = Image::from_layer(layer);
    let mut out = Cursor::new(Vec::with_capacity(size.0 * size.1 * 4 + size.1 * 16 + 1024));
    image.write().non_parallel().to_buffered(&mut out).map_err(err)?;
    Ok(out.into_inner())
}

// ---------------------------------------------------------------------------------------------
// Writing files
// ---------------------------------------------------------------------------------------------

/// Writes `bytes` to `path` atomically ([`uwllf_fsio::write_atomic`]: a temporary file in the
/// same directory, flushed to disk, renamed over `path`, with the mode an ordinary
/// `File::create` gives). Creates no directories.
///
/// Errors: [`ImageError::Io`] naming `path`; the temporary file is removed on every failure.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ImageError> {
    Ok(uwllf_fsio::write_atomic(path, bytes)?)
}

/// The 16-bit image file kinds, by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// PNG (`.png`).
    Png,
    /// TIFF (`.tif`, `.tiff`).
    Tiff,
}

/// The floating-point luminance (radiance) file kinds, by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RadianceFormat {
    /// NumPy `.npy`, `f64`.
    Npy,
    /// OpenEXR `.exr`, `f32`.
    Exr,
}

/// The file's extension, lower-cased; empty when it has none.
fn extension_of(path: &Path) -> (String, String) {
    let raw = path.extension().map(|e| e.to_string_lossy().into_owned()).unwrap_or_default();
    let lower = raw.to_ascii_lowercase();
    (raw, lower)
}

/// The 16-bit image format a file name asks for: `.png` → PNG, `.tif`/`.tiff` → TIFF (any
/// case). Otherwise [`ImageError::UnknownExtension`] naming the extension.
pub fn image_format_for(path: &Path) -> Result<ImageFormat, ImageError> {
    let (raw, lower) = extension_of(path);
    match lower.as_str() {
        "png" => Ok(ImageFormat::Png),
        "tif" | "tiff" => Ok(ImageFormat::Tiff),
        _ => Err(ImageError::UnknownExtension {
            path: path.to_path_buf(),
            extension: raw,
            expected: "png, tif or tiff",
        }),
    }
}

/// The radiance format a file name asks for: `.npy` → NumPy `f64`, `.exr` → OpenEXR `f32`
/// (any case). Otherwise [`ImageError::UnknownExtension`] naming the extension.
pub fn radiance_format_for(path: &Path) -> Result<RadianceFormat, ImageError> {
    let (raw, lower) = extension_of(path);
    match lower.as_str() {
        "npy" => Ok(RadianceFormat::Npy),
        "exr" => Ok(RadianceFormat::Exr),
        _ => Err(ImageError::UnknownExtension {
            path: path.to_path_buf(),
            extension: raw,
            expected: "npy or exr",
        }),
    }
}

/// Writes a 16-bit grey image as PNG or TIFF, chosen by the file's extension
/// ([`image_format_for`]), atomically ([`write_atomic`]).
pub fn write_image16(path: &Path, img: &Gray<u16>) -> Result<(), ImageError> {
    let bytes = match image_format_for(path)? {
        ImageFormat::Png => encode_png16(img),
        ImageFormat::Tiff => encode_tiff16(img),
    }
    .map_err(|e| e.at(path))?;
    write_atomic(path, &bytes)
}

/// Writes an 8-bit label mask as a grey PNG ([`encode_png8`]), atomically. Any extension is
/// accepted; `.png` is the one to use.
pub fn write_mask(path: &Path, img: &Gray<u8>) -> Result<(), ImageError> {
    let bytes = encode_png8(img).map_err(|e| e.at(path))?;
    write_atomic(path, &bytes)
}

/// Writes the floating-point scene luminance (cd/m²): `.npy` as `f64` at full precision or
/// `.exr` as `f32` (rounded to nearest; magnitudes above 3.4·10³⁸ become ±∞), chosen by the
/// extension ([`radiance_format_for`]), atomically ([`write_atomic`]).
pub fn write_radiance(path: &Path, img: &Gray<f64>) -> Result<(), ImageError> {
    let format = radiance_format_for(path)?;
    img.check_len()?;
    let bytes = match format {
        RadianceFormat::Npy => encode_npy_f64(img),
        RadianceFormat::Exr => {
            let width = img.width as usize;
            encode_exr(img.width, img.height, |x, y| img.data[y * width + x] as f32)
                .map_err(|e| e.at(path))?
        }
    };
    write_atomic(path, &bytes)
}

// ---------------------------------------------------------------------------------------------
// Reading
// ---------------------------------------------------------------------------------------------

/// An image as read for analysis: raw sample values, interleaved, with what was found.
///
/// `samples[(y * width + x) * channels + c]` is channel `c` of pixel (x, y), as the integer the
/// file holds (0 to [`Decoded::max_value`]), with no gamma or colour transform applied.
#[derive(Debug, Clone, PartialEq)]
pub struct Decoded {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Samples per pixel: 1 grey, 2 grey + alpha, 3 RGB, 4 RGBA.
    pub channels: u8,
    /// Bits per sample: 8 or 16.
    pub bit_depth: u8,
    /// The samples, pixel after pixel, row after row, channels interleaved.
    pub samples: Vec<f64>,
}

impl Decoded {
    /// A decoded image from its parts, checked: [`ImageError::Layout`] unless `channels` is
    /// 1–4 and `bit_depth` is 8 or 16, [`ImageError::Samples`] unless `samples.len()` is
    /// `width · height · channels`.
    pub fn new(
        width: u32,
        height: u32,
        channels: u8,
        bit_depth: u8,
        samples: Vec<f64>,
    ) -> Result<Self, ImageError> {
        let d = Decoded { width, height, channels, bit_depth, samples };
        d.check()?;
        Ok(d)
    }

    fn check(&self) -> Result<(), ImageError> {
        if !(1..=4).contains(&self.channels) || !matches!(self.bit_depth, 8 | 16) {
            return Err(ImageError::Layout { channels: self.channels, bit_depth: self.bit_depth });
        }
        let needed =
            pixel_count(self.width, self.height).and_then(|n| n.checked_mul(usize::from(self.channels)));
        if needed != Some(self.samples.len()) {
            return Err(ImageError::Samples {
                width: self.width,
                height: self.height,
                channels: self.channels,
                len: self.samples.len(),
            });
        }
        Ok(())
    }

    fn assert_consistent(&self) {
        if let Err(e) = self.check() {
            panic!("inconsistent Decoded image: {e}");
        }
    }

    /// The luminance in the file's sample units: `Y = 0.2126 R + 0.7152 G + 0.0722 B`
    /// ([`REC709_WEIGHTS`]) for RGB and RGBA, the grey channel for grey and grey + alpha;
    /// alpha is ignored.
    ///
    /// The weights apply to the values as stored: on gamma-encoded (sRGB) files this is luma
    /// `Y′`, not linear luminance; linear camera output (raw-converted TIFF) gives `Y`.
    ///
    /// # Panics
    ///
    /// If the fields are inconsistent (see [`Decoded::new`]); [`read_image`] never returns
    /// such a value.
    pub fn luminance(&self) -> Gray<f64> {
        self.assert_consistent();
        let ch = usize::from(self.channels);
        let [wr, wg, wb] = REC709_WEIGHTS;
        let data = match self.channels {
            1 => self.samples.clone(),
            2 => self.samples.iter().step_by(2).copied().collect(),
            _ => self.samples.chunks_exact(ch).map(|p| wr * p[0] + wg * p[1] + wb * p[2]).collect(),
        };
        Gray { width: self.width, height: self.height, data }
    }

    /// Channel `c` (0-based: R, G, B, A or grey, alpha) as a grey image;
    /// [`ImageError::Channel`] when the image has no such channel.
    ///
    /// # Panics
    ///
    /// If the fields are inconsistent (see [`Decoded::new`]).
    pub fn channel(&self, c: u8) -> Result<Gray<f64>, ImageError> {
        self.assert_consistent();
        if c >= self.channels {
            return Err(ImageError::Channel { channel: c, channels: self.channels });
        }
        let data =
            self.samples.iter().skip(usize::from(c)).step_by(usize::from(self.channels)).copied().collect();
        Ok(Gray { width: self.width, height: self.height, data })
    }

    /// The largest sample value the bit depth allows, `2^bit_depth − 1`: 255 or 65535. A
    /// sample at this value is saturated.
    pub fn max_value(&self) -> f64 {
        2f64.powi(i32::from(self.bit_depth)) - 1.0
    }
}

/// Samples as the decoder produced them.
enum RawSamples {
    U8(Vec<u8>),
    U16(Vec<u16>),
}

/// A decoded image before conversion, interleaved.
struct RawImage {
    width: u32,
    height: u32,
    channels: u8,
    samples: RawSamples,
}

impl RawImage {
    fn bit_depth(&self) -> u8 {
        match self.samples {
            RawSamples::U8(_) => 8,
            RawSamples::U16(_) => 16,
        }
    }

    fn len(&self) -> usize {
        match &self.samples {
            RawSamples::U8(v) => v.len(),
            RawSamples::U16(v) => v.len(),
        }
    }
}

/// Reads an image for analysis: 8- or 16-bit PNG or TIFF in grey, grey + alpha, RGB or RGBA,
/// recognised by its first bytes (the extension is not consulted).
///
/// Returns the raw samples as `f64`, interleaved, with the channel count and bit depth, so the
/// caller can take a channel ([`Decoded::channel`]) or the Rec. 709 luminance
/// ([`Decoded::luminance`]) and check saturation against [`Decoded::max_value`].
///
/// PNG: palette images come back as RGB (RGBA with a transparency chunk), grey below 8 bits is
/// scaled up to 8 bits, a `tRNS` chunk becomes an alpha channel; only the first frame of an
/// animated PNG is read. TIFF: the first image of the file; chunky or planar storage; any
/// compression the tiff crate decodes (deflate, LZW, PackBits, JPEG); WhiteIsZero grey is
/// inverted to BlackIsZero. Refused with [`ImageError::Format`]: signed or floating-point
/// samples, bit depths other than 8 and 16, palette, CMYK, YCbCr and multi-band TIFF.
///
/// The size is checked against the header with the default [`ReadLimits`] before anything is
/// decoded ([`read_image_with`] takes others); only a regular file is read.
pub fn read_image(path: &Path) -> Result<Decoded, ImageError> {
    read_image_with(path, &ReadLimits::default())
}

/// [`read_image`] within `limits`.
pub fn read_image_with(path: &Path, limits: &ReadLimits) -> Result<Decoded, ImageError> {
    let raw = read_raw(path, limits)?;
    decoded(path, raw)
}

/// The samples of `raw` as `f64`.
fn decoded(path: &Path, raw: RawImage) -> Result<Decoded, ImageError> {
    let bit_depth = raw.bit_depth();
    let samples = match raw.samples {
        RawSamples::U8(v) => v.into_iter().map(f64::from).collect(),
        RawSamples::U16(v) => v.into_iter().map(f64::from).collect(),
    };
    Decoded::new(raw.width, raw.height, raw.channels, bit_depth, samples)
        .map_err(|e| format_error(path, e.to_string()))
}

/// Reads an 8-bit label mask (255 target, 128 background, 0 neither): a grey PNG as
/// [`write_mask`] writes it. A mask with more channels (grey + alpha, RGB, RGBA) is
/// reduced to its first channel; TIFF is read too. A 16-bit file is refused with
/// [`ImageError::Format`], as its values could not be labels.
pub fn read_mask(path: &Path) -> Result<Gray<u8>, ImageError> {
    read_mask_with(path, &ReadLimits::default())
}

/// [`read_mask`] within `limits`.
pub fn read_mask_with(path: &Path, limits: &ReadLimits) -> Result<Gray<u8>, ImageError> {
    let raw = read_raw(path, limits)?;
    mask_of(path, raw)
}

/// The first channel of `raw`, which must have 8-bit samples.
fn mask_of(path: &Path, raw: RawImage) -> Result<Gray<u8>, ImageError> {
    let RawSamples::U8(samples) = raw.samples else {
        return Err(format_error(path, "a label mask must have 8-bit samples, found 16-bit"));
    };
    let data = if raw.channels == 1 {
        samples
    } else {
        samples.into_iter().step_by(usize::from(raw.channels)).collect()
    };
    Gray::from_vec(raw.width, raw.height, data).map_err(|e| format_error(path, e.to_string()))
}

/// [`read_image_with`] on a file's bytes already in memory; `path` only names it in errors.
pub fn decode_image(path: &Path, bytes: &[u8], limits: &ReadLimits) -> Result<Decoded, ImageError> {
    let raw = raw_from_bytes(path, bytes, limits)?;
    decoded(path, raw)
}

/// [`read_mask_with`] on a file's bytes already in memory; `path` only names it in errors.
pub fn decode_mask(path: &Path, bytes: &[u8], limits: &ReadLimits) -> Result<Gray<u8>, ImageError> {
    let raw = raw_from_bytes(path, bytes, limits)?;
    mask_of(path, raw)
}

/// [`read_npy_f64`] on a file's bytes already in memory; `path` only names it in errors.
pub fn decode_npy_f64(path: &Path, bytes: &[u8]) -> Result<Gray<f64>, ImageError> {
    npy::decode(bytes).map_err(|m| format_error(path, m))
}

/// Reads and decodes a PNG or TIFF, checking that the sample count matches the size.
fn read_raw(path: &Path, limits: &ReadLimits) -> Result<RawImage, ImageError> {
    let bytes = read_regular_file(path, limits.max_file_bytes)?;
    raw_from_bytes(path, &bytes, limits)
}

/// Decodes a PNG or TIFF in memory, checking the sample count and the expected size.
fn raw_from_bytes(path: &Path, bytes: &[u8], limits: &ReadLimits) -> Result<RawImage, ImageError> {
    let raw = read_raw_bytes(path, bytes, limits)?;
    if let Some(expected) = limits.expected_size
        && (raw.width, raw.height) != expected
    {
        return Err(ImageError::UnexpectedSize {
            path: path.to_path_buf(),
            width: raw.width,
            height: raw.height,
            expected,
        });
    }
    Ok(raw)
}

fn read_raw_bytes(path: &Path, bytes: &[u8], limits: &ReadLimits) -> Result<RawImage, ImageError> {
    // The size the header declares, checked before any decoder allocates for it.
    if let Some((width, height)) = header_size(bytes) {
        limits.check(width, height).map_err(|m| format_error(path, m))?;
        if let Some(expected) = limits.expected_size
            && (width, height) != expected
        {
            return Err(ImageError::UnexpectedSize { path: path.to_path_buf(), width, height, expected });
        }
    }
    let raw = if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        decode_png(bytes, limits).map_err(|m| format_error(path, m))?
    } else if bytes.starts_with(b"II*\0")
        || bytes.starts_with(b"MM\0*")
        || bytes.starts_with(b"II+\0")
        || bytes.starts_with(b"MM\0+")
    {
        decode_tiff(bytes, limits).map_err(|m| format_error(path, m))?
    } else {
        return Err(format_error(path, "not a PNG or TIFF file (unrecognised first bytes)"));
    };
    let needed = pixel_count(raw.width, raw.height).and_then(|n| n.checked_mul(usize::from(raw.channels)));
    if needed != Some(raw.len()) {
        return Err(format_error(
            path,
            format!(
                "decoded {} samples, but {}×{} px with {} channels needs {}",
                raw.len(),
                raw.width,
                raw.height,
                raw.channels,
                u64::from(raw.width) * u64::from(raw.height) * u64::from(raw.channels)
            ),
        ));
    }
    Ok(raw)
}

/// The `(width, height)` a PNG or TIFF header declares, read without decoding the image;
/// `None` where the header cannot be read (the decoder then says why).
fn header_size(bytes: &[u8]) -> Option<(u32, u32)> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        // IHDR is the first chunk: length (4), type (4), then width and height, big-endian.
        let ihdr = bytes.get(8..24)?;
        if &ihdr[4..8] != b"IHDR" {
            return None;
        }
        let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
        return Some((be(&ihdr[8..12]), be(&ihdr[12..16])));
    }
    tiff::decoder::Decoder::new(Cursor::new(bytes)).ok()?.dimensions().ok()
}

fn decode_png(bytes: &[u8], limits: &ReadLimits) -> Result<RawImage, String> {
    let err = |e: png::DecodingError| format!("invalid PNG: {e}");
    let mut decoder =
        png::Decoder::new_with_limits(Cursor::new(bytes), png::Limits { bytes: limits.decode_bytes() });
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(err)?;
    // The header's size, before the image buffer is allocated.
    let (width, height) = (reader.info().width, reader.info().height);
    limits.check(width, height)?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).map_err(err)?;
    buf.truncate(info.buffer_size());
    let channels = match info.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Indexed => return Err("palette PNG was not expanded to RGB".into()),
    };
    let samples = match info.bit_depth {
        png::BitDepth::Eight => RawSamples::U8(buf),
        png::BitDepth::Sixteen => {
            RawSamples::U16(buf.chunks_exact(2).map(|b| u16::from_be_bytes([b[0], b[1]])).collect())
        }
        other => return Err(format!("unsupported PNG bit depth {other:?} after expansion")),
    };
    Ok(RawImage { width: info.width, height: info.height, channels, samples })
}

fn decode_tiff(bytes: &[u8], read_limits: &ReadLimits) -> Result<RawImage, String> {
    use tiff::ColorType as C;
    use tiff::decoder::{Decoder, DecodingResult, Limits};
    let err = |e: tiff::TiffError| format!("invalid TIFF: {e}");
    let mut limits = Limits::default();
    limits.decoding_buffer_size = read_limits.decode_bytes();
    let mut decoder = Decoder::new(Cursor::new(bytes)).map_err(err)?.with_limits(limits);
    let (width, height) = decoder.dimensions().map_err(err)?;
    read_limits.check(width, height)?;
    let colour = decoder.colortype().map_err(err)?;
    let (channels, depth): (u8, u8) = match colour {
        C::Gray(d) => (1, d),
        C::GrayA(d) => (2, d),
        // The tiff crate reports grey with an extra (alpha) sample as two-band.
        C::Multiband { bit_depth, num_samples: 2 } => (2, bit_depth),
        C::RGB(d) => (3, d),
        C::RGBA(d) => (4, d),
        other => {
            return Err(format!(
                "unsupported TIFF colour type {other:?} (expected grey, grey + alpha, RGB or RGBA)"
            ));
        }
    };
    if depth != 8 && depth != 16 {
        return Err(format!("unsupported TIFF bit depth {depth} (expected 8 or 16)"));
    }
    let mut result = DecodingResult::U8(Vec::new());
    let layout = decoder.read_image_to_buffer(&mut result).map_err(err)?;
    if layout.sample_format != tiff::tags::SampleFormat::Uint {
        return Err(format!(
            "unsupported TIFF sample format {:?} (expected unsigned integers)",
            layout.sample_format
        ));
    }
    let samples = match result {
        DecodingResult::U8(v) => RawSamples::U8(interleave(v, layout.planes, channels)?),
        DecodingResult::U16(v) => RawSamples::U16(interleave(v, layout.planes, channels)?),
        _ => return Err(format!("unsupported TIFF samples for colour type {colour:?}")),
    };
    Ok(RawImage { width, height, channels, samples })
}

/// Turns planar TIFF data (all of channel 0, then all of channel 1, …) into interleaved
/// samples; chunky data (one plane) passes through.
fn interleave<T: Copy>(v: Vec<T>, planes: usize, channels: u8) -> Result<Vec<T>, String> {
    if planes <= 1 {
        return Ok(v);
    }
    let ch = usize::from(channels);
    let plane = v.len() / ch;
    if planes != ch || plane * ch != v.len() {
        return Err(format!(
            "planar TIFF with {planes} planes read as {} samples for {ch} channels",
            v.len()
        ));
    }
    let mut out = Vec::with_capacity(v.len());
    for i in 0..plane {
        out.extend((0..ch).map(|c| v[c * plane + i]));
    }
    Ok(out)
}

/// Reads a NumPy `.npy` file holding a 2-D array of `f64` or `f32`, as [`encode_npy_f64`]
/// writes it: shape `(rows, cols)` becomes `height × width`.
///
/// Accepted: format versions 1.0, 2.0 and 3.0; dtypes `'<f8'`, `'<f4'`, `'>f8'`, `'>f4'`
/// (`f32` widened exactly); C or Fortran order. Anything else, and a file whose data length
/// does not match its shape, is [`ImageError::Format`] naming what was found.
pub fn read_npy_f64(path: &Path) -> Result<Gray<f64>, ImageError> {
    let bytes = read_regular_file(path, ReadLimits::default().max_file_bytes)?;
    npy::decode(&bytes).map_err(|m| format_error(path, m))
}

/// Parsing of the `.npy` format (NumPy Enhancement Proposal 1, `numpy.lib.format`).
mod npy {
    use super::Gray;

    /// A value in the header's Python dict literal.
    #[derive(Debug, PartialEq)]
    enum Value {
        Str(String),
        Bool(bool),
        Int(u64),
        Tuple(Vec<u64>),
    }

    /// Decodes a whole `.npy` file into a 2-D grey image; the error says what is wrong.
    pub(super) fn decode(bytes: &[u8]) -> Result<Gray<f64>, String> {
        if !bytes.starts_with(b"\x93NUMPY") || bytes.len() < 10 {
            return Err("not a .npy file (no \\x93NUMPY magic)".into());
        }
        let (major, minor) = (bytes[6], bytes[7]);
        let (header_len, start): (usize, usize) = match major {
            1 => (usize::from(u16::from_le_bytes([bytes[8], bytes[9]])), 10),
            2 | 3 if bytes.len() >= 12 => {
                let n = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
                (usize::try_from(n).map_err(|_| "header length overflows".to_string())?, 12)
            }
            _ => {
                return Err(format!(
                    "unsupported .npy format version {major}.{minor} (expected 1.0, 2.0 or 3.0)"
                ));
            }
        };
        let end = start.checked_add(header_len).filter(|&e| e <= bytes.len()).ok_or_else(|| {
            format!("truncated .npy header: {header_len} bytes announced, {} present", bytes.len() - start)
        })?;
        // Versions 1 and 2 use Latin-1, 3 UTF-8; a valid header is plain ASCII either way.
        let header =
            std::str::from_utf8(&bytes[start..end]).map_err(|_| "the .npy header is not text".to_string())?;
        let dict = Parser { s: header.as_bytes(), i: 0 }.dict()?;
        let get = |key: &str| {
            dict.iter()
                .find(|(k, _)| k == key)
                .map(|(_, v)| v)
                .ok_or_else(|| format!("the .npy header has no '{key}'"))
        };
        let descr = match get("descr")? {
            Value::Str(s) => s.as_str(),
            other => return Err(format!("'descr' is {other:?}, expected a dtype string")),
        };
        let (size, little, wide) = match descr {
            "<f8" => (8, true, true),
            ">f8" => (8, false, true),
            "<f4" => (4, true, false),
            ">f4" => (4, false, false),
            other => return Err(format!("unsupported dtype '{other}' (expected '<f8' or '<f4')")),
        };
        let fortran = match get("fortran_order")? {
            Value::Bool(b) => *b,
            other => return Err(format!("'fortran_order' is {other:?}, expected True or False")),
        };
        let (rows, cols) = match get("shape")? {
            Value::Tuple(t) if t.len() == 2 => (t[0], t[1]),
            Value::Tuple(t) => return Err(format!("the array has shape {t:?}; only 2-D arrays are images")),
            other => return Err(format!("'shape' is {other:?}, expected a tuple")),
        };
        let height = u32::try_from(rows).map_err(|_| format!("{rows} rows exceed the image size limit"))?;
        let width = u32::try_from(cols).map_err(|_| format!("{cols} columns exceed the image size limit"))?;
        let n = super::pixel_count(width, height).ok_or("the array size overflows")?;
        let data = &bytes[end..];
        if n.checked_mul(size) != Some(data.len()) {
            return Err(format!(
                "the data holds {} bytes, but shape ({rows}, {cols}) of '{descr}' needs {}",
                data.len(),
                u128::from(rows) * u128::from(cols) * size as u128
            ));
        }
        let values: Vec<f64> = if wide {
            data.chunks_exact(8)
                .map(|b| {
                    let b: [u8; 8] = b.try_into().expect("chunks of 8");
                    if little { f64::from_le_bytes(b) } else { f64::from_be_bytes(b) }
                })
                .collect()
        } else {
            data.chunks_exact(4)
                .map(|b| {
                    let b: [u8; 4] = b.try_into().expect("chunks of 4");
                    f64::from(if little { f32::from_le_bytes(b) } else { f32::from_be_bytes(b) })
                })
                .collect()
        };
        let data = if fortran {
            // Column-major: element (y, x) sits at x · rows + y.
            let (w, h) = (width as usize, height as usize);
            let mut out = Vec::with_capacity(n);
            for y in 0..h {
                out.extend((0..w).map(|x| values[x * h + y]));
            }
            out
        } else {
            values
        };
        Ok(Gray { width, height, data })
    }

    /// A parser for the subset of Python literals that `.npy` headers use: a dict of string
    /// keys to strings, `True`/`False`, integers and tuples of integers.
    struct Parser<'a> {
        s: &'a [u8],
        i: usize,
    }

    impl Parser<'_> {
        fn dict(mut self) -> Result<Vec<(String, Value)>, String> {
            self.expect(b'{')?;
            let mut entries = Vec::new();
            loop {
                self.skip_space();
                if self.eat(b'}') {
                    break;
                }
                let key = self.string()?;
                self.skip_space();
                self.expect(b':')?;
                let value = self.value()?;
                entries.push((key, value));
                self.skip_space();
                if !self.eat(b',') {
                    self.skip_space();
                    self.expect(b'}')?;
                    break;
                }
            }
            if self.s[self.i..].iter().any(|c| !c.is_ascii_whitespace()) {
                return Err(format!("unexpected text after the .npy header dict at byte {}", self.i));
            }
            Ok(entries)
        }

        fn value(&mut self) -> Result<Value, String> {
            self.skip_space();
            match self.peek() {
                Some(b'\'' | b'"') => Ok(Value::Str(self.string()?)),
                Some(b'(') => {
                    self.i += 1;
                    let mut items = Vec::new();
                    loop {
                        self.skip_space();
                        if self.eat(b')') {
                            break;
                        }
                        items.push(self.int()?);
                        self.skip_space();
                        if !self.eat(b',') {
                            self.expect(b')')?;
                            break;
                        }
                    }
                    Ok(Value::Tuple(items))
                }
                Some(c) if c.is_ascii_digit() => Ok(Value::Int(self.int()?)),
                _ if self.s[self.i..].starts_with(b"True") => {
                    self.i += 4;
                    Ok(Value::Bool(true))
                }
                _ if self.s[self.i..].starts_with(b"False") => {
                    self.i += 5;
                    Ok(Value::Bool(false))
                }
                _ => Err(format!("unexpected value in the .npy header at byte {}", self.i)),
            }
        }

        fn string(&mut self) -> Result<String, String> {
            let quote = match self.peek() {
                Some(q @ (b'\'' | b'"')) => q,
                _ => return Err(format!("expected a quoted string in the .npy header at byte {}", self.i)),
            };
            let begin = self.i + 1;
            let len = self.s[begin..]
                .iter()
                .position(|&c| c == quote)
                .ok_or_else(|| "unterminated string in the .npy header".to_string())?;
            self.i = begin + len + 1;
            Ok(String::from_utf8_lossy(&self.s[begin..begin + len]).into_owned())
        }

        fn int(&mut self) -> Result<u64, String> {
            let begin = self.i;
            while self.peek().is_some_and(|c| c.is_ascii_digit()) {
                self.i += 1;
            }
            let digits = std::str::from_utf8(&self.s[begin..self.i]).expect("ASCII digits");
            let n = digits
                .parse()
                .map_err(|_| format!("expected an integer in the .npy header at byte {begin}"))?;
            // Python 2 era files write long integers as `3L`.
            self.eat(b'L');
            Ok(n)
        }

        fn peek(&self) -> Option<u8> {
            self.s.get(self.i).copied()
        }

        fn eat(&mut self, c: u8) -> bool {
            if self.peek() == Some(c) {
                self.i += 1;
                true
            } else {
                false
            }
        }

        fn expect(&mut self, c: u8) -> Result<(), String> {
            if self.eat(c) {
                Ok(())
            } else {
                Err(format!("expected '{}' in the .npy header at byte {}", c as char, self.i))
            }
        }

        fn skip_space(&mut self) {
            while self.peek().is_some_and(|c| c.is_ascii_whitespace()) {
                self.i += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    /// A deterministic test pattern covering 0, the maximum and values in between.
    fn pattern16(width: u32, height: u32) -> Gray<u16> {
        let mut img = Gray::new(width, height);
        for y in 0..height {
            for x in 0..width {
                let v = (x * 7919 + y * 104_729) % 65_536;
                img.set(x, y, v as u16);
            }
        }
        img.set(0, 0, 0);
        img.set(width - 1, height - 1, u16::MAX);
        img
    }

    fn pattern_f64(width: u32, height: u32) -> Gray<f64> {
        let data =
            (0..width * height).map(|i| (f64::from(i) * 0.37).sin() * 10f64.powi(i as i32 % 7 - 3)).collect();
        Gray::from_vec(width, height, data).unwrap()
    }

    /// Encodes an image with the png crate directly, for decoding tests.
    fn png_bytes(
        width: u32,
        height: u32,
        color: png::ColorType,
        depth: png::BitDepth,
        raw: &[u8],
    ) -> Vec<u8> {
        let mut out = Vec::new();
        let mut e = png::Encoder::new(&mut out, width, height);
        e.set_color(color);
        e.set_depth(depth);
        let mut w = e.write_header().unwrap();
        w.write_image_data(raw).unwrap();
        w.finish().unwrap();
        out
    }

    #[test]
    fn gray_new_get_set() {
        let mut img: Gray<u16> = Gray::new(3, 2);
        assert_eq!(img.data, vec![0; 6]);
        img.set(2, 1, 9);
        assert_eq!(img.get(2, 1), 9);
        assert_eq!(img.data[5], 9);
        assert!(Gray::from_vec(3, 2, vec![0u8; 5]).is_err());
    }

    #[test]
    #[should_panic(expected = "outside")]
    fn gray_get_past_the_edge_panics() {
        let img: Gray<u8> = Gray::new(3, 2);
        let _ = img.get(3, 0);
    }

    #[test]
    fn png16_round_trip_is_exact() {
        let dir = tempfile::tempdir().unwrap();
        let img = pattern16(37, 23);
        let path = dir.path().join("camera.png");
        write_image16(&path, &img).unwrap();
        let d = read_image(&path).unwrap();
        assert_eq!((d.width, d.height, d.channels, d.bit_depth), (37, 23, 1, 16));
        assert_eq!(d.max_value(), 65_535.0);
        assert_eq!(d.samples, img.data.iter().map(|&v| f64::from(v)).collect::<Vec<_>>());
        assert_eq!(d.luminance().data, d.samples);
    }

    #[test]
    fn png8_mask_round_trip_is_exact() {
        let dir = tempfile::tempdir().unwrap();
        let mut mask = Gray::new(5, 4);
        for (i, v) in mask.data.iter_mut().enumerate() {
            *v = [255, 128, 0][i % 3];
        }
        let path = dir.path().join("mask.png");
        write_mask(&path, &mask).unwrap();
        assert_eq!(read_mask(&path).unwrap(), mask);
        let d = read_image(&path).unwrap();
        assert_eq!((d.channels, d.bit_depth, d.max_value()), (1, 8, 255.0));
    }

    #[test]
    fn tiff16_round_trip_is_exact() {
        let dir = tempfile::tempdir().unwrap();
        let img = pattern16(41, 17);
        for name in ["camera.tif", "camera.TIFF"] {
            let path = dir.path().join(name);
            write_image16(&path, &img).unwrap();
            let d = read_image(&path).unwrap();
            assert_eq!((d.width, d.height, d.channels, d.bit_depth), (41, 17, 1, 16));
            assert_eq!(d.samples, img.data.iter().map(|&v| f64::from(v)).collect::<Vec<_>>());
        }
    }

    #[test]
    fn npy_round_trip_is_bit_exact() {
        let dir = tempfile::tempdir().unwrap();
        let mut img = pattern_f64(13, 7);
        img.data[1] = f64::MIN_POSITIVE / 3.0; // subnormal
        img.data[2] = -0.0;
        img.data[3] = f64::INFINITY;
        img.data[4] = f64::NAN;
        let path = dir.path().join("radiance.npy");
        write_radiance(&path, &img).unwrap();
        let back = read_npy_f64(&path).unwrap();
        assert_eq!((back.width, back.height), (13, 7));
        let bits = |g: &Gray<f64>| g.data.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back), bits(&img));
    }

    #[test]
    fn npy_header_is_what_numpy_writes() {
        // X-Val: `numpy.save(f, numpy.zeros((2, 3)))` with NumPy 2.4.6: a 118-byte header
        // (`v\x00`), so that preamble + header = 128 bytes, the dict followed by spaces and '\n'.
        let numpy = "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }";
        let mut expected = b"\x93NUMPY\x01\x00v\x00".to_vec();
        expected.extend_from_slice(numpy.as_bytes());
        expected.resize(127, b' ');
        expected.push(b'\n');
        let bytes = encode_npy_f64(&Gray::new(3, 2));
        assert_eq!(&bytes[..128], &expected[..]);
        assert_eq!(bytes.len(), 128 + 6 * 8);

        // The NPY v1.0 rules on any size: magic, version 1.0, header length little-endian,
        // preamble + header a multiple of 64, ending in '\n'.
        for (w, h) in [(640, 480), (1, 1), (0, 0), (1, 123_456_789)] {
            let header = npy_header("<f8", false, h, w);
            assert_eq!(&header[..8], b"\x93NUMPY\x01\x00");
            let len = usize::from(u16::from_le_bytes([header[8], header[9]]));
            assert_eq!(header.len(), 10 + len);
            assert_eq!(header.len() % 64, 0, "{w}×{h}");
            assert_eq!(header.last(), Some(&b'\n'));
            let text = std::str::from_utf8(&header[10..]).unwrap();
            let dict = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({h}, {w}), }}");
            assert!(text.starts_with(&dict), "{text:?}");
            assert!(text[dict.len()..text.len() - 1].bytes().all(|c| c == b' '));
            // X-Val: NumPy 2.4.6 gives a 128-byte preamble + header for all of these shapes.
            assert_eq!(header.len(), 128);
        }
    }

    #[test]
    fn npy_reads_numpy_f32_fortran_order() {
        // X-Val: bytes of `numpy.save(f, numpy.asfortranarray(numpy.array(
        // [[1.5, -2.0, 3.25], [0.0, 1e-3, 65504.0]], dtype='<f4')))` with NumPy 2.4.6.
        let mut bytes = b"\x93NUMPY\x01\x00v\x00".to_vec();
        bytes.extend_from_slice(b"{'descr': '<f4', 'fortran_order': True, 'shape': (2, 3), }");
        bytes.resize(127, b' ');
        bytes.push(b'\n');
        let data = "0000c03f00000000000000c06f12833a0000504000e07f47";
        bytes.extend((0..data.len()).step_by(2).map(|i| u8::from_str_radix(&data[i..i + 2], 16).unwrap()));
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f4.npy");
        fs::write(&path, &bytes).unwrap();
        let img = read_npy_f64(&path).unwrap();
        assert_eq!((img.width, img.height), (3, 2));
        let expected = [1.5f32, -2.0, 3.25, 0.0, 1e-3, 65504.0].map(f64::from);
        assert_eq!(img.data, expected);
    }

    #[test]
    fn npy_rejects_what_it_cannot_read() {
        let dir = tempfile::tempdir().unwrap();
        let header = |dict: &str| {
            let mut b = b"\x93NUMPY\x01\x00".to_vec();
            let len = (dict.len() + 1) as u16;
            b.extend_from_slice(&len.to_le_bytes());
            b.extend_from_slice(dict.as_bytes());
            b.push(b'\n');
            b
        };
        let cases: [(&str, Vec<u8>, &str); 5] = [
            ("int.npy", header("{'descr': '<i4', 'fortran_order': False, 'shape': (1, 1), }"), "'<i4'"),
            ("3d.npy", header("{'descr': '<f8', 'fortran_order': False, 'shape': (1, 1, 1), }"), "2-D"),
            ("short.npy", header("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2), }"), "needs 32"),
            ("magic.npy", b"PK\x03\x04 not numpy".to_vec(), "magic"),
            ("dict.npy", header("{'descr': '<f8', 'shape': (1, 1)}"), "'fortran_order'"),
        ];
        for (name, bytes, needle) in cases {
            let path = dir.path().join(name);
            fs::write(&path, bytes).unwrap();
            let e = read_npy_f64(&path).unwrap_err();
            assert!(matches!(&e, ImageError::Format { path: p, .. } if p == &path), "{e}");
            let text = e.to_string();
            assert!(text.contains(needle) && text.contains(name), "{text}");
        }
    }

    #[test]
    fn exr_is_read_back_by_the_exr_crate() {
        use exr::prelude::{FlatSamples, ReadChannels as _, ReadLayers as _, Text, Vec2, read};
        let img32 =
            Gray::from_vec(19, 11, pattern_f64(19, 11).data.iter().map(|&v| v as f32).collect()).unwrap();
        let from_bytes = encode_exr_f32(&img32).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("radiance.exr");
        write_radiance(&path, &pattern_f64(19, 11)).unwrap();
        // Writing the f64 image converts each sample as `as f32` does: the same file.
        assert_eq!(fs::read(&path).unwrap(), from_bytes);

        let image = read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .first_valid_layer()
            .all_attributes()
            .from_buffered(Cursor::new(from_bytes))
            .unwrap();
        let layer = &image.layer_data;
        assert_eq!(layer.size, Vec2(19, 11));
        assert_eq!(layer.channel_data.list.len(), 1);
        let channel = &layer.channel_data.list[0];
        assert_eq!(channel.name, Text::from("Y"));
        let FlatSamples::F32(values) = &channel.sample_data else {
            panic!("not f32: {:?}", channel.sample_data)
        };
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(values), bits(&img32.data));
    }

    #[test]
    fn encoding_is_deterministic() {
        let img = pattern16(64, 48);
        assert_eq!(encode_png16(&img).unwrap(), encode_png16(&img).unwrap());
        assert_eq!(encode_tiff16(&img).unwrap(), encode_tiff16(&img).unwrap());
        let mask = Gray::from_vec(64, 48, img.data.iter().map(|&v| (v >> 8) as u8).collect()).unwrap();
        assert_eq!(encode_png8(&mask).unwrap(), encode_png8(&mask).unwrap());
        let radiance = pattern_f64(64, 48);
        assert_eq!(encode_npy_f64(&radiance), encode_npy_f64(&radiance));
        let r32 = Gray::from_vec(64, 48, radiance.data.iter().map(|&v| v as f32).collect()).unwrap();
        assert_eq!(encode_exr_f32(&r32).unwrap(), encode_exr_f32(&r32).unwrap());
    }

    #[test]
    fn rgb_png_decodes_and_weighs_luminance_rec709() {
        let dir = tempfile::tempdir().unwrap();
        // Pure red, green, blue and a grey: Y = 0.2126·255, 0.7152·255, 0.0722·255, 100.
        let rgb8 = [255, 0, 0, 0, 255, 0, 0, 0, 255, 100, 100, 100];
        let path = dir.path().join("rgb8.png");
        fs::write(&path, png_bytes(2, 2, png::ColorType::Rgb, png::BitDepth::Eight, &rgb8)).unwrap();
        let d = read_image(&path).unwrap();
        assert_eq!((d.width, d.height, d.channels, d.bit_depth, d.max_value()), (2, 2, 3, 8, 255.0));
        assert_eq!(d.samples, rgb8.map(f64::from));
        let y = d.luminance();
        let expected = [0.2126 * 255.0, 0.7152 * 255.0, 0.0722 * 255.0, 100.0];
        for (got, want) in y.data.iter().zip(expected) {
            assert!((got - want).abs() < 1e-9, "{got} vs {want}");
        }
        assert_eq!(d.channel(1).unwrap().data, [0.0, 255.0, 0.0, 100.0]);
        let e = d.channel(3).unwrap_err();
        assert!(matches!(e, ImageError::Channel { channel: 3, channels: 3 }), "{e}");

        // RGBA, 16 bit (big-endian in the file): alpha is ignored by the luminance.
        let px: [u16; 8] = [1000, 2000, 3000, 65535, 65535, 0, 0, 7];
        let raw: Vec<u8> = px.iter().flat_map(|v| v.to_be_bytes()).collect();
        let path = dir.path().join("rgba16.png");
        fs::write(&path, png_bytes(2, 1, png::ColorType::Rgba, png::BitDepth::Sixteen, &raw)).unwrap();
        let d = read_image(&path).unwrap();
        assert_eq!((d.channels, d.bit_depth, d.max_value()), (4, 16, 65535.0));
        assert_eq!(d.samples, px.map(f64::from));
        let y = d.luminance();
        assert!((y.data[0] - (0.2126 * 1000.0 + 0.7152 * 2000.0 + 0.0722 * 3000.0)).abs() < 1e-9);
        assert!((y.data[1] - 0.2126 * 65535.0).abs() < 1e-9);
        assert_eq!(d.channel(3).unwrap().data, [65535.0, 7.0]);

        // An RGB mask reduces to its first channel.
        let path = dir.path().join("mask_rgb.png");
        fs::write(&path, png_bytes(2, 2, png::ColorType::Rgb, png::BitDepth::Eight, &rgb8)).unwrap();
        assert_eq!(read_mask(&path).unwrap().data, [255, 0, 0, 100]);
    }

    #[test]
    fn eight_bit_and_grey_alpha_png_decode() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("grey8.png");
        fs::write(&path, png_bytes(3, 1, png::ColorType::Grayscale, png::BitDepth::Eight, &[0, 128, 255]))
            .unwrap();
        let d = read_image(&path).unwrap();
        assert_eq!((d.channels, d.bit_depth), (1, 8));
        assert_eq!(d.luminance().data, [0.0, 128.0, 255.0]);

        let path = dir.path().join("grey_alpha8.png");
        let raw = [10, 255, 20, 0, 30, 128];
        fs::write(&path, png_bytes(3, 1, png::ColorType::GrayscaleAlpha, png::BitDepth::Eight, &raw))
            .unwrap();
        let d = read_image(&path).unwrap();
        assert_eq!(d.channels, 2);
        assert_eq!(d.luminance().data, [10.0, 20.0, 30.0]);
        assert_eq!(d.channel(1).unwrap().data, [255.0, 0.0, 128.0]);
        assert_eq!(read_mask(&path).unwrap().data, [10, 20, 30]);

        // A 16-bit file is no label mask.
        let path = dir.path().join("grey16.png");
        fs::write(&path, encode_png16(&pattern16(2, 2)).unwrap()).unwrap();
        let e = read_mask(&path).unwrap_err();
        assert!(e.to_string().contains("8-bit"), "{e}");
    }

    #[test]
    fn rgb_tiff_decodes() {
        use tiff::encoder::{TiffEncoder, colortype};
        let dir = tempfile::tempdir().unwrap();
        let rgb8: [u8; 6] = [255, 0, 0, 0, 0, 255];
        let mut bytes = Cursor::new(Vec::new());
        TiffEncoder::new(&mut bytes).unwrap().write_image::<colortype::RGB8>(2, 1, &rgb8).unwrap();
        let path = dir.path().join("rgb8.tif");
        fs::write(&path, bytes.into_inner()).unwrap();
        let d = read_image(&path).unwrap();
        assert_eq!((d.width, d.height, d.channels, d.bit_depth), (2, 1, 3, 8));
        assert_eq!(d.samples, rgb8.map(f64::from));
        let y = d.luminance();
        assert!((y.data[0] - 0.2126 * 255.0).abs() < 1e-9 && (y.data[1] - 0.0722 * 255.0).abs() < 1e-9);

        let rgba16: [u16; 4] = [100, 200, 300, 65535];
        let mut bytes = Cursor::new(Vec::new());
        TiffEncoder::new(&mut bytes).unwrap().write_image::<colortype::RGBA16>(1, 1, &rgba16).unwrap();
        let path = dir.path().join("rgba16.tiff");
        fs::write(&path, bytes.into_inner()).unwrap();
        let d = read_image(&path).unwrap();
        assert_eq!((d.channels, d.bit_depth), (4, 16));
        assert_eq!(d.samples, rgba16.map(f64::from));

        // Floating-point samples are not camera counts.
        let mut bytes = Cursor::new(Vec::new());
        TiffEncoder::new(&mut bytes).unwrap().write_image::<colortype::Gray32Float>(1, 1, &[0.5]).unwrap();
        let path = dir.path().join("float.tif");
        fs::write(&path, bytes.into_inner()).unwrap();
        let e = read_image(&path).unwrap_err();
        assert!(matches!(&e, ImageError::Format { .. }), "{e}");
    }

    #[test]
    fn planar_tiff_is_interleaved() {
        use tiff::encoder::TiffEncoder;
        use tiff::tags::Tag;
        // 2×1 px RGB, stored as three planes (PlanarConfiguration = 2), written tag by tag.
        let planes: [[u8; 2]; 3] = [[10, 11], [20, 21], [30, 31]];
        let mut bytes = Cursor::new(Vec::new());
        let mut tiff = TiffEncoder::new(&mut bytes).unwrap();
        let mut dir = tiff.image_directory().unwrap();
        let offsets: Vec<u32> = planes.iter().map(|p| dir.write_data(&p[..]).unwrap() as u32).collect();
        dir.write_tag(Tag::ImageWidth, 2u32).unwrap();
        dir.write_tag(Tag::ImageLength, 1u32).unwrap();
        dir.write_tag(Tag::BitsPerSample, &[8u16, 8, 8][..]).unwrap();
        dir.write_tag(Tag::Compression, 1u16).unwrap();
        dir.write_tag(Tag::PhotometricInterpretation, 2u16).unwrap();
        dir.write_tag(Tag::StripOffsets, &offsets[..]).unwrap();
        dir.write_tag(Tag::SamplesPerPixel, 3u16).unwrap();
        dir.write_tag(Tag::RowsPerStrip, 1u32).unwrap();
        dir.write_tag(Tag::StripByteCounts, &[2u32, 2, 2][..]).unwrap();
        dir.write_tag(Tag::PlanarConfiguration, 2u16).unwrap();
        dir.finish().unwrap();
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("planar.tif");
        fs::write(&path, bytes.into_inner()).unwrap();
        let d = read_image(&path).unwrap();
        assert_eq!((d.width, d.height, d.channels, d.bit_depth), (2, 1, 3, 8));
        assert_eq!(d.samples, [10.0, 20.0, 30.0, 11.0, 21.0, 31.0]);
    }

    #[test]
    fn data_length_mismatch_is_a_size_error() {
        let bad = Gray { width: 3, height: 2, data: vec![0u16; 5] };
        for e in [encode_png16(&bad).unwrap_err(), encode_tiff16(&bad).unwrap_err()] {
            assert!(matches!(e, ImageError::Size { width: 3, height: 2, len: 5 }), "{e}");
            assert_eq!(e.to_string(), "image data holds 5 samples, but 3×2 px needs 6");
        }
        let bad = Gray { width: 3, height: 2, data: vec![0u8; 7] };
        assert!(matches!(encode_png8(&bad), Err(ImageError::Size { len: 7, .. })));
        let bad = Gray { width: 3, height: 2, data: vec![0f32; 1] };
        assert!(matches!(encode_exr_f32(&bad), Err(ImageError::Size { len: 1, .. })));
        let dir = tempfile::tempdir().unwrap();
        let bad = Gray { width: 3, height: 2, data: vec![0f64; 4] };
        for name in ["r.npy", "r.exr"] {
            let path = dir.path().join(name);
            assert!(matches!(write_radiance(&path, &bad), Err(ImageError::Size { len: 4, .. })));
            assert!(!path.exists());
        }
        assert!(matches!(Decoded::new(2, 2, 3, 8, vec![0.0; 11]), Err(ImageError::Samples { len: 11, .. })));
        assert!(matches!(
            Decoded::new(2, 2, 5, 8, vec![0.0; 20]),
            Err(ImageError::Layout { channels: 5, .. })
        ));
    }

    #[test]
    #[should_panic(expected = "needs 6")]
    fn npy_encoding_a_mismatched_image_panics() {
        let _ = encode_npy_f64(&Gray { width: 3, height: 2, data: vec![0.0; 5] });
    }

    #[test]
    fn an_empty_image_is_an_encode_error_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("empty.png");
        let e = write_image16(&path, &Gray::new(0, 0)).unwrap_err();
        assert!(matches!(&e, ImageError::Format { path: p, .. } if p == &path), "{e}");
        assert!(e.to_string().contains("empty.png: encoding PNG"), "{e}");
        assert!(matches!(encode_tiff16(&Gray::new(0, 3)), Err(ImageError::Encode { format: "TIFF", .. })));
    }

    #[test]
    fn unknown_extension_error_names_it() {
        let img = pattern16(2, 2);
        let e = write_image16(Path::new("out/picture.bmp"), &img).unwrap_err();
        assert!(matches!(&e, ImageError::UnknownExtension { extension, .. } if extension == "bmp"), "{e}");
        assert_eq!(
            e.to_string(),
            "out/picture.bmp: unknown file extension \"bmp\", expected png, tif or tiff"
        );
        let e = write_radiance(Path::new("radiance.png"), &pattern_f64(2, 2)).unwrap_err();
        assert!(e.to_string().contains("\"png\", expected npy or exr"), "{e}");
        let e = image_format_for(Path::new("noext")).unwrap_err();
        assert!(e.to_string().contains("no extension"), "{e}");
        assert_eq!(image_format_for(Path::new("a.PNG")).unwrap(), ImageFormat::Png);
        assert_eq!(image_format_for(Path::new("a.tif")).unwrap(), ImageFormat::Tiff);
        assert_eq!(radiance_format_for(Path::new("a.EXR")).unwrap(), RadianceFormat::Exr);
        assert_eq!(radiance_format_for(Path::new("a.npy")).unwrap(), RadianceFormat::Npy);
    }

    #[test]
    fn a_failed_write_is_an_io_error_naming_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("missing-dir").join("out.png");
        let e = write_atomic(&path, b"x").unwrap_err();
        assert!(matches!(&e, ImageError::Io { path: p, .. } if p == &path), "{e}");
        assert!(
            e.to_string().starts_with(&format!("{}: cannot create a temporary file", path.display())),
            "{e}"
        );
    }

    #[test]
    fn reading_a_missing_or_foreign_file_names_it() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("absent.png");
        let e = read_image(&missing).unwrap_err();
        assert!(matches!(&e, ImageError::Io { path: p, .. } if p == &missing), "{e}");
        let jpeg = dir.path().join("pool.jpg");
        fs::write(&jpeg, b"\xff\xd8\xff\xe0 not decoded here").unwrap();
        let e = read_image(&jpeg).unwrap_err();
        assert!(matches!(&e, ImageError::Format { path: p, .. } if p == &jpeg), "{e}");
        assert!(e.to_string().contains("not a PNG or TIFF"), "{e}");
        // A truncated PNG is a format error, not an I/O one.
        let cut = dir.path().join("cut.png");
        let bytes = encode_png16(&pattern16(30, 30)).unwrap();
        fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
        assert!(matches!(read_image(&cut), Err(ImageError::Format { .. })));
        assert!(matches!(read_npy_f64(&missing), Err(ImageError::Io { .. })));
    }
    /// A PNG whose header declares `width × height` grey 8-bit pixels, with a tiny body that
    /// is not that image (a decoder that trusts the header allocates the whole image first).
    fn huge_png_header(width: u32, height: u32) -> Vec<u8> {
        fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
            out.extend((data.len() as u32).to_be_bytes());
            let mut body = kind.to_vec();
            body.extend(data);
            out.extend(&body);
            out.extend(crc32fast::hash(&body).to_be_bytes());
        }
        let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
        let mut ihdr = Vec::new();
        ihdr.extend(width.to_be_bytes());
        ihdr.extend(height.to_be_bytes());
        ihdr.extend([8, 0, 0, 0, 0]);
        chunk(&mut out, b"IHDR", &ihdr);
        chunk(&mut out, b"IDAT", &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01]);
        chunk(&mut out, b"IEND", &[]);
        out
    }

    /// A little-endian TIFF whose header declares `width × height` grey 8-bit pixels in one
    /// 10-byte strip.
    fn huge_tiff_header(width: u32, height: u32) -> Vec<u8> {
        let entries: [(u16, u16, u32); 9] = [
            (256, 4, width),
            (257, 4, height),
            (258, 3, 8),
            (259, 3, 1),
            (262, 3, 1),
            (273, 4, 8 + 2 + 9 * 12 + 4),
            (277, 3, 1),
            (278, 4, height),
            (279, 4, 10),
        ];
        let mut out = b"II*\0".to_vec();
        out.extend(8u32.to_le_bytes());
        out.extend((entries.len() as u16).to_le_bytes());
        for (tag, kind, value) in entries {
            out.extend(tag.to_le_bytes());
            out.extend(kind.to_le_bytes());
            out.extend(1u32.to_le_bytes());
            if kind == 3 {
                out.extend((value as u16).to_le_bytes());
                out.extend([0, 0]);
            } else {
                out.extend(value.to_le_bytes());
            }
        }
        out.extend(0u32.to_le_bytes());
        out.extend([0u8; 10]);
        out
    }

    #[test]
    fn a_huge_image_is_refused_from_its_header_before_decoding() {
        let dir = tempfile::tempdir().unwrap();
        for (name, bytes) in
            [("huge.png", huge_png_header(30_000, 30_000)), ("huge.tif", huge_tiff_header(30_000, 30_000))]
        {
            let path = dir.path().join(name);
            fs::write(&path, bytes).unwrap();
            for e in [read_image(&path).unwrap_err(), read_mask(&path).unwrap_err()] {
                let m = e.to_string();
                assert!(matches!(e, ImageError::Format { .. }), "{name}: {m}");
                assert!(m.contains("30000×30000") && m.contains("--max-pixels"), "{name}: {m}");
            }
            // Raising the limit lets the header through (the body is then what is wrong).
            let big = ReadLimits::with_max_pixels(1_000_000_000);
            let e = read_image_with(&path, &big).unwrap_err().to_string();
            assert!(!e.contains("--max-pixels"), "{name}: {e}");
        }
    }

    #[test]
    fn an_image_of_another_size_than_expected_is_refused_before_decoding() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("huge.png");
        fs::write(&path, huge_png_header(3000, 2000)).unwrap();
        let limits = ReadLimits { expected_size: Some((30, 20)), ..ReadLimits::default() };
        let e = read_image_with(&path, &limits).unwrap_err();
        assert!(
            matches!(e, ImageError::UnexpectedSize { width: 3000, height: 2000, expected: (30, 20), .. }),
            "{e}"
        );
    }

    #[cfg(unix)]
    #[test]
    fn only_regular_files_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("fifo.png");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
        assert!(made.success());
        for path in [Path::new("/dev/zero"), fifo.as_path(), dir.path()] {
            for e in
                [read_image(path).unwrap_err(), read_mask(path).unwrap_err(), read_npy_f64(path).unwrap_err()]
            {
                let m = e.to_string();
                assert!(matches!(e, ImageError::Io { .. }) && m.contains("not a regular file"), "{m}");
            }
        }
    }
}
