//! Reading an OpenSim XML document: elements by tag, numbers and vectors from their text, every
//! error with the file, line and column of the element at fault.

use std::path::{Path, PathBuf};

use roxmltree::{Document, Node};

use crate::{Error, Location, Result};

/// A parsed `.osim` file with what its messages need: the file name and the text's positions.
pub(crate) struct OsimDocument<'input> {
    pub(crate) doc: Document<'input>,
    pub(crate) source: PathBuf,
}

impl<'input> OsimDocument<'input> {
    /// Parses `text`; a malformed document is an error at its line and column.
    pub(crate) fn parse(text: &'input str, source: &Path) -> Result<Self> {
        let doc = Document::parse(text).map_err(|e| {
            let pos = e.pos();
            Error::ModelSyntax {
                location: Location::new(source, pos.row as usize, pos.col as usize),
                message: format!("malformed XML: {e}"),
            }
        })?;
        Ok(Self {
            doc,
            source: source.to_path_buf(),
        })
    }

    /// The location of `node` (its start tag).
    pub(crate) fn location(&self, node: Node) -> Location {
        let pos = self.doc.text_pos_at(node.range().start);
        Location::new(&self.source, pos.row as usize, pos.col as usize)
    }

    /// An error at `node`.
    pub(crate) fn error(&self, node: Node, message: impl Into<String>) -> Error {
        Error::ModelSyntax {
            location: self.location(node),
            message: message.into(),
        }
    }

    /// The line of `node` (for the RON file's comments).
    pub(crate) fn line(&self, node: Node) -> usize {
        self.location(node).line
    }

    /// The child element of `node` with tag `tag`, if any (the first one).
    pub(crate) fn child<'a>(&self, node: Node<'a, 'input>, tag: &str) -> Option<Node<'a, 'input>> {
        node.children().find(|c| c.is_element() && c.has_tag_name(tag))
    }

    /// The child element `tag`, required.
    pub(crate) fn require<'a>(&self, node: Node<'a, 'input>, tag: &str) -> Result<Node<'a, 'input>> {
        self.child(node, tag).ok_or_else(|| {
            self.error(
                node,
                format!(
                    "<{}> {}: expected a <{tag}> element",
                    node.tag_name().name(),
                    describe(node)
                ),
            )
        })
    }

    /// The trimmed text of a child element, if present.
    pub(crate) fn text<'a>(&self, node: Node<'a, 'input>, tag: &str) -> Option<&'a str> {
        self.child(node, tag).map(|c| c.text().unwrap_or("").trim())
    }

    /// The numbers in the text of `node` (white-space separated).
    pub(crate) fn numbers_of(&self, node: Node) -> Result<Vec<f64>> {
        node.text()
            .unwrap_or("")
            .split_whitespace()
            .map(|word| {
                parse_number(word)
                    .ok_or_else(|| self.error(node, format!("<{}>: '{word}' is not a number", node.tag_name().name())))
            })
            .collect()
    }

    /// Exactly `N` numbers in the text of `node`.
    pub(crate) fn fixed_of<const N: usize>(&self, node: Node) -> Result<[f64; N]> {
        let values = self.numbers_of(node)?;
        <[f64; N]>::try_from(values.as_slice()).map_err(|_| {
            self.error(
                node,
                format!(
                    "<{}>: expected {N} numbers, found {}",
                    node.tag_name().name(),
                    values.len()
                ),
            )
        })
    }

    /// One number from the child element `tag`, or `default` if it is absent.
    pub(crate) fn number_or(&self, node: Node, tag: &str, default: f64) -> Result<f64> {
        match self.child(node, tag) {
            None => Ok(default),
            Some(c) => Ok(self.fixed_of::<1>(c)?[0]),
        }
    }

    /// `N` numbers from the child element `tag`, or `default` if it is absent.
    pub(crate) fn fixed_or<const N: usize>(&self, node: Node, tag: &str, default: [f64; N]) -> Result<[f64; N]> {
        match self.child(node, tag) {
            None => Ok(default),
            Some(c) => self.fixed_of::<N>(c),
        }
    }

    /// A boolean from the child element `tag` (`true`/`false`), or `default`.
    pub(crate) fn flag_or(&self, node: Node, tag: &str, default: bool) -> Result<bool> {
        match self.child(node, tag) {
            None => Ok(default),
            Some(c) => match c.text().unwrap_or("").trim() {
                "true" | "1" => Ok(true),
                "false" | "0" => Ok(false),
                other => Err(self.error(c, format!("<{tag}>: expected true or false, found '{other}'"))),
            },
        }
    }

    /// The elements inside `<set><objects>` (OpenSim's Set layout), or inside `set` itself
    /// when it has no `<objects>` (4.0's `<coordinates>`, `<frames>`).
    pub(crate) fn objects<'a>(&self, set: Node<'a, 'input>) -> Vec<Node<'a, 'input>> {
        let holder = self.child(set, "objects").unwrap_or(set);
        holder.children().filter(|c| c.is_element()).collect()
    }
}

/// `<Tag name="x">` as `'x'`, or empty.
pub(crate) fn describe(node: Node) -> String {
    match node.attribute("name") {
        Some(n) => format!("'{n}'"),
        None => String::new(),
    }
}

/// The `name` attribute, or an empty string.
pub(crate) fn name_of<'a>(node: Node<'a, '_>) -> &'a str {
    node.attribute("name").unwrap_or("")
}

/// A number as OpenSim writes them (also `inf`, `-inf`, `NaN`).
fn parse_number(word: &str) -> Option<f64> {
    match word.to_ascii_lowercase().as_str() {
        "inf" | "+inf" | "infinity" => Some(f64::INFINITY),
        "-inf" | "-infinity" => Some(f64::NEG_INFINITY),
        "nan" => Some(f64::NAN),
        _ => word.parse().ok(),
    }
}
