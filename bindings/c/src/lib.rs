//! The C ABI of the chebrdf bit-true model (`chebrdf.h`, docs/interop.md): create a unit
//! from a JSON configuration (or a vector set's `manifest.json`), evaluate one transaction
//! or a batch of rows of port codes, free it. A thin layer over `chebrdf::interop::Model`.
//!
//! ```text
//!   chebrdf_unit_new(json) | chebrdf_unit_from_file(path) --> ChebrdfUnit* (opaque, owned)
//!   chebrdf_eval(u, row, len, &out, &flags)      one row, in the order chebrdf_port_name gives
//!   chebrdf_eval_rtl(u, n_x .. v_z, x, exp, &out) the RTL's 14 data ports (DPI-C friendly)
//!   chebrdf_eval_batch(u, rows, k, out)          k rows, on the fast kernel
//!   chebrdf_last_error()                         the message of this thread's last failure
//!   chebrdf_unit_free(u)
//! ```
//!
//! Every function returns a status (`CHEBRDF_OK` = 0, or an error code) and writes results
//! through pointers. Every pointer is checked for null, and no panic crosses the boundary
//! (it becomes `CHEBRDF_ERR_PANIC`). The functions are `unsafe`: a non-null pointer must
//! point where its documentation says, which no check can establish.

use chebrdf::interop::{Model, RTL_PORTS};
use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

/// Success.
pub const CHEBRDF_OK: i32 = 0;
/// A required pointer was null.
pub const CHEBRDF_ERR_NULL: i32 = 1;
/// The configuration is invalid (or the JSON malformed, or a string not UTF-8).
pub const CHEBRDF_ERR_CONFIG: i32 = 2;
/// A code its port cannot carry, or a row of the wrong length.
pub const CHEBRDF_ERR_INPUT: i32 = 3;
/// A file could not be read.
pub const CHEBRDF_ERR_IO: i32 = 4;
/// A bug: the library panicked (the message says where).
pub const CHEBRDF_ERR_PANIC: i32 = 5;

/// A configured unit's bit-true model (opaque to C).
pub struct ChebrdfUnit {
    model: Model,
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_error(msg: &str) {
    // A message with a NUL inside (none of the library's has one) is cut there.
    let text = msg.split('\0').next().unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = CString::new(text).unwrap_or_default());
}

/// The status of a library error, its message kept for `chebrdf_last_error`.
fn fail(e: chebrdf::Error) -> i32 {
    set_error(&e.to_string());
    match e {
        chebrdf::Error::Ports(_) => CHEBRDF_ERR_INPUT,
        chebrdf::Error::Io { .. } => CHEBRDF_ERR_IO,
        chebrdf::Error::ConfigFile { ref msg, .. } if msg.starts_with("cannot read it") => {
            CHEBRDF_ERR_IO
        }
        _ => CHEBRDF_ERR_CONFIG,
    }
}

fn null(what: &str) -> i32 {
    set_error(&format!("{what} is a null pointer"));
    CHEBRDF_ERR_NULL
}

/// Runs `f`, turning a panic into `CHEBRDF_ERR_PANIC`.
fn guard(f: impl FnOnce() -> i32) -> i32 {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(s) => s,
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            set_error(&format!("internal error (please report): {msg}"));
            CHEBRDF_ERR_PANIC
        }
    }
}

/// A C string as UTF-8.
///
/// # Safety
/// `s` is non-null and points to a NUL-terminated string.
unsafe fn text<'a>(s: *const c_char, what: &str) -> Result<&'a str, i32> {
    // SAFETY: the caller's contract.
    unsafe { CStr::from_ptr(s) }.to_str().map_err(|_| {
        set_error(&format!("{what} is not UTF-8"));
        CHEBRDF_ERR_CONFIG
    })
}

/// Stores a new unit in `*out` (and leaves `*out` untouched on failure).
///
/// # Safety
/// `out` is non-null and valid for one pointer write.
unsafe fn give(model: chebrdf::Result<Model>, out: *mut *mut ChebrdfUnit) -> i32 {
    match model {
        Ok(model) => {
            // SAFETY: the caller's contract.
            unsafe { *out = Box::into_raw(Box::new(ChebrdfUnit { model })) };
            CHEBRDF_OK
        }
        Err(e) => fail(e),
    }
}

