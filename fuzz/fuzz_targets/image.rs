//! Bytes → the image decoders (PNG, TIFF, label masks, NumPy `.npy`): an error, never a panic.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use uwllf_imageio::ReadLimits;

fuzz_target!(|data: &[u8]| {
    let path = Path::new("fuzz.img");
    // 4 megapixels (32 MiB of samples at most) keeps each run within libFuzzer's RSS limit; the
    // limit is checked against the header the same way as the default one.
    let limits = ReadLimits::with_max_pixels(1 << 22);
    if let Ok(decoded) = uwllf_imageio::decode_image(path, data, &limits) {
        let _ = decoded.luminance();
        let _ = decoded.channel(0);
    }
    let _ = uwllf_imageio::decode_mask(path, data, &limits);
    let _ = uwllf_imageio::decode_npy_f64(path, data);
});
