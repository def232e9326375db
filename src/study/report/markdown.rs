//! The report's text: the method, cut and scene tables in Markdown, the verdict on the
//! paper's claims, and `report.md` itself.

use super::{CutRow, Options, Report, Row};
use crate::study::methods::N_MAX;
use crate::study::render;
use std::fmt::Write as _;

pub(super) fn workload_text(o: &Options, samples: usize) -> String {
    let ns = if o.ns.len() == N_MAX as usize {
        format!("every n in 1..={N_MAX}")
    } else {
        format!("n in {:?}", o.ns)
    };
    format!(
        "highlight workload: {ns}, {} + {} Blinn samples each (gamma over [0, min(90 deg, 6/sqrt(n))] and over [0, 90 deg]), seed {}: {samples} samples",
        o.near, o.far, o.seed
    )
}

fn fmt_opt<T>(v: Option<T>, f: impl Fn(T) -> String) -> String {
    v.map_or("-".into(), f)
}

/// The method table in Markdown.
pub fn method_table(rows: &[Row]) -> String {
    let mut t = String::from(
        "| method | max abs err (LSB) | worst at (n, gamma) | max rel err, epicentre | monotone | mul | add | div | sqrt | ROM bits | area (GE) | iCE40 LUT4 / BRAM | latency (cycles) | model speed (Msample/s) |\n\
         |---|---:|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let mono = if r.max_rise_lsb <= 1e-9 {
            "yes".to_string()
        } else {
            format!("no (rises {:.2} LSB)", r.max_rise_lsb)
        };
        let hw = r.estimate.is_some();
        let cnt = |v: usize| if hw { v.to_string() } else { "-".into() };
        let _ = writeln!(
            t,
            "| {} | {:.3} | {} | {:.4} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} |",
            r.name,
            r.max_abs_lsb,
            if r.max_abs_lsb > 0.0 {
                format!("{}, {:.2}°", r.worst_n, r.worst_gamma_deg)
            } else {
                "-".into()
            },
            r.max_rel_epicentre,
            mono,
            cnt(r.multipliers),
            cnt(r.adders),
            cnt(r.dividers),
            cnt(r.square_roots),
            if hw {
                r.rom_bits.to_string()
            } else {
                "-".into()
            },
            fmt_opt(r.estimate, |e| format!("{:.0}", e.cost.ge)),
            fmt_opt(r.estimate, |e| format!(
                "{:.0} / {:.0}",
                e.cost.lut4, e.cost.bram
            )),
            fmt_opt(r.estimate, |e| e.latency_cycles.to_string()),
            r.model_samples_per_s / 1e6,
        );
    }
    t
}

/// The device's cut in Markdown.
pub fn cut_table(rows: &[CutRow]) -> String {
    let mut t = String::from(
        "| n | b(n) | cut | 255 cos^n at the cut | max err in [0, b(n)] | max err, whole highlight | device > 1 LSB off: first and last angle |\n\
         |---:|---:|---:|---:|---:|---:|---|\n",
    );
    for c in rows {
        let band = match (c.over_1lsb_from_deg, c.over_1lsb_to_deg) {
            (Some(a), Some(b)) => format!("{a:.2}°, {b:.2}°"),
            _ => "nowhere".into(),
        };
        let _ = writeln!(
            t,
            "| {} | {:.2}° | {:.2}° | {:.1} LSB | {:.2} LSB | {:.1} LSB | {} |",
            c.n,
            c.fit_end_deg,
            c.cut_deg,
            c.ideal_at_cut_lsb,
            c.max_inside_lsb,
            c.max_whole_lsb,
            band
        );
    }
    t
}

