//! The `sinsim-gui` window: `sinsim-gui [SCENARIO.toml]`.

use sinsim_gui::SinsimApp;

fn main() -> eframe::Result<()> {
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
    eframe::run_native("sinsim", options, Box::new(|_cc| Ok(Box::new(app))))
}
