//! The file of a Monte Carlo shard (`sinsim montecarlo --shard K/M --partial FILE`): the exact sums of
//! its runs, to be merged with the other shards' by `sinsim montecarlo merge`.
//!
//! Layout: the line `sinsim-mc-partial 2`, a line of JSON (the scenario as TOML, the seed, rate,
//! statistics interval, the run ranges, the times, the counts and the NIS epochs), then the exact sums
//! as little-endian binary: for each sum (Σx then Σx² of the errors at every time and component, the
//! same of the fused errors, the NEES sums, the NIS sums), a u32 count and that many f64 partials; last,
//! the CRC-32 (IEEE) of everything before it, as a little-endian u32.
//!
//! A merge trusts none of it: the checksum finds a flipped bit or a cut file, and the header's counts
//! are checked against each other and the body (the runs of the ranges against `n`, the cells against
//! the times, the partials of a sum against the most an f64 sum can have), so that a partial that
//! does not hold what it says is refused with what is wrong, never merged into wrong statistics.

use super::files::StagedDir;
use super::{Context, ReportError, Result};
use crate::analysis::exact::ExactSum;
use crate::analysis::montecarlo::{McPartial, NisSum, Sums, COMPONENTS};
use serde_json::json;
use std::io::{BufRead, Write};
use std::path::Path;

const MAGIC: &str = "sinsim-mc-partial 2";

/// The most partials an exact sum of f64 holds: non-overlapping partials span the exponent range
/// (2098 binary orders) in steps of at least the 53-bit mantissa, so 40; more is a corrupt file.
const MAX_PARTIALS: usize = 64;

/// The longest header line read [bytes]: the scenario (at most 16 MiB) and the times.
const MAX_HEADER_BYTES: usize = 64 << 20;

fn put(out: &mut Vec<u8>, s: &ExactSum) {
    let p = s.partials();
    out.extend_from_slice(&(p.len() as u32).to_le_bytes());
    for x in p {
        out.extend_from_slice(&x.to_le_bytes());
    }
}

fn put_cells<const K: usize>(out: &mut Vec<u8>, cells: &[[ExactSum; K]]) {
    for cell in cells {
        for s in cell {
            put(out, s);
        }
    }
}

/// Writes `part` to `path` (all or nothing).
pub fn write_partial(part: &McPartial, path: &Path) -> Result<()> {
    let bad = || ReportError::BadOutput(format!("{}: not a file path", path.display()));
    let name = path
        .file_name()
        .ok_or_else(bad)?
        .to_string_lossy()
        .into_owned();
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty());
    let mut dir = StagedDir::create(parent.unwrap_or(Path::new(".")))?;
    let mut f = dir.file(&name)?;
    let shown = path.display().to_string();
    f.write_all(&partial_bytes(part)).context(&shown)?;
    f.flush().context(&shown)?;
    drop(f);
    dir.commit()
}

