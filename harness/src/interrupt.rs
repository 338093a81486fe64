//! The temporary files of unfinished atomic writes, and the signal handler that removes them:
//! a [`Pending`] guard registers a temporary file until the write renames it, and on SIGINT,
//! SIGTERM or SIGHUP (Ctrl-C, a scheduler's time limit, a closed terminal) the handler deletes
//! every registered file and exits with status 130.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn pending() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    // A panic while the list was held leaves it usable: it is only paths.
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

/// A temporary file registered for removal on interruption while this guard lives.
#[derive(Debug)]
pub struct Pending(PathBuf);

impl Pending {
    /// Registers `path`.
    pub fn new(path: &Path) -> Self {
        pending().push(path.to_path_buf());
        Self(path.to_path_buf())
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        let mut list = pending();
        if let Some(i) = list.iter().position(|p| *p == self.0) {
            list.swap_remove(i);
        }
    }
}

/// Removes every registered file (what the handler does before exiting); returns how many
/// existed.
pub fn remove_pending() -> usize {
    pending()
        .iter()
        .filter(|p| std::fs::remove_file(p).is_ok())
        .count()
}

/// Installs the handler; an error if another handler is installed already.
pub fn install() -> Result<(), String> {
    ctrlc::set_handler(|| {
        remove_pending();
        eprintln!("fuji: interrupted");
        std::process::exit(130);
    })
    .map_err(|e| format!("cannot install the interruption handler: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn registered_files_are_removed_and_finished_ones_forgotten() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.partial");
        let b = dir.path().join("b.partial");
        std::fs::write(&a, "x").unwrap();
        std::fs::write(&b, "x").unwrap();
        let _a = Pending::new(&a);
        {
            let _b = Pending::new(&b);
        }
        assert_eq!(remove_pending(), 1);
        assert!(!a.exists());
        assert!(b.exists(), "a finished write's file is not the handler's");
    }
}
