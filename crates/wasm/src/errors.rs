//! Errors crossing into JavaScript: an `Error` with a readable message and a stable `code`.

use std::sync::Mutex;

use wasm_bindgen::prelude::*;

static LAST_PANIC: Mutex<String> = Mutex::new(String::new());

pub(crate) fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        if let Ok(mut last) = LAST_PANIC.lock() {
            *last = info.to_string();
        }
    }));
}

/// The message of the panic that aborted this instance, or an empty string. After a panic
/// the instance is unusable; the JS side reads this, reports code `panic` and starts anew.
#[wasm_bindgen(js_name = lastPanicMessage)]
pub fn last_panic_message() -> String {
    LAST_PANIC.lock().map(|m| m.clone()).unwrap_or_default()
}

/// A JS `Error` with `error.code = code`.
pub(crate) fn coded_error(code: &str, message: &str) -> JsValue {
    let error = js_sys::Error::new(message);
    // Reflect::set on a fresh Error object cannot fail.
    let _ = js_sys::Reflect::set(&error, &JsValue::from_str("code"), &JsValue::from_str(code));
    error.into()
}

impl From<&regrade_formats::FormatError> for CodedError {
    fn from(e: &regrade_formats::FormatError) -> Self {
        CodedError { code: e.code(), message: e.to_string() }
    }
}

/// An error on its way to JavaScript.
pub(crate) struct CodedError {
    pub code: &'static str,
    pub message: String,
}

impl From<CodedError> for JsValue {
    fn from(e: CodedError) -> JsValue {
        coded_error(e.code, &e.message)
    }
}

/// Panics with `message`. Only for tests of the panic boundary: a Rust panic must reach
/// JavaScript as an error with code `panic` and its message, never as a bare trap.
#[wasm_bindgen(js_name = debugPanic)]
pub fn debug_panic(message: &str) {
    panic!("{message}");
}
