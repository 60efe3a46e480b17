//! SIGINT, SIGTERM, SIGHUP and SIGQUIT for the commands that write as they go (`run`, `nav`, `imu`,
//! `fuse`, `gnss`): the first signal asks the command to stop at its next check, remove what it wrote
//! and exit 128 + the signal's number (130, 143, 129, 131); a second one ends the process at once. The
//! commands check as they go and once more when their input ends, so a signal that came while a read
//! waited (a FIFO that stalls) is not lost.
//!
//! The commands that compute first and write at the end (`allan`, `align`, `diagnose`, `montecarlo`,
//! `covariance`, `validate`) use [`install_for_staged`] instead: a thread takes the signals and ends the
//! process at once while nothing is on disk, or makes the writers fail and clean up when they have
//! begun; either way nothing is left behind.

use crate::Failure;
use signal_hook::consts::{SIGHUP, SIGINT, SIGQUIT, SIGTERM};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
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

/// The index in [`SIGNALS`] of the signal the staged-output thread took, plus one (0: none).
static STAGED_SIGNAL: AtomicUsize = AtomicUsize::new(0);

/// Catches the signals for a command whose outputs are all [`sinsim::report::files::StagedDir`]s.
pub fn install_for_staged() {
    let Ok(mut signals) = signal_hook::iterator::Signals::new(SIGNALS.map(|(sig, _, _)| sig))
    else {
        return;
    };
    std::thread::spawn(move || {
        for sig in signals.forever() {
            let Some(i) = SIGNALS.iter().position(|(s, _, _)| *s == sig) else {
                continue;
            };
            let (_, name, code) = SIGNALS[i];
            if STAGED_SIGNAL.swap(i + 1, Ordering::SeqCst) != 0 {
                // A second signal: stop now.
                std::process::exit(i32::from(code));
            }
            sinsim::report::files::cancel_outputs(|| {
                eprintln!("interrupted by {name}: stopped; nothing had been written");
                std::process::exit(i32::from(code));
            });
        }
    });
}

/// The failure to report when the staged-output thread took a signal and the writers stopped.
pub fn staged_failure() -> Option<Failure> {
    let i = STAGED_SIGNAL.load(Ordering::SeqCst);
    (i > 0 && sinsim::report::files::outputs_cancelled()).then(|| {
        let (_, name, code) = SIGNALS[i - 1];
        Failure::Interrupted(name, code)
    })
}
