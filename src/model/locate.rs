//! Finding the line and column of a value in a model file, for errors found after parsing
//! (a DOF name that the skeleton does not have, a duplicate muscle name).

use crate::Location;

/// The location of the first `needle` after the first `anchor` (or from the start when the
/// anchor is empty or absent); line 0 when the needle is not found.
pub(crate) fn locate(text: &str, source: &std::path::Path, anchor: &str, needle: &str) -> Location {
    let start = if anchor.is_empty() {
        0
    } else {
        text.find(anchor).unwrap_or(0)
    };
    match text[start..].find(needle) {
        Some(offset) => location_at(text, source, start + offset),
        None => Location::new(source, 0, 0),
    }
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
}
