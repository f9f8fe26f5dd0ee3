//! Finding the line of a key in TOML text, for error messages after validation.

/// 1-based line of a byte offset.
pub fn line_of_offset(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// 1-based line where a dotted key such as `robot.radius` or
/// `obstacles[2].patrol` is set; `None` when it is not written in the file.
pub fn line_of_key(text: &str, dotted: &str) -> Option<usize> {
    let (section, index, key) = split(dotted)?;
    let mut current: Option<(String, usize)> = None;
    let mut counts: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    let mut section_line = None;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if let Some(name) = line.strip_prefix("[[").and_then(|l| l.split("]]").next()) {
            let name = name.trim().to_string();
            let n = counts.entry(name.clone()).or_insert(0);
            current = Some((name, *n));
            *n += 1;
        } else if let Some(name) = line.strip_prefix('[').and_then(|l| l.split(']').next()) {
            current = Some((name.trim().to_string(), 0));
        } else if let Some((k, _)) = line.split_once('=') {
            let in_section = match &current {
                Some((s, n)) => *s == section && *n == index,
                None => section.is_empty(),
            };
            if in_section && k.trim() == key {
                return Some(i + 1);
            }
            continue;
        } else {
            continue;
        }
        if let Some((s, n)) = &current
            && *s == section
            && *n == index
            && section_line.is_none()
        {
            section_line = Some(i + 1);
        }
    }
    section_line
}

fn split(dotted: &str) -> Option<(String, usize, String)> {
    let (head, key) = match dotted.rsplit_once('.') {
        Some((h, k)) => (h, k),
        None => ("", dotted),
    };
    let (section, index) = match head.split_once('[') {
        Some((s, rest)) => (s, rest.trim_end_matches(']').parse().ok()?),
        None => (head, 0),
    };
    Some((section.to_string(), index, key.to_string()))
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
        assert_eq!(line_of_offset(t, 0), 1);
    }
}
