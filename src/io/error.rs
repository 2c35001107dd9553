//! The error every loader returns: which file, where in it, and what is wrong.

use std::fmt;
use std::path::{Path, PathBuf};

/// Where in a file a problem is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// 1-based line of a text file.
    Line(usize),
    /// 0-based byte offset of a binary file.
    Byte(u64),
}

/// A problem with one input file, shown to users as `path: line N: message`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct FileError {
    /// The file.
    pub path: PathBuf,
    /// Where in it, when known.
    pub location: Option<Location>,
    /// What is wrong, and where possible how to fix it.
    pub message: String,
}

impl FileError {
    /// An error about the whole file.
    pub fn new(path: impl AsRef<Path>, message: impl Into<String>) -> Self {
        Self {
            path: path.as_ref().to_path_buf(),
            location: None,
            message: message.into(),
        }
    }

    /// An error at a 1-based line of a text file.
    pub fn at_line(path: impl AsRef<Path>, line: usize, message: impl Into<String>) -> Self {
        Self {
            location: Some(Location::Line(line)),
            ..Self::new(path, message)
        }
    }

    /// An error at a byte offset of a binary file.
    pub fn at_byte(path: impl AsRef<Path>, offset: u64, message: impl Into<String>) -> Self {
        Self {
            location: Some(Location::Byte(offset)),
            ..Self::new(path, message)
        }
    }
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        match self.location {
            Some(Location::Line(n)) => write!(f, ": line {n}")?,
            Some(Location::Byte(n)) => write!(f, ": byte {n}")?,
            None => {}
        }
        write!(f, ": {}", self.message)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_names_file_and_line() {
        let e = FileError::at_line("scan.obj", 12, "expected 3 coordinates");
        assert_eq!(e.to_string(), "scan.obj: line 12: expected 3 coordinates");
        let e = FileError::at_byte("scan.glb", 20, "chunk length exceeds the file");
        assert_eq!(
            e.to_string(),
            "scan.glb: byte 20: chunk length exceeds the file"
        );
    }
}
