//! The experiment manifest: one row an image (docs/model.md §9). The simulator writes it; a lab lays
//! its own pool images out the same way.
//!
//! Required columns: `image`, `mask` (paths relative to the manifest), `distance_m`,
//! `intensity_fraction`, `divergence_deg`. Two optional columns are read when present:
//! `black_level_dn`, the camera's black level for that image [DN], and `background_image`,
//! the same configuration photographed without the board (the near range, where the board
//! fills the frame; docs/model.md §9). Any other column is kept and passed through, and so
//! are these two. [`Manifest::push`] and [`Manifest::to_csv`] write a manifest that [`read`]
//! reads back: the simulator writes its manifests with them.

use std::path::{Path, PathBuf};

/// The columns every manifest needs.
pub const REQUIRED: [&str; 5] = ["image", "mask", "distance_m", "intensity_fraction", "divergence_deg"];

/// The optional column of the camera's black level [DN]: an empty cell is "not given".
pub const BLACK_LEVEL: &str = "black_level_dn";

/// The optional column of the background frame (a path relative to the manifest): an empty
/// cell is "none".
pub const BACKGROUND_IMAGE: &str = "background_image";

/// One image of the experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// 1-based line in the manifest (the header is line 1).
    pub line: usize,
    /// The image's path as written in the manifest.
    pub image: String,
    /// The mask's path as written.
    pub mask: String,
    /// Target distance [m].
    pub distance_m: f64,
    /// Intensity fraction.
    pub intensity_fraction: f64,
    /// Divergence [deg].
    pub divergence_deg: f64,
    /// The `black_level_dn` column's value [DN], where given.
    pub black_level_dn: Option<f64>,
    /// The `background_image` column's path as written, where given.
    pub background_image: Option<String>,
    /// The other columns' values, in the header's order (`black_level_dn` and
    /// `background_image` among them).
    pub extra: Vec<String>,
}

/// A row that could not be read.
#[derive(Debug, Clone, PartialEq)]
pub struct RowError {
    /// 1-based line.
    pub line: usize,
    /// The image column's text, if there was one.
    pub image: String,
    /// What is wrong.
    pub message: String,
}

/// A whole manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct Manifest {
    /// Its directory: image and mask paths are relative to it.
    pub dir: PathBuf,
    /// The names of the pass-through columns.
    pub extra_columns: Vec<String>,
    /// The rows, each read or refused.
    pub rows: Vec<Result<Row, RowError>>,
}

impl Manifest {
    /// Where a manifest path points.
    pub fn resolve(&self, p: &str) -> PathBuf {
        self.dir.join(p)
    }
}

/// A manifest that cannot be read at all.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct ManifestError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong.
    pub message: String,
}

/// Reads the manifest at `path` (a regular file of at most
/// [`uwllf_fsio::MAX_TEXT_BYTES`]). A missing required column fails every row (each is
/// recorded); a row with a missing, non-numeric or out-of-range value fails alone
/// (`distance_m` positive, `intensity_fraction` in (0, 1], `divergence_deg` in (0, 180), a
/// non-empty `black_level_dn` a non-negative number of DN), and so does a row that repeats an
/// earlier row's image.
pub fn read(path: &Path) -> Result<Manifest, ManifestError> {
    let fail = |message: String| ManifestError { path: path.to_path_buf(), message };
    let bytes = uwllf_fsio::read_regular_file(path, uwllf_fsio::MAX_TEXT_BYTES)
        .map_err(|e| fail(format!("cannot read the manifest: {}", e.message())))?;
    parse(path, &bytes)
}

/// Reads a manifest from its bytes, as [`read`] does; `path` names it in errors and its
/// directory anchors the image and mask paths (nothing is read from it).
pub fn parse(path: &Path, bytes: &[u8]) -> Result<Manifest, ManifestError> {
    let fail = |message: String| ManifestError { path: path.to_path_buf(), message };
    let mut reader = csv::ReaderBuilder::new().flexible(true).trim(csv::Trim::All).from_reader(bytes);
    let mut seen: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| fail(format!("cannot read the header: {e}")))?
        .iter()
        .map(String::from)
        .collect();
    let index = |name: &str| header.iter().position(|h| h == name);
    let missing: Vec<&str> = REQUIRED.iter().copied().filter(|c| index(c).is_none()).collect();
    let extra_idx: Vec<usize> =
        (0..header.len()).filter(|i| !REQUIRED.contains(&header[*i].as_str())).collect();
    let extra_names: Vec<String> = extra_idx.iter().map(|&i| header[i].clone()).collect();
    let mut rows = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let line = k + 2;
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                rows.push(Err(RowError {
                    line,
                    image: String::new(),
                    message: format!("unreadable row: {e}"),
                }));
                continue;
            }
        };
        let field = |name: &str| index(name).and_then(|i| record.get(i)).unwrap_or("").to_string();
        let image = field("image");
        if !missing.is_empty() {
            rows.push(Err(RowError {
                line,
                image,
                message: format!("the manifest has no column {}", missing.join(", ")),
            }));
            continue;
        }
        let extra: Vec<String> = extra_idx.iter().map(|&i| record.get(i).unwrap_or("").to_string()).collect();
        rows.push(check_row(line, &field, &extra_names, extra, &mut seen));
    }
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    Ok(Manifest { dir, extra_columns: extra_names, rows })
}

