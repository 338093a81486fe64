//! Output paths checked before the work that fills them: each must be writable where it is
//! going (its folder exists and takes a new file), and none may be an input or another output
//! of the same command, so no render ends in a late error or overwrites what it read.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The path as the file system resolves it: canonical when the file exists, else its folder's
/// canonical path joined with its name.
fn resolved(path: &Path) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    match (dir.canonicalize(), path.file_name()) {
        (Ok(d), Some(name)) => d.join(name),
        _ => path.to_path_buf(),
    }
}

/// Checks the outputs `(flag, path)` against the `inputs` and each other, and that each can be
/// written; the first problem is a one-line error naming the flag and the path.
pub fn check(outputs: &[(&'static str, &Path)], inputs: &[&Path]) -> Result<()> {
    let argument = |flag, message| Error::Argument { flag, message };
    for (k, &(flag, out)) in outputs.iter().enumerate() {
        let r = resolved(out);
        for input in inputs {
            if resolved(input) == r {
                return Err(argument(
                    flag,
                    format!(
                        "{} is an input of this command; it would be overwritten",
                        out.display()
                    ),
                ));
            }
        }
        for &(other_flag, other) in &outputs[..k] {
            if resolved(other) == r {
                return Err(argument(
                    flag,
                    format!("{} is also the output of {other_flag}", out.display()),
                ));
            }
        }
        if out.is_dir() {
            return Err(argument(flag, format!("{} is a folder", out.display())));
        }
        let dir = match out.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        if !dir.is_dir() {
            return Err(argument(
                flag,
                format!(
                    "{}: the folder {} does not exist",
                    out.display(),
                    dir.display()
                ),
            ));
        }
        // The atomic writes make their temporary file in this folder: try one now.
        tempfile::Builder::new()
            .prefix(".fuji-check-")
            .tempfile_in(dir)
            .map_err(|e| {
                argument(
                    flag,
                    format!("{}: cannot write in {}: {e}", out.display(), dir.display()),
                )
            })?;
    }
    Ok(())
}
