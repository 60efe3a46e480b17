//! A file dialog drawn with egui itself (no GTK or other toolkit on the machine): folders and scenario
//! files of a directory, a file name, and the action. It fills *File* or *Export to* and carries out
//! the Open, Save or Export.

use super::SinsimApp;
use std::path::{Path, PathBuf};

/// What the dialog is choosing for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    /// A scenario file to open.
    Open,
    /// The file to save the scenario as.
    Save,
    /// The directory to export into.
    Export,
}

/// The open dialog.
#[derive(Debug, Clone)]
pub struct FileDialog {
    /// What it chooses for.
    pub purpose: Purpose,
    /// The directory shown.
    pub dir: PathBuf,
    /// The file name typed or clicked (Open, Save).
    pub name: String,
    /// Sub-directories and `.toml` files of `dir` (a directory with a trailing `/`), sorted.
    pub entries: Vec<String>,
    /// Why `dir` could not be listed.
    pub error: Option<String>,
}

impl FileDialog {
    /// A dialog for `purpose` starting in the directory of `current` (a file or a directory), or the
    /// working directory.
    pub fn new(purpose: Purpose, current: &str) -> Self {
        let current = Path::new(current);
        let dir = if purpose == Purpose::Export && current.is_dir() {
            current.to_path_buf()
        } else {
            current
                .parent()
                .filter(|p| p.is_dir() && !p.as_os_str().is_empty())
                .map(Path::to_path_buf)
                .unwrap_or_else(|| PathBuf::from("."))
        };
        let name = match purpose {
            Purpose::Export => String::new(),
            _ => current
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default(),
        };
        let mut d = Self {
            purpose,
            dir: std::fs::canonicalize(&dir).unwrap_or(dir),
            name,
            entries: Vec::new(),
            error: None,
        };
        d.list();
        d
    }

    /// Lists `dir`: its sub-directories (hidden ones left out), then its `.toml` files (not for an
    /// export, which chooses a directory).
    pub fn list(&mut self) {
        self.entries.clear();
        self.error = None;
        let read = match std::fs::read_dir(&self.dir) {
            Ok(r) => r,
            Err(e) => {
                self.error = Some(format!("cannot list {}: {e}", self.dir.display()));
                return;
            }
        };
        let (mut dirs, mut files) = (Vec::new(), Vec::new());
        for entry in read.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') {
                continue;
            }
            if entry.path().is_dir() {
                dirs.push(format!("{name}/"));
            } else if self.purpose != Purpose::Export && name.ends_with(".toml") {
                files.push(name);
            }
        }
        dirs.sort();
        files.sort();
        self.entries = dirs.into_iter().chain(files).collect();
    }

    /// Goes into the sub-directory `name` (with its trailing `/`), or up with "../".
    pub fn enter(&mut self, name: &str) {
        if name == "../" {
            if let Some(p) = self.dir.parent() {
                self.dir = p.to_path_buf();
            }
        } else {
            self.dir = self.dir.join(name.trim_end_matches('/'));
        }
        self.list();
    }

    /// The chosen path: the file in `dir` (Open, Save) or `dir` itself (Export).
    pub fn chosen(&self) -> Option<PathBuf> {
        match self.purpose {
            Purpose::Export => Some(self.dir.clone()),
            _ => {
                let n = self.name.trim();
                (!n.is_empty()).then(|| self.dir.join(n))
            }
        }
    }
}

impl SinsimApp {
    /// Opens the file dialog for `purpose`.
    pub fn browse(&mut self, purpose: Purpose) {
        let current = if purpose == Purpose::Export {
            self.export_dir.clone()
        } else {
            self.path.clone()
        };
        self.file_dialog = Some(FileDialog::new(purpose, &current));
    }

