//! A small file dialog inside the app: browse folders, pick a scene, a
//! lesson or an exported PNG to open, or a file name to save or export to.
//! (Built in, so it works the same on every desktop and needs no system
//! libraries; dropping a file on the window works too.)

use super::LightLab;
use std::path::{Path, PathBuf};

/// What the dialog is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Purpose {
    /// Open a scene, lesson or PNG.
    Open,
    /// Save the scene as TOML.
    Save,
    /// Export the viewport as PNG.
    Export,
    /// Export the viewport and the computation panel as PNG.
    ExportWithComputation,
}

/// The dialog's state.
pub struct FileDialog {
    /// What it is for.
    pub purpose: Purpose,
    /// The folder shown.
    pub dir: PathBuf,
    /// The file name typed (save/export) or chosen (open).
    pub name: String,
}

impl FileDialog {
    /// A dialog for `purpose`, starting in the folder of `current` (or the
    /// working directory).
    #[must_use]
    pub fn new(purpose: Purpose, current: Option<&Path>) -> Self {
        let dir = current
            .and_then(Path::parent)
            .filter(|d| d.is_dir())
            .map(Path::to_path_buf)
            .or_else(|| std::env::current_dir().ok())
            .unwrap_or_else(|| PathBuf::from("."));
        let name = match purpose {
            Purpose::Open => String::new(),
            Purpose::Save => current
                .and_then(Path::file_name)
                .map_or_else(|| "scene.toml".into(), |n| n.to_string_lossy().into_owned()),
            Purpose::Export | Purpose::ExportWithComputation => "light-lab.png".into(),
        };
        Self { purpose, dir, name }
    }

    /// The folder's entries: sub-folders first, then the files this
    /// dialog can use (.toml, and .png when opening or exporting).
    #[must_use]
    pub fn entries(&self) -> Vec<(String, bool)> {
        let mut dirs = Vec::new();
        let mut files = Vec::new();
        if let Ok(rd) = std::fs::read_dir(&self.dir) {
            for e in rd.flatten() {
                let p = e.path();
                let name = e.file_name().to_string_lossy().into_owned();
                if name.starts_with('.') {
                    continue;
                }
                if p.is_dir() {
                    dirs.push((name, true));
                } else {
                    let ext = p.extension().map(|x| x.to_string_lossy().to_lowercase());
                    let wanted = match self.purpose {
                        Purpose::Open => matches!(ext.as_deref(), Some("toml" | "png")),
                        Purpose::Save => ext.as_deref() == Some("toml"),
                        Purpose::Export | Purpose::ExportWithComputation => {
                            ext.as_deref() == Some("png")
                        }
                    };
                    if wanted {
                        files.push((name, false));
                    }
                }
            }
        }
        dirs.sort();
        files.sort();
        dirs.extend(files);
        dirs
    }
}

/// Shows the dialog if one is open; acts on the chosen file.
pub fn window(app: &mut LightLab, ctx: &egui::Context) {
    let Some(dialog) = &mut app.windows.file_dialog else {
        return;
    };
    let title = match dialog.purpose {
        Purpose::Open => "Open a scene, lesson or PNG",
        Purpose::Save => "Save the scene",
        Purpose::Export => "Export the picture as PNG",
        Purpose::ExportWithComputation => "Export the picture and the computation as PNG",
    };
    let mut open = true;
    let mut chosen: Option<PathBuf> = None;
    egui::Window::new(title)
        .open(&mut open)
        .collapsible(false)
        .default_width(460.0)
        .show(ctx, |ui| {
            ui.horizontal(|ui| {
                if ui.button("Up").clicked()
                    && let Some(p) = dialog.dir.parent()
                {
                    dialog.dir = p.to_path_buf();
                }
                ui.monospace(dialog.dir.display().to_string());
            });
            ui.separator();
            egui::ScrollArea::vertical()
                .max_height(260.0)
                .show(ui, |ui| {
                    for (name, is_dir) in dialog.entries() {
                        let label = if is_dir {
                            format!("[folder] {name}")
                        } else {
                            name.clone()
                        };
                        let r = ui.selectable_label(!is_dir && dialog.name == name, label);
                        if r.clicked() {
                            if is_dir {
                                dialog.dir = dialog.dir.join(&name);
                            } else {
                                dialog.name = name.clone();
                            }
                        }
                        if r.double_clicked() && !is_dir {
                            chosen = Some(dialog.dir.join(&name));
                        }
                    }
                });
            ui.separator();
            ui.horizontal(|ui| {
                let l = ui.label("File name:");
                ui.add(egui::TextEdit::singleline(&mut dialog.name).desired_width(240.0))
                    .labelled_by(l.id);
                let verb = match dialog.purpose {
                    Purpose::Open => "Open file",
                    Purpose::Save => "Save file",
                    Purpose::Export | Purpose::ExportWithComputation => "Export file",
                };
                if ui
                    .add_enabled(!dialog.name.trim().is_empty(), egui::Button::new(verb))
                    .clicked()
                {
                    chosen = Some(dialog.dir.join(dialog.name.trim()));
                }
            });
        });
    let purpose = dialog.purpose;
    if let Some(path) = chosen {
        app.windows.file_dialog = None;
        app.path_input = path.display().to_string();
        match purpose {
            Purpose::Open => app.open_path(&path),
            Purpose::Save => {
                let p = if path.extension().is_some() {
                    path
                } else {
                    path.with_extension("toml")
                };
                app.save_to(&p);
            }
            Purpose::Export => app.export_png(&png_path(path)),
            Purpose::ExportWithComputation => app.export_with_computation(&png_path(path), ctx),
        }
    } else if !open {
        app.windows.file_dialog = None;
    }
}

/// `path` if it ends in `.png`, else `path` with that extension.
#[must_use]
pub fn png_path(path: PathBuf) -> PathBuf {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
    {
        path
    } else {
        path.with_extension("png")
    }
}
