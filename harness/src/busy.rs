//! A line on stderr for a step that takes a while (a grid build, photon tracing): it appears
//! only once the step has run for a second, so quick steps print nothing, says what runs and for
//! how long, and is cleared when the step ends. Only on a terminal, like the render's bar.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

/// How long a step runs before its line appears.
const QUIET_FOR: Duration = Duration::from_secs(1);

/// The result of `work`, with a line saying `what` on stderr while it runs, if `show`, stderr is
/// a terminal and it takes over a second.
pub fn step<T>(show: bool, what: &str, work: impl FnOnce() -> T) -> T {
    if !show || !std::io::stderr().is_terminal() {
        return work();
    }
    shown(what, ProgressDrawTarget::stderr(), work)
}

/// [`step`] drawing on `target`.
fn shown<T>(what: &str, target: ProgressDrawTarget, work: impl FnOnce() -> T) -> T {
    let (done, finished) = mpsc::channel::<()>();
    std::thread::scope(|s| {
        s.spawn(move || {
            if finished.recv_timeout(QUIET_FOR) != Err(RecvTimeoutError::Timeout) {
                return;
            }
            let line = ProgressBar::with_draw_target(None, target).with_elapsed(QUIET_FOR);
            if let Ok(style) = ProgressStyle::with_template("{spinner} [{elapsed_precise}] {msg}") {
                line.set_style(style);
            }
            line.set_message(what.to_string());
            line.enable_steady_tick(Duration::from_millis(100));
            // Returns when `done` is dropped, at the end of the step.
            let _ = finished.recv();
            line.finish_and_clear();
        });
        let out = work();
        drop(done);
        out
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Quick and slow steps (the line shown, then cleared) give their work's result and end.
    #[test]
    fn steps_return_their_result() {
        assert_eq!(shown("quick", ProgressDrawTarget::hidden(), || 7), 7);
        let slow = || {
            std::thread::sleep(QUIET_FOR + Duration::from_millis(300));
            "slow"
        };
        assert_eq!(shown("slow", ProgressDrawTarget::hidden(), slow), "slow");
        assert_eq!(step(false, "off", || 3), 3);
    }
}
