//! The progress bar of a long run (sim's samples, verify's exponents, sweep's points): one
//! look, `{bar:40} {pos}/{len} WHAT[, RATE], eta {eta}` on stderr, and hidden when not asked
//! for, so that piped or captured output never carries bar drawing.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar of `len` steps counting `what` (samples, exponents, points), with the rate per
/// second if `rate`; hidden unless `show` (the caller decides: a terminal, a flag, a size).
pub fn bar(show: bool, len: u64, what: &str, rate: bool) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(len);
    b.set_style(
        ProgressStyle::with_template(&template(what, rate)).expect("a well-formed template"),
    );
    b
}

fn template(what: &str, rate: bool) -> String {
    let rate = if rate { ", {per_sec}" } else { "" };
    format!("{{bar:40}} {{pos}}/{{len}} {what}{rate}, eta {{eta}}")
}

#[cfg(test)]
mod tests {
    #[test]
    fn templates_are_those_of_each_command() {
        use super::template;
        assert_eq!(
            template("samples", true),
            "{bar:40} {pos}/{len} samples, {per_sec}, eta {eta}"
        );
        assert_eq!(
            template("points", false),
            "{bar:40} {pos}/{len} points, eta {eta}"
        );
        assert_eq!(
            template("exponents", false),
            "{bar:40} {pos}/{len} exponents, eta {eta}"
        );
    }
}