/// The scene's pixel counts in Markdown.
pub fn scene_table(s: &[render::Summary]) -> String {
    let mut t = String::from(
        "| n | object pixels | highlight pixels (ideal >= 0.5 LSB) | max diff (LSB) | pixels > 1 LSB off | cut while visible (ideal >= 1 LSB, device 0) | CIEDE2000 max / mean | pixels with dE00 > 1 |\n\
         |---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for x in s {
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} ({:.1} %) | {} | {:.1} / {:.3} | {:.1} % |",
            x.n,
            x.pixels,
            x.highlight_pixels,
            x.image_max_abs_lsb,
            x.image_pixels_over_1lsb,
            100.0 * x.image_share_over_1lsb,
            x.cut_while_visible_pixels,
            x.ciede2000_max,
            x.ciede2000_mean,
            100.0 * x.ciede2000_share_over_1
        );
    }
    t
}

/// The verdict on the paper's claim, with the numbers.
pub fn verdict(r: &Report) -> String {
    let dev = r.rows.iter().find(|x| x.name == "device-angle-cheb-c1");
    let inside = r.cut.iter().map(|c| c.max_inside_lsb).fold(0.0, f64::max);
    let whole = r.cut.iter().map(|c| c.max_whole_lsb).fold(0.0, f64::max);
    let mut t = String::new();
    let _ = writeln!(
        t,
        "**No, not over the whole highlight.** Inside the fit interval `[0, b(n)]` the paper's quadratic \
         stays within its 2 % relative tolerance, which is at most {inside:.1} LSB of an 8-bit output \
         (n in the cut table). But `b(n)` is not where the highlight ends: past it the parabola keeps \
         falling, crosses zero at the cut while `cos^n` is still about {:.0} LSB (0.23 of full scale), and the \
         device outputs 0 from there on. The worst error over the whole highlight is {whole:.1} LSB for the \
         algorithm and {:.1} LSB for the bit-true device on the highlight workload.",
        r.cut.iter().map(|c| c.ideal_at_cut_lsb).fold(0.0, f64::max),
        dev.map_or(f64::NAN, |d| d.max_abs_lsb),
    );
    if let (Some(a), Some(b)) = (r.scene.first(), r.scene.last()) {
        let _ = writeln!(
            t,
            "\nIn the sphere scene ({} px square, orthographic, light at 35° off the view axis) \
             the cut shows as a hard-edged ring: at n = {} it leaves {} of {} object pixels more than 1 LSB off \
             (max {} LSB, CIEDE2000 up to {:.1}, where 1 is one just-noticeable difference), at n = {} still {} pixels \
             (max {} LSB, CIEDE2000 up to {:.1}). A difference of 20 in CIEDE2000 is plainly visible.",
            r.options.scene_size,
            a.n,
            a.image_pixels_over_1lsb,
            a.pixels,
            a.image_max_abs_lsb,
            a.ciede2000_max,
            b.n,
            b.image_pixels_over_1lsb,
            b.image_max_abs_lsb,
            b.ciede2000_max
        );
    }
    t
}

/// The side-by-side table of the two units, with the renders and which to build.
pub fn units_table(r: &Report) -> String {
    let mut t = String::from(
        "Each unit at its default configuration, the whole unit (dot product included): error on the \
         highlight workload below, monotone on the plane sweep, area, latency and clock from the design-level \
         estimate on the iCE40 HX8K (synthesised figures: docs/results.md, `chebrdf synth --unit ...`), model \
         speed of the bit-true reference model, one thread.\n\n\
         | unit | max abs err (LSB) | correctly rounded | monotone | cells (LUT4 + carry + DFF) | BRAM | GE | latency (cycles) | Fmax (MHz) | model speed (Msample/s) |\n\
         |---|---:|---:|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for u in &r.units {
        let _ = writeln!(
            t,
            "| {} | {:.3} | {:.2} % | {} | {} | {} | {:.0} | {} | {:.1} | {:.2} |",
            u.unit,
            u.max_abs_lsb,
            100.0 * u.correctly_rounded,
            if u.max_rise_lsb == 0.0 { "yes" } else { "no" },
            u.cells,
            u.bram,
            u.ge,
            u.latency_cycles,
            u.fmax_mhz,
            u.model_samples_per_s / 1e6
        );
    }
    let _ = writeln!(
        t,
        "\nThe sphere scene through the explog unit (the paper unit's is below):\n\n{}\n\
         ![sphere strip, explog unit: ideal, device, difference](sphere_strip_explog.png)\n\n\
         Which to build: the explog unit wherever the output is seen (it stays within 1 LSB of `cos^n` \
         over the whole highlight, for every n, with no per-n table); the paper unit only where a \
         specular term tens of LSB off at the highlight's edge is acceptable, since it is no smaller.\n",
        scene_table(&r.explog_scene)
    );
    t
}

