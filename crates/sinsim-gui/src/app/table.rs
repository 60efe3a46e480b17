//! The Table 2 view: the navigation errors at the output times and at the end, in plain decimals, with
//! the height error, and a copy of the table as CSV for a spreadsheet or a paper.

use super::SinsimApp;
use sinsim::records::NavError;
use sinsim::sim::{ErrorTable, TableRow, TABLE_ROWS};

/// The rows shown: those `sinsim run` prints, and the height error (up component of the position
/// error).
pub fn rows() -> Vec<TableRow> {
    let mut r = TABLE_ROWS.to_vec();
    r.insert(1, ("height [m]", |e: &NavError| e.position[2]));
    r
}

/// A cell in plain decimals with four significant digits (1234, 12.35, 0.001235; no exponents).
pub fn cell(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let magnitude = x.abs().log10().floor() as i32;
    let decimals = (3 - magnitude).clamp(0, 12) as usize;
    format!("{x:.decimals$}")
}

/// The table as CSV: a header of the times, a row per quantity, every number to full precision (the
/// shortest text that reads back as the same f64).
pub fn csv(t: &ErrorTable) -> String {
    let cols: Vec<&NavError> = t.at.iter().chain(std::iter::once(&t.last)).collect();
    let mut out = String::from("quantity");
    for (k, e) in cols.iter().enumerate() {
        let end = if k + 1 == cols.len() { "end " } else { "" };
        out.push_str(&format!(",{end}{} s", e.t));
    }
    out.push('\n');
    for (label, f) in rows() {
        out.push_str(&format!("\"{label}\""));
        for e in &cols {
            out.push_str(&format!(",{}", f(e)));
        }
        out.push('\n');
    }
    out
}

impl SinsimApp {
    /// The Table 2 view: one column per output time and the end.
    pub(super) fn table(&mut self, ui: &mut egui::Ui) {
        let Some(r) = self.result.clone() else {
            return;
        };
        let filter = r.fused.as_ref().filter(|_| self.filter_errors);
        let (table, what) = match (filter, &r.fused) {
            (Some(f), _) => (
                f.table.clone(),
                "The GNSS/INS filter's error (fused − truth)",
            ),
            (None, Some(_)) => (
                r.table.clone(),
                "The pure inertial solution's error (never corrected by GNSS)",
            ),
            (None, None) => (r.table.clone(), "Navigation error (nav − truth)"),
        };
        let Some(t) = table else {
            return;
        };
        // Wrapped: in a narrow window *Copy as CSV* goes on to a second line, not off the edge.
        ui.horizontal_wrapped(|ui| {
            if r.fused.is_some() {
                self.solution_choice(ui);
            }
            ui.label(format!("{what} at the output times and at the end"));
            if ui
                .button("Copy as CSV")
                .on_hover_text("the table with every number to full precision")
                .clicked()
            {
                ui.ctx().copy_text(csv(&t));
                self.status = format!(
                    "copied Table 2 as CSV ({} rows, {} times)",
                    rows().len(),
                    t.at.len() + 1
                );
            }
        });
        // Scrolled sideways when the times do not fit the window.
        egui::ScrollArea::horizontal().show(ui, |ui| {
            egui::Grid::new("table2").striped(true).show(ui, |ui| {
                ui.label("time");
                for e in &t.at {
                    ui.label(format!("{} s", e.t));
                }
                ui.label(format!("end {} s", t.last.t));
                ui.end_row();
                for (label, f) in rows() {
                    ui.label(label);
                    for e in t.at.iter().chain(std::iter::once(&t.last)) {
                        ui.label(cell(f(e)));
                    }
                    ui.end_row();
                }
            });
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_are_plain_decimals_with_four_significant_digits() {
        assert_eq!(cell(1234.49), "1234");
        assert_eq!(cell(12.3456), "12.35");
        assert_eq!(cell(-0.00123456), "-0.001235");
        assert_eq!(cell(3.2e-7), "0.0000003200");
        assert_eq!(cell(0.0), "0");
        assert!(!cell(1.5e-9).contains('e'));
    }
}
