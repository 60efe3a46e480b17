//! Output files: a directory whose files appear only when the whole run succeeded, CSV writing with
//! full f64 precision (shortest round-trip form), and the same tables as Apache Parquet.

use super::{Context, ReportError, Result};
use crate::names::Named;
use crate::scenario::OutputFormat;
use parquet::basic::{Compression, Encoding, Repetition, Type as PhysicalType};
use parquet::data_type::DoubleType;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use std::collections::BTreeMap;
use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// Set once the process is asked to stop (a signal): staged files then refuse to be written or
/// committed, so what they wrote is removed.
static CANCELLED: AtomicBool = AtomicBool::new(false);

/// How many [`StagedDir`]s have something on disk; held while one puts something there, so a stop
/// request sees either nothing written or a writer that will fail and clean up.
static ON_DISK: Mutex<usize> = Mutex::new(0);

/// Asks every staged output to stop. When none has anything on disk, `when_idle` runs at once, with
/// new outputs held back until it returns (a program that exits there leaves nothing behind); otherwise
/// the writers fail at their next write or commit and remove what they wrote.
///
/// A program calls this from its signal handling thread: the output of a command that computes for an
/// hour and then writes is then clean whenever the signal comes.
pub fn cancel_outputs(when_idle: impl FnOnce()) {
    let on_disk = ON_DISK.lock().unwrap_or_else(|e| e.into_inner());
    CANCELLED.store(true, Ordering::SeqCst);
    if *on_disk == 0 {
        when_idle();
    }
}

/// Whether [`cancel_outputs`] was called.
pub fn outputs_cancelled() -> bool {
    CANCELLED.load(Ordering::SeqCst)
}

fn interrupted() -> ReportError {
    ReportError::Cancelled
}

/// An output directory whose files are written under temporary names and renamed into place by
/// [`StagedDir::commit`]. Dropped without a commit, it removes what it wrote (and the directory, if it
/// created it), so a failed run leaves nothing half-written.
///
/// [`StagedDir::memory`] makes one that keeps everything in memory instead — the series as f64
/// columns, the other files as bytes — for a program that wants the tables, not files (the Python
/// package): the same code writes both, so the tables are the files' contents.
pub struct StagedDir {
    dir: PathBuf,
    /// Whether the directory has been made (at the first file) and counts in the files on disk.
    on_disk: bool,
    /// The directories this run created (the output directory and any missing parents), innermost first.
    created: Vec<PathBuf>,
    files: Vec<(PathBuf, PathBuf)>,
    committed: bool,
    memory: Option<Arc<Mutex<MemoryOutput>>>,
}

/// What a [`StagedDir::memory`] received: the series tables by stem (`truth`, `nav`, …) and the
/// other files (`summary.json`, …) by name.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct MemoryOutput {
    /// Each series: its column names and its columns.
    pub tables: BTreeMap<String, MemoryTable>,
    /// Each other file's bytes.
    pub files: BTreeMap<String, Vec<u8>>,
}

/// A series kept in memory: the columns of the file of that name, in its order.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct MemoryTable {
    /// The column names.
    pub names: Vec<String>,
    /// The columns, each as long as the table.
    pub columns: Vec<Vec<f64>>,
}

/// An error writing `path`, with its name: a full disk says which file met it.
fn io_named(e: std::io::Error, path: &Path) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("writing {}: {e}", path.display()))
}

/// A file of a [`StagedDir`]: on disk, or bytes kept in memory under its name.
pub enum Output {
    /// A file on disk, and the name it will have (for messages).
    File(File, PathBuf),
    /// Bytes for the memory output.
    Memory {
        /// The file's name.
        name: String,
        /// What was written so far.
        bytes: Vec<u8>,
        /// Where they go when the writer is flushed.
        to: Arc<Mutex<MemoryOutput>>,
    },
}

impl Drop for Output {
    fn drop(&mut self) {
        let _ = self.flush();
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Output::File(f, path) => {
                if outputs_cancelled() {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::Interrupted,
                        "interrupted",
                    ));
                }
                f.write(buf).map_err(|e| io_named(e, path))
            }
            Output::Memory { bytes, .. } => {
                bytes.extend_from_slice(buf);
                Ok(buf.len())
            }
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Output::File(f, path) => f.flush().map_err(|e| io_named(e, path)),
            Output::Memory { name, bytes, to } => {
                let mut m = to.lock().unwrap_or_else(|e| e.into_inner());
                m.files.insert(name.clone(), bytes.clone());
                Ok(())
            }
        }
    }
}

