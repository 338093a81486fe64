//! The harness's typed errors. Every message names the file it is about and, where the scene
//! parser knows it, the line and column.

use std::fmt;
use std::path::{Path, PathBuf};

/// A place in a text file, 1-based.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The file.
    pub path: PathBuf,
    /// Line, from 1.
    pub line: usize,
    /// Column in characters, from 1.
    pub column: usize,
}

impl Location {
    /// The location of byte `offset` of `source`, read from `path`.
    pub fn of_offset(path: &Path, source: &str, offset: usize) -> Self {
        let offset = offset.min(source.len());
        let before = source.get(..offset).unwrap_or(source);
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before.get(line_start..).map_or(0, |s| s.chars().count()) + 1;
        Self {
            path: path.to_path_buf(),
            line,
            column,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.path.display(), self.line, self.column)
    }
}

/// Everything that can go wrong in the harness.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A file could not be written.
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The scene file is not valid: a TOML error or a value out of range, at a known place.
    #[error("{location}: {message}")]
    Scene {
        /// Where.
        location: Location,
        /// What is wrong.
        message: String,
    },
    /// The scene is inconsistent in a way that has no single place in the file.
    #[error("{}: {message}", path.display())]
    SceneWhole {
        /// The scene file (or `<built-in>`).
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A mesh file could not be loaded.
    #[error("{}: mesh {}: {message}", scene.display(), mesh.display())]
    Mesh {
        /// The scene that names the mesh.
        scene: PathBuf,
        /// The mesh file.
        mesh: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A command-line value is out of range.
    #[error("{flag}: {message}")]
    Argument {
        /// The flag.
        flag: &'static str,
        /// What is wrong.
        message: String,
    },
    /// An image could not be encoded or decoded.
    #[error("{}: {message}", path.display())]
    Image {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A ray file could not be read or is not a ray array.
    #[error("{}: {message}", path.display())]
    Rays {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A render farm's scheduler refused a job or a job failed.
    #[error("farm: {0}")]
    Farm(String),
    /// Something the kernel refused (a bug in the harness if it ever shows).
    #[error("render failed: {0}")]
    Render(String),
}

/// The harness's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
