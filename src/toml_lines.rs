//! Where things are written in a TOML text, so that an error names the file's line: the line
//! of a byte offset, of a key given by its path of tables, and the key written on a line of a
//! text that may not parse. Scenario files and study files both use it.

use toml::de::{DeTable, DeValue};

/// The 1-based line of byte `offset` in `text`.
pub fn line_of_offset(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// The line where the key at `path` (tables from the top, then the key; each part one TOML key,
/// which may itself contain dots if it was quoted) is written in `text`. Where a part before the
/// last is not a table, the line of that value. `None` if the text does not parse or the key is
/// not written.
pub fn line_of_path<'a>(text: &str, path: impl IntoIterator<Item = &'a str>) -> Option<usize> {
    let document = DeTable::parse(text).ok()?;
    let mut table = document.get_ref();
    let mut parts = path.into_iter().peekable();
    while let Some(part) = parts.next() {
        let (k, v) = table.iter().find(|(k, _)| k.get_ref() == part)?;
        if parts.peek().is_none() {
            return Some(line_of_offset(text, k.span().start));
        }
        match v.get_ref() {
            DeValue::Table(inner) => table = inner,
            _ => return Some(line_of_offset(text, v.span().start)),
        }
    }
    None
}

/// The keys of the top-level table `section` in the order they are written (empty if there is
/// no such table or the text does not parse).
pub fn keys_in_order(text: &str, section: &str) -> Vec<String> {
    let Ok(document) = DeTable::parse(text) else {
        return Vec::new();
    };
    let Some((_, v)) = document
        .get_ref()
        .iter()
        .find(|(k, _)| k.get_ref() == section)
    else {
        return Vec::new();
    };
    let DeValue::Table(table) = v.get_ref() else {
        return Vec::new();
    };
    let mut keys: Vec<(usize, String)> = table
        .iter()
        .map(|(k, _)| (k.span().start, k.get_ref().to_string()))
        .collect();
    keys.sort();
    keys.into_iter().map(|(_, k)| k).collect()
}

/// The dotted key written on 1-based `line` of a TOML text that may not parse (a value
/// TOML refuses, such as a float that overflows): the last `[table]` header above it and the
/// bare or quoted key before the line's `=`. `None` where the line holds no `key = value`.
pub fn key_at_line(text: &str, line: usize) -> Option<String> {
    let mut table = String::new();
    for (i, row) in text.lines().enumerate().take(line) {
        let row = row.trim();
        if i + 1 == line {
            let (key, _) = row.split_once('=')?;
            let key: String = key.trim().chars().filter(|&c| c != '"').collect();
            if key.is_empty() || row.starts_with('[') {
                return None;
            }
            return Some(if table.is_empty() {
                key
            } else {
                format!("{table}.{key}")
            });
        }
        if let Some(header) = row.strip_prefix('[').and_then(|h| h.split(']').next()) {
            table = header.trim_matches(['[', ' ']).replace('"', "");
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str =
        "scenario = \"crater\"\n[set]\n\"rover.m_payload\" = 5.0\n[rover]\nradius = 1.0\n";

    #[test]
    fn keys_are_found_by_their_path_of_tables() {
        assert_eq!(line_of_path(TEXT, ["scenario"]), Some(1));
        assert_eq!(line_of_path(TEXT, ["set", "rover.m_payload"]), Some(3));
        assert_eq!(line_of_path(TEXT, "rover.radius".split('.')), Some(5));
        assert_eq!(line_of_path(TEXT, ["rover", "b_p"]), None);
        // A part that is not a table: the line of its value.
        assert_eq!(line_of_path(TEXT, ["scenario", "x"]), Some(1));
        assert_eq!(line_of_path("a = [", ["a"]), None);
        assert_eq!(keys_in_order(TEXT, "set"), ["rover.m_payload"]);
        assert!(keys_in_order(TEXT, "nothing").is_empty());
    }

    #[test]
    fn the_key_on_a_line_of_a_text_that_does_not_parse() {
        assert_eq!(
            key_at_line("a = 1\n[rover]\nm_payload = 1e400\n", 3).as_deref(),
            Some("rover.m_payload")
        );
        assert_eq!(key_at_line("x = 1e400\n", 1).as_deref(), Some("x"));
        assert_eq!(key_at_line("[rover]\n", 1), None);
        assert_eq!(line_of_offset("a\nb\nc", 4), 3);
        assert_eq!(line_of_offset("a", 99), 1);
    }
}
