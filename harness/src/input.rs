//! Input files read with bounds: only regular files (a FIFO would block forever, a device such as
//! `/dev/zero` never ends), and no more bytes than a limit checked against the file's size before
//! anything is read (and enforced while reading, in case the file grows).
//!
//! The limits are generous for real work and overridable through the environment:
//! `FUJI_MAX_SCENE_BYTES` (scene files, 16 MiB) and `FUJI_MAX_MESH_BYTES` (OBJ meshes, 2 GiB).
//! (Ray arrays have their own bound, from the most rays `fuji rays` takes.)

use std::io::Read;
use std::path::Path;

/// What an input is, for its limit and for messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A scene file.
    Scene,
    /// A mesh file.
    Mesh,
}

impl Kind {
    /// The environment variable that overrides this kind's limit.
    pub fn variable(self) -> &'static str {
        match self {
            Kind::Scene => "FUJI_MAX_SCENE_BYTES",
            Kind::Mesh => "FUJI_MAX_MESH_BYTES",
        }
    }

    /// The limit without an override.
    pub fn default_limit(self) -> u64 {
        match self {
            Kind::Scene => 16 << 20,
            Kind::Mesh => 2 << 30,
        }
    }

    /// The limit in force: the environment's value if it is a whole number, else the default.
    pub fn limit(self) -> u64 {
        std::env::var(self.variable())
            .ok()
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or_else(|| self.default_limit())
    }

    fn name(self) -> &'static str {
        match self {
            Kind::Scene => "a scene file",
            Kind::Mesh => "a mesh",
        }
    }
}

/// Checks that `path` is a regular file (symbolic links followed); the error says what it is
/// instead.
pub fn check_regular(path: &Path) -> Result<std::fs::Metadata, String> {
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read: {e}"))?;
    if meta.is_file() {
        return Ok(meta);
    }
    let what = if meta.is_dir() {
        "a folder"
    } else {
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            let t = meta.file_type();
            if t.is_fifo() {
                "a FIFO"
            } else if t.is_char_device() || t.is_block_device() {
                "a device"
            } else if t.is_socket() {
                "a socket"
            } else {
                "not a regular file"
            }
        }
        #[cfg(not(unix))]
        {
            "not a regular file"
        }
    };
    Err(format!("cannot read: it is {what}, not a regular file"))
}

/// The bytes of the regular file at `path`, at most `kind`'s limit; the error says what is wrong
/// in words fit to follow the path.
pub fn read(path: &Path, kind: Kind) -> Result<Vec<u8>, String> {
    let meta = check_regular(path)?;
    let limit = kind.limit();
    let too_big = |size: u64| {
        format!(
            "{size} bytes is above the limit of {limit} bytes for {} (raise it with {}=BYTES)",
            kind.name(),
            kind.variable()
        )
    };
    if meta.len() > limit {
        return Err(too_big(meta.len()));
    }
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    let mut bytes = Vec::new();
    // Sized from the file, and never past the limit even if the file grows while it is read.
    bytes
        .try_reserve_exact(usize::try_from(meta.len()).map_err(|_| too_big(meta.len()))?)
        .map_err(|_| format!("cannot hold {} bytes in memory", meta.len()))?;
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read: {e}"))?;
    if bytes.len() as u64 > limit {
        return Err(too_big(bytes.len() as u64));
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folders_and_devices_are_refused_without_reading() {
        let dir = tempfile::tempdir().unwrap();
        let err = read(dir.path(), Kind::Mesh).unwrap_err();
        assert!(err.contains("a folder"), "{err}");
        #[cfg(unix)]
        {
            let err = read(Path::new("/dev/zero"), Kind::Mesh).unwrap_err();
            assert!(err.contains("a device"), "{err}");
        }
    }

    #[test]
    fn files_above_the_limit_are_refused_before_reading() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.toml");
        let file = std::fs::File::create(&path).unwrap();
        // Sparse: no bytes are written, the size alone is above the limit.
        file.set_len(Kind::Scene.default_limit() + 1).unwrap();
        let err = read(&path, Kind::Scene).unwrap_err();
        assert!(err.contains("above the limit"), "{err}");
        assert!(err.contains("FUJI_MAX_SCENE_BYTES"), "{err}");
        std::fs::write(&path, "[camera]\n").unwrap();
        assert_eq!(read(&path, Kind::Scene).unwrap(), b"[camera]\n");
    }
}
