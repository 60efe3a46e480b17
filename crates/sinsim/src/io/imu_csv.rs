//! sinsim's IMU CSV (`imu_ideal.csv`, `imu.csv`): `t_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,
//! dv_y_mps,dv_z_mps`, one row per interval ending at `t_s`, body frame right-forward-up. Columns are found
//! by name, so extra columns and other orders are accepted; the real data set `psins-fog-mems` uses the
//! same columns.

use super::ReadError;
use crate::frames::BodyVec;
use crate::records::ImuIncrement;

/// The required columns, in the order written by `sinsim run`.
pub const COLUMNS: [&str; 7] = [
    "t_s",
    "dtheta_x_rad",
    "dtheta_y_rad",
    "dtheta_z_rad",
    "dv_x_mps",
    "dv_y_mps",
    "dv_z_mps",
];

/// Parses a whole IMU CSV text. The interval of each row is the time since the previous row. The file
/// does not say when the first interval began: when the first time equals the second row's spacing (to
/// 1e-6 of it, as in files that start at t = 0, like sinsim's), the first interval is (0, t₀]; otherwise
/// it is taken equal to the second row's spacing.
pub fn parse(text: &str, origin: &str) -> Result<Vec<ImuIncrement>, ReadError> {
    let err = |line: Option<usize>, message: String| ReadError {
        origin: origin.to_string(),
        line,
        message,
    };
    if super::cr_only(text.split('\n').next().unwrap_or("")) {
        return Err(ReadError {
            origin: origin.to_string(),
            line: None,
            message: super::CR_ONLY.into(),
        });
    }
    let mut lines = super::strip_bom(text).lines().enumerate();
    let header = lines
        .next()
        .ok_or_else(|| err(None, "empty file; expected a header row".into()))?
        .1;
    let names: Vec<&str> = header.split(',').map(super::unquoted).collect();
    let mut index = [0usize; 7];
    for (i, col) in COLUMNS.iter().enumerate() {
        index[i] = names.iter().position(|n| n == col).ok_or_else(|| {
            err(
                Some(1),
                format!(
                    "missing column `{col}`; an IMU CSV needs the columns {}",
                    COLUMNS.join(",")
                ),
            )
        })?;
    }
    let mut rows: Vec<(f64, [f64; 6])> = Vec::new();
    for (n, line) in lines {
        let line_no = n + 1;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(err(
                Some(line_no),
                format!(
                    "{} fields, but the header has {}",
                    fields.len(),
                    names.len()
                ),
            ));
        }
        let mut v = [0.0; 7];
        for (i, &ix) in index.iter().enumerate() {
            v[i] = fields[ix].parse::<f64>().map_err(|_| {
                err(
                    Some(line_no),
                    format!(
                        "`{}` in column `{}` is not a number",
                        fields[ix], COLUMNS[i]
                    ),
                )
            })?;
            if !v[i].is_finite() {
                return Err(err(
                    Some(line_no),
                    format!(
                        "column `{}` holds {}, not a finite number",
                        COLUMNS[i], v[i]
                    ),
                ));
            }
        }
        if let Some((t_prev, _)) = rows.last() {
            if rows.len() >= 2 {
                let first = rows[1].0 - rows[0].0;
                if let Some(m) = super::gap(v[0], v[0] - t_prev, first) {
                    return Err(err(Some(line_no), m));
                }
            }
            if v[0] <= *t_prev {
                return Err(err(
                    Some(line_no),
                    format!(
                        "time {} s does not increase (previous row {} s)",
                        v[0], t_prev
                    ),
                ));
            }
        }
        rows.push((v[0], [v[1], v[2], v[3], v[4], v[5], v[6]]));
    }
    if rows.len() < 2 {
        return Err(err(
            None,
            format!("{} data rows; at least 2 are needed", rows.len()),
        ));
    }
    Ok(assemble(&rows))
}

/// The increments of checked rows (t, Δθ, Δv): each sample's interval is the time since the row before;
/// the first's is its own time when the data start at t = 0 (its time equals the spacing), else the
/// spacing.
fn assemble(rows: &[(f64, [f64; 6])]) -> Vec<ImuIncrement> {
    let spacing = rows[1].0 - rows[0].0;
    let first_dt = if (rows[0].0 - spacing).abs() <= 1e-6 * spacing {
        rows[0].0
    } else {
        spacing
    };
    rows.iter()
        .enumerate()
        .map(|(k, (t, d))| ImuIncrement {
            t: *t,
            dt: if k == 0 { first_dt } else { t - rows[k - 1].0 },
            dtheta: BodyVec::new(d[0], d[1], d[2]),
            dvel: BodyVec::new(d[3], d[4], d[5]),
        })
        .collect()
}

/// The increments of rows in this file's column order (t, Δθ x y z, Δv x y z) held in memory (a
/// program's arrays), checked as the file's rows are: finite, times increasing without gaps, at least
/// two rows. Errors name the 0-based row.
pub fn increments_from_rows(rows: &[(f64, [f64; 6])]) -> Result<Vec<ImuIncrement>, String> {
    if rows.len() < 2 {
        return Err(format!("{} rows; at least 2 are needed", rows.len()));
    }
    let first = rows[1].0 - rows[0].0;
    for (k, (t, d)) in rows.iter().enumerate() {
        if let Some(c) = std::iter::once(t).chain(d).position(|x| !x.is_finite()) {
            return Err(format!(
                "row {k}: column `{}` is not a finite number",
                COLUMNS[c]
            ));
        }
        if k > 0 {
            let prev = rows[k - 1].0;
            if *t <= prev {
                return Err(format!(
                    "row {k}: time {} s does not increase (previous row {} s)",
                    crate::names::shown_number(*t),
                    crate::names::shown_number(prev)
                ));
            }
            if let Some(m) = super::gap(*t, t - prev, first) {
                return Err(format!("row {k}: {m}"));
            }
        }
    }
    let out = assemble(rows);
    if let Some((k, m)) = out
        .iter()
        .enumerate()
        .find_map(|(k, s)| super::physical(s).err().map(|m| (k, m)))
    {
        return Err(format!("row {k}: {m}"));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_columns_by_name_and_reports_bad_rows() {
        let text = "dv_x_mps,t_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_y_mps,dv_z_mps,extra\n\
                    1,0.01,2,3,4,5,6,x\n1,0.02,2,3,4,5,6.5,y\n";
        let v = parse(text, "a.csv").unwrap();
        assert_eq!(v.len(), 2);
        assert_eq!(v[1].dvel.to_array(), [1.0, 5.0, 6.5]);
        assert!((v[0].dt - 0.01).abs() < 1e-15 && (v[1].dt - 0.01).abs() < 1e-15);
        let e = parse("t_s,dtheta_x_rad\n", "b.csv").unwrap_err();
        assert_eq!(e.to_string(), "b.csv:1: missing column `dtheta_y_rad`; an IMU CSV needs the columns t_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps");
        let bad = format!("{}\n0.1,1,2,3,4,5,6\n0.2,1,2,zz,4,5,6\n", COLUMNS.join(","));
        assert!(parse(&bad, "c.csv")
            .unwrap_err()
            .to_string()
            .starts_with("c.csv:3: `zz` in column `dtheta_z_rad`"));
        let back = format!("{}\n0.2,1,2,3,4,5,6\n0.1,1,2,3,4,5,6\n", COLUMNS.join(","));
        assert!(parse(&back, "d.csv")
            .unwrap_err()
            .message
            .contains("does not increase"));
    }
}