    /// Carries out the dialog's choice: fills *File* (or *Export to*) and opens, saves or exports.
    pub fn choose(&mut self) {
        let Some(d) = self.file_dialog.take() else {
            return;
        };
        let Some(path) = d.chosen() else {
            self.status = "choose or type a file name".into();
            self.file_dialog = Some(d);
            return;
        };
        let text = path.to_string_lossy().into_owned();
        match d.purpose {
            Purpose::Open => {
                self.path = text;
                self.ask_open();
            }
            Purpose::Save => {
                self.path = if text.ends_with(".toml") {
                    text
                } else {
                    format!("{text}.toml")
                };
                self.save();
            }
            Purpose::Export => {
                self.export_dir = text;
                self.export();
            }
        }
    }

    /// The dialog, while one is open.
    pub(super) fn file_dialog_window(&mut self, ui: &mut egui::Ui) {
        let Some(d) = self.file_dialog.as_mut() else {
            return;
        };
        let (title, action) = match d.purpose {
            Purpose::Open => ("Open a scenario", "Open the file"),
            Purpose::Save => ("Save the scenario as", "Save the file"),
            Purpose::Export => ("Export into a directory", "Export here"),
        };
        let mut go = false;
        let mut cancel = false;
        let mut enter = None;
        egui::Modal::new(egui::Id::unique("file-dialog")).show(ui.ctx(), |ui| {
            ui.set_width(520.0);
            ui.heading(title);
            ui.horizontal(|ui| {
                if ui.button("Up").clicked() {
                    enter = Some("../".to_string());
                }
                ui.label(d.dir.display().to_string());
            });
            egui::ScrollArea::vertical()
                .id_salt("file-dialog-list")
                .max_height(300.0)
                .show(ui, |ui| {
                    if let Some(e) = &d.error {
                        ui.colored_label(egui::Color32::from_rgb(220, 50, 50), e);
                    }
                    if d.entries.is_empty() && d.error.is_none() {
                        ui.weak("(no folders or .toml files here)");
                    }
                    for e in &d.entries {
                        let selected = d.name == *e;
                        let r = ui.selectable_label(selected, e);
                        if r.clicked() {
                            if e.ends_with('/') {
                                enter = Some(e.clone());
                            } else {
                                d.name = e.clone();
                            }
                        }
                        if r.double_clicked() && !e.ends_with('/') {
                            go = true;
                        }
                    }
                });
            if d.purpose != Purpose::Export {
                ui.horizontal(|ui| {
                    let l = ui.label("File name");
                    let r = ui
                        .add(egui::TextEdit::singleline(&mut d.name).desired_width(320.0))
                        .labelled_by(l.id);
                    go |= r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                });
            }
            ui.horizontal(|ui| {
                go |= ui.button(action).clicked();
                cancel = ui.button("Cancel").clicked();
            });
        });
        if let Some(e) = enter {
            d.enter(&e);
        }
        if cancel {
            self.file_dialog = None;
        } else if go {
            self.choose();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_folders_then_scenarios_and_walks_in_and_out() {
        let root = std::env::temp_dir().join(format!("sinsim-dialog-{}", std::process::id()));
        std::fs::create_dir_all(root.join("sub")).unwrap();
        std::fs::create_dir_all(root.join(".hidden")).unwrap();
        std::fs::write(root.join("b.toml"), "").unwrap();
        std::fs::write(root.join("a.toml"), "").unwrap();
        std::fs::write(root.join("notes.txt"), "").unwrap();
        let mut d = FileDialog::new(Purpose::Open, root.join("a.toml").to_str().unwrap());
        assert_eq!(d.entries, ["sub/", "a.toml", "b.toml"]);
        assert_eq!(d.name, "a.toml");
        d.enter("sub/");
        assert!(d.entries.is_empty());
        d.enter("../");
        assert_eq!(d.entries.len(), 3);
        let e = FileDialog::new(Purpose::Export, root.to_str().unwrap());
        assert_eq!(e.entries, ["sub/"]);
        assert_eq!(e.chosen().unwrap(), std::fs::canonicalize(&root).unwrap());
        std::fs::remove_dir_all(&root).unwrap();
    }
}
