//! Finding where a key is written in TOML text, for error messages: the line of
//! a dotted key found after validation (`robot.radius`, `obstacles[2].patrol`,
//! `map.rows[4]` for the fifth element of an array), and the dotted key written
//! at a byte offset the TOML parser reported.
//!
//! A key's line comes from the TOML parser's spans, exact however the file
//! is laid out. Where the key is not written (a default that failed a check),
//! a line scanner for the layout people write by hand (one key per line,
//! `[section]` and `[[array]]` headers) falls back to the section's header
//! line, or to no line at all; the same scanner names the key at an offset
//! the parser reported.

/// 1-based line of a byte offset.
pub fn line_of_offset(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// A header line: `[name]` or `[[name]]`, with the name.
fn header(line: &str) -> Option<(String, bool)> {
    let line = strip_comment(line).trim();
    if let Some(rest) = line.strip_prefix("[[") {
        return Some((rest.strip_suffix("]]")?.trim().to_string(), true));
    }
    let rest = line.strip_prefix('[')?;
    Some((rest.strip_suffix(']')?.trim().to_string(), false))
}

/// The bare key of a `key = value` line.
fn key_of(line: &str) -> Option<&str> {
    let (k, _) = line.split_once('=')?;
    let k = k.trim();
    let bare = !k.is_empty()
        && k.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    bare.then_some(k)
}

/// The text before a `#` that is not inside a string (good enough for headers).
fn strip_comment(line: &str) -> &str {
    let mut in_str = None;
    for (i, c) in line.char_indices() {
        match (in_str, c) {
            (None, '"' | '\'') => in_str = Some(c),
            (Some(q), _) if c == q => in_str = None,
            (None, '#') => return &line[..i],
            _ => {}
        }
    }
    line
}

/// Lines with their byte offsets.
fn lines_with_offsets(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut offset = 0;
    text.split_inclusive('\n').map(move |l| {
        let start = offset;
        offset += l.len();
        (start, l.trim_end_matches(['\n', '\r']))
    })
}

/// 1-based line where a dotted key such as `robot.radius`,
/// `obstacles[2].patrol` or `map.rows[4]` (an array element, 0-based) is set;
/// the section's header line when the key is not written there; `None` when
/// the section is not written either.
pub fn line_of_key(text: &str, dotted: &str) -> Option<usize> {
    if let Some(at) = offset_of_value(text, dotted) {
        return Some(line_of_offset(text, at));
    }
    let (section, index, key, element) = split(dotted)?;
    let mut current: Option<(String, usize)> = None;
    let mut counts: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    let mut section_line = None;
    for (i, (offset, raw)) in lines_with_offsets(text).enumerate() {
        if let Some((name, is_array)) = header(raw) {
            let n = if is_array {
                let n = counts.entry(name.clone()).or_insert(0);
                *n += 1;
                *n - 1
            } else {
                0
            };
            if name == section && n == index && section_line.is_none() {
                section_line = Some(i + 1);
            }
            current = Some((name, n));
            continue;
        }
        let in_section = match &current {
            Some((s, n)) => *s == section && *n == index,
            None => section.is_empty(),
        };
        if in_section && key_of(raw.trim()) == Some(key.as_str()) {
            if let Some(k) = element {
                let value_start = offset + raw.find('=').map_or(0, |p| p + 1);
                if let Some(at) = array_element_offset(text, value_start, k) {
                    return Some(line_of_offset(text, at));
                }
            }
            return Some(i + 1);
        }
    }
    // A bare section name (`map`) is located at its header.
    if section_line.is_none() && section.is_empty() && element.is_none() {
        return lines_with_offsets(text)
            .position(|(_, raw)| header(raw).is_some_and(|(name, _)| name == key))
            .map(|i| i + 1);
    }
    section_line
}

/// The byte offset of the value a dotted key such as `obstacles[2].radius`
/// or `map.rows[4]` names, from the TOML parser's spans: exact however the
/// file is laid out (inline tables, dotted keys, arrays of tables). `None`
/// when the text does not parse or the key is not written.
fn offset_of_value(text: &str, dotted: &str) -> Option<usize> {
    use toml::de::{DeTable, DeValue};
    let root = DeTable::parse(text).ok()?;
    let mut value: Option<&toml::Spanned<DeValue<'_>>> = None;
    for segment in dotted.split('.') {
        let (name, rest) = match segment.find('[') {
            Some(i) => (&segment[..i], &segment[i..]),
            None => (segment, ""),
        };
        let table = match value.map(toml::Spanned::get_ref) {
            None => root.get_ref(),
            Some(DeValue::Table(t)) => t,
            Some(_) => return None,
        };
        let mut here = table.get(name)?;
        // `[i]` indices, possibly several.
        for index in rest.split(']').filter(|p| !p.is_empty()) {
            let i: usize = index.strip_prefix('[')?.parse().ok()?;
            match here.get_ref() {
                DeValue::Array(a) => here = a.get(i)?,
                _ => return None,
            }
        }
        value = Some(here);
    }
    value.map(|v| v.span().start)
}

/// The byte offset where the `k`-th element (0-based) of the array value
/// starting at `from` begins, or `None` if it has fewer elements.
fn array_element_offset(text: &str, from: usize, k: usize) -> Option<usize> {
    let bytes = text.as_bytes();
    let mut i = from;
    // Skip to the opening bracket.
    while i < bytes.len() && bytes[i] != b'[' {
        if !bytes[i].is_ascii_whitespace() {
            return None;
        }
        i += 1;
    }
    i += 1;
    let mut depth = 1usize;
    let mut element = 0usize;
    let mut expecting = true; // at the start of an element
    while i < bytes.len() && depth > 0 {
        let b = bytes[i];
        match b {
            b'#' => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b' ' | b'\t' | b'\r' | b'\n' => {}
            b',' if depth == 1 => {
                element += 1;
                expecting = true;
            }
            b']' => depth -= 1,
            _ => {
                if depth == 1 && expecting {
                    if element == k {
                        return Some(i);
                    }
                    expecting = false;
                }
                match b {
                    b'[' => depth += 1,
                    b'"' | b'\'' => {
                        // Skip the string, honouring backslash escapes in basic strings.
                        i += 1;
                        while i < bytes.len() && bytes[i] != b {
                            if b == b'"' && bytes[i] == b'\\' {
                                i += 1;
                            }
                            i += 1;
                        }
                    }
                    _ => {}
                }
            }
        }
        i += 1;
    }
    None
}

/// The dotted key written at a byte offset (the key of the line, or of the
/// `key = [` line a multi-line array started on), with its section:
/// `robot.radius`, `obstacles[1].colour`. `None` when none is found.
pub fn key_at_offset(text: &str, offset: usize) -> Option<String> {
    let mut section: Option<String> = None;
    let mut counts: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    let mut last_key: Option<String> = None;
    for (start, raw) in lines_with_offsets(text) {
        if start > offset {
            break;
        }
        if let Some((name, is_array)) = header(raw) {
            section = Some(if is_array {
                let n = counts.entry(name.clone()).or_insert(0);
                *n += 1;
                format!("{name}[{}]", *n - 1)
            } else {
                name
            });
            last_key = None;
        } else if let Some(k) = key_of(raw.trim()) {
            last_key = Some(k.to_string());
        }
    }
    match (section, last_key) {
        (Some(s), Some(k)) => Some(format!("{s}.{k}")),
        (None, Some(k)) => Some(k),
        (Some(s), None) => Some(s),
        (None, None) => None,
    }
}

/// `obstacles[2].patrol` -> ("obstacles", 2, "patrol", None);
/// `map.rows[4]` -> ("map", 0, "rows", Some(4)).
fn split(dotted: &str) -> Option<(String, usize, String, Option<usize>)> {
    let (head, key) = match dotted.rsplit_once('.') {
        Some((h, k)) => (h, k),
        None => ("", dotted),
    };
    let (section, index) = match head.split_once('[') {
        Some((s, rest)) => (s, rest.trim_end_matches(']').parse().ok()?),
        None => (head, 0),
    };
    let (key, element) = match key.split_once('[') {
        Some((k, rest)) => (k, Some(rest.trim_end_matches(']').parse().ok()?)),
        None => (key, None),
    };
    Some((section.to_string(), index, key.to_string(), element))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_keys_in_sections_and_arrays() {
        let t = "name = \"x\"\n[robot]\nradius = -1\n[[obstacles]]\nposition = [1, 2]\n[[obstacles]]\nposition = [3, 4]\npatrol = [3, 4]\n";
        assert_eq!(line_of_key(t, "robot.radius"), Some(3));
        assert_eq!(line_of_key(t, "obstacles[1].patrol"), Some(8));
        assert_eq!(line_of_key(t, "obstacles[0].position"), Some(5));
        assert_eq!(line_of_key(t, "obstacles[0].radius"), Some(4));
        assert_eq!(line_of_key(t, "name"), Some(1));
        assert_eq!(line_of_key(t, "goal.position"), None);
        assert_eq!(line_of_key(t, "robot"), Some(2));
        assert_eq!(line_of_offset(t, 0), 1);
    }

    #[test]
    fn finds_array_elements_over_lines() {
        let t = "[map] # the map\nrows = [ # top first\n  \"..\",\n  # a comment, with a comma\n  \"#.\", \"..\",\n  \"x,]\"\n]\n";
        assert_eq!(line_of_key(t, "map.rows"), Some(2));
        assert_eq!(line_of_key(t, "map.rows[0]"), Some(3));
        assert_eq!(line_of_key(t, "map.rows[1]"), Some(5));
        assert_eq!(line_of_key(t, "map.rows[2]"), Some(5));
        assert_eq!(line_of_key(t, "map.rows[3]"), Some(6));
        // Past the end: the key's own line.
        assert_eq!(line_of_key(t, "map.rows[4]"), Some(2));
        let one_line = "[map]\nrows = [\"..\", \"#.\"]\n";
        assert_eq!(line_of_key(one_line, "map.rows[1]"), Some(2));
    }

    #[test]
    fn names_the_key_at_an_offset() {
        let t = "name = 1\n[robot]\nradius = \"big\"\n[[obstacles]]\nx = 1\n[[obstacles]]\ncolour = 2\n[map]\nrows = [\n \"..\",\n 3,\n]\n";
        let at = |s: &str| t.find(s).unwrap();
        assert_eq!(key_at_offset(t, 7).as_deref(), Some("name"));
        assert_eq!(
            key_at_offset(t, at("\"big\"")).as_deref(),
            Some("robot.radius")
        );
        assert_eq!(
            key_at_offset(t, at("colour")).as_deref(),
            Some("obstacles[1].colour")
        );
        assert_eq!(key_at_offset(t, at(" 3,")).as_deref(), Some("map.rows"));
        assert_eq!(key_at_offset(t, at("[map]")).as_deref(), Some("map"));
    }
}