/// One row from its fields (`field` gives a required column's text), checked: the numbers
/// and their ranges, the optional columns, and that no earlier row (`seen`) has its image.
fn check_row(
    line: usize,
    field: &dyn Fn(&str) -> String,
    extra_columns: &[String],
    extra: Vec<String>,
    seen: &mut std::collections::HashMap<String, usize>,
) -> Result<Row, RowError> {
    let image = field("image");
    let number = |name: &str, unit: &str| -> Result<f64, String> {
        let text = field(name);
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!("{name} = `{text}` is not a number of {unit}")),
        }
    };
    let optional = |name: &str| {
        extra_columns.iter().position(|c| c == name).and_then(|i| extra.get(i)).filter(|v| !v.is_empty())
    };
    let parsed = (|| -> Result<Row, String> {
        let mask = field("mask");
        if image.is_empty() || mask.is_empty() {
            return Err("empty image or mask path".into());
        }
        let distance_m = number("distance_m", "m")?;
        if distance_m <= 0.0 {
            return Err(format!("distance_m = {distance_m} m must be positive"));
        }
        let intensity_fraction = number("intensity_fraction", "1 (a fraction)")?;
        if !(intensity_fraction > 0.0 && intensity_fraction <= 1.0) {
            return Err(format!("intensity_fraction = {intensity_fraction} must lie in (0, 1]"));
        }
        let divergence_deg = number("divergence_deg", "deg")?;
        if !(divergence_deg > 0.0 && divergence_deg < 180.0) {
            return Err(format!("divergence_deg = {divergence_deg} deg must lie in (0, 180)"));
        }
        let black_level_dn = match optional(BLACK_LEVEL) {
            None => None,
            Some(text) => match text.parse::<f64>() {
                Ok(v) if v.is_finite() && v >= 0.0 => Some(v),
                Ok(v) if v.is_finite() => return Err(format!("{BLACK_LEVEL} = {v} DN must not be negative")),
                _ => return Err(format!("{BLACK_LEVEL} = `{text}` is not a number of DN")),
            },
        };
        let background_image = optional(BACKGROUND_IMAGE).cloned();
        if let Some(first) = seen.get(&image) {
            return Err(format!("repeats the image of line {first} ({image}); each image once"));
        }
        seen.insert(image.clone(), line);
        Ok(Row {
            line,
            image: image.clone(),
            mask,
            distance_m,
            intensity_fraction,
            divergence_deg,
            black_level_dn,
            background_image,
            extra: extra.clone(),
        })
    })();
    parsed.map_err(|message| RowError { line, image: image.clone(), message })
}

