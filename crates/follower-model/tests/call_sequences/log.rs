//! The captured log of the FMI 2.0 sequences: the logger the instances get (the variadic
//! `fmi2CallbackLogger` called through a function of its six fixed arguments, see the crate
//! doc) and the messages it recorded, per thread.

use follower_model::abi::types::{Logger, Status};
use std::cell::RefCell;
use std::ffi::{CStr, c_char, c_void};

/// One logger call: the environment (the id of the instance's callbacks), status, category, text.
#[derive(Debug, Clone)]
pub(crate) struct Message {
    pub(crate) env: usize,
    pub(crate) status: Status,
    pub(crate) category: String,
    pub(crate) text: String,
}

thread_local! {
    static LOG: RefCell<Vec<Message>> = const { RefCell::new(Vec::new()) };
}

/// The logger with the fixed arguments the FMU always passes (see the module doc).
pub(crate) unsafe extern "C" fn capture(
    env: *mut c_void,
    _name: *const c_char,
    status: Status,
    category: *const c_char,
    _format: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            "<null>".to_string()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings that live for the call.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let m = Message {
        env: env as usize,
        status,
        category: text(category),
        text: text(message),
    };
    LOG.with(|l| l.borrow_mut().push(m));
}

pub(crate) type Fixed = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    Status,
    *const c_char,
    *const c_char,
    *const c_char,
);

pub(crate) fn logger() -> Logger {
    // SAFETY: both are function pointers of the C ABI; the FMU calls the logger with exactly the
    // six arguments `capture` takes, which the targets in this file's `cfg` pass identically to
    // a variadic and a fixed-argument function (see the module doc).
    Some(unsafe {
        std::mem::transmute::<
            Fixed,
            unsafe extern "C" fn(
                *mut c_void,
                *const c_char,
                Status,
                *const c_char,
                *const c_char,
                ...
            ),
        >(capture)
    })
}

pub(crate) fn take_log() -> Vec<Message> {
    LOG.with(|l| std::mem::take(&mut *l.borrow_mut()))
}
