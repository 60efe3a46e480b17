//! The five series tables of a run (truth, imu_ideal, imu, nav, errors), filled on a second thread.
//!
//! Turning the kept steps into rows (the solution's Euler angles, the error of every update, a CSV number
//! or a pushed column value for each field) costs about half as much as the run itself. The run's loop
//! therefore only collects the kept steps into batches and hands them to a writer thread, which builds
//! and writes the rows in order: the tables hold exactly what an inline writer would write. Where no
//! thread can be started (a browser), the same code runs inline.

use super::files::TableWriter;
use super::rows::{error_row, imu_row, truth_row};
use super::{ReportError, Result};
use crate::records::{ImuIncrement, NavError, TruthState};
use crate::sim::Update;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::{Builder, Scope, ScopedJoinHandle};

/// Kept steps per batch: large enough that a hand-over costs nothing next to the rows, small enough that
/// the batches in flight stay about a megabyte.
const BATCH: usize = 1024;

/// The series tables a scenario writes (a table it does not write is `None`).
pub struct SeriesTables {
    /// truth: every kept sample.
    pub truth: Option<TableWriter>,
    /// imu_ideal: every kept sample.
    pub ideal: Option<TableWriter>,
    /// imu: every kept sample.
    pub imu: Option<TableWriter>,
    /// nav: every kept update.
    pub nav: Option<TableWriter>,
    /// errors: every kept update.
    pub errors: Option<TableWriter>,
}

impl SeriesTables {
    fn any(&self) -> bool {
        self.truth.is_some()
            || self.ideal.is_some()
            || self.imu.is_some()
            || self.nav.is_some()
            || self.errors.is_some()
    }

    fn write(&mut self, b: &Batch) -> Result<()> {
        for (truth, ideal, measured) in &b.samples {
            if let Some(w) = self.truth.as_mut() {
                w.row(&truth_row(truth))?;
            }
            if let Some(w) = self.ideal.as_mut() {
                w.row(&imu_row(ideal))?;
            }
            if let Some(w) = self.imu.as_mut() {
                w.row(&imu_row(measured))?;
            }
        }
        for (u, e) in &b.updates {
            if let Some(w) = self.nav.as_mut() {
                w.row(&truth_row(&u.nav.as_truth()))?;
            }
            if let Some(w) = self.errors.as_mut() {
                w.row(&error_row(&e.unwrap_or_else(|| u.error())))?;
            }
        }
        Ok(())
    }

    /// Completes every table, in the order of the fields.
    pub fn finish(self) -> Result<()> {
        for w in [self.truth, self.ideal, self.imu, self.nav, self.errors]
            .into_iter()
            .flatten()
        {
            w.finish()?;
        }
        Ok(())
    }
}

/// Kept steps not yet written.
#[derive(Default)]
struct Batch {
    samples: Vec<(TruthState, ImuIncrement, ImuIncrement)>,
    updates: Vec<(Update, Option<NavError>)>,
}

impl Batch {
    fn with_capacity() -> Self {
        Self {
            samples: Vec::with_capacity(BATCH),
            updates: Vec::with_capacity(BATCH),
        }
    }

    fn full(&self) -> bool {
        self.samples.len() >= BATCH || self.updates.len() >= BATCH
    }
}

/// Where the kept steps go: batches for a writer thread, or the tables themselves.
pub struct SeriesSink<'scope> {
    batch: Batch,
    to: Target<'scope>,
}

enum Target<'scope> {
    Inline(Box<SeriesTables>),
    Thread {
        full: SyncSender<Batch>,
        empty: Receiver<Batch>,
        writer: ScopedJoinHandle<'scope, Result<SeriesTables>>,
    },
}