/// `part` in the file's layout (for a file, or to send to another process).
pub fn partial_bytes(part: &McPartial) -> Vec<u8> {
    let s = &part.sums;
    let header = json!({
        "scenario_toml": part.scenario_toml,
        "origin": part.origin,
        "seed": part.seed,
        "rate_hz": part.rate_hz,
        "every": part.every,
        "runs_total": part.runs_total,
        "ranges": part.ranges,
        "times": part.times,
        "fusion": part.fusion,
        "n": s.n,
        "used": s.used,
        "rejected": s.rejected,
        "cells": [s.s1.len(), s.s2.len(), s.f1.len(), s.f2.len(), s.nees.len()],
        "nis": s.nis.iter().map(|x| json!([x.t, x.dof, x.n])).collect::<Vec<_>>(),
    });
    let mut out = format!("{MAGIC}\n{header}\n").into_bytes();
    put_cells(&mut out, &s.s1);
    put_cells(&mut out, &s.s2);
    put_cells(&mut out, &s.f1);
    put_cells(&mut out, &s.f2);
    put_cells(&mut out, &s.nees);
    for x in &s.nis {
        put(&mut out, &x.sum);
    }
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// Reads a partial written by [`write_partial`]; a file that is not one is a [`ReportError::Input`]
/// naming it.
pub fn read_partial(path: &Path) -> Result<McPartial> {
    use std::io::Read;
    let shown = path.display().to_string();
    let bad = |what: String| {
        ReportError::Input(format!(
            "{shown}: {what}; allowed: a file written by `sinsim montecarlo --partial`"
        ))
    };
    let f = std::fs::File::open(path).map_err(|e| bad(format!("cannot open it ({e})")))?;
    let mut r = std::io::BufReader::new(f);
    // The first line, then the header, each capped, then at most the body its counts allow: a file
    // that never ends (a device) is refused, not read whole.
    let mut bytes = Vec::new();
    (&mut r)
        .take(64)
        .read_until(b'\n', &mut bytes)
        .map_err(|e| bad(format!("cannot read it ({e})")))?;
    if bytes.strip_suffix(b"\n") != Some(MAGIC.as_bytes()) {
        return Err(bad(if bytes.starts_with(b"sinsim-mc-partial 1") {
            "it was written by an earlier sinsim (format 1, without a checksum): make the shard again"
                .into()
        } else {
            "it does not start with `sinsim-mc-partial 2`".into()
        }));
    }
    let start = bytes.len();
    (&mut r)
        .take(MAX_HEADER_BYTES as u64)
        .read_until(b'\n', &mut bytes)
        .map_err(|e| bad(format!("cannot read it ({e})")))?;
    if bytes.last() != Some(&b'\n') {
        return Err(bad(format!(
            "its header does not end within {} MiB",
            MAX_HEADER_BYTES >> 20
        )));
    }
    let h: serde_json::Value = serde_json::from_slice(&bytes[start..])
        .map_err(|e| bad(format!("its header is not JSON ({e})")))?;
    let sums = header_sums(&h).map_err(|m| bad(m.to_string()))?;
    let most = sums.saturating_mul(4 + 8 * MAX_PARTIALS as u64) + 4;
    r.take(most + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| bad(format!("cannot read it ({e})")))?;
    partial_from_bytes(&bytes, &shown)
}

/// The number of sums a header says its body holds.
fn header_sums(h: &serde_json::Value) -> std::result::Result<u64, &'static str> {
    let cells = h["cells"]
        .as_array()
        .filter(|a| a.len() == 5)
        .ok_or("no `cells` in its header")?;
    let mut n = 0u64;
    for (i, c) in cells.iter().enumerate() {
        let k = c.as_u64().ok_or("bad `cells` in its header")?;
        n = n.saturating_add(k.saturating_mul(if i == 4 { 3 } else { COMPONENTS as u64 }));
    }
    let nis = h["nis"].as_array().ok_or("no `nis` in its header")?.len() as u64;
    Ok(n.saturating_add(nis))
}

/// Whether a partial's counts agree with each other: what is wrong if not.
fn check(p: &McPartial) -> std::result::Result<(), String> {
    let s = &p.sums;
    let mut runs = 0u64;
    let mut prev = 0u64;
    for (i, (a, b)) in p.ranges.iter().enumerate() {
        if a >= b || *b > p.runs_total || (i > 0 && *a < prev) {
            return Err(format!(
                "its run range {a}..{b} is empty, overlaps the one before or passes the {} runs",
                p.runs_total
            ));
        }
        runs += b - a;
        prev = *b;
    }
    if runs != s.n {
        return Err(format!(
            "its header counts {} runs (`n`) where its ranges hold {runs}",
            s.n
        ));
    }
    if !p.times.iter().all(|t| t.is_finite()) || p.times.windows(2).any(|w| w[1] <= w[0]) {
        return Err("its `times` are not finite and increasing".into());
    }
    let want = if s.n > 0 { p.times.len() } else { s.s1.len() };
    if s.n > 0 && p.times.is_empty() {
        return Err("it holds runs but no `times`".into());
    }
    let fused = if p.fusion { want } else { 0 };
    for (name, have, need) in [
        ("Σx", s.s1.len(), want),
        ("Σx²", s.s2.len(), want),
        ("fused Σx", s.f1.len(), fused),
        ("fused Σx²", s.f2.len(), fused),
        ("NEES", s.nees.len(), fused),
    ] {
        if have != need {
            return Err(format!(
                "its {name} sums cover {have} times where its header lists {}",
                p.times.len()
            ));
        }
    }
    if let Some(x) = s.nis.iter().find(|x| x.n > s.n || !x.t.is_finite()) {
        return Err(format!(
            "a NIS epoch at {} s counts {} runs of the partial's {}",
            x.t, x.n, s.n
        ));
    }
    if s.used.checked_add(s.rejected).is_none() {
        return Err("its fix counts overflow".into());
    }
    Ok(())
}

