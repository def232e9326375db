//! The check of one input field, as an inputs CSV row's fields are checked: finite, a
//! vector component in `[-2, 2)`, an angle in `[0, 2)`, an exponent in `1..=n_max` or in the
//! n set (with `--out-of-range-n`, any code of the `in_exp` port). Apart from `csv.rs` because
//! the bindings (`interop`) check float arrays with the same rules, so that they refuse what
//! the CLI refuses, and `hard.rs` reads the port's range from here.

pub(super) fn parse_finite(field: &str) -> std::result::Result<f64, String> {
    // Rust's parser accepts "nan" and "inf": they parse, and are then rejected by name.
    match field.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("`{field}` is not finite")),
        Err(_) if field.is_empty() => Err("empty field is not a number".into()),
        Err(_) => Err(format!("`{field}` is not a number")),
    }
}

/// Checks one value of column `col` (`n`, `x` or a vector component) as an inputs row's
/// field is checked; the error is the text after the field (`is outside [-2, 2]`). The
/// bindings (`interop`) check float arrays with it, so that they refuse what the CLI refuses.
pub fn check_field(
    col: &str,
    v: f64,
    n_max: u32,
    n_set: Option<&[u32]>,
    any_n: bool,
) -> std::result::Result<(), String> {
    if !v.is_finite() {
        return Err("is not finite".into());
    }
    match col {
        "n" => match n_set {
            Some(set) => check_exp_in_set(v, set, any_n),
            None => check_exp(v, n_max, any_n),
        },
        "x" => check_range(v, 0.0, 2.0, true, " radians"),
        _ => check_range(v, -2.0, 2.0, true, ""),
    }
}

fn check_exp(v: f64, n_max: u32, any_n: bool) -> std::result::Result<(), String> {
    if v.fract() != 0.0 {
        return Err("is not an integer (the exponent n must be)".into());
    }
    if any_n {
        let port = port_max(n_max);
        if v < 0.0 || v > port as f64 {
            return Err(format!("is outside 0..={port} (the in_exp port)"));
        }
    } else if v < 1.0 || v > n_max as f64 {
        return Err(format!(
            "is outside 1..={n_max} (n_max; --out-of-range-n takes 0 and the port's other codes)"
        ));
    }
    Ok(())
}

fn check_exp_in_set(v: f64, set: &[u32], any_n: bool) -> std::result::Result<(), String> {
    if v.fract() != 0.0 {
        return Err("is not an integer (the exponent n must be)".into());
    }
    if v >= 0.0 && v <= u32::MAX as f64 && set.contains(&(v as u32)) {
        return Ok(());
    }
    let list = set
        .iter()
        .map(|n| n.to_string())
        .collect::<Vec<_>>()
        .join(",");
    let k = set.len();
    let full = 1usize << crate::device::config::index_bits(k) == k;
    if any_n && !full && (0.0..=u32::MAX as f64).contains(&v) {
        return Ok(());
    }
    if any_n {
        Err(format!(
            "is not in the n set {list}, and its {k} exponents fill every in_exp code: the port has no out-of-range index"
        ))
    } else {
        Err(format!(
            "is not in the n set {list} (--n-set; --out-of-range-n sends it as index {k}, past the set)"
        ))
    }
}

/// The largest code of the `in_exp` port for `n_max`: `2^bits(n_max) - 1`.
pub(super) fn port_max(n_max: u32) -> u32 {
    let bits = crate::device::config::bits_for(n_max as u64);
    ((1u64 << bits) - 1) as u32
}

fn check_range(
    v: f64,
    lo: f64,
    hi: f64,
    open: bool,
    unit: &str,
) -> std::result::Result<(), String> {
    let above = if open { v >= hi } else { v > hi };
    if v < lo || above {
        let close = if open { ')' } else { ']' };
        return Err(format!("is outside [{lo}, {hi}{close}{unit}"));
    }
    Ok(())
}
