//! `params.vh`: the Verilog `localparam`s of a vector set, which the testbench passes on to
//! the unit's top (`brdf_unit` or `brdf_explog`): the codes of the modes, every signal's
//! format, the file layouts, the counts, and (pipelined or explog sets) the cuts and the
//! explog unit's tables (docs/vectors.md, "params.vh").

use super::layout::{PaperPart, expect_layout, in_x_format, seg_layout, stim_layout};
use super::set::Counts;
use crate::device::config::{ArgMode, FrontEnd, Micro};
use crate::device::design::Design;
use crate::device::units::{Back, Explog};
use crate::hw::fixed_point::{Format, Overflow};
use std::fmt::Write as _;

/// `params.vh`: `localparam`s to include inside a module (the testbench passes them on to
/// the unit's top). Every number the RTL needs, from the design's formats. Each unit's set
/// names only what that unit has: the front end, the ports and the vector files both units
/// share; the paper unit's modes, argument, angle constants, ROM and Horner names in a
/// paper set only; the explog unit's tables and signals ([`explog_params`]) in an explog
/// set only (docs/vectors.md lists both).
pub fn params_vh(d: &Design, counts: &Counts) -> String {
    let pp = PaperPart::of(d);
    let f = &d.fmt;
    let c = &d.cfg;
    let r = &c.rounding;
    let stim = stim_layout(d);
    let exp = expect_layout(d);
    let mut s = String::new();
    let mut p = |name: &str, v: i64, what: &str| {
        let _ = if what.is_empty() {
            writeln!(s, "localparam integer {name:<16} = {v:>10};")
        } else {
            writeln!(s, "localparam integer {name:<16} = {v:>10};  // {what}")
        };
    };
    if pp.is_some() {
        p("ARG_ANGLE", 0, "mode codes");
        p("ARG_COSINE", 1, "");
        p("ARG_CORE", 2, "");
    }
    p("MODEL_BLINN", 0, "front-end codes");
    p("MODEL_PHONG", 1, "");
    if pp.is_some() {
        p("MICRO_PARALLEL", 0, "micro-architecture codes");
        p("MICRO_SHARED", 1, "");
    }
    p("ROUND_TRUNC", 0, "rounding codes (Rounding::code)");
    p("ROUND_HALF_UP", 1, "");
    p("ROUND_HALF_EVEN", 2, "");
    p("OVF_SATURATE", 0, "overflow codes");
    p("OVF_WRAP", 1, "");
    let arg = match c.arg {
        ArgMode::Angle => 0,
        ArgMode::Cosine => 1,
        ArgMode::Core => 2,
    };
    let model = match c.model {
        FrontEnd::Blinn => 0,
        FrontEnd::Phong => 1,
    };
    let micro = match c.micro {
        Micro::Parallel => 0,
        Micro::Shared => 1,
    };
    if pp.is_some() {
        p("ARG", arg, c.arg.name());
    }
    p("MODEL", model, c.model.name());
    match &pp {
        Some(_) => {
            p("MICRO", micro, c.micro.name());
            p("N_MAX", c.n_max as i64, "largest exponent in the ROM");
        }
        None => p(
            "N_MAX",
            c.n_max as i64,
            "largest exponent (in_exp above it gives 0)",
        ),
    }
    p("W_N", d.w_n() as i64, "in_exp port width");
    if let Some(set) = &c.n_set {
        p(
            "N_WORDS",
            set.len() as i64,
            "ROM words: the exponent set's k",
        );
        p(
            "N_BASE",
            0,
            "in_exp carries the material index (word i at code i)",
        );
        for (i, n) in set.iter().enumerate() {
            p(
                &format!("N_SET_{i}"),
                *n as i64,
                &format!("exponent of index {i}"),
            );
        }
    }
    let x = in_x_format(d);
    let mut pf = |name: &str, x: &Format| {
        let _ = writeln!(
            s,
            "localparam integer W_{name:<14} = {:>10};  // {x}",
            x.width()
        );
        let _ = writeln!(s, "localparam integer F_{name:<14} = {:>10};", x.frac_bits);
    };
    pf("IN", &f.vin);
    pf("D", &f.d);
    match &pp {
        Some(pp) => {
            let q = &pp.fmt;
            for (name, x) in [("U", &q.u), ("S", &q.s), ("K", &q.k), ("Q", &q.q)] {
                pf(name, x);
            }
            pf("X", &x);
            for (name, x) in [
                ("XS", &q.xs),
                ("AB", &q.ab),
                ("C", &q.c),
                ("E", &q.e),
                ("T", &q.t),
                ("Y", &q.y),
            ] {
                pf(name, x);
            }
        }
        None => pf("X", &x),
    }
    pf("OUT", &f.out);
    let mut p = |name: &str, v: i64, what: &str| {
        let _ = if what.is_empty() {
            writeln!(s, "localparam integer {name:<16} = {v:>10};")
        } else {
            writeln!(s, "localparam integer {name:<16} = {v:>10};  // {what}")
        };
    };
    if let Some(pp) = &pp {
        p("C_SIGNED", pp.fmt.c.signed as i64, "ROM field C is signed");
        p(
            "REFLECTED",
            pp.reflected as i64,
            "Horner variable u = x_cut - x (cosine mode)",
        );
    }
    let points: &[(&str, _)] = match &pp {
        Some(_) => &[
            ("R_DOT", r.dot),
            ("R_REFLECT", r.reflect),
            ("R_SQRT", r.sqrt),
            ("R_POLY", r.poly),
            ("R_X", r.x),
            ("R_T", r.t),
            ("R_OUT", r.out),
        ],
        None => &[("R_DOT", r.dot), ("R_REFLECT", r.reflect), ("R_OUT", r.out)],
    };
    for (name, mode) in points {
        p(name, mode.code() as i64, mode.name());
    }
    p(
        "OVF",
        match c.overflow {
            Overflow::Saturate => 0,
            Overflow::Wrap => 1,
        },
        c.overflow.name(),
    );
    if let Some(pp) = &pp {
        p("K1", pp.k.0, "angle unit constant k1, format k");
        p("K2", pp.k.1, "angle unit constant k2, format k");
        p(
            "ROM_W",
            pp.rom.width as i64,
            "ROM word bits: a | b | c | e | x_cut",
        );
        p(
            "ROM_DIGITS",
            pp.rom.hex_digits as i64,
            "hex digits per rom.hex line",
        );
    }
    p("LATENCY", d.latency() as i64, "cycles from input to output");
    p(
        "INTERVAL",
        crate::hw::clock::initiation_interval(&d) as i64,
        "initiation interval",
    );
    p(
        "CYCLES",
        counts.cycles as i64,
        "lines of stim.hex and expect.hex",
    );
    p("SAMPLES", counts.samples as i64, "samples offered");
    p(
        "OUTPUTS",
        counts.outputs as i64,
        "outputs taken (flushed ones excluded)",
    );
    p("STIM_W", stim.width as i64, "stim.hex word bits");
    p(
        "STIM_DIGITS",
        stim.hex_digits as i64,
        "hex digits per stim.hex line",
    );
    p("EXPECT_W", exp.width as i64, "expect.hex word bits");
    p(
        "EXPECT_DIGITS",
        exp.hex_digits as i64,
        "hex digits per expect.hex line",
    );
    // Field positions; the testbench reads absent fields from position 0 and ignores them.
    for port in [
        "rst", "ce", "in_valid", "in_exp", "in_n_x", "in_n_y", "in_n_z", "in_h_x", "in_h_y",
        "in_h_z", "in_l_x", "in_l_y", "in_l_z", "in_v_x", "in_v_y", "in_v_z", "in_x",
    ] {
        let field = stim.field(port);
        let up = port.to_uppercase();
        p(
            &format!("HAS_{up}"),
            field.is_some() as i64,
            "field present in stim.hex",
        );
        p(
            &format!("POS_{up}"),
            field.map_or(0, |f| f.lsb) as i64,
            "its lsb in the stim word",
        );
    }
    for port in ["in_ready", "out_valid", "out"] {
        let f = exp.field(port).expect("expect field");
        p(
            &format!("POS_{}", port.to_uppercase()),
            f.lsb as i64,
            "its lsb in the expect word",
        );
    }
    if let Back::Explog(x) = &d.back {
        explog_params(d, x, &mut s);
    }
    if super::has_cuts(d) {
        cut_params(d, &mut s);
    }
    if c.n_set.is_some() {
        let _ = writeln!(
            s,
            "// An exponent set (n_set): the ROM holds N_WORDS words, in_exp is the material index."
        );
        let _ = writeln!(s, "`define CHEBRDF_NSET");
    }
    let mut head = format!(
        "// params.vh: the configuration of a chebrdf vector set (docs/vectors.md).\n\
         // Generated by chebrdf {} export; include it inside a module.\n\
         // {}\n",
        env!("CARGO_PKG_VERSION"),
        crate::device::describe::every_setting(d)
    );
    head.push_str(&s);
    head
}

