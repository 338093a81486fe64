//! The text of a scene file and where it came from, for paths relative to it and located errors.

use super::build;
use super::{Built, Overrides};
use crate::error::{Error, Location, Result};
use crate::format::{self, SceneFile};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The text of a scene and where it came from.
#[derive(Clone, Debug)]
pub struct Source {
    /// The file, or `<built-in>`, for messages.
    pub path: PathBuf,
    /// The folder mesh paths are relative to.
    pub dir: PathBuf,
    /// The TOML text.
    pub text: String,
}

impl Source {
    /// Reads the scene file at `path`.
    pub fn read(path: &Path) -> Result<Self> {
        let bytes = crate::input::read(path, crate::input::Kind::Scene).map_err(|message| {
            Error::SceneWhole {
                path: path.to_path_buf(),
                message,
            }
        })?;
        let text = String::from_utf8(bytes).map_err(|e| Error::Scene {
            location: Location::of_offset(path, "", 0),
            message: format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        })?;
        let dir = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        Ok(Self {
            path: path.to_path_buf(),
            dir,
            text,
        })
    }

    /// Scene text made in code, named `name` for messages; meshes are relative to the working
    /// folder.
    pub fn inline(name: &str, text: impl Into<String>) -> Self {
        Self {
            path: PathBuf::from(name),
            dir: PathBuf::from("."),
            text: text.into(),
        }
    }

    /// Parses and builds this scene with `overrides`.
    pub fn build(&self, overrides: &Overrides) -> Result<Built> {
        build(&self.parse()?, self, overrides)
    }

    /// [`build`](Self::build), the geometry and its grids held to `max_bytes`.
    pub fn build_within(&self, overrides: &Overrides, max_bytes: u64) -> Result<Built> {
        super::build_within(&self.parse()?, self, overrides, max_bytes)
    }

    /// The built-in default scene.
    pub fn builtin() -> Self {
        Self {
            path: PathBuf::from("<built-in>"),
            dir: PathBuf::from("."),
            text: crate::DEFAULT_SCENE.to_string(),
        }
    }

    /// Parses the text.
    pub fn parse(&self) -> Result<SceneFile> {
        format::parse(&self.text, &self.path)
    }

    pub(super) fn at(&self, span: Range<usize>, message: impl Into<String>) -> Error {
        Error::Scene {
            location: Location::of_offset(&self.path, &self.text, span.start),
            message: message.into(),
        }
    }

    pub(super) fn whole(&self, message: impl Into<String>) -> Error {
        Error::SceneWhole {
            path: self.path.clone(),
            message: message.into(),
        }
    }
}
