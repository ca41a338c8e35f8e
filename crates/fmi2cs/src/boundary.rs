//! The C boundary every exported function of every layer crosses: the instance is looked up in
//! the registry of live instances (a freed, foreign or random pointer, or an instance of another
//! model or layer, is rejected without being read), the allowed-call mask is checked, the body
//! runs inside `catch_unwind` (no panic crosses the C boundary; a caught panic puts the instance
//! in its Fatal mode), and the pointer arguments are read as FMI describes them.

pub use crate::hosted::Hosted;
use crate::log::LogCategory;
use crate::registry;
use crate::types::{Component, ERROR, FATAL, Status};
use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Runs `body` on the instance `I` behind `c` if it is live and `function` is allowed in its
/// mode. A handle that is not live (null, freed, foreign, random, another type) gets fmiError and
/// no message: without an instance there is no logger to reach.
pub fn with_instance<I: Hosted>(
    c: Component,
    function: &str,
    allowed: u32,
    body: impl FnOnce(&mut I) -> Status,
) -> Status {
    let Some(ptr) = registry::lookup_any::<I>(c) else {
        return ERROR;
    };
    let ptr = ptr.as_ptr();
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `ptr` is live in the registry with type I, so it is a boxed I that the free
        // function has not freed; FMI forbids concurrent calls on one instance, so this is the
        // only reference to it for the duration of the call.
        let inst = unsafe { &mut *ptr };
        if !inst.allowed(function, allowed) {
            return ERROR;
        }
        body(inst)
    }));
    match result {
        Ok(status) => status,
        Err(_) => {
            // SAFETY: as above; the reference of the unwound closure is gone.
            let inst = unsafe { &mut *ptr };
            inst.set_fatal();
            inst.log().log(
                FATAL,
                LogCategory::Error,
                &format!("{function}: internal error (panic caught at the FMI boundary)"),
            );
            FATAL
        }
    }
}

/// `ptr` may be null only when `n == 0`; otherwise the slice it points to.
///
/// # Safety
/// A non-null `ptr` points to `n` initialized `T` that stay valid and unaliased by writes for
/// `'a`.
pub unsafe fn slice<'a, T>(ptr: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if ptr.is_null() {
        None
    } else {
        // SAFETY: non-null and, by this function's contract, pointing to n valid elements.
        Some(unsafe { std::slice::from_raw_parts(ptr, n) })
    }
}

/// The mutable counterpart of [`slice()`].
///
/// # Safety
/// A non-null `ptr` points to `n` writable `T`, not otherwise accessed during `'a`.
pub unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if ptr.is_null() {
        None
    } else {
        // SAFETY: non-null and, by this function's contract, pointing to n writable elements.
        Some(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
    }
}

/// The UTF-8 text of a C string; `None` for null or non-UTF-8.
///
/// # Safety
/// A non-null `p` points to a NUL-terminated string valid for `'a`.
pub unsafe fn c_str<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-null and NUL-terminated by this function's contract.
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

/// The message for a null pointer argument.
pub fn null_message(function: &str, argument: &str) -> String {
    format!("{function}: argument {argument} is a null pointer")
}
