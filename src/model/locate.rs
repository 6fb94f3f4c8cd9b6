//! Finding the line and column of a value in a model file, for errors found after parsing
//! (a DOF name that the skeleton does not have, a duplicate muscle name).

use crate::Location;

/// The location of the first `needle` after the first `anchor` (or from the start when the
/// anchor is empty or absent); line 0 when the needle is not found.
/// Comments are skipped: a field name in a comment (`// the criterion: ...`) is not the field.
pub(crate) fn locate(text: &str, source: &std::path::Path, anchor: &str, needle: &str) -> Location {
    let code = without_comments(text);
    let start = if anchor.is_empty() {
        0
    } else {
        code.find(anchor).unwrap_or(0)
    };
    match code[start..].find(needle) {
        Some(offset) => location_at(text, source, start + offset),
        None => Location::new(source, 0, 0),
    }
}

/// `text` with the bytes of its `//` and `/* */` comments (outside strings) made spaces, so that
/// byte offsets stay those of `text`.
fn without_comments(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = bytes.to_vec();
    let (mut i, mut in_string) = (0, false);
    while i < bytes.len() {
        let next = bytes.get(i + 1).copied();
        if in_string {
            match bytes[i] {
                b'\\' => i += 1,
                b'"' => in_string = false,
                _ => {}
            }
            i += 1;
        } else if bytes[i] == b'"' {
            in_string = true;
            i += 1;
        } else if bytes[i] == b'/' && next == Some(b'/') {
            while i < bytes.len() && bytes[i] != b'\n' {
                out[i] = b' ';
                i += 1;
            }
        } else if bytes[i] == b'/' && next == Some(b'*') {
            let end = text[i + 2..].find("*/").map_or(bytes.len(), |e| i + 2 + e + 2);
            for b in &mut out[i..end] {
                if *b != b'\n' {
                    *b = b' ';
                }
            }
            i = end;
        } else {
            i += 1;
        }
    }
    // only ASCII bytes were written over whole characters' bytes, so this is UTF-8
    String::from_utf8(out).unwrap_or_else(|_| text.to_string())
}

/// The line and column of byte offset `at` of `text`.
pub(crate) fn location_at(text: &str, source: &std::path::Path, at: usize) -> Location {
    let line = text[..at].matches('\n').count() + 1;
    let column = text[text[..at].rfind('\n').map_or(0, |p| p + 1)..at].chars().count() + 1;
    Location::new(source, line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_needle_after_its_anchor() {
        let text = "(\n  a: \"x\",\n  b: (name: \"m\", dof: \"x\"),\n)";
        let l = locate(text, std::path::Path::new("f.ron"), "\"m\"", "\"x\"");
        assert_eq!((l.line, l.column), (3, 23));
    }

    #[test]
    fn skips_comments_but_not_strings() {
        let text = "(\n  // criterion: in a comment\n  /* criterion */ s: \"a//b\", criterion: x,\n)";
        let l = locate(text, std::path::Path::new("f.ron"), "", "criterion");
        assert_eq!((l.line, l.column), (3, 30));
        let l = locate(text, std::path::Path::new("f.ron"), "", "b\"");
        assert_eq!((l.line, l.column), (3, 26));
    }
}