/// A partial from the bytes of [`partial_bytes`]; `name` names them in messages.
pub fn partial_from_bytes(bytes: &[u8], name: &str) -> Result<McPartial> {
    let bad = |what: &str| {
        ReportError::Input(format!(
            "{name}: {what}; allowed: a file written by `sinsim montecarlo --partial`"
        ))
    };
    if bytes.starts_with(b"sinsim-mc-partial 1\n") {
        return Err(bad(
            "it was written by an earlier sinsim (format 1, without a checksum): make the shard again",
        ));
    }
    let Some((data, crc)) = bytes.split_last_chunk::<4>() else {
        return Err(bad("it is too short"));
    };
    if !data.starts_with(format!("{MAGIC}\n").as_bytes()) {
        return Err(bad("it does not start with `sinsim-mc-partial 2`"));
    }
    if crc32fast::hash(data) != u32::from_le_bytes(*crc) {
        return Err(bad(
            "its checksum does not match its contents (the file was changed or cut after it was written)",
        ));
    }
    let mut r = data;
    let mut line = String::new();
    r.read_line(&mut line).map_err(|_| bad("unreadable"))?;
    line.clear();
    r.read_line(&mut line)
        .map_err(|_| bad("unreadable header"))?;
    let h: serde_json::Value =
        serde_json::from_str(&line).map_err(|e| bad(&format!("its header is not JSON ({e})")))?;
    let body = r;
    let num = |k: &str| {
        h[k].as_u64()
            .ok_or_else(|| bad(&format!("no `{k}` in its header")))
    };
    let cells: Vec<usize> = h["cells"]
        .as_array()
        .filter(|a| a.len() == 5)
        .ok_or_else(|| bad("no `cells` in its header"))?
        .iter()
        .map(|x| {
            x.as_u64()
                .map(|v| v as usize)
                .ok_or_else(|| bad("bad `cells`"))
        })
        .collect::<Result<_>>()?;
    let mut at = 0usize;
    let mut take = |bytes: usize| -> Result<&[u8]> {
        let s = body
            .get(at..at + bytes)
            .ok_or_else(|| bad("it ends early"))?;
        at += bytes;
        Ok(s)
    };
    let mut sum = || -> Result<ExactSum> {
        let count = u32::from_le_bytes(take(4)?.try_into().expect("4 bytes")) as usize;
        if count > MAX_PARTIALS {
            return Err(bad("a sum with more partials than an f64 sum can have"));
        }
        let raw = take(count * 8)?;
        let partials: Vec<f64> = raw
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        Ok(ExactSum::from_partials(&partials))
    };
    fn cells_of<const K: usize>(
        n: usize,
        sum: &mut dyn FnMut() -> Result<ExactSum>,
    ) -> Result<Vec<[ExactSum; K]>> {
        (0..n)
            .map(|_| {
                let mut cell: [ExactSum; K] = std::array::from_fn(|_| ExactSum::default());
                for c in cell.iter_mut() {
                    *c = sum()?;
                }
                Ok(cell)
            })
            .collect()
    }
    let s1 = cells_of::<COMPONENTS>(cells[0], &mut sum)?;
    let s2 = cells_of::<COMPONENTS>(cells[1], &mut sum)?;
    let f1 = cells_of::<COMPONENTS>(cells[2], &mut sum)?;
    let f2 = cells_of::<COMPONENTS>(cells[3], &mut sum)?;
    let nees = cells_of::<3>(cells[4], &mut sum)?;
    let nis_meta = h["nis"]
        .as_array()
        .ok_or_else(|| bad("no `nis` in its header"))?;
    let mut nis = Vec::with_capacity(nis_meta.len());
    for m in nis_meta {
        let (t, dof, n) = (m[0].as_f64(), m[1].as_u64(), m[2].as_u64());
        let (Some(t), Some(dof), Some(n)) = (t, dof, n) else {
            return Err(bad("a bad NIS epoch in its header"));
        };
        nis.push(NisSum {
            t,
            dof: dof as usize,
            sum: sum()?,
            n,
        });
    }
    if at != body.len() {
        return Err(bad("it has bytes after its sums"));
    }
    let ranges: Vec<(u64, u64)> = serde_json::from_value(h["ranges"].clone())
        .map_err(|_| bad("bad `ranges` in its header"))?;
    let times: Vec<f64> =
        serde_json::from_value(h["times"].clone()).map_err(|_| bad("bad `times` in its header"))?;
    let p = McPartial {
        scenario_toml: h["scenario_toml"]
            .as_str()
            .ok_or_else(|| bad("no `scenario_toml` in its header"))?
            .to_string(),
        origin: h["origin"].as_str().unwrap_or("").to_string(),
        seed: num("seed")?,
        rate_hz: h["rate_hz"]
            .as_f64()
            .ok_or_else(|| bad("no `rate_hz` in its header"))?,
        every: num("every")?,
        runs_total: num("runs_total")?,
        ranges,
        times,
        fusion: h["fusion"].as_bool().unwrap_or(false),
        sums: Sums {
            n: num("n")?,
            s1,
            s2,
            f1,
            f2,
            nees,
            nis,
            used: num("used")?,
            rejected: num("rejected")?,
        },
    };
    check(&p).map_err(|m| bad(&m))?;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::montecarlo::{monte_carlo, monte_carlo_part};

    /// A partial survives its bytes exactly, and two shards merged give `monte_carlo`'s statistics
    /// bit for bit.
    #[test]
    fn partials_round_trip_and_merge_to_the_whole() {
        let s = crate::examples::scenario("car").unwrap().unwrap();
        let s = crate::Scenario {
            imu: crate::scenario::ImuSettings {
                preset: crate::imu::presets::Preset::Tactical,
                errors: crate::imu::presets::Preset::Tactical.model(),
                ..s.imu.clone()
            },
            ..s
        };
        let whole = monte_carlo(&s, 50.0, 5, 25, &|| {}).unwrap();
        let a = monte_carlo_part(&s, 50.0, 5, 0..2, 25, &|| {}).unwrap();
        let b = monte_carlo_part(&s, 50.0, 5, 2..5, 25, &|| {}).unwrap();
        let back = partial_from_bytes(&partial_bytes(&b), "b").unwrap();
        assert_eq!(back, b);
        let mut m = back;
        m.merge(&a).unwrap();
        assert_eq!(m.finish().unwrap(), whole);
        let err = partial_from_bytes(b"not a partial", "x")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("x: it does not start with `sinsim-mc-partial 2`"),
            "{err}"
        );
        // Every single flipped bit, and a cut, fail the checksum (CRC-32 finds every one-bit error).
        let good = partial_bytes(&b);
        for i in (0..good.len()).step_by(97) {
            let mut flipped = good.clone();
            flipped[i] ^= 0x10;
            let e = partial_from_bytes(&flipped, "f").unwrap_err().to_string();
            assert!(
                e.contains("checksum") || e.contains("does not start"),
                "byte {i}: {e}"
            );
        }
        let cut = &good[..good.len() - 9];
        assert!(partial_from_bytes(cut, "c")
            .unwrap_err()
            .to_string()
            .contains("checksum"));
    }

    /// A header whose counts disagree with each other, checksummed as if written so (a tool that
    /// writes partials by hand, a bug): refused with what is wrong, never merged into wrong statistics.
    #[test]
    fn partials_whose_counts_disagree_are_refused() {
        let s = crate::examples::scenario("car").unwrap().unwrap();
        let b = monte_carlo_part(&s, 50.0, 5, 2..5, 25, &|| {}).unwrap();
        let with = |edit: &dyn Fn(&mut McPartial)| {
            let mut p = b.clone();
            edit(&mut p);
            partial_from_bytes(&partial_bytes(&p), "p")
                .unwrap_err()
                .to_string()
        };
        assert!(with(&|p| p.sums.n = 0).contains("counts 0 runs (`n`) where its ranges hold 3"));
        assert!(with(&|p| {
            let t = *p.times.last().unwrap();
            p.times.extend([t + 1.0, t + 2.0]);
        })
        .contains("sums cover"));
        assert!(with(&|p| p.ranges = vec![(2, 2), (2, 5)]).contains("is empty"));
        assert!(with(&|p| p.times.reverse()).contains("increasing"));
    }
}
