//! A well-formedness check of XML text with the line and column of the first error, so that
//! a malformed URDF reads like a compiler's message (`arm.urdf:12:3: ...`).

use std::path::Path;

use quick_xml::events::Event;
use quick_xml::Reader;

use crate::{Error, Location, Result};

/// Checks that `text` is well-formed XML with one root element; `source` names it in messages.
pub fn check_well_formed(text: &str, source: &Path) -> Result<()> {
    let mut reader = Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    let mut open: Vec<String> = Vec::new();
    let mut roots = 0usize;
    let at = |offset: u64, message: String| {
        let offset = (offset as usize).min(text.len());
        let offset = (0..=offset).rev().find(|&o| text.is_char_boundary(o)).unwrap_or(0);
        let before = &text[..offset];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        Error::ModelSyntax {
            location: Location::new(source, line, column),
            message,
        }
    };
    loop {
        match reader.read_event() {
            Ok(Event::Start(e)) => {
                roots += usize::from(open.is_empty());
                open.push(String::from_utf8_lossy(e.name().as_ref()).into_owned());
            }
            Ok(Event::Empty(_)) => roots += usize::from(open.is_empty()),
            Ok(Event::End(_)) => {
                open.pop();
            }
            Ok(Event::Eof) => break,
            Ok(_) => {}
            Err(e) => return Err(at(reader.error_position(), format!("malformed XML: {e}"))),
        }
    }
    if let Some(name) = open.last() {
        return Err(at(
            text.len() as u64,
            format!("malformed XML: the element <{name}> is not closed: expected </{name}> before the end"),
        ));
    }
    if roots != 1 {
        return Err(at(
            0,
            format!("malformed XML: expected one root element (<robot>), found {roots}"),
        ));
    }
    Ok(())
}
