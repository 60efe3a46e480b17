//! The `sinsim-gui` window: `sinsim-gui [SCENARIO.toml]`; in a browser, the page's canvas `sinsim`
//! with the paper's scenario, or what the address's query asks for (`?example=car-gnss&tab=gnss`,
//! see [`sinsim_gui::app::LINK_KEYS`]; `scripts/build-web.sh`).
//!
//! Exit codes: 0 when the window was closed, 1 when no window could be opened (no display, no OpenGL).

use sinsim_gui::SinsimApp;
#[cfg(not(target_arch = "wasm32"))]
use std::process::ExitCode;

/// In a browser: starts the app on the page's canvas with the paper's scenario.
#[cfg(target_arch = "wasm32")]
fn main() {
    use wasm_bindgen::JsCast;
    wasm_bindgen_futures::spawn_local(async {
        let canvas = web_sys::window()
            .and_then(|w| w.document())
            .and_then(|d| d.get_element_by_id("sinsim"))
            .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok());
        let Some(canvas) = canvas else {
            web_sys::console::error_1(&"sinsim: the page has no <canvas id=\"sinsim\">".into());
            return;
        };
        let mut app = SinsimApp::default();
        app.open_example("paper");
        app.status = "the paper's scenario; more under Examples".into();
        // A link into the window: `?example=car-gnss&tab=gnss&montecarlo=20`.
        let query = web_sys::window()
            .and_then(|w| w.location().search().ok())
            .unwrap_or_default();
        if !query.is_empty() {
            app.follow_link(&query);
        }
        let started = eframe::WebRunner::new()
            .start(
                canvas,
                eframe::WebOptions::default(),
                Box::new(|_cc| Ok(Box::new(app))),
            )
            .await;
        if let Err(e) = started {
            web_sys::console::error_2(&"sinsim: the app did not start:".into(), &e);
        }
    });
}

#[cfg(not(target_arch = "wasm32"))]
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
#[cfg(not(target_arch = "wasm32"))]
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
