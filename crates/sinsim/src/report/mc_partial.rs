//! The file of a Monte Carlo shard (`sinsim montecarlo --shard K/M --partial FILE`): the exact sums of
//! its runs, to be merged with the other shards' by `sinsim montecarlo merge`.
//!
//! Layout: the line `sinsim-mc-partial 1`, a line of JSON (the scenario as TOML, the seed, rate,
//! statistics interval, the run ranges, the times, the counts and the NIS epochs), then the exact sums
//! as little-endian binary: for each sum (Σx then Σx² of the errors at every time and component, the
//! same of the fused errors, the NEES sums, the NIS sums), a u32 count and that many f64 partials.

use super::files::StagedDir;
use super::{Context, ReportError, Result};
use crate::analysis::exact::ExactSum;
use crate::analysis::montecarlo::{McPartial, NisSum, Sums, COMPONENTS};
use serde_json::json;
use std::io::{BufRead, Write};
use std::path::Path;

const MAGIC: &str = "sinsim-mc-partial 1";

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
    out
}

/// Reads a partial written by [`write_partial`]; a file that is not one is a [`ReportError::Input`]
/// naming it.
pub fn read_partial(path: &Path) -> Result<McPartial> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| {
        ReportError::Input(format!(
            "{shown}: cannot open it ({e}); allowed: a file written by `sinsim montecarlo --partial`"
        ))
    })?;
    partial_from_bytes(&bytes, &shown)
}

/// A partial from the bytes of [`partial_bytes`]; `name` names them in messages.
pub fn partial_from_bytes(bytes: &[u8], name: &str) -> Result<McPartial> {
    let bad = |what: &str| {
        ReportError::Input(format!(
            "{name}: {what}; allowed: a file written by `sinsim montecarlo --partial`"
        ))
    };
    let mut r = bytes;
    let mut line = String::new();
    r.read_line(&mut line).map_err(|_| bad("unreadable"))?;
    if line.trim_end() != MAGIC {
        return Err(bad("it does not start with `sinsim-mc-partial 1`"));
    }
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
    Ok(McPartial {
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
    })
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
            err.contains("x: it does not start with `sinsim-mc-partial 1`"),
            "{err}"
        );
    }
}