/// `report.md`.
pub fn markdown(r: &Report) -> String {
    let o = &r.options;
    let mut t = String::new();
    let _ = writeln!(t, "# chebrdf report\n");
    let _ = writeln!(
        t,
        "Regenerate: `{}` ({:.0} s on this machine). Workload of the method table: {}. \
         Errors are `|output - 255 cos^n|` in 8-bit LSB, `cos^n` of the float vectors; the device rows are \
         bit-true (default widths: w_in 20, w_d 24, w_x 16 angle / 22 cosine, w_coef 16, w_out 8).\n",
        o.command,
        r.elapsed_s,
        workload_text(o, r.samples)
    );
    let _ = writeln!(t, "## The two units side by side\n\n{}", units_table(r));
    let _ = writeln!(t, "## Is there a visual difference?\n\n{}", verdict(r));
    let _ = writeln!(
        t,
        "### Where the device's error is (default device: angle, cheb-c1)\n"
    );
    let _ = writeln!(
        t,
        "Algorithm-level figures (unquantised coefficients, exact arccos) from the coefficient table; the \
         band is the bit-true device on the plane sweep.\n\n{}",
        cut_table(&r.cut)
    );
    let _ = writeln!(
        t,
        "### The sphere scene\n\nSphere, {} px, default device, Blinn, `ks = 1`; reference = ideal `cos^n`. \
         Regenerate the images: `chebrdf render --scene sphere --n 8,32,128,512 --out DIR`.\n\n{}\n\
         ![sphere strip: ideal, device, difference](sphere_strip.png)\n",
        o.scene_size,
        scene_table(&r.scene)
    );
    let _ = writeln!(
        t,
        "## Methods\n\nEvery method on the highlight workload. Float models are unquantised (their hardware \
         adds up to 0.5 LSB of output rounding); tables store rounded entries. Monotone: output non-increasing \
         in the angle on the plane sweep ({} + {} angles per n, every n of the workload). Areas: the cost \
         model's primitives at nominal 16-bit widths (device rows: the design-level estimate), the common N.H \
         dot product left out, pipelined to {:.1} ns of logic per cycle (40 MHz on the iCE40 HX8K). Model \
         speed: samples per second of the software model, one thread, the fastest of 3 runs over the first 100 000 samples of the workload.\n\n{}",
        o.sweep,
        o.sweep / 4,
        r.period_ns,
        method_table(&r.rows)
    );
    let _ = writeln!(t, "Notes:\n");
    for row in &r.rows {
        let _ = writeln!(t, "* `{}`: {}", row.name, row.note);
    }
    let _ = writeln!(
        t,
        "\n## Figures\n\n\
         ![error against angle](error_vs_angle.png)\n\n\
         Error against angle: plane sweep, n = 8, 32, 128, 512, both argument modes (cheb-c1). `{}`\n\n\
         ![error against width](error_vs_width.png)\n\n\
         Error against width: bit-true, one width at a time from the defaults, {} rejected configurations \
         left out (a width too narrow for a format). `{}`\n\n\
         ![area against error](area_vs_error.png)\n\n\
         Area against max error with the Pareto front. `{}`\n",
        o.command, r.widths_rejected, o.command, o.command
    );
    t
}
