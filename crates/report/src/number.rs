//! Numbers as tables and captions show them: six significant digits, no trailing zeros.

/// A number for a table: 6 significant digits, trailing zeros dropped (`0.005`, `5.1`,
/// `2.24e5` stays `224000`; below 1e-3 or from 1e6 up, scientific: `1.5e-4`).
pub fn num(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let trim = |s: String| -> String {
        if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
    };
    if (1e-3..1e6).contains(&v.abs()) {
        let digits = (5 - v.abs().log10().floor() as i32).max(0) as usize;
        trim(format!("{v:.digits$}"))
    } else {
        let s = format!("{v:.5e}");
        match s.split_once('e') {
            Some((mantissa, exp)) => format!("{}e{exp}", trim(mantissa.to_string())),
            None => s,
        }
    }
}

/// An optional number for a table: [`num`], or `-` when absent.
pub fn opt_num(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), num)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_well() {
        assert_eq!(num(0.005), "0.005");
        assert_eq!(num(5.1), "5.1");
        assert_eq!(num(7.292999999999999), "7.293");
        assert_eq!(num(2.24e5), "224000");
        assert_eq!(num(1.5e-4), "1.5e-4");
        assert_eq!(num(2.624e6), "2.624e6");
        assert_eq!(num(-0.1), "-0.1");
    }
}
