//! The C ABI against the library's reference model, its errors and its null checks, called
//! from Rust as C would; and a C program compiled against include/chebrdf.h and the shared
//! library (tests/smoke.c), so that the header is usable as written.

use chebrdf::device::config::Config;
use chebrdf::device::design::Design;
use chebrdf::interop::Model;
use chebrdf_capi::*;
use std::ffi::{CStr, CString};
use std::process::Command;

fn last_error() -> String {
    // SAFETY: chebrdf_last_error returns a NUL-terminated string of this thread.
    unsafe { CStr::from_ptr(chebrdf_last_error()) }
        .to_string_lossy()
        .into_owned()
}

fn new_unit(json: &str) -> Result<*mut ChebrdfUnit, (i32, String)> {
    let j = CString::new(json).unwrap();
    let mut u = std::ptr::null_mut();
    // SAFETY: valid string and out pointer.
    match unsafe { chebrdf_unit_new(j.as_ptr(), &mut u) } {
        CHEBRDF_OK => Ok(u),
        s => Err((s, last_error())),
    }
}

#[test]
fn evaluates_as_the_reference_model() {
    for json in [
        "{}",
        r#"{"unit": "explog", "model": "phong"}"#,
        r#"{"target_mhz": 40}"#,
    ] {
        let cfg: Config = serde_json::from_str(json).unwrap();
        let d = Design::new(&cfg).unwrap();
        let m = Model::new(&cfg).unwrap();
        let u = new_unit(json).unwrap();
        // SAFETY: u is live.
        let p = unsafe { chebrdf_ports(u) } as usize;
        assert_eq!(p, m.ports().len());
        assert_eq!(unsafe { chebrdf_latency(u) } as usize, d.latency());
        let names: Vec<String> = (0..p as u32 + 1)
            .map(|i| {
                // SAFETY: u is live; the result is null or a static string.
                let s = unsafe { chebrdf_port_name(u, i) };
                if s.is_null() {
                    String::new()
                } else {
                    unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned()
                }
            })
            .collect();
        assert_eq!(&names[..p], m.ports());
        assert_eq!(names[p], "");
        // Rows of codes over each port's range (a cheap LCG: the reference decides).
        let mut s = 12345u64;
        let mut rnd = |lo: i64, hi: i64| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            lo + ((s >> 11) % (hi - lo + 1) as u64) as i64
        };
        let f = d.fmt.vin;
        let k = 3000;
        let mut rows = Vec::with_capacity(k * p);
        for _ in 0..k {
            for _ in 0..p - 1 {
                // Half of them near +1 (unit-ish vectors), half anywhere.
                rows.push(if rnd(0, 1) == 0 {
                    rnd(f.max_raw() - 4000, f.max_raw())
                } else {
                    rnd(f.min_raw(), f.max_raw())
                });
            }
            rows.push(rnd(0, (1 << d.w_n()) - 1));
        }
        let mut batch = vec![0u16; k];
        // SAFETY: buffers of k rows and k outputs.
        assert_eq!(
            unsafe { chebrdf_eval_batch(u, rows.as_ptr(), k, batch.as_mut_ptr()) },
            CHEBRDF_OK
        );
        let mut nonzero = 0;
        for (i, row) in rows.chunks_exact(p).enumerate() {
            let want = d.eval(&m.input(row).unwrap());
            let (mut out, mut flags) = (0u32, 0u32);
            // SAFETY: a row of p codes, writable outputs.
            assert_eq!(
                unsafe { chebrdf_eval(u, row.as_ptr(), p, &mut out, &mut flags) },
                CHEBRDF_OK
            );
            assert_eq!(
                (out as i64, flags as u8, batch[i] as i64),
                (want.out, want.flags, want.out)
            );
            let mut all = [0i64; 14];
            for (name, &c) in m.ports().iter().zip(row) {
                all[chebrdf::interop::RTL_PORTS
                    .iter()
                    .position(|q| q == name)
                    .unwrap()] = c;
            }
            let mut rtl = 0u32;
            // SAFETY: live unit, writable output.
            let st = unsafe {
                chebrdf_eval_rtl(
                    u, all[0], all[1], all[2], all[3], all[4], all[5], all[6], all[7], all[8],
                    all[9], all[10], all[11], all[12], all[13], &mut rtl,
                )
            };
            assert_eq!((st, rtl as i64), (CHEBRDF_OK, want.out));
            nonzero += (want.out != 0) as usize;
        }
        assert!(nonzero > 100, "{json}: {nonzero} nonzero outputs");
        // SAFETY: u came from chebrdf_unit_new, freed once.
        unsafe { chebrdf_unit_free(u) };
    }
}