impl StagedDir {
    /// An output into the directory `dir` (made, with its missing parents, when the first file is
    /// written, so a run stopped before it writes leaves no empty directory; whether it can be made is
    /// checked now). A `dir` that exists and is not a directory is a [`ReportError::BadOutput`].
    pub fn create(dir: &Path) -> Result<Self> {
        if dir.exists() && !dir.is_dir() {
            return Err(ReportError::BadOutput(format!(
                "{}: exists and is not a directory; allowed: a directory, or a path to create one at",
                dir.display()
            )));
        }
        let mut created = Vec::new();
        let mut d = Some(dir);
        while let Some(p) = d.filter(|p| !p.as_os_str().is_empty() && !p.exists()) {
            created.push(p.to_path_buf());
            d = p.parent();
        }
        fs::create_dir_all(dir)
            .with_context(|| format!("cannot create output directory {}", dir.display()))?;
        for d in &created {
            let _ = fs::remove_dir(d);
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            on_disk: false,
            created,
            files: Vec::new(),
            committed: false,
            memory: None,
        })
    }

    /// An output kept in memory (see the type's documentation); [`StagedDir::take_memory`] gives it.
    pub fn memory() -> Self {
        Self {
            dir: PathBuf::new(),
            on_disk: false,
            created: Vec::new(),
            files: Vec::new(),
            committed: false,
            memory: Some(Arc::default()),
        }
    }

    /// Whether the output is kept in memory (there are no paths to draw figures at).
    pub fn is_memory(&self) -> bool {
        self.memory.is_some()
    }

    /// What a memory output received (empty for a directory).
    pub fn take_memory(&self) -> MemoryOutput {
        self.memory
            .as_ref()
            .map_or_else(MemoryOutput::default, |m| {
                std::mem::take(&mut *m.lock().unwrap_or_else(|e| e.into_inner()))
            })
    }

    /// A buffered writer for `name` inside the directory (written to a temporary name until commit).
    pub fn file(&mut self, name: &str) -> Result<BufWriter<Output>> {
        if let Some(m) = &self.memory {
            return Ok(BufWriter::new(Output::Memory {
                name: name.to_string(),
                bytes: Vec::new(),
                to: m.clone(),
            }));
        }
        let tmp = self.dir.join(format!(".partial.{name}"));
        let fin = self.dir.join(name);
        let f = self.on_disk_do(|| {
            File::create(&tmp).with_context(|| format!("cannot write {}", fin.display()))
        })?;
        self.files.push((tmp, fin.clone()));
        Ok(BufWriter::with_capacity(1 << 16, Output::File(f, fin)))
    }

    /// Makes the directory (the first time) and runs `put`, which puts something in it, unless the
    /// outputs were cancelled; both under the lock [`cancel_outputs`] takes.
    fn on_disk_do<T>(&mut self, put: impl FnOnce() -> Result<T>) -> Result<T> {
        let mut on_disk = ON_DISK.lock().unwrap_or_else(|e| e.into_inner());
        if outputs_cancelled() {
            return Err(interrupted());
        }
        if !self.on_disk {
            fs::create_dir_all(&self.dir).with_context(|| {
                format!("cannot create output directory {}", self.dir.display())
            })?;
            self.on_disk = true;
            *on_disk += 1;
        }
        put()
    }

    /// Registers `name` and returns the temporary path to write it at, for writers that take a path.
    pub fn staged_path(&mut self, name: &str) -> Result<PathBuf> {
        let tmp = self.dir.join(format!(".partial.{name}"));
        if self.memory.is_none() {
            self.on_disk_do(|| Ok(()))?;
        }
        self.files.push((tmp.clone(), self.dir.join(name)));
        Ok(tmp)
    }

    /// The final path of `name`.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Renames every file into place (all of them, or none when the outputs were cancelled).
    pub fn commit(mut self) -> Result<()> {
        if self.on_disk {
            let mut on_disk = ON_DISK.lock().unwrap_or_else(|e| e.into_inner());
            if outputs_cancelled() {
                return Err(interrupted());
            }
            for (tmp, fin) in &self.files {
                fs::rename(tmp, fin).with_context(|| {
                    format!("cannot move {} to {}", tmp.display(), fin.display())
                })?;
            }
            self.committed = true;
            self.on_disk = false;
            *on_disk -= 1;
        } else {
            self.committed = true;
        }
        Ok(())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if self.committed || !self.on_disk {
            return;
        }
        let mut on_disk = ON_DISK.lock().unwrap_or_else(|e| e.into_inner());
        for (tmp, _) in &self.files {
            let _ = fs::remove_file(tmp);
        }
        // The directories it made, innermost first (each only if empty: nothing else is touched).
        for d in &self.created {
            let _ = fs::remove_dir(d);
        }
        *on_disk -= 1;
    }
}

