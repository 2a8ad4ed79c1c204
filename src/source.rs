//! Source files and spans: the first thing every stage touches. A [`SourceMap`] owns the text of
//! every file a run reads (scripts from disk, the stdlib embedded in the binary), so that a
//! [`Span`] — a file id plus a byte range — can be turned back into `file:line:col` and an excerpt
//! by the renderer in `cli/`.

use std::ops::Range;
use std::path::{Path, PathBuf};

/// Index of a file in a [`SourceMap`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct FileId(pub u32);

/// A byte range in one source file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Span {
    pub file: FileId,
    pub start: u32,
    pub end: u32,
}

impl Span {
    pub fn new(file: FileId, range: Range<usize>) -> Self {
        Span {
            file,
            start: range.start as u32,
            end: range.end as u32,
        }
    }

    pub fn range(&self) -> Range<usize> {
        self.start as usize..self.end as usize
    }

    /// The smallest span covering both (same file assumed).
    pub fn join(self, other: Span) -> Span {
        Span {
            file: self.file,
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }
}

/// One loaded file.
#[derive(Debug, Clone)]
pub struct SourceFile {
    /// The name shown in diagnostics: a path as given, or `std/<name>.dig` for the stdlib.
    pub name: String,
    /// Directory that relative `use` paths resolve against (`None` for embedded files).
    pub dir: Option<PathBuf>,
    pub text: String,
}

impl SourceFile {
    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let before = &self.text[..floor_char_boundary(&self.text, offset)];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let col = before[line_start..].chars().count() + 1;
        (line, col)
    }
}

fn floor_char_boundary(text: &str, mut offset: usize) -> usize {
    while offset > 0 && !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

/// Every file of a run, addressed by [`FileId`].
#[derive(Debug, Clone, Default)]
pub struct SourceMap {
    files: Vec<SourceFile>,
}

impl SourceMap {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a file and returns its id (a file already added under the same name is reused).
    pub fn add(&mut self, name: impl Into<String>, dir: Option<PathBuf>, text: impl Into<String>) -> FileId {
        let name = name.into();
        if let Some(index) = self.files.iter().position(|f| f.name == name) {
            return FileId(index as u32);
        }
        self.files.push(SourceFile {
            name,
            dir,
            text: text.into(),
        });
        FileId(self.files.len() as u32 - 1)
    }

    /// Reads a script from disk. Text that is not UTF-8 is an `InvalidData` error that says
    /// where: the line, the column and the line as it reads.
    pub fn load(&mut self, path: &Path) -> std::io::Result<FileId> {
        let bytes = std::fs::read(path)?;
        let text = String::from_utf8(bytes).map_err(|err| not_utf8(err.as_bytes(), err.utf8_error()))?;
        let dir = path.parent().map(Path::to_path_buf);
        Ok(self.add(path.display().to_string(), dir, text))
    }

    pub fn find(&self, name: &str) -> Option<FileId> {
        self.files
            .iter()
            .position(|f| f.name == name)
            .map(|i| FileId(i as u32))
    }

    pub fn get(&self, id: FileId) -> &SourceFile {
        &self.files[id.0 as usize]
    }

    pub fn files(&self) -> impl Iterator<Item = (FileId, &SourceFile)> {
        self.files.iter().enumerate().map(|(i, f)| (FileId(i as u32), f))
    }

    /// The text a span covers.
    pub fn slice(&self, span: Span) -> &str {
        let text = &self.get(span.file).text;
        text.get(span.range()).unwrap_or("")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_is_one_based_and_counts_characters() {
        let mut map = SourceMap::new();
        let id = map.add("a.dig", None, "ab\nçd x");
        let file = map.get(id);
        assert_eq!(file.line_col(0), (1, 1));
        assert_eq!(file.line_col(3), (2, 1));
        // 'ç' is two bytes: the byte after "çd " is column 4.
        assert_eq!(file.line_col(7), (2, 4));
    }
}

/// Where a file stops being UTF-8: `line 3, column 7 (byte 0xff): `let x = �`` — a column
/// counted in characters of the valid text before it.
fn not_utf8(bytes: &[u8], error: std::str::Utf8Error) -> std::io::Error {
    let at = error.valid_up_to();
    let valid = String::from_utf8_lossy(&bytes[..at]);
    let line = valid.matches('\n').count() + 1;
    let line_start = valid.rfind('\n').map_or(0, |i| i + 1);
    let column = valid[line_start..].chars().count() + 1;
    let line_end = bytes[at..]
        .iter()
        .position(|&b| b == b'\n')
        .map_or(bytes.len(), |i| at + i);
    let excerpt = String::from_utf8_lossy(&bytes[line_start..line_end]);
    std::io::Error::new(
        std::io::ErrorKind::InvalidData,
        format!(
            "not UTF-8 text: line {line}, column {column} (byte 0x{:02x}): `{}`; save the file as UTF-8",
            bytes[at],
            excerpt.trim_end()
        ),
    )
}

#[cfg(test)]
mod utf8_tests {
    use super::*;

    /// A Latin-1 `°` on line 2 is reported at its line and column, with the line.
    #[test]
    fn text_that_is_not_utf8_is_refused_at_its_line_and_column() {
        let path = std::env::temp_dir().join(format!("shovel-latin1-{}.dig", std::process::id()));
        std::fs::write(&path, b"// ok\nlet angle = 30\xb0\n").expect("write");
        let err = SourceMap::default().load(&path).expect_err("not UTF-8");
        let _ = std::fs::remove_file(&path);
        assert_eq!(err.kind(), std::io::ErrorKind::InvalidData);
        let text = err.to_string();
        assert!(text.contains("line 2, column 15 (byte 0xb0)"), "{text}");
        assert!(text.contains("`let angle = 30\u{fffd}`"), "{text}");
    }
}
