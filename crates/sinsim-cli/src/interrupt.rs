//! SIGINT, SIGTERM, SIGHUP and SIGQUIT for the commands that write as they go (`run`, `nav`, `imu`,
//! `fuse`, `gnss`): the first signal asks the command to stop at its next check, remove what it wrote
//! and exit 128 + the signal's number (130, 143, 129, 131); a second one ends the process at once. The
//! commands check as they go and once more when their input ends, so a signal that came while a read
//! waited (a FIFO that stalls) is not lost.

use crate::Failure;
use signal_hook::consts::{SIGHUP, SIGINT, SIGQUIT, SIGTERM};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The signals caught, with their names and exit codes, in the order a failure reports them.
const SIGNALS: [(i32, &str, u8); 4] = [
    (SIGTERM, "SIGTERM", 143),
    (SIGHUP, "SIGHUP", 129),
    (SIGQUIT, "SIGQUIT", 131),
    (SIGINT, "SIGINT", 130),
];

/// The flags set by the signals.
pub struct Interrupt {
    flags: [Arc<AtomicBool>; 4],
}

impl Interrupt {
    /// Catches the signals from now on (where the system has them).
    pub fn install() -> Self {
        let flags: [Arc<AtomicBool>; 4] = std::array::from_fn(|_| Arc::new(AtomicBool::new(false)));
        for ((sig, _, code), flag) in SIGNALS.iter().zip(&flags) {
            // The second signal finds the flag set and exits; the first only sets it.
            let _ = signal_hook::flag::register_conditional_shutdown(
                *sig,
                i32::from(*code),
                Arc::clone(flag),
            );
            let _ = signal_hook::flag::register(*sig, Arc::clone(flag));
        }
        Self { flags }
    }

    /// Whether a signal asked to stop.
    pub fn pending(&self) -> bool {
        self.flags.iter().any(|f| f.load(Ordering::Relaxed))
    }

    /// The failure to return when a signal asked to stop (`None` when none did).
    pub fn failure(&self) -> Option<Failure> {
        SIGNALS
            .iter()
            .zip(&self.flags)
            .find(|(_, f)| f.load(Ordering::Relaxed))
            .map(|((_, name, code), _)| Failure::Interrupted(name, *code))
    }
}
