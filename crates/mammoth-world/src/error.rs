//! Errors of world loading, each naming the file, the line and the field.

use std::fmt;
use std::path::PathBuf;

/// A world file that cannot be used, and where.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldError {
    /// The file (or `<string>` for text given directly).
    pub path: PathBuf,
    /// 1-based line and column of the offending text, where known.
    pub location: Option<(usize, usize)>,
    /// The field, as a path such as `obstacles[2].size`, where known.
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl WorldError {
    pub(crate) fn new(path: &std::path::Path, message: impl Into<String>) -> Self {
        Self {
            path: path.to_path_buf(),
            location: None,
            field: None,
            message: message.into(),
        }
    }

    pub(crate) fn at(mut self, text: &str, byte_offset: Option<usize>) -> Self {
        self.location = byte_offset.map(|o| line_column(text, o));
        self
    }

    pub(crate) fn field(mut self, field: impl Into<String>) -> Self {
        self.field = Some(field.into());
        self
    }
}

/// 1-based line and column of a byte offset.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rfind('\n')
        .map_or(before.len(), |nl| before.len() - nl - 1)
        + 1;
    (line, column)
}

impl fmt::Display for WorldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some((line, column)) = self.location {
            write!(f, ":{line}:{column}")?;
        }
        write!(f, ": ")?;
        if let Some(field) = &self.field {
            write!(f, "field `{field}`: ")?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for WorldError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_become_lines_and_columns() {
        let text = "a = 1\nbb = 2\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 6), (2, 1));
        assert_eq!(line_column(text, 9), (2, 4));
    }
}
