//! Where results go and in what shape: `--format table|json|csv` on stdout, or atomically
//! into a file with `--output`.

use std::io::Write;
use std::path::Path;

use anyhow::Context;

/// The shape of a command's output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Format {
    /// Aligned text for people.
    #[default]
    Table,
    /// JSON (one object, or JSON lines for a curve).
    Json,
    /// CSV with a header row.
    Csv,
}

/// Writes `text` to `path` atomically (a temporary file beside it, then a rename), so an
/// interrupted run never leaves a half-written file that looks complete; the file gets the
/// ordinary permissions (0666 less the umask). The workspace's one atomic write,
/// [`uwllf_fsio::write_atomic`], with its error as an [`anyhow::Error`].
pub fn write_atomic(path: &Path, text: &str) -> anyhow::Result<()> {
    uwllf_fsio::write_atomic(path, text.as_bytes()).map_err(|e| anyhow::anyhow!("{e}"))
}

/// Whether `-o path` may be written: nothing there, `force`, or a regular file uwllf wrote,
/// recognised by its content: JSON whose (first) top-level object has a `uwllf_version`
/// string (`--format json`, also JSON lines), or CSV whose header names a `uwllf_version`
/// column. Anything else (a table, a CSV without the column, a directory, someone's file) is
/// refused naming the path and `--force`.
pub fn check_overwrite(path: &Path, force: bool) -> anyhow::Result<()> {
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
    };
    if meta.is_dir() {
        anyhow::bail!("{} is a directory; -o needs a file name", path.display());
    }
    if force || (meta.is_file() && written_by_uwllf(path)) {
        return Ok(());
    }
    anyhow::bail!(
        "{} exists and was not written by uwllf (not its JSON or CSV with a uwllf_version); \
         refusing to overwrite it: choose another -o, or pass --force to replace it",
        path.display()
    )
}

/// Whether the file at `path` holds uwllf's JSON or CSV (see [`check_overwrite`]).
fn written_by_uwllf(path: &Path) -> bool {
    let Ok(text) = std::fs::read_to_string(path) else { return false };
    let first_line = text.lines().next().unwrap_or("");
    let json = serde_json::from_str::<serde_json::Value>(&text)
        .or_else(|_| serde_json::from_str::<serde_json::Value>(first_line));
    if let Ok(v) = json {
        return v.get("uwllf_version").is_some_and(serde_json::Value::is_string);
    }
    first_line.split(',').any(|c| c.trim() == "uwllf_version")
}

/// Refuses (before anything is written) two outputs of one run on the same file, e.g.
/// `render -o X --mask X`: `outputs` are `(flag, path)`; paths are compared after resolving
/// `.`, `..` and links in their directories.
pub fn check_distinct(outputs: &[(&str, &Path)]) -> anyhow::Result<()> {
    let key = |p: &Path| {
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        match (std::fs::canonicalize(dir), p.file_name()) {
            (Ok(d), Some(n)) => d.join(n),
            _ => std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf()),
        }
    };
    for (i, (flag_a, a)) in outputs.iter().enumerate() {
        for (flag_b, b) in &outputs[i + 1..] {
            anyhow::ensure!(
                key(a) != key(b),
                "{flag_a} {} and {flag_b} {} are the same file; give each output its own name",
                a.display(),
                b.display()
            );
        }
    }
    Ok(())
}

/// Prints `text` to stdout, or writes it to `output`. A closed pipe (`| head`) is not an
/// error.
pub fn emit(text: &str, output: Option<&Path>) -> anyhow::Result<()> {
    match output {
        Some(p) => write_atomic(p, text),
        None => {
            let mut out = std::io::stdout().lock();
            match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
                other => other.context("writing to stdout"),
            }
        }
    }
}

/// Aligned `key  value` lines.
pub fn key_value_table(rows: &[(String, String)]) -> String {
    let width = rows.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
    rows.iter().map(|(k, v)| format!("{k:<width$}  {v}\n")).collect()
}

/// Columns aligned under a header.
pub fn column_table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut widths: Vec<usize> = header.iter().map(|h| h.len()).collect();
    for row in rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.len());
        }
    }
    let line = |cells: Vec<&str>| {
        let mut s: String = cells.iter().zip(&widths).map(|(c, w)| format!("{c:>w$}  ")).collect();
        s.truncate(s.trim_end().len());
        s.push('\n');
        s
    };
    let mut out = line(header.to_vec());
    for row in rows {
        out.push_str(&line(row.iter().map(String::as_str).collect()));
    }
    out
}

pub use uwllf_workflow::table::{csv_record, csv_text, escape_formula, safe_csv, unescape_formula};

/// A JSON object as CSV: its keys as the header, one row of values (text as is, `null`
/// empty, lists and objects as compact JSON), so that `--format csv` of a command whose
/// summary is one object prints CSV, not JSON.
pub fn json_csv(value: &serde_json::Value) -> anyhow::Result<String> {
    use serde_json::Value;
    let object = value.as_object().context("a CSV summary needs a JSON object")?;
    let keys: Vec<&str> = object.keys().map(String::as_str).collect();
    let row: Vec<String> = object
        .values()
        .map(|v| match v {
            Value::String(s) => s.clone(),
            Value::Null => String::new(),
            v => v.to_string(),
        })
        .collect();
    Ok(csv_record(&keys) + &csv_record(&row))
}

pub use uwllf_report::{num, opt_num};

#[cfg(test)]
mod tests {
    use std::path::Path;

    #[test]
    fn only_uwllf_files_are_overwritten_without_force() {
        let dir = tempfile::tempdir().unwrap();
        let p = |n: &str| dir.path().join(n);
        std::fs::write(p("a.json"), "{\"uwllf_version\": \"0.1.0\", \"x\": 1}\n").unwrap();
        std::fs::write(p("b.jsonl"), "{\"uwllf_version\":\"0.1.0\"}\n{\"uwllf_version\":\"0.1.0\"}\n")
            .unwrap();
        std::fs::write(p("c.csv"), "contrast,uwllf_version\n1,0.1.0\n").unwrap();
        std::fs::write(p("d.txt"), "precious").unwrap();
        std::fs::write(p("e.json"), "{\"version\": 1}").unwrap();
        for ok in ["a.json", "b.jsonl", "c.csv", "absent"] {
            super::check_overwrite(&p(ok), false).unwrap();
        }
        for refused in ["d.txt", "e.json"] {
            let e = super::check_overwrite(&p(refused), false).unwrap_err().to_string();
            assert!(e.contains(refused) && e.contains("--force"), "{e}");
            super::check_overwrite(&p(refused), true).unwrap();
        }
        assert!(super::check_overwrite(dir.path(), true).is_err(), "a directory is never a file");
    }

    #[test]
    fn outputs_on_one_file_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.png"), dir.path().join("sub/../a.png"));
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        let e = super::check_distinct(&[("-o", &a), ("--mask", &b)]).unwrap_err().to_string();
        assert!(e.contains("same file"), "{e}");
        super::check_distinct(&[("-o", &a), ("--mask", Path::new("m.png"))]).unwrap();
    }
}