/// Creates a unit from the JSON text of a configuration (the keys of `chebrdf --config`,
/// e.g. `{"unit": "explog"}`; `{}` is the default unit) or of a vector set's
/// `manifest.json`. On success `*out` owns the unit (free it with `chebrdf_unit_free`).
///
/// # Safety
/// `json` is null or a NUL-terminated string; `out` is null or valid for one pointer write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn chebrdf_unit_new(json: *const c_char, out: *mut *mut ChebrdfUnit) -> i32 {
    guard(|| {
        if json.is_null() {
            return null("json");
        }
        if out.is_null() {
            return null("out");
        }
        // SAFETY: non-null, NUL-terminated by the contract.
        let text = match unsafe { text(json, "json") } {
            Ok(t) => t,
            Err(s) => return s,
        };
        let model = Model::config_from_json(text, Path::new("<json>")).and_then(|c| Model::new(&c));
        // SAFETY: `out` is non-null, writable by the contract.
        unsafe { give(model, out) }
    })
}

/// Creates a unit from a configuration file or a vector set's `manifest.json`.
///
/// # Safety
/// `path` is null or a NUL-terminated string; `out` is null or valid for one pointer write.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn chebrdf_unit_from_file(
    path: *const c_char,
    out: *mut *mut ChebrdfUnit,
) -> i32 {
    guard(|| {
        if path.is_null() {
            return null("path");
        }
        if out.is_null() {
            return null("out");
        }
        // SAFETY: non-null, NUL-terminated by the contract.
        let p = match unsafe { text(path, "path") } {
            Ok(t) => t,
            Err(s) => return s,
        };
        // SAFETY: `out` is non-null, writable by the contract.
        unsafe { give(Model::from_json_file(Path::new(p)), out) }
    })
}

/// Frees a unit (null is a no-op).
///
/// # Safety
/// `unit` is null or a pointer from `chebrdf_unit_new` / `chebrdf_unit_from_file` not yet
/// freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn chebrdf_unit_free(unit: *mut ChebrdfUnit) {
    if !unit.is_null() {
        // SAFETY: the pointer came from Box::into_raw and is freed once (the contract).
        // Dropping a Model cannot panic (it owns plain data only).
        drop(unsafe { Box::from_raw(unit) });
    }
}

/// The unit behind a pointer, or the status for a null one.
///
/// # Safety
/// `unit` is null or a live pointer from `chebrdf_unit_new`.
unsafe fn unit_ref<'a>(unit: *const ChebrdfUnit) -> Result<&'a Model, i32> {
    if unit.is_null() {
        return Err(null("unit"));
    }
    // SAFETY: non-null and live by the contract.
    Ok(unsafe { &(*unit).model })
}

/// Cycles from an input transfer to its output, or -1 for a null unit.
///
/// # Safety
/// `unit` is null or a live unit.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn chebrdf_latency(unit: *const ChebrdfUnit) -> i32 {
    // SAFETY: the caller's contract.
    match unsafe { unit_ref(unit) } {
        Ok(m) => m.latency() as i32,
        Err(_) => -1,
    }
}

/// The number of codes in a row (the unit's input ports), or -1 for a null unit.
///
/// # Safety
/// `unit` is null or a live unit.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn chebrdf_ports(unit: *const ChebrdfUnit) -> i32 {
    // SAFETY: the caller's contract.
    match unsafe { unit_ref(unit) } {
        Ok(m) => m.ports().len() as i32,
        Err(_) => -1,
    }
}

/// The name of port `i` of a row (`in_n_x`, ..., `in_exp`), a static string; null for a
/// null unit or `i` past the last port.
///
/// # Safety
/// `unit` is null or a live unit.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn chebrdf_port_name(unit: *const ChebrdfUnit, i: u32) -> *const c_char {
    const NAMES: [&CStr; 14] = [
        c"in_n_x", c"in_n_y", c"in_n_z", c"in_h_x", c"in_h_y", c"in_h_z", c"in_l_x", c"in_l_y",
        c"in_l_z", c"in_v_x", c"in_v_y", c"in_v_z", c"in_x", c"in_exp",
    ];
    // SAFETY: the caller's contract.
    let Ok(m) = (unsafe { unit_ref(unit) }) else {
        return std::ptr::null();
    };
    m.ports()
        .get(i as usize)
        .and_then(|n| RTL_PORTS.iter().position(|p| p == n))
        .map_or(std::ptr::null(), |k| NAMES[k].as_ptr())
}