#[test]
fn errors_have_codes_and_the_librarys_messages() {
    let (s, msg) = new_unit(r#"{"w_x": 40}"#).unwrap_err();
    assert_eq!(s, CHEBRDF_ERR_CONFIG);
    assert_eq!(
        msg,
        "invalid configuration: w_x = 40 is outside the accepted range 4..=26"
    );
    let (s, msg) = new_unit("{\"w_xx\": 1}").unwrap_err();
    assert_eq!(s, CHEBRDF_ERR_CONFIG);
    assert!(
        msg.starts_with("config file <json>: unknown field `w_xx`"),
        "{msg}"
    );
    let p = CString::new("/nonexistent/c.json").unwrap();
    let mut u = std::ptr::null_mut();
    // SAFETY: valid pointers.
    assert_eq!(
        unsafe { chebrdf_unit_from_file(p.as_ptr(), &mut u) },
        CHEBRDF_ERR_IO
    );
    assert!(u.is_null());
    assert!(last_error().contains("cannot read it"), "{}", last_error());

    let u = new_unit("{}").unwrap();
    let row = [1i64 << 19, 0, 0, 0, 0, 0, 1];
    let mut out = 77u32;
    // SAFETY: live unit, a row of 7, writable out.
    assert_eq!(
        unsafe { chebrdf_eval(u, row.as_ptr(), 7, &mut out, std::ptr::null_mut()) },
        CHEBRDF_ERR_INPUT
    );
    assert_eq!(out, 77, "nothing written on an error");
    assert!(last_error().contains("in_n_x = 524288 is outside its format sQ1.18"));
    assert_eq!(
        unsafe { chebrdf_eval(u, row.as_ptr(), 5, &mut out, std::ptr::null_mut()) },
        CHEBRDF_ERR_INPUT
    );
    let mut batch = [9u16; 2];
    let rows = [
        0i64,
        0,
        1 << 18,
        0,
        0,
        1 << 18,
        8,
        1 << 19,
        0,
        0,
        0,
        0,
        0,
        1,
    ];
    assert_eq!(
        unsafe { chebrdf_eval_batch(u, rows.as_ptr(), 2, batch.as_mut_ptr()) },
        CHEBRDF_ERR_INPUT
    );
    assert_eq!(batch, [9, 9], "a failed batch writes nothing");
    // Null pointers: a status and a message, never a crash.
    unsafe {
        assert_eq!(
            chebrdf_eval(
                std::ptr::null(),
                row.as_ptr(),
                7,
                &mut out,
                std::ptr::null_mut()
            ),
            CHEBRDF_ERR_NULL
        );
        assert_eq!(last_error(), "unit is a null pointer");
        assert_eq!(
            chebrdf_eval(u, std::ptr::null(), 7, &mut out, std::ptr::null_mut()),
            CHEBRDF_ERR_NULL
        );
        assert_eq!(
            chebrdf_eval(
                u,
                row.as_ptr(),
                7,
                std::ptr::null_mut(),
                std::ptr::null_mut()
            ),
            CHEBRDF_ERR_NULL
        );
        assert_eq!(
            chebrdf_eval_batch(u, std::ptr::null(), 1, batch.as_mut_ptr()),
            CHEBRDF_ERR_NULL
        );
        assert_eq!(
            chebrdf_unit_new(std::ptr::null(), std::ptr::null_mut()),
            CHEBRDF_ERR_NULL
        );
        assert_eq!(chebrdf_latency(std::ptr::null()), -1);
        assert_eq!(chebrdf_ports(std::ptr::null()), -1);
        assert!(chebrdf_port_name(std::ptr::null(), 0).is_null());
        chebrdf_unit_free(std::ptr::null_mut());
        chebrdf_unit_free(u);
    }
}

/// tests/smoke.c, compiled with -Wall -Werror against the header and linked to the shared
/// library cargo built beside this test, runs and prints what the library computes.
#[test]
fn a_c_program_builds_and_runs_against_the_header() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    // This test runs from target/<profile>/deps. `cargo test` leaves the cdylib beside it in
    // deps/; `cargo build` also copies it up to target/<profile>. Either will do.
    let deps = std::env::current_exe()
        .unwrap()
        .parent()
        .unwrap()
        .to_path_buf();
    let lib = [deps.clone(), deps.parent().unwrap().to_path_buf()]
        .into_iter()
        .find(|d| d.join("libchebrdf_capi.so").exists())
        .unwrap_or_else(|| panic!("no libchebrdf_capi.so in {} or its parent", deps.display()));
    let exe = tempfile::NamedTempFile::new().unwrap().into_temp_path();
    let o = Command::new("cc")
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-I"])
        .arg(dir.join("include"))
        .arg(dir.join("tests/smoke.c"))
        .arg("-o")
        .arg(&exe)
        .arg(format!("-L{}", lib.display()))
        .arg("-lchebrdf_capi")
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .output()
        .expect("cc (gcc) is needed");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = Command::new(&exe).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{text}");
    let cfg = Config::default();
    let m = Model::new(&cfg).unwrap();
    let want = m
        .eval_row(&[0, 0, 1 << 18, 0, 26214, 260833, 8])
        .unwrap()
        .out;
    assert_eq!(
        text.trim(),
        format!(
            "latency 5 ports 7 out {want} batch {want} {want} error 2: invalid configuration: w_out = 0 is outside the accepted range 1..=16"
        )
    );
}
