//! The `sinsim-gui` window: `sinsim-gui [SCENARIO.toml]`.
//!
//! Exit codes: 0 when the window was closed, 1 when no window could be opened (no display, no OpenGL).

use sinsim_gui::SinsimApp;
use std::process::ExitCode;

fn main() -> ExitCode {
    let app = match std::env::args().nth(1) {
        Some(path) => SinsimApp::open_path(&path),
        None => SinsimApp::default(),
    };
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("sinsim")
            .with_inner_size([1400.0, 900.0]),
        renderer: eframe::Renderer::Glow,
        ..Default::default()
    };
    match eframe::run_native("sinsim", options, Box::new(|_cc| Ok(Box::new(app)))) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", no_window(&e));
            ExitCode::from(1)
        }
    }
}

/// Why no window opened, in one line a person can act on.
fn no_window(e: &eframe::Error) -> String {
    let detail = e.to_string();
    let unset = |v: &str| std::env::var_os(v).is_none_or(|s| s.is_empty());
    let no_display = unset("DISPLAY") && unset("WAYLAND_DISPLAY") && unset("WAYLAND_SOCKET");
    if no_display {
        "sinsim-gui needs a display, and neither DISPLAY nor WAYLAND_DISPLAY is set (on a server, run it \
         under Xvfb: `xvfb-run sinsim-gui`; the `sinsim` command needs no display)"
            .into()
    } else {
        format!(
            "sinsim-gui could not open its window: {}",
            detail.lines().next().unwrap_or("unknown error")
        )
    }
}