/// One transaction: the output code of a row of `len` port codes (signed codes, in the
/// order of `chebrdf_port_name`) in `*out`, and its flags (bit 0 back-facing, 1 d clamped,
/// 2 n outside the ROM, 3 beyond the cut, 4 phong's light behind the surface: L.N <= 0,
/// back-facing too) in `*flags` unless `flags` is null.
///
/// # Safety
/// `unit` is null or a live unit; `row` is null or points to `len` readable `int64_t`;
/// `out` is null or writable; `flags` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn chebrdf_eval(
    unit: *const ChebrdfUnit,
    row: *const i64,
    len: usize,
    out: *mut u32,
    flags: *mut u32,
) -> i32 {
    guard(|| {
        // SAFETY: the caller's contract.
        let m = match unsafe { unit_ref(unit) } {
            Ok(m) => m,
            Err(s) => return s,
        };
        if row.is_null() {
            return null("row");
        }
        if out.is_null() {
            return null("out");
        }
        // SAFETY: `row` points to `len` readable values (the contract).
        let codes = unsafe { std::slice::from_raw_parts(row, len) };
        match m.eval_row(codes) {
            Ok(o) => {
                // SAFETY: non-null, writable by the contract.
                unsafe {
                    *out = o.out as u32;
                    if !flags.is_null() {
                        *flags = o.flags as u32;
                    }
                }
                CHEBRDF_OK
            }
            Err(e) => fail(e),
        }
    })
}

/// One transaction given as the RTL's data ports (those the mode does not read are
/// ignored): what a DPI-C scoreboard passes, `$signed` port values as `longint`.
///
/// # Safety
/// `unit` is null or a live unit; `out` is null or writable.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn chebrdf_eval_rtl(
    unit: *const ChebrdfUnit,
    n_x: i64,
    n_y: i64,
    n_z: i64,
    h_x: i64,
    h_y: i64,
    h_z: i64,
    l_x: i64,
    l_y: i64,
    l_z: i64,
    v_x: i64,
    v_y: i64,
    v_z: i64,
    x: i64,
    exp: i64,
    out: *mut u32,
) -> i32 {
    guard(|| {
        // SAFETY: the caller's contract.
        let m = match unsafe { unit_ref(unit) } {
            Ok(m) => m,
            Err(s) => return s,
        };
        if out.is_null() {
            return null("out");
        }
        let ports = [
            n_x, n_y, n_z, h_x, h_y, h_z, l_x, l_y, l_z, v_x, v_y, v_z, x, exp,
        ];
        match m.input_rtl(&ports) {
            Ok(inp) => {
                // SAFETY: non-null, writable by the contract.
                unsafe { *out = m.eval_input(&inp).out as u32 };
                CHEBRDF_OK
            }
            Err(e) => fail(e),
        }
    })
}

/// A batch: `k` rows of port codes (row-major, `chebrdf_ports` codes a row) into `k`
/// output codes, on the fast kernel. Nothing is written on an error.
///
/// # Safety
/// `unit` is null or a live unit; `rows` is null or points to `k * chebrdf_ports(unit)`
/// readable `int64_t`; `out` is null or points to `k` writable `uint16_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn chebrdf_eval_batch(
    unit: *const ChebrdfUnit,
    rows: *const i64,
    k: usize,
    out: *mut u16,
) -> i32 {
    guard(|| {
        // SAFETY: the caller's contract.
        let m = match unsafe { unit_ref(unit) } {
            Ok(m) => m,
            Err(s) => return s,
        };
        if rows.is_null() {
            return null("rows");
        }
        if out.is_null() {
            return null("out");
        }
        let Some(n) = k.checked_mul(m.ports().len()) else {
            set_error("k rows overflow the address space");
            return CHEBRDF_ERR_INPUT;
        };
        // SAFETY: the buffers' sizes are the contract's.
        let (codes, dst) = unsafe {
            (
                std::slice::from_raw_parts(rows, n),
                std::slice::from_raw_parts_mut(out, k),
            )
        };
        // Into a buffer of our own first, so that an error leaves `out` as it was.
        let mut tmp = vec![0u16; k];
        match m.eval_rows(codes, &mut tmp, None) {
            Ok(()) => {
                dst.copy_from_slice(&tmp);
                CHEBRDF_OK
            }
            Err(e) => fail(e),
        }
    })
}

/// The message of the last failure on this thread (the CLI's `error:` text), "" if none;
/// valid until the next failing call on this thread.
#[unsafe(no_mangle)]
pub extern "C" fn chebrdf_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}
