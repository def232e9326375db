//! The report's text: the method, cut and scene tables in Markdown, the verdict on the
//! paper's claims, and `report.md` itself.

use super::{BANDS, BandErr, CutRow, Options, Report, Row};
use crate::study::methods::{FULL, N_MAX};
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

/// The epicentre figure; for a device, bit-true and (in brackets) with float inputs through
/// its algorithm, which is the figure comparable with the float methods'.
fn epicentre(r: &Row) -> String {
    match &r.algorithm {
        Some(a) => format!("{:.4} ({:.4})", r.max_rel_epicentre, a.max_rel_epicentre),
        None => format!("{:.4}", r.max_rel_epicentre),
    }
}

/// The method table in Markdown.
pub fn method_table(rows: &[Row]) -> String {
    let mut t = String::from(
        "| method | max abs err (LSB) | worst at (n, gamma) | max rel err, epicentre (device: bit-true (float inputs)) | monotone | mul | add | div | sqrt | ROM bits | area (GE) | iCE40 LUT4 / BRAM | latency (cycles) | model speed (Msample/s) |\n\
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
            "| {} | {:.3} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2} |",
            r.name,
            r.max_abs_lsb,
            if r.max_abs_lsb > 0.0 {
                format!("{}, {:.2}°", r.worst_n, r.worst_gamma_deg)
            } else {
                "-".into()
            },
            epicentre(r),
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

/// The band columns' heading, `n 1-7 | n 8-63 | ...`.
fn band_heads() -> String {
    BANDS
        .iter()
        .map(|(lo, hi)| format!("n {lo}-{hi}"))
        .collect::<Vec<_>>()
        .join(" | ")
}

fn band_cells(b: &[BandErr]) -> String {
    b.iter()
        .map(|b| fmt_opt(b.max_abs_lsb, |v| format!("{v:.3}")))
        .collect::<Vec<_>>()
        .join(" | ")
}

/// The max error per band of n and overall, one row per method; device rows twice, bit-true
/// and with float inputs through the algorithm.
pub fn band_table(rows: &[Row]) -> String {
    let mut t = format!(
        "| method | {} | overall |\n|---|{}---:|\n",
        band_heads(),
        "---:|".repeat(BANDS.len())
    );
    for r in rows {
        let _ = writeln!(
            t,
            "| {} | {} | {:.3} |",
            r.name,
            band_cells(&r.bands),
            r.max_abs_lsb
        );
        if let Some(a) = &r.algorithm {
            let _ = writeln!(
                t,
                "| {} (float inputs) | {} | {:.3} |",
                r.name,
                band_cells(&a.bands),
                a.max_abs_lsb
            );
        }
    }
    t
}

/// A band of n and its most accurate methods, `(name, max error in LSB)`, best first.
pub type BandBest = ((u32, u32), Vec<(String, f64)>);

/// The most accurate methods of each band (the reference `pow` left out), best first.
pub fn best_per_band(rows: &[Row], count: usize) -> Vec<BandBest> {
    BANDS
        .iter()
        .enumerate()
        .map(|(k, &band)| {
            let mut v: Vec<(String, f64)> = rows
                .iter()
                .filter(|r| r.name != "pow")
                .filter_map(|r| r.bands[k].max_abs_lsb.map(|e| (r.name.clone(), e)))
                .collect();
            v.sort_by(|a, b| a.1.total_cmp(&b.1));
            v.truncate(count);
            (band, v)
        })
        .collect()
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
    let max_of = |c: &[CutRow], f: fn(&CutRow) -> f64| c.iter().map(f).fold(0.0, f64::max);
    let inside_cheb = max_of(&r.cut_cheb, |c| c.max_inside_lsb);
    let rel_cheb = max_of(&r.cut_cheb, |c| c.max_rel_inside);
    let rel = max_of(&r.cut, |c| c.max_rel_inside);
    // The level at the cut: nearly constant for n >= 8, lower at the smallest n.
    let big: Vec<f64> = r
        .cut
        .iter()
        .filter(|c| c.n >= 8)
        .map(|c| c.ideal_at_cut_lsb / FULL)
        .collect();
    let (big_lo, big_hi) = big
        .iter()
        .fold((f64::INFINITY, 0f64), |(a, b), &v| (a.min(v), b.max(v)));
    let small: Vec<String> = r
        .cut
        .iter()
        .filter(|c| c.n < 8)
        .map(|c| format!("{:.2} at n = {}", c.ideal_at_cut_lsb / FULL, c.n))
        .collect();
    let mut t = String::new();
    let _ = writeln!(
        t,
        "**No, not over the whole highlight.** Inside the fit interval `[0, b(n)]` the plain Chebyshev fit \
         (`cheb`) stays within its 2 % relative tolerance (at most {:.1} %, {inside_cheb:.1} LSB of an 8-bit \
         output); the default `cheb-c1`, the same A and B with C forced to 1 (the paper's exact peak), \
         reaches {:.1} % there ({inside:.1} LSB) (n in the cut table). But `b(n)` is not where the \
         highlight ends: past it the parabola keeps falling, crosses zero at the cut while `cos^n` is still \
         {:.2} to {:.2} of full scale for n >= 8 (about {:.0} LSB; {}), and the device outputs 0 from there on. \
         The worst error over the whole highlight is {whole:.1} LSB for the algorithm and {:.1} LSB for the \
         bit-true device on the highlight workload.",
        100.0 * rel_cheb,
        100.0 * rel,
        big_lo,
        big_hi,
        big_hi * FULL,
        if small.is_empty() {
            "smaller n not in the table".to_string()
        } else {
            format!("lower at small n: {}", small.join(", "))
        },
        dev.map_or(f64::NAN, |d| d.max_abs_lsb),
    );
    if let Some((d, a)) = dev.and_then(|d| d.algorithm.as_ref().map(|a| (d, a))) {
        let _ = writeln!(
            t,
            "\nAt the epicentre (`cos^n >= 0.5`) the default device is {:.2} % off bit-true on the highlight \
             workload and {:.2} % with float inputs through its algorithm (the figure comparable with the \
             float methods, which get an exact cosine).",
            100.0 * d.max_rel_epicentre,
            100.0 * a.max_rel_epicentre
        );
    }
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
    let clock = match r.options.target_mhz {
        Some(f) => format!(", pipelined to {f} MHz (`--target-mhz`)"),
        None => String::new(),
    };
    let mut t = format!(
        "Each unit at its default configuration{clock}, the whole unit (dot product included): error \
         on the highlight workload below, monotone on the plane sweep, area, latency and clock from the \
         design-level estimate on the iCE40 {} (synthesised figures: docs/results.md, `chebrdf synth \
         --unit ...`), model speed of the bit-true reference model, one thread.\n\n\
         | unit | max abs err (LSB) | correctly rounded | monotone | cells (LUT4 + carry + DFF) | BRAM | GE | latency (cycles) | Fmax (MHz) | model speed (Msample/s) |\n\
         |---|---:|---:|---|---:|---:|---:|---:|---:|---:|\n",
        r.options.part.name().to_uppercase()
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
    let _ = writeln!(
        t,
        "### Error by band of n\n\nMax abs error (LSB) over the exponents of each band of the workload: a \
         single max over all n hides what a method is for.\n\n{}",
        band_table(&r.rows)
    );
    for ((lo, hi), best) in best_per_band(&r.rows, 3) {
        let names: Vec<String> = best
            .iter()
            .map(|(name, e)| format!("`{name}` ({e:.3} LSB)"))
            .collect();
        let _ = writeln!(t, "* best for n {lo}-{hi}: {}", names.join(", then "));
    }
    let _ = writeln!(t);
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
         Area against max error with the Pareto front. `{}`\n\n\
         ![error by band of n](error_by_band.png)\n\n\
         Max error per band of n, every method (devices bit-true). `{}`\n",
        o.command, r.widths_rejected, o.command, o.command, o.command
    );
    t
}