/// Writes CSV rows of f64 in the shortest form that reads back to the same bits.
pub struct CsvWriter<W: Write> {
    out: W,
    buf: ryu::Buffer,
}

impl<W: Write> CsvWriter<W> {
    /// A writer that first writes the header row `columns`.
    pub fn new(mut out: W, columns: &[&str]) -> Result<Self> {
        writeln!(out, "{}", columns.join(","))?;
        Ok(Self {
            out,
            buf: ryu::Buffer::new(),
        })
    }

    /// Writes one row; a NaN or an infinity is refused, not written.
    #[inline]
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(ReportError::Write(format!(
                "a row holds {v}; nothing with a NaN or an infinity is written (an input out of range, or a \
                 bug to report)"
            )));
        }
        for (i, v) in values.iter().enumerate() {
            if i > 0 {
                self.out.write_all(b",")?;
            }
            self.out.write_all(self.buf.format(*v).as_bytes())?;
        }
        self.out.write_all(b"\n")?;
        Ok(())
    }

    /// Flushes and returns the inner writer.
    pub fn finish(mut self) -> Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

/// A table of f64 columns written as Apache Parquet: one `REQUIRED DOUBLE` column per name, rows
/// buffered per column and flushed as a row group every [`ParquetTable::GROUP_ROWS`] rows, so memory
/// stays bounded however long the run. Pages are Snappy-compressed (lossless; a reader needs no option).
pub struct ParquetTable<W: Write + Send> {
    writer: SerializedFileWriter<W>,
    columns: Vec<Vec<f64>>,
}

impl<W: Write + Send> ParquetTable<W> {
    /// Rows per row group (at 14 columns, 3.7 MB of buffered values).
    pub const GROUP_ROWS: usize = 32_768;

    /// A table with the given column names, written to `out`.
    pub fn new(out: W, columns: &[&str]) -> Result<Self> {
        let fields = columns
            .iter()
            .map(|name| {
                Type::primitive_type_builder(name, PhysicalType::DOUBLE)
                    .with_repetition(Repetition::REQUIRED)
                    .build()
                    .map(Arc::new)
            })
            .collect::<std::result::Result<Vec<_>, _>>()?;
        let schema = Type::group_type_builder("sinsim")
            .with_fields(fields)
            .build()?;
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_dictionary_enabled(false)
            .set_encoding(Encoding::BYTE_STREAM_SPLIT)
            .set_created_by(format!("sinsim {}", env!("CARGO_PKG_VERSION")))
            .build();
        Ok(Self {
            writer: SerializedFileWriter::new(out, Arc::new(schema), Arc::new(props))?,
            columns: vec![Vec::with_capacity(Self::GROUP_ROWS); columns.len()],
        })
    }

