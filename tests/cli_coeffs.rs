//! `chebrdf coeffs` end to end (issue 2, item 2): the JSON and text tables follow the
//! paper's laws where they should, the `law` and `cheb-c1` sources, one `n` and a range.

mod common;

use common::chebrdf;
use serde_json::Value;

fn coeffs_json(args: &[&str]) -> Vec<Value> {
    let v = common::json_of("coeffs", args);
    v.as_array().expect("an array").clone()
}

/// The values of `"key": NUMBER` in `text`, in order, parsed by `str::parse` (correctly
/// rounded: serde_json's default float parser may land one ulp off, too coarse for checks
/// of exact equality).
fn raw_numbers(text: &str, key: &str) -> Vec<f64> {
    let pat = format!("\"{key}\":");
    text.match_indices(&pat)
        .map(|(i, _)| {
            let rest = text[i + pat.len()..].trim_start();
            let end = rest
                .find(|c: char| c == ',' || c == '}' || c.is_whitespace())
                .unwrap_or(rest.len());
            rest[..end]
                .parse()
                .unwrap_or_else(|_| panic!("`{key}`: `{}` is not a number", &rest[..end]))
        })
        .collect()
}

fn coeffs_text(args: &[&str]) -> String {
    let out = chebrdf()
        .arg("coeffs")
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap()
}

fn num(e: &Value, k: &str) -> f64 {
    e[k].as_f64()
        .unwrap_or_else(|| panic!("`{k}` is not a number in {e}"))
}

const COEFF_KEYS: [&str; 7] = ["n", "a", "b", "c", "x_end", "max_rel_err", "x_cut"];

/// The paper's laws (SPEC section 2).
fn law_a(n: u32) -> f64 {
    -0.272 * n as f64 - 0.16
}
fn law_b(n: u32) -> f64 {
    let nf = n as f64;
    match n {
        1..=31 => -0.018 * nf - 0.158,
        32..=63 => -0.010 * nf - 0.380,
        64..=255 => -0.005 * nf - 0.700,
        _ => -0.003 * nf - 1.200,
    }
}

#[test]
fn coeffs_json_angle_cheb_follows_the_papers_law_for_a() {
    let t = coeffs_json(&["--n-range", "1..1000"]);
    assert_eq!(t.len(), 1000);
    for (i, e) in t.iter().enumerate() {
        let obj = e.as_object().expect("each entry is an object");
        for k in COEFF_KEYS {
            assert!(obj.contains_key(k), "key `{k}` missing in {e}");
        }
        let n = e["n"].as_u64().expect("n is an integer") as u32;
        assert_eq!(n as usize, i + 1, "entries in order of n");
        for k in &COEFF_KEYS[1..] {
            assert!(num(e, k).is_finite(), "`{k}` not finite at n = {n}");
        }
        let (a, c, x_end, err) = (
            num(e, "a"),
            num(e, "c"),
            num(e, "x_end"),
            num(e, "max_rel_err"),
        );
        // The fit meets its tolerance on [0, x_end], the parabola crosses zero beyond it,
        // and C comes out a little above 1 (SPEC section 2).
        assert!(err <= 0.02 + 1e-9, "n = {n}: max_rel_err {err}");
        assert!(x_end > 0.0 && num(e, "x_cut") >= x_end, "n = {n}: {e}");
        assert!(c > 1.0 && c < 1.01, "n = {n}: C = {c}");
        assert!(a < 0.0, "n = {n}: A = {a}");
        // A(n) against -0.272 n - 0.16: within 1 % from n = 19 on. For n = 10..18 the exact
        // method lands 1-1.8 % off (a known, documented finding), so 2 % there.
        let dev = (a / law_a(n) - 1.0).abs();
        if n >= 19 {
            assert!(dev < 0.01, "n = {n}: A = {a} is {dev:.4} off the law");
        } else if n >= 10 {
            assert!(dev < 0.02, "n = {n}: A = {a} is {dev:.4} off the law");
        }
    }
}

#[test]
fn coeffs_law_reproduces_the_papers_laws_exactly() {
    let text = coeffs_text(&["--n-range", "1..1000", "--coef", "law"]);
    let (ns, a, b, c) = (
        raw_numbers(&text, "n"),
        raw_numbers(&text, "a"),
        raw_numbers(&text, "b"),
        raw_numbers(&text, "c"),
    );
    assert_eq!(ns.len(), 1000);
    assert!(a.len() == 1000 && b.len() == 1000 && c.len() == 1000);
    for i in 0..1000 {
        let n = i as u32 + 1;
        assert_eq!(ns[i], n as f64);
        assert_eq!(a[i], law_a(n), "A at n = {n}");
        assert_eq!(b[i], law_b(n), "B at n = {n}");
        assert_eq!(c[i], 1.0, "C at n = {n}");
    }
}

#[test]
fn coeffs_cheb_c1_forces_c_to_one_and_keeps_a_b() {
    let c1 = coeffs_text(&["--n-range", "1..300", "--coef", "cheb-c1"]);
    let ch = coeffs_text(&["--n-range", "1..300", "--coef", "cheb"]);
    let c = raw_numbers(&c1, "c");
    assert_eq!(c.len(), 300);
    assert!(c.iter().all(|&c| c == 1.0), "C is not exactly 1 everywhere");
    // A and B are the exact Chebyshev ones, as in `cheb`.
    assert_eq!(raw_numbers(&c1, "a"), raw_numbers(&ch, "a"));
    assert_eq!(raw_numbers(&c1, "b"), raw_numbers(&ch, "b"));
    // cheb's C differs from 1: the comparison above is not vacuous.
    assert!(raw_numbers(&ch, "c").iter().all(|&c| c != 1.0));
}

#[test]
fn coeffs_single_n_and_table() {
    let t = coeffs_json(&["--n", "7"]);
    assert_eq!(t.len(), 1);
    assert_eq!(t[0]["n"], 7);
    // The readable table: a header naming the columns, one row per n.
    let out = chebrdf()
        .args(["coeffs", "--n-range", "3..5"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4, "{text}");
    let header: Vec<&str> = lines[0].split_whitespace().collect();
    assert_eq!(
        header,
        ["n", "A", "B", "C", "x_end", "max_rel_err", "x_cut"]
    );
    for (i, l) in lines[1..].iter().enumerate() {
        let f: Vec<&str> = l.split_whitespace().collect();
        assert_eq!(f.len(), 7, "{l}");
        assert_eq!(f[0], (i + 3).to_string());
    }
}
