//! Errors and warnings about a scene file, printed the way compilers and pbrt print them,
//! `path:line:col: error: message`, which editors and terminals turn into links.
//!
//! The parser reports everything it finds wrong with the text; the scene builder reports
//! what only shows when the scene is built (a texture that cannot be read, a zero scale)
//! with [`error_at`], at the span the description kept for the object.

use super::desc::Span;
use std::fmt;
use std::path::{Path, PathBuf};

/// A problem that stops a scene from loading.
///
/// `Display` prints only this error, as `path:line:col: error: message` (or
/// `path: error: message` when no line applies, e.g. the file cannot be read). The parser
/// keeps going after an error where it safely can and puts what it found after the first
/// error into [`SceneError::more`], in file order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneError {
    pub path: PathBuf,
    pub span: Option<Span>,
    pub message: String,
    /// Further errors found after this one, in file order (each with an empty `more`).
    pub more: Vec<SceneError>,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        Located {
            path: &self.path,
            span: self.span,
            severity: "error",
            message: &self.message,
        }
        .fmt(f)
    }
}

impl std::error::Error for SceneError {}

impl SceneError {
    /// An error at a place in the file.
    pub fn at(path: &Path, span: Span, message: impl Into<String>) -> Self {
        SceneError {
            path: path.to_path_buf(),
            span: Some(span),
            message: message.into(),
            more: Vec::new(),
        }
    }

    /// An error about the file as a whole (it cannot be read, say).
    pub fn whole_file(path: &Path, message: impl Into<String>) -> Self {
        SceneError {
            path: path.to_path_buf(),
            span: None,
            message: message.into(),
            more: Vec::new(),
        }
    }

    /// This error followed by the further ones in [`SceneError::more`].
    pub fn all(&self) -> impl Iterator<Item = &SceneError> {
        std::iter::once(self).chain(self.more.iter())
    }
}

/// An error at `span` of the scene file `path`: what the scene builder reports for an object
/// it cannot build, using the object's `span` and the description's `source`.
pub fn error_at(path: &Path, span: Span, message: impl Into<String>) -> SceneError {
    SceneError::at(path, span, message)
}

/// Something in a scene file that is probably a mistake but does not stop it from loading
/// (an unknown key, a key given twice). Displays as `path:line:col: warning: message`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    pub path: PathBuf,
    pub span: Span,
    pub message: String,
}

impl Diagnostic {
    pub fn at(path: &Path, span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            path: path.to_path_buf(),
            span,
            message: message.into(),
        }
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        Located {
            path: &self.path,
            span: Some(self.span),
            severity: "warning",
            message: &self.message,
        }
        .fmt(f)
    }
}

/// The one place that knows the `path:line:col: severity: message` layout.
struct Located<'a> {
    path: &'a Path,
    span: Option<Span>,
    severity: &'a str,
    message: &'a str,
}

impl fmt::Display for Located<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Located {
            path,
            span,
            severity,
            message,
        } = self;
        match span {
            Some(s) => write!(f, "{}:{}:{}: {severity}: {message}", path.display(), s.line, s.col),
            None => write!(f, "{}: {severity}: {message}", path.display()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_display_with_and_without_span() {
        let p = Path::new("scenes/a.txt");
        assert_eq!(
            error_at(p, Span { line: 3, col: 14 }, "bad").to_string(),
            "scenes/a.txt:3:14: error: bad"
        );
        assert_eq!(
            SceneError::whole_file(p, "gone").to_string(),
            "scenes/a.txt: error: gone"
        );
    }

    #[test]
    fn warning_display() {
        let w = Diagnostic::at(Path::new("a.txt"), Span { line: 1, col: 2 }, "hm");
        assert_eq!(w.to_string(), "a.txt:1:2: warning: hm");
    }
}
