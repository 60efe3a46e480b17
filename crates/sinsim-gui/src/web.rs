//! What the window does differently in a browser, where there is no file system: a saved scenario
//! leaves the page as a download.

use wasm_bindgen::JsCast;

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
