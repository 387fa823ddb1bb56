//! CSV text that a spreadsheet opens safely: every cell that it would take for a formula is
//! escaped (OWASP, "CSV Injection"), the last step of every CSV writer of uwllf.

use crate::error::{Error, Result};

/// A cell as written into CSV: one that begins with `=`, `+`, `-`, `@`, a tab or a carriage
/// return and is not a number gets a leading `'`, so that a spreadsheet shows it as text
/// instead of running it as a formula (OWASP, "CSV Injection"); numbers such as `-0.5` or
/// `-inf` stay as they are.
pub fn escape_formula(cell: &str) -> std::borrow::Cow<'_, str> {
    let risky = cell.starts_with(['=', '+', '-', '@', '\t', '\r']);
    if risky && cell.parse::<f64>().is_err() {
        std::borrow::Cow::Owned(format!("'{cell}"))
    } else {
        std::borrow::Cow::Borrowed(cell)
    }
}

/// Undoes [`escape_formula`] on a cell read back from uwllf's own CSV (to resume from it).
pub fn unescape_formula(cell: &str) -> &str {
    match cell.strip_prefix('\'') {
        Some(rest) if rest.starts_with(['=', '+', '-', '@', '\t', '\r']) && rest.parse::<f64>().is_err() => {
            rest
        }
        _ => cell,
    }
}

/// One CSV line (with its newline) of `fields`, each escaped by [`escape_formula`].
pub fn csv_record<S: AsRef<str>>(fields: &[S]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(fields.iter().map(|f| escape_formula(f.as_ref()).into_owned()))
        .expect("writing to memory");
    String::from_utf8(w.into_inner().expect("flush to memory")).expect("UTF-8")
}

/// `text` (CSV written by the csv crate) with every cell escaped by [`escape_formula`]: the
/// last step of every CSV writer of the CLI.
pub fn safe_csv(text: &str) -> Result<String> {
    let mut r = csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(text.as_bytes());
    let mut out = String::with_capacity(text.len());
    for record in r.records() {
        let record = record.map_err(|e| Error::Io { what: "formatting CSV".into(), error: e.into() })?;
        out.push_str(&csv_record(&record.iter().collect::<Vec<_>>()));
    }
    Ok(out)
}

/// CSV text of serialisable records, header first, every cell that a spreadsheet would take
/// for a formula escaped ([`escape_formula`]).
pub fn csv_text<T: serde::Serialize>(records: &[T]) -> Result<String> {
    let format = |e: csv::Error| Error::Io { what: "formatting CSV".into(), error: e.into() };
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in records {
        w.serialize(r).map_err(format)?;
    }
    let bytes =
        w.into_inner().map_err(|e| Error::Io { what: "formatting CSV".into(), error: e.into_error() })?;
    safe_csv(&String::from_utf8(bytes).expect("CSV of UTF-8 fields is UTF-8"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formula_cells_are_escaped_and_numbers_kept() {
        for (cell, written) in [
            ("=1+2", "'=1+2"),
            ("+cmd", "'+cmd"),
            ("-x", "'-x"),
            ("@SUM(A1)", "'@SUM(A1)"),
            ("\tx", "'\tx"),
            ("-0.5", "-0.5"),
            ("+3", "+3"),
            ("-inf", "-inf"),
            ("plain", "plain"),
            ("", ""),
        ] {
            assert_eq!(escape_formula(cell), written);
            assert_eq!(unescape_formula(&escape_formula(cell)), cell);
        }
        assert_eq!(safe_csv("a,b\n=1+2,\"-x,y\"\n").unwrap(), "a,b\n'=1+2,\"'-x,y\"\n");
    }
}