    /// Appends one row (`values.len()` must equal the number of columns).
    #[inline]
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        debug_assert_eq!(values.len(), self.columns.len());
        for (c, v) in self.columns.iter_mut().zip(values) {
            c.push(*v);
        }
        if self.columns[0].len() >= Self::GROUP_ROWS {
            self.flush_group()?;
        }
        Ok(())
    }

    fn flush_group(&mut self) -> Result<()> {
        if self.columns[0].is_empty() {
            return Ok(());
        }
        let mut group = self.writer.next_row_group()?;
        for values in &mut self.columns {
            let mut col = group.next_column()?.ok_or_else(|| {
                ReportError::Write("parquet schema has fewer columns than the table".into())
            })?;
            col.typed::<DoubleType>().write_batch(values, None, None)?;
            col.close()?;
            values.clear();
        }
        group.close()?;
        Ok(())
    }

    /// Writes the last row group and the file footer.
    pub fn finish(mut self) -> Result<()> {
        self.flush_group()?;
        let mut out = self.writer.into_inner()?;
        out.flush()?;
        Ok(())
    }
}

/// A series file in the format the scenario asked for; its errors name the file.
pub struct TableWriter {
    name: String,
    rows: u64,
    inner: Table,
}

enum Table {
    Csv(CsvWriter<BufWriter<Output>>),
    Parquet(Box<ParquetTable<BufWriter<Output>>>),
    Memory(MemoryTable, Arc<Mutex<MemoryOutput>>),
}

impl TableWriter {
    /// Opens `{stem}.{ext}` in `dir` with the given columns.
    pub fn create(
        dir: &mut StagedDir,
        stem: &str,
        format: OutputFormat,
        columns: &[&str],
    ) -> Result<Self> {
        if let Some(m) = &dir.memory {
            let table = MemoryTable {
                names: columns.iter().map(|c| c.to_string()).collect(),
                columns: vec![Vec::new(); columns.len()],
            };
            return Ok(Self {
                name: stem.to_string(),
                rows: 0,
                inner: Table::Memory(table, m.clone()),
            });
        }
        let name = format!("{stem}.{}", format.name());
        let out = dir.file(&name)?;
        let path = dir.path(&name).display().to_string();
        let inner = match format {
            OutputFormat::Csv => Table::Csv(CsvWriter::new(out, columns).context(&path)?),
            OutputFormat::Parquet => {
                Table::Parquet(Box::new(ParquetTable::new(out, columns).context(&path)?))
            }
        };
        Ok(Self {
            name: path,
            rows: 0,
            inner,
        })
    }

    /// Makes room for `rows` more rows in a memory table (files need none): a table kept in memory
    /// then fills without growing, which is most of its cost.
    pub fn reserve(&mut self, rows: u64) {
        if let Table::Memory(t, _) = &mut self.inner {
            let rows = usize::try_from(rows).unwrap_or(usize::MAX);
            for c in &mut t.columns {
                c.reserve(rows);
            }
        }
    }

    /// Writes one row. A row with a NaN or an infinity is refused: no output file ever holds one (an input
    /// in range cannot make one; if one appears, it is reported, not written).
    #[inline]
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        self.rows += 1;
        if let Some(c) = values.iter().position(|v| !v.is_finite()) {
            return Err(ReportError::Write(format!(
                "{}: row {} has {} in column {}; nothing with a NaN or an infinity is written (an input \
                 out of range, or a bug to report)",
                self.name,
                self.rows,
                values[c],
                c + 1
            )));
        }
        let r = match &mut self.inner {
            Table::Csv(w) => w.row(values),
            Table::Parquet(w) => w.row(values),
            Table::Memory(t, _) => {
                for (c, v) in t.columns.iter_mut().zip(values) {
                    c.push(*v);
                }
                Ok(())
            }
        };
        r.map_err(|e| named(&self.name, e))
    }

    /// Completes the file.
    pub fn finish(self) -> Result<()> {
        let r = match self.inner {
            Table::Csv(w) => w.finish().map(drop),
            Table::Parquet(w) => w.finish(),
            Table::Memory(t, to) => {
                let mut m = to.lock().unwrap_or_else(|e| e.into_inner());
                m.tables.insert(self.name.clone(), t);
                Ok(())
            }
        };
        r.map_err(|e| named(&self.name, e))
    }
}

/// A write error of file `name` that says which file it was.
fn named(name: &str, e: ReportError) -> ReportError {
    match e {
        // The file's own writer names it already (with its directory).
        ReportError::Write(m) if m.starts_with("writing ") => ReportError::Write(m),
        ReportError::Write(m) => ReportError::Write(format!("writing {name}: {m}")),
        other => other,
    }
}
