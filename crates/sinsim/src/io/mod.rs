//! Readers for IMU increment files (sinsim's CSV, PSINS's count log and `[wm, vm, t]` text, KF-GINS's
//! text) and for reference trajectories. The core modules never depend
//! on these; the command line uses them at the file boundary.

pub mod imu_csv;
pub mod imu_file;
pub mod psins;
pub mod reference;
pub mod text_imu;

use std::fmt;
use std::fs::File;
use std::io::BufReader;
use std::path::Path;

/// A file that could not be read: where, and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadError {
    /// The file (as given by the caller).
    pub origin: String,
    /// 1-based line, when the error belongs to one.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{l}: {}", self.origin, self.message),
            None => write!(f, "{}: {}", self.origin, self.message),
        }
    }
}

impl std::error::Error for ReadError {}

/// Opens `path` for buffered reading, with its name for messages.
fn open_buffered(path: &Path) -> Result<(BufReader<File>, String), ReadError> {
    let origin = path.display().to_string();
    match File::open(path) {
        Ok(f) => Ok((BufReader::with_capacity(1 << 16, f), origin)),
        Err(e) => Err(ReadError {
            origin,
            line: None,
            message: format!("cannot read: {e}"),
        }),
    }
}
