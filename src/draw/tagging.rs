//! A drawing backend that passes everything to another and remembers which of its paths
//! belong to which muscle, so that an SVG can mark them (`class="muscle"`, `data-muscle`).

use std::cell::RefCell;
use std::rc::Rc;

use plotters_backend::{BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind};

/// The muscle being drawn now and the muscle of each path drawn so far (None for others).
#[derive(Debug, Default)]
pub(crate) struct Tags {
    /// The muscle name set before drawing its path.
    pub current: Option<String>,
    /// Per `draw_path` call, in order: the muscle it drew.
    pub paths: Vec<Option<String>>,
}

/// Shared tags: the renderer sets `current`, the backend records.
pub(crate) type SharedTags = Rc<RefCell<Tags>>;

/// `inner`, recording the current tag of every path it draws.
pub(crate) struct Tagging<B> {
    pub inner: B,
    pub tags: SharedTags,
}

impl<B: DrawingBackend> DrawingBackend for Tagging<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        {
            let mut tags = self.tags.borrow_mut();
            let current = tags.current.clone();
            tags.paths.push(current);
        }
        self.inner.draw_path(path, style)
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }
    fn draw_text<T: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &T,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_text(text, style, pos)
    }
    fn estimate_text_size<T: BackendTextStyle>(
        &self,
        text: &str,
        style: &T,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.inner.estimate_text_size(text, style)
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }
}

/// `svg` with the muscle paths marked: the i-th `<polyline` gets `class="muscle"` and
/// `data-muscle="NAME"` when path i was drawn for muscle NAME.
pub(crate) fn mark_paths(svg: &str, paths: &[Option<String>]) -> String {
    let mut out = String::with_capacity(svg.len() + 64 * paths.len());
    let mut rest = svg;
    let mut index = 0;
    while let Some(at) = rest.find("<polyline") {
        let end = at + "<polyline".len();
        out.push_str(&rest[..end]);
        if let Some(Some(name)) = paths.get(index) {
            let escaped = name.replace('&', "&amp;").replace('"', "&quot;").replace('<', "&lt;");
            out.push_str(&format!(" class=\"muscle\" data-muscle=\"{escaped}\""));
        }
        index += 1;
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}
