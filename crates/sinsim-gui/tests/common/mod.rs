//! What the headless GUI tests share: the window in a harness, waiting for its run, finding a segment
//! row, retyping a field as a user does.

#![allow(dead_code)]

use egui::{Key, Modifiers};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use sinsim_gui::SinsimApp;

/// The window at 1400 × 1000, frames of `dt` seconds.
pub fn harness_dt(app: SinsimApp, dt: f32) -> Harness<'static, SinsimApp> {
    Harness::builder()
        .with_size([1400.0, 1000.0])
        .with_step_dt(dt)
        .build_ui_state(|ui, app: &mut SinsimApp| app.ui(ui), app)
}

/// The window at 1400 × 1000, frames of 1/4 s (the harness's default).
pub fn harness(app: SinsimApp) -> Harness<'static, SinsimApp> {
    harness_dt(app, 0.25)
}

/// The window with the built-in example `name` (as *Examples* opens it, but with its file name).
pub fn example(name: &str) -> Harness<'static, SinsimApp> {
    let text = sinsim_gui::examples::example(name).expect("a built-in example");
    let draft = sinsim_gui::draft::Draft::from_toml(text, &format!("{name}.toml")).unwrap();
    harness(SinsimApp::new(draft))
}

/// Lets the debounce pass and the background run finish.
pub fn settle(h: &mut Harness<'static, SinsimApp>) {
    h.run_steps(3);
    h.state_mut().wait_for_simulation();
    h.run_steps(2);
}

/// Row `n` (1-based) of the segment list: "n.  start s  summary".
pub fn row<'a>(h: &'a Harness<'static, SinsimApp>, n: usize) -> egui_kittest::Node<'a> {
    let prefix = format!("{n}. ");
    h.get_by(move |node| node.label().is_some_and(|l| l.starts_with(&prefix)))
}

/// Replaces the text of the field labelled `label` by `text`, as a user would: click, select all, type.
pub fn retype(h: &mut Harness<'static, SinsimApp>, label: &str, text: &str) {
    h.get_by_label(label).click();
    h.run_steps(1);
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.run_steps(1);
    if text.is_empty() {
        h.key_press(Key::Backspace);
    } else {
        h.get_by_label(label).type_text(text);
    }
    h.run_steps(1);
}

/// The text of row `n` (1-based) of the segment list.
pub fn row_text(h: &Harness<'static, SinsimApp>, n: usize) -> String {
    use egui_kittest::kittest::NodeT;
    row(h, n)
        .accesskit_node()
        .label()
        .expect("a row has a label")
}
