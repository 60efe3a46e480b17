//! What the window does differently in a browser, where there is no file system: a saved scenario
//! leaves the page as a download, and a scenario comes in through the browser's file picker.

use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::JsCast;

/// A file that arrived: its name and text, or why it could not be read.
pub type Arrived = Result<(String, String), String>;

/// Where the file picker leaves the file chosen (its name and text, or why it could not be read) for
/// the window to take at its next frame: the picker answers later, from the browser's event loop.
#[derive(Default, Clone)]
pub struct Inbox(Rc<RefCell<Option<Arrived>>>);

impl Inbox {
    /// The file that arrived since the last call, if any.
    pub fn take(&self) -> Option<Arrived> {
        self.0.borrow_mut().take()
    }
}

/// Opens the browser's file picker for a scenario file; the file chosen arrives in `inbox`, and `ctx`
/// is asked to repaint so the window takes it at once. Choosing nothing leaves the inbox empty.
pub fn upload(inbox: &Inbox, ctx: &egui::Context) -> Result<(), String> {
    let window = web_sys::window().ok_or("no window")?;
    let document = window.document().ok_or("no document")?;
    let input: web_sys::HtmlInputElement = document
        .create_element("input")
        .map_err(|e| format!("{e:?}"))?
        .dyn_into()
        .map_err(|_| "not an input element".to_string())?;
    input.set_type("file");
    input.set_accept(".toml,text/plain");
    let (picker, inbox, ctx) = (input.clone(), inbox.clone(), ctx.clone());
    let on_change = wasm_bindgen::closure::Closure::once_into_js(move || {
        let Some(file) = picker.files().and_then(|f| f.get(0)) else {
            return;
        };
        let name = file.name();
        wasm_bindgen_futures::spawn_local(async move {
            let text = wasm_bindgen_futures::JsFuture::from(file.text())
                .await
                .map_err(|e| format!("{e:?}"))
                .and_then(|v| v.as_string().ok_or_else(|| "not text".to_string()));
            *inbox.0.borrow_mut() = Some(text.map(|t| (name, t)));
            ctx.request_repaint();
        });
    });
    input.set_onchange(Some(on_change.unchecked_ref()));
    input.click();
    Ok(())
}

/// Reads the file `f` dropped on the page (called `name`) into `inbox`: a browser reads it
/// asynchronously, and `ctx` repaints when it has.
pub fn read_dropped(f: egui::DroppedFileHandle, name: String, inbox: &Inbox, ctx: &egui::Context) {
    let (inbox, ctx) = (inbox.clone(), ctx.clone());
    wasm_bindgen_futures::spawn_local(async move {
        let text = f.bytes_async().await.and_then(crate::app::file_text);
        *inbox.0.borrow_mut() = Some(text.map(|t| (name, t)));
        ctx.request_repaint();
    });
}

thread_local! {
    static TITLE: RefCell<String> = const { RefCell::new(String::new()) };
}

/// Sets the page's title (what its browser tab shows), touching the page only when it changes.
pub fn set_title(title: &str) {
    TITLE.with(|t| {
        if *t.borrow() != title {
            if let Some(d) = web_sys::window().and_then(|w| w.document()) {
                d.set_title(title);
            }
            *t.borrow_mut() = title.to_string();
        }
    });
}

/// Offers `text` to the user as the download `file_name`; the browser's error, if it refused.
pub fn download(file_name: &str, text: &str) -> Result<(), String> {
    let err = |e: wasm_bindgen::JsValue| format!("{e:?}");
    let window = web_sys::window().ok_or("no window")?;
    let document = window.document().ok_or("no document")?;
    let parts = js_sys_array(text);
    let options = web_sys::BlobPropertyBag::new();
    options.set_type("application/toml");
    let blob = web_sys::Blob::new_with_str_sequence_and_options(&parts, &options).map_err(err)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(err)?;
    let a: web_sys::HtmlAnchorElement = document
        .create_element("a")
        .map_err(err)?
        .dyn_into()
        .map_err(|_| "not an anchor".to_string())?;
    a.set_href(&url);
    a.set_download(file_name);
    a.click();
    web_sys::Url::revoke_object_url(&url).map_err(err)?;
    Ok(())
}

/// A one-element JavaScript array holding `text` (what a Blob is built from).
fn js_sys_array(text: &str) -> wasm_bindgen::JsValue {
    let a = js_sys::Array::new();
    a.push(&wasm_bindgen::JsValue::from_str(text));
    a.into()
}