impl Manifest {
    /// An empty manifest to fill with [`Manifest::push`] and write with [`Manifest::to_csv`]:
    /// the required columns, then `extra_columns`; paths relative to `dir`.
    pub fn new(dir: PathBuf, extra_columns: &[&str]) -> Self {
        Manifest {
            dir,
            extra_columns: extra_columns.iter().map(|c| c.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Adds a row, checked as [`read`] checks one (`extra` holds the values of the
    /// pass-through columns in order); a row that would be refused on reading is refused here.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        image: &str,
        mask: &str,
        distance_m: f64,
        intensity_fraction: f64,
        divergence_deg: f64,
        extra: Vec<String>,
    ) -> Result<&Row, RowError> {
        let line = self.rows.len() + 2;
        if extra.len() != self.extra_columns.len() {
            return Err(RowError {
                line,
                image: image.to_string(),
                message: format!(
                    "{} values for the {} columns {}",
                    extra.len(),
                    self.extra_columns.len(),
                    self.extra_columns.join(", ")
                ),
            });
        }
        let values = [
            image.to_string(),
            mask.to_string(),
            distance_m.to_string(),
            intensity_fraction.to_string(),
            divergence_deg.to_string(),
        ];
        let field = |name: &str| {
            REQUIRED.iter().position(|c| *c == name).map_or(String::new(), |i| values[i].clone())
        };
        let mut seen: std::collections::HashMap<String, usize> =
            self.rows.iter().filter_map(|r| r.as_ref().ok()).map(|r| (r.image.clone(), r.line)).collect();
        let row = check_row(line, &field, &self.extra_columns, extra, &mut seen)?;
        self.rows.push(Ok(row));
        Ok(self.rows.last().and_then(|r| r.as_ref().ok()).expect("just pushed"))
    }

    /// The manifest as CSV: the header, then every row that was read or pushed whole (a
    /// refused row is left out), quoted where a field needs it.
    pub fn to_csv(&self) -> String {
        let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
        let header: Vec<&str> =
            REQUIRED.iter().copied().chain(self.extra_columns.iter().map(String::as_str)).collect();
        // Writing CSV to memory cannot fail.
        w.write_record(&header).expect("writing to memory");
        for r in self.rows.iter().filter_map(|r| r.as_ref().ok()) {
            let required = [
                r.image.clone(),
                r.mask.clone(),
                r.distance_m.to_string(),
                r.intensity_fraction.to_string(),
                r.divergence_deg.to_string(),
            ];
            w.write_record(required.iter().chain(&r.extra)).expect("writing to memory");
        }
        String::from_utf8(w.into_inner().expect("writing to memory")).expect("CSV of UTF-8 fields")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_and_their_errors() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("manifest.csv");
        std::fs::write(
            &p,
            "image,mask,distance_m,intensity_fraction,divergence_deg,seed,note\n\
             a.png,ma.png,0.5,1,7.6,3,first\n\
             b.png,mb.png,far,1,7.6,4,bad\n\
             c.png,mc.png,1.5,0.01,29.9,5,ok\n",
        )
        .unwrap();
        let m = read(&p).unwrap();
        assert_eq!(m.extra_columns, vec!["seed", "note"]);
        let a = m.rows[0].as_ref().unwrap();
        assert_eq!((a.distance_m, a.extra.clone()), (0.5, vec!["3".to_string(), "first".to_string()]));
        let b = m.rows[1].as_ref().unwrap_err();
        assert_eq!(b.line, 3);
        assert!(b.message.contains("distance_m = `far`"), "{}", b.message);
        assert!(m.rows[2].is_ok());
        assert_eq!(m.resolve("a.png"), dir.path().join("a.png"));
    }

    #[test]
    fn a_missing_column_fails_every_row() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.csv");
        std::fs::write(&p, "image,mask,distance_m,divergence_deg\na.png,m.png,1,7.6\n").unwrap();
        let m = read(&p).unwrap();
        assert!(m.rows[0].as_ref().unwrap_err().message.contains("no column intensity_fraction"));
    }

    #[test]
    fn rows_out_of_range_and_repeated_images_fail_alone() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.csv");
        std::fs::write(
            &p,
            "image,mask,distance_m,intensity_fraction,divergence_deg\n\
             a.png,m.png,1,1,7.6\nb.png,m.png,1,-1,7.6\nc.png,m.png,1,5,7.6\n\
             d.png,m.png,1,1,400\na.png,m.png,2,1,7.6\ne.png,m.png,1,0.5,29.9\n",
        )
        .unwrap();
        let m = read(&p).unwrap();
        let message = |i: usize| m.rows[i].as_ref().unwrap_err().message.clone();
        assert!(m.rows[0].is_ok() && m.rows[5].is_ok());
        assert!(message(1).contains("intensity_fraction = -1"), "{}", message(1));
        assert!(message(2).contains("intensity_fraction = 5"), "{}", message(2));
        assert!(message(3).contains("divergence_deg = 400"), "{}", message(3));
        assert!(message(4).contains("repeats the image of line 2"), "{}", message(4));
    }

    #[test]
    fn what_is_pushed_and_written_reads_back_the_same() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("manifest.csv");
        let mut m = Manifest::new(dir.path().to_path_buf(), &["seed", BLACK_LEVEL, BACKGROUND_IMAGE]);
        m.push("a, b.png", "ma.png", 0.2, 1.0, 7.6, vec!["3".into(), "1024".into(), "bg/a.png".into()])
            .unwrap();
        m.push("c.png", "mc.png", 1.5, 0.059, 29.9, vec!["4".into(), String::new(), String::new()]).unwrap();
        let bad = m.push("d.png", "md.png", 1.5, 1.0, 7.6, vec!["5".into(), "-1".into(), String::new()]);
        assert!(bad.unwrap_err().message.contains("black_level_dn = -1 DN must not be negative"));
        let again = m.push("c.png", "mc.png", 2.0, 1.0, 7.6, vec!["6".into(), String::new(), String::new()]);
        assert!(again.unwrap_err().message.contains("repeats the image of line 3"));
        std::fs::write(&p, m.to_csv()).unwrap();
        let back = read(&p).unwrap();
        assert_eq!(back, m);
        let a = back.rows[0].as_ref().unwrap();
        assert_eq!((a.black_level_dn, a.background_image.as_deref()), (Some(1024.0), Some("bg/a.png")));
        let c = back.rows[1].as_ref().unwrap();
        assert_eq!((c.black_level_dn, c.background_image.clone()), (None, None));
    }

    #[test]
    fn a_bad_black_level_fails_its_row() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.csv");
        std::fs::write(
            &p,
            "image,mask,distance_m,intensity_fraction,divergence_deg,black_level_dn\n\
             a.png,m.png,1,1,7.6,dark\nb.png,m.png,1,1,7.6,\n",
        )
        .unwrap();
        let m = read(&p).unwrap();
        let e = m.rows[0].as_ref().unwrap_err();
        assert!(e.message.contains("black_level_dn = `dark` is not a number of DN"), "{}", e.message);
        assert_eq!(m.rows[1].as_ref().unwrap().black_level_dn, None);
    }

    #[cfg(unix)]
    #[test]
    fn a_device_is_not_read() {
        let e = read(Path::new("/dev/zero")).unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
    }
}