/// The cuts' part of `params.vh` (docs/vectors.md, "Pipelined sets"): the define that
/// makes `tb_brdf` pass them on, and the `CUT_*` mask(s) and `DEPTH_*` of every stage the
/// unit can have (those this configuration does not have: 0 and 1). A paper set names
/// the explog unit's stages too, as it always has (its bytes stay as they were); an explog
/// set names the front end's and its own only.
fn cut_params(d: &Design, s: &mut String) {
    use crate::device::datapath::StageKind::{self, *};
    let _ = writeln!(
        s,
        "// The pipeline's cuts (target_mhz): registers inside the blocks (cost::cuts)."
    );
    let _ = writeln!(s, "`define CHEBRDF_CUTS");
    let all: &[StageKind] = match &d.back {
        Back::Paper(_) => &[
            Dot, DotLn, Reflect, DotVr, AngleRoot, AngleX, CosineT, Fetch, Horner1, Horner2,
            LogNorm, LogT, LogL, MulN, ExpT, ExpY,
        ],
        Back::Explog(_) => &[
            Dot, DotLn, Reflect, DotVr, LogNorm, LogT, LogL, MulN, ExpT, ExpY,
        ],
    };
    for &k in all {
        let cut = d
            .stages
            .iter()
            .position(|s| *s == k)
            .map(|i| d.cuts[i].clone())
            .unwrap_or_else(|| crate::cost::cuts::Cut::none(k.paths()));
        let up = k.name().to_uppercase();
        let mut p = |name: String, v: u64, what: &str| {
            let _ = writeln!(s, "localparam integer {name:<16} = {v:>10};  // {what}");
        };
        if k == AngleRoot {
            p(
                "CUT_SQRT".into(),
                cut.masks[0],
                "angle_root: square-root cuts",
            );
            p(
                "CUT_POLY".into(),
                cut.masks[1],
                "angle_root: polynomial cuts",
            );
        } else if !matches!(k, CosineT | Fetch | LogNorm) {
            p(
                format!("CUT_{up}"),
                cut.masks[0],
                "cuts of the stage's block",
            );
        }
        p(format!("DEPTH_{up}"), cut.depth as u64, "its registers");
    }
}

