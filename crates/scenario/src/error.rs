//! Scenario errors: each names the file, the line, the key, the value and its unit.

use std::fmt;

/// One step of a key path: a table key or an array index.
#[derive(Debug, Clone, PartialEq)]
pub enum Seg {
    /// A key.
    Key(&'static str),
    /// An index into an array of tables.
    Index(usize),
}

/// A key path such as `sources[1].divergence_deg`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct KeyPath(pub Vec<Seg>);

impl KeyPath {
    /// The path `a.b.c`.
    pub fn of(keys: &[&'static str]) -> Self {
        KeyPath(keys.iter().map(|k| Seg::Key(k)).collect())
    }

    /// This path with `key` appended.
    pub fn key(&self, key: &'static str) -> Self {
        let mut p = self.clone();
        p.0.push(Seg::Key(key));
        p
    }

    /// This path with an array index appended.
    pub fn index(&self, i: usize) -> Self {
        let mut p = self.clone();
        p.0.push(Seg::Index(i));
        p
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, seg) in self.0.iter().enumerate() {
            match seg {
                Seg::Key(k) if i == 0 => write!(f, "{k}")?,
                Seg::Key(k) => write!(f, ".{k}")?,
                Seg::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// A scenario that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct ScenarioError {
    /// The file (or `embedded default`).
    pub origin: String,
    /// 1-based line, where known.
    pub line: Option<u32>,
    /// The key, where known.
    pub key: Option<String>,
    /// What is wrong, with the value and its unit.
    pub message: String,
    /// The value refused, as the message shows it, where one value is at fault (`-1.5`,
    /// `(0, 0, 2000)`, `turbid`).
    pub value: Option<String>,
    /// The value's unit (`1/m`, `deg`; `1` for a pure number or a name), where it has one.
    pub unit: Option<&'static str>,
}

impl ScenarioError {
    /// A scenario file at `origin` that could not be read (`error`: why).
    pub fn unreadable(origin: &str, error: impl fmt::Display) -> Self {
        ScenarioError {
            origin: origin.to_string(),
            line: None,
            key: None,
            message: format!("cannot read the scenario: {error}"),
            value: None,
            unit: None,
        }
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.origin)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if let Some(key) = &self.key {
            write!(f, ": {key}")?;
        }
        write!(f, ": {}", self.message)
    }
}

/// The 1-based line of `key` in the TOML `text`, found through `toml_edit`'s spans; the
/// nearest enclosing key that exists when the key itself is absent (a missing key is reported
/// at its table).
pub fn locate(text: &str, path: &KeyPath) -> Option<u32> {
    let doc = toml_edit::Document::parse(text).ok()?;
    let mut item = doc.as_item();
    let mut best: Option<usize> = None;
    for seg in &path.0 {
        let next = match seg {
            Seg::Key(k) => {
                let found = item.get(*k);
                // The key's own span points at the line a person wrote it on.
                if let Some(span) = item.as_table_like().and_then(|t| t.key(k)).and_then(|key| key.span()) {
                    best = Some(span.start);
                }
                found
            }
            Seg::Index(i) => item.get(*i),
        };
        match next {
            Some(n) => {
                if let Some(span) = n.span().filter(|_| best.is_none() || matches!(seg, Seg::Index(_))) {
                    best = Some(span.start);
                }
                item = n;
            }
            None => break,
        }
    }
    best.map(|offset| line_of(text, offset))
}

/// The key path (`sources[0].position_m`) of the value at byte `offset` of the TOML `text`,
/// for errors that toml reports by position only (a type error, a duplicate key): through
/// `toml_edit`'s spans when the text parses, else from the line itself and the table header
/// above it.
pub fn key_at(text: &str, offset: usize) -> Option<String> {
    // toml_edit's parser panics on some malformed documents ("setting a key should set a
    // prefix", toml_edit 0.25.21; found by fuzzing): it only sees text that toml parses.
    if toml::from_str::<toml::Table>(text).is_ok()
        && let Ok(doc) = toml_edit::Document::parse(text)
    {
        let mut path = Vec::new();
        if descend(doc.as_item(), offset, &mut path) && !path.is_empty() {
            return Some(join(&path));
        }
    }
    key_from_lines(text, offset)
}

fn covers(span: Option<std::ops::Range<usize>>, offset: usize) -> bool {
    span.is_some_and(|s| s.start <= offset && offset < s.end.max(s.start + 1))
}

fn join(path: &[String]) -> String {
    let mut out = String::new();
    for p in path {
        if !p.starts_with('[') && !out.is_empty() {
            out.push('.');
        }
        out.push_str(p);
    }
    out
}

/// Pushes onto `path` the keys down to the item at `offset`; whether it was found.
fn descend(item: &toml_edit::Item, offset: usize, path: &mut Vec<String>) -> bool {
    use toml_edit::{Item, Value};
    if let Item::ArrayOfTables(a) = item {
        for (i, t) in a.iter().enumerate() {
            path.push(format!("[{i}]"));
            if covers(t.span(), offset) || descend_table(t, offset, path) {
                return true;
            }
            path.pop();
        }
        return false;
    }
    if let Some(t) = item.as_table() {
        return descend_table(t, offset, path);
    }
    if let Some(Value::InlineTable(t)) = item.as_value() {
        for (k, v) in t.iter() {
            path.push(k.to_string());
            let key_span = t.key(k).and_then(|key| key.span());
            if covers(key_span, offset) || covers(v.span(), offset) {
                if let Value::InlineTable(_) = v {
                    descend(&Item::Value(v.clone()), offset, path);
                }
                return true;
            }
            path.pop();
        }
    }
    false
}

fn descend_table(t: &toml_edit::Table, offset: usize, path: &mut Vec<String>) -> bool {
    for (k, v) in t.iter() {
        path.push(k.to_string());
        let key_span = t.key(k).and_then(|key| key.span());
        if covers(key_span, offset) || covers(v.span(), offset) {
            descend(v, offset, path);
            return true;
        }
        if (v.is_table() || v.is_array_of_tables() || v.is_inline_table()) && descend(v, offset, path) {
            return true;
        }
        path.pop();
    }
    false
}

/// The key on the line of `offset` (the text before its `=`), under the last table header
/// above it, counting `[[sources]]` headers for the index.
fn key_from_lines(text: &str, offset: usize) -> Option<String> {
    let before = &text[..offset.min(text.len())];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next().unwrap_or("");
    let key = line.split_once('=').map(|(k, _)| k.trim().trim_matches('"').to_string())?;
    if key.is_empty() || key.starts_with('[') || key.contains(char::is_whitespace) {
        return None;
    }
    let mut table: Option<String> = None;
    let mut counts: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    for l in text[..line_start].lines().map(str::trim) {
        if let Some(name) = l.strip_prefix("[[").and_then(|r| r.split_once("]]")).map(|(n, _)| n.trim()) {
            let n = counts.entry(name.to_string()).or_insert(0);
            table = Some(format!("{name}[{}]", *n));
            *n += 1;
        } else if let Some(name) = l.strip_prefix('[').and_then(|r| r.split_once(']')).map(|(n, _)| n.trim())
        {
            table = Some(name.to_string());
        }
    }
    Some(match table {
        Some(t) => format!("{t}.{key}"),
        None => key,
    })
}

/// `s` with control characters written as `\u{..}` and cut to `max` characters: a message
/// may quote what a file holds, and that must not drive the terminal or flood it.
pub fn printable(s: &str, max: usize) -> String {
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i == max {
            out.push('…');
            break;
        }
        if c.is_control() && c != '\n' {
            out.push_str(&c.escape_unicode().to_string());
        } else {
            out.push(c);
        }
    }
    out
}

/// 1-based line number of a byte offset.
pub fn line_of(text: &str, offset: usize) -> u32 {
    let breaks = text.as_bytes()[..offset.min(text.len())].iter().filter(|&&b| b == b'\n').count();
    u32::try_from(breaks).map_or(u32::MAX, |n| n.saturating_add(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locates_keys_in_tables_and_arrays() {
        let text = "schema_version = 1\n[water]\nc_per_m = -1\n\n[[sources]]\nlevel = 'RDLF'\n\n[[sources]]\nlevel = 'X'\nintensity_cd = 5\n";
        assert_eq!(locate(text, &KeyPath::of(&["water", "c_per_m"])), Some(3));
        let src = KeyPath::of(&["sources"]).index(1);
        assert_eq!(locate(text, &src.key("intensity_cd")), Some(10));
        assert_eq!(locate(text, &src.key("level")), Some(9));
        // Missing key: reported where its table starts.
        assert_eq!(locate(text, &KeyPath::of(&["water", "albedo"])), Some(2));
        assert_eq!(KeyPath::of(&["sources"]).index(1).key("level").to_string(), "sources[1].level");
    }

    #[test]
    fn finds_the_key_at_an_offset() {
        let text = "schema_version = 1\n[water]\nalbedo = 'x'\nphase = { kind = 'hg', g = 'y' }\n\n[[sources]]\nlevel = 'A'\n\n[[sources]]\nposition_m = [1, 'a', 3]\n";
        let at = |needle: &str| key_at(text, text.find(needle).unwrap());
        assert_eq!(at("'x'").as_deref(), Some("water.albedo"));
        assert_eq!(at("'y'").as_deref(), Some("water.phase.g"));
        assert_eq!(at("'a'").as_deref(), Some("sources[1].position_m"));
        let dup = "[water]\nalbedo = 1\nalbedo = 2\n";
        assert_eq!(key_at(dup, dup.rfind("albedo").unwrap()).as_deref(), Some("water.albedo"));
        assert_eq!(printable("a\u{1b}[31mb", 100), "a\\u{1b}[31mb");
    }
}