impl<'scope> SeriesSink<'scope> {
    /// A sink that writes `tables` on a thread of `scope` (inline when no thread starts, or when no
    /// table is written).
    pub fn new<'env>(scope: &'scope Scope<'scope, 'env>, tables: SeriesTables) -> Self {
        if !tables.any() {
            return Self::inline(tables);
        }
        let batch = Batch::with_capacity();
        let (full, rx) = sync_channel::<Batch>(1);
        let (tx, empty) = sync_channel::<Batch>(2);
        // The tables move to the thread; if it cannot start, they come back through this slot.
        let slot = std::sync::Arc::new(std::sync::Mutex::new(Some(tables)));
        let theirs = slot.clone();
        let started = Builder::new()
            .name("sinsim-series".into())
            .spawn_scoped(scope, move || {
                let mut tables = theirs
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .take()
                    .expect("the series tables are handed over once");
                drop(theirs);
                for mut b in rx {
                    tables.write(&b)?;
                    b.samples.clear();
                    b.updates.clear();
                    // The loop may have ended already; a batch it does not take back is dropped.
                    let _ = tx.try_send(b);
                }
                Ok(tables)
            });
        match started {
            Ok(writer) => Self {
                batch,
                to: Target::Thread {
                    full,
                    empty,
                    writer,
                },
            },
            Err(_) => Self::inline(
                slot.lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .take()
                    .expect("a thread that did not start took nothing"),
            ),
        }
    }

    /// A sink that writes on the caller's thread.
    fn inline(tables: SeriesTables) -> Self {
        Self {
            batch: Batch::with_capacity(),
            to: Target::Inline(Box::new(tables)),
        }
    }

    /// Adds a kept sample: its truth and its ideal and measured increments.
    #[inline]
    pub fn sample(
        &mut self,
        truth: TruthState,
        ideal: ImuIncrement,
        measured: ImuIncrement,
    ) -> Result<()> {
        self.batch.samples.push((truth, ideal, measured));
        self.hand_over_if_full()
    }

    /// Adds a kept update, with its error when the caller has it (it is computed otherwise).
    #[inline]
    pub fn update(&mut self, u: Update, error: Option<NavError>) -> Result<()> {
        self.batch.updates.push((u, error));
        self.hand_over_if_full()
    }

    #[inline]
    fn hand_over_if_full(&mut self) -> Result<()> {
        if self.batch.full() {
            self.hand_over()?;
        }
        Ok(())
    }

    fn hand_over(&mut self) -> Result<()> {
        match &mut self.to {
            Target::Inline(tables) => {
                tables.write(&self.batch)?;
                self.batch.samples.clear();
                self.batch.updates.clear();
                Ok(())
            }
            Target::Thread { full, empty, .. } => {
                let next = empty.try_recv().unwrap_or_else(|_| Batch::with_capacity());
                let b = std::mem::replace(&mut self.batch, next);
                if full.send(b).is_err() {
                    // The writer stopped on an error; `finish` returns it.
                    return Err(self.take_writer_error());
                }
                Ok(())
            }
        }
    }

    fn take_writer_error(&mut self) -> ReportError {
        let to = std::mem::replace(
            &mut self.to,
            Target::Inline(Box::new(SeriesTables {
                truth: None,
                ideal: None,
                imu: None,
                nav: None,
                errors: None,
            })),
        );
        match to {
            Target::Thread { full, writer, .. } => {
                drop(full);
                match writer.join() {
                    Ok(Err(e)) => e,
                    Ok(Ok(_)) => ReportError::Write("the series writer stopped early".into()),
                    Err(p) => std::panic::resume_unwind(p),
                }
            }
            Target::Inline(_) => ReportError::Write("the series writer stopped early".into()),
        }
    }

    /// Writes what is left and returns the tables, for [`SeriesTables::finish`].
    pub fn close(mut self) -> Result<SeriesTables> {
        if !self.batch.samples.is_empty() || !self.batch.updates.is_empty() {
            self.hand_over()?;
        }
        match self.to {
            Target::Inline(tables) => Ok(*tables),
            Target::Thread { full, writer, .. } => {
                drop(full);
                match writer.join() {
                    Ok(r) => r,
                    Err(p) => std::panic::resume_unwind(p),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attitude::Euler;
    use crate::frames::{BodyVec, NavVec};
    use crate::report::files::{MemoryTable, StagedDir};
    use crate::report::rows::{IMU_COLUMNS, TRUTH_COLUMNS};
    use crate::scenario::OutputFormat;

    fn tables(dir: &mut StagedDir) -> SeriesTables {
        let open = |dir: &mut StagedDir, stem: &str, columns: &[&str]| {
            Some(TableWriter::create(dir, stem, OutputFormat::Csv, columns).unwrap())
        };
        SeriesTables {
            truth: open(dir, "truth", &TRUTH_COLUMNS),
            ideal: open(dir, "imu_ideal", &IMU_COLUMNS),
            imu: None,
            nav: None,
            errors: None,
        }
    }

    /// A sample whose every field differs from row to row, so that a lost, repeated or reordered row
    /// shows.
    fn sample(k: usize) -> (TruthState, ImuIncrement) {
        let x = k as f64;
        let truth = TruthState {
            t: x * 0.01,
            lat: 0.5 + x * 1e-9,
            lon: 0.1 - x * 1e-9,
            height: 100.0 + x,
            vel: NavVec::new(x, -x, 0.5 * x),
            attitude: Euler::new(1e-6 * x, -1e-6 * x, 1e-3 * x),
        };
        let imu = ImuIncrement {
            t: x * 0.01,
            dt: 0.01,
            dtheta: BodyVec::new(x, 2.0 * x, 3.0 * x),
            dvel: BodyVec::new(-x, -2.0 * x, -3.0 * x),
        };
        (truth, imu)
    }

    fn fill(mut sink: SeriesSink, n: usize, bad_at: Option<usize>) -> Result<()> {
        for k in 0..n {
            let (mut truth, imu) = sample(k);
            if bad_at == Some(k) {
                truth.height = f64::NAN;
            }
            sink.sample(truth, imu, imu)?;
        }
        sink.close()?.finish()
    }

    fn written(threaded: bool, n: usize) -> Vec<(String, MemoryTable)> {
        let mut dir = StagedDir::memory();
        let t = tables(&mut dir);
        std::thread::scope(|scope| {
            let sink = if threaded {
                SeriesSink::new(scope, t)
            } else {
                SeriesSink::inline(t)
            };
            fill(sink, n, None).unwrap();
        });
        dir.take_memory().tables.into_iter().collect()
    }

    #[test]
    fn the_writer_thread_writes_what_an_inline_writer_writes() {
        // Several batches and a partial last one (BATCH = 1024).
        let n = 3 * BATCH + 17;
        let threaded = written(true, n);
        assert_eq!(threaded, written(false, n));
        let truth = &threaded.iter().find(|(k, _)| k == "truth").unwrap().1;
        assert_eq!(truth.columns[0].len(), n);
        // Row k holds sample k, in order (the height column is 100 + k).
        assert!(truth.columns[3]
            .iter()
            .enumerate()
            .all(|(k, h)| *h == 100.0 + k as f64));
    }

    #[test]
    fn a_row_the_writer_thread_refuses_stops_the_run_with_its_error() {
        let mut dir = StagedDir::memory();
        let t = tables(&mut dir);
        let e = std::thread::scope(|scope| fill(SeriesSink::new(scope, t), 5 * BATCH, Some(1500)))
            .unwrap_err()
            .to_string();
        assert!(e.contains("truth: row 1501 has NaN in column 4"), "{e}");
    }
}
