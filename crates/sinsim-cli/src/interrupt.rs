//! SIGINT and SIGTERM for the commands that write as they go (`run`, `nav`, `imu`): the first signal asks
//! the command to stop at its next check, remove what it wrote and exit 130 (SIGINT) or 143 (SIGTERM); a
//! second one ends the process at once.

use crate::Failure;
use signal_hook::consts::{SIGINT, SIGTERM};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The flags set by the signals.
pub struct Interrupt {
    int: Arc<AtomicBool>,
    term: Arc<AtomicBool>,
}

impl Interrupt {
    /// Catches SIGINT and SIGTERM from now on (where the system has them).
    pub fn install() -> Self {
        let (int, term) = (
            Arc::new(AtomicBool::new(false)),
            Arc::new(AtomicBool::new(false)),
        );
        for (sig, flag, code) in [(SIGINT, &int, 130), (SIGTERM, &term, 143)] {
            // The second signal finds the flag set and exits; the first only sets it.
            let _ = signal_hook::flag::register_conditional_shutdown(sig, code, Arc::clone(flag));
            let _ = signal_hook::flag::register(sig, Arc::clone(flag));
        }
        Self { int, term }
    }

    /// Whether a signal asked to stop.
    pub fn pending(&self) -> bool {
        self.int.load(Ordering::Relaxed) || self.term.load(Ordering::Relaxed)
    }

    /// The failure to return when a signal asked to stop (`None` when none did).
    pub fn failure(&self) -> Option<Failure> {
        if self.term.load(Ordering::Relaxed) {
            Some(Failure::Interrupted("SIGTERM", 143))
        } else if self.int.load(Ordering::Relaxed) {
            Some(Failure::Interrupted("SIGINT", 130))
        } else {
            None
        }
    }
}