/// The explog unit's part of `params.vh` (docs/vectors.md, "Explog sets"): the define that
/// makes `tb_brdf` instantiate `brdf_explog`, the formats of its signals and tables, and the
/// rounding of its own points (the front end's, the ports' and the vector files' are above).
fn explog_params(d: &Design, x: &Explog, s: &mut String) {
    let f = &x.fmt;
    let r = &d.cfg.rounding;
    let _ = writeln!(
        s,
        "// The explog unit (unit = explog): tb_brdf instantiates brdf_explog."
    );
    let _ = writeln!(s, "`define CHEBRDF_EXPLOG");
    let mut p = |name: &str, v: i64, what: &str| {
        let _ = writeln!(s, "localparam integer {name:<16} = {v:>10};  // {what}");
    };
    let fields = |t: &crate::device::blocks::seg_table::SegLayout| {
        [t.seg_bits, t.fr, t.fc, t.w_a, t.w_b, t.w_c]
    };
    for (pre, t, file) in [
        ("LOG", &f.log, super::LOG_ROM_HEX),
        ("EXP", &f.exp, super::EXP_ROM_HEX),
    ] {
        let [seg_bits, fr, fc, w_a, w_b, w_c] = fields(t);
        let word = seg_layout(t);
        p(
            &format!("{pre}_SEG_BITS"),
            seg_bits as i64,
            &format!("{file}: 2^this segments"),
        );
        p(
            &format!("{pre}_SEGMENTS"),
            1i64 << seg_bits,
            &format!("lines of {file}"),
        );
        p(
            &format!("{pre}_FR"),
            fr as i64,
            "fraction bits of the Horner variable r",
        );
        p(
            &format!("{pre}_FC"),
            fc as i64,
            "the coefficients' grid: a, b, c have FC fraction bits (t: F_<pre>_T >= FC)",
        );
        p(
            &format!("{pre}_W_A"),
            w_a as i64,
            "stored width of a (two's complement)",
        );
        p(&format!("{pre}_W_B"), w_b as i64, "stored width of b");
        p(&format!("{pre}_W_C"), w_c as i64, "stored width of c");
        p(
            &format!("{pre}_ROM_W"),
            word.width as i64,
            &format!("{file} word bits: a | b | c"),
        );
        p(
            &format!("{pre}_ROM_DIGITS"),
            word.hex_digits as i64,
            &format!("hex digits per {file} line"),
        );
    }
    let mut pf = |name: &str, v: &Format, what: &str| {
        let _ = writeln!(
            s,
            "localparam integer W_{name:<14} = {:>10};  // {v} {what}",
            v.width()
        );
        let _ = writeln!(s, "localparam integer F_{name:<14} = {:>10};", v.frac_bits);
    };
    pf("LOG_K", &f.k, "normalising shift k: c = m 2^-k");
    pf("LOG_R", &f.r_log, "log Horner variable r (low bits of m)");
    pf("LOG_T", &f.log.t, "log Horner step 1, t = a r + b");
    pf("LOG_L", &f.log.y, "log Horner step 2, l = t r + c = log2 m");
    pf("L", &f.l, "L = l - k = log2 c");
    pf("P", &f.p, "P = n L, clamped at -(I_MAX + 1)");
    pf("EXP_R", &f.r_exp, "exp Horner variable r (low bits of P)");
    pf("EXP_T", &f.exp.t, "exp Horner step 1, t = a r + b");
    pf("EXP_E", &f.exp.y, "exp Horner step 2, e = t r + c = 2^f");
    pf("EXP_I", &f.i, "integer part I = -floor(P)");
    pf("EXP_Y", &f.y, "y = e 2^-I rounded, before the clamp");
    let mut p = |name: &str, v: i64, what: &str| {
        let _ = writeln!(s, "localparam integer {name:<16} = {v:>10};  // {what}");
    };
    p(
        "I_MAX",
        x.exp.i_max as i64,
        "largest I with a visible output: w_out + 1",
    );
    for (name, mode) in [("R_LOG", r.log), ("R_P", r.p), ("R_EXP", r.exp)] {
        p(name, mode.code() as i64, mode.name());
    }
}
