//! Label masks (docs/model.md §9, Figure 5(f)): 255 on the target, 128 on the background — the ring of
//! pixels around the target within a given width — and 0 elsewhere. The renderer writes them;
//! the analysis reads them, and makes the ring itself for a target-only mask.

use crate::Gray;

/// Target label.
pub const TARGET: u8 = 255;
/// Background label.
pub const BACKGROUND: u8 = 128;
/// Neither.
pub const IGNORED: u8 = 0;

/// The mask of `w × h` pixels whose target pixels are `is_target` (row-major), with a
/// background ring `ring_px` wide (chessboard distance, by a two-pass distance transform).
pub fn label_mask(w: u32, h: u32, is_target: &[bool], ring_px: u32) -> Gray<u8> {
    let (w, h) = (w as usize, h as usize);
    let far = u32::MAX / 2;
    let mut d: Vec<u32> = is_target.iter().map(|&t| if t { 0 } else { far }).collect();
    // Forward then backward pass of the chessboard (8-neighbour) distance transform.
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let mut v = d[i];
            if x > 0 {
                v = v.min(d[i - 1] + 1);
            }
            if y > 0 {
                v = v.min(d[i - w] + 1);
                if x > 0 {
                    v = v.min(d[i - w - 1] + 1);
                }
                if x + 1 < w {
                    v = v.min(d[i - w + 1] + 1);
                }
            }
            d[i] = v;
        }
    }
    for y in (0..h).rev() {
        for x in (0..w).rev() {
            let i = y * w + x;
            let mut v = d[i];
            if x + 1 < w {
                v = v.min(d[i + 1] + 1);
            }
            if y + 1 < h {
                v = v.min(d[i + w] + 1);
                if x + 1 < w {
                    v = v.min(d[i + w + 1] + 1);
                }
                if x > 0 {
                    v = v.min(d[i + w - 1] + 1);
                }
            }
            d[i] = v;
        }
    }
    let data = d
        .iter()
        .map(|&v| match v {
            0 => TARGET,
            v if v <= ring_px => BACKGROUND,
            _ => IGNORED,
        })
        .collect();
    Gray { width: w as u32, height: h as u32, data }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_around_a_square() {
        // A 2 × 2 target in a 8 × 8 image, ring 2: a 6 × 6 block minus the target.
        let mut t = vec![false; 64];
        for (x, y) in [(3, 3), (4, 3), (3, 4), (4, 4)] {
            t[y * 8 + x] = true;
        }
        let m = label_mask(8, 8, &t, 2);
        assert_eq!(m.data.iter().filter(|&&v| v == TARGET).count(), 4);
        assert_eq!(m.data.iter().filter(|&&v| v == BACKGROUND).count(), 36 - 4);
        assert_eq!(m.get(0, 0), IGNORED);
        assert_eq!(m.get(1, 1), BACKGROUND);
    }
}
