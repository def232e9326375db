//! `params.vh`: the Verilog `localparam`s of a vector set, which the testbench passes on to
//! the unit's top (`brdf_unit` or `brdf_explog`): the codes of the modes, every signal's
//! format, the file layouts, the counts, and (pipelined or explog sets) the cuts and the
//! explog unit's tables (docs/vectors.md, "params.vh").

use super::layout::{PaperPart, expect_layout, in_x_format, seg_layout, stim_layout};
use super::set::Counts;
use crate::device::config::{ArgMode, FrontEnd, Micro, Place, Point, Unit};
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
    let mut s = Vh::default();
    if pp.is_some() {
        s.int("ARG_ANGLE", 0, "mode codes");
        s.int("ARG_COSINE", 1, "");
        s.int("ARG_CORE", 2, "");
    }
    s.int("MODEL_BLINN", 0, "front-end codes");
    s.int("MODEL_PHONG", 1, "");
    if pp.is_some() {
        s.int("MICRO_PARALLEL", 0, "micro-architecture codes");
        s.int("MICRO_SHARED", 1, "");
    }
    s.int("ROUND_TRUNC", 0, "rounding codes (Rounding::code)");
    s.int("ROUND_HALF_UP", 1, "");
    s.int("ROUND_HALF_EVEN", 2, "");
    s.int("OVF_SATURATE", 0, "overflow codes");
    s.int("OVF_WRAP", 1, "");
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
        s.int("ARG", arg, c.arg.name());
    }
    s.int("MODEL", model, c.model.name());
    match &pp {
        Some(_) => {
            s.int("MICRO", micro, c.micro.name());
            s.int("N_MAX", c.n_max as i64, "largest exponent in the ROM");
        }
        None => s.int(
            "N_MAX",
            c.n_max as i64,
            "largest exponent (in_exp above it gives 0)",
        ),
    }
    s.int("W_N", d.w_n() as i64, "in_exp port width");
    if let Some(set) = &c.n_set {
        s.int(
            "N_WORDS",
            set.len() as i64,
            "ROM words: the exponent set's k",
        );
        s.int(
            "N_BASE",
            0,
            "in_exp carries the material index (word i at code i)",
        );
        for (i, n) in set.iter().enumerate() {
            s.int(
                &format!("N_SET_{i}"),
                *n as i64,
                &format!("exponent of index {i}"),
            );
        }
    }
    let x = in_x_format(d);
    s.fmt("IN", &f.vin, "");
    s.fmt("D", &f.d, "");
    match &pp {
        Some(pp) => {
            let q = &pp.fmt;
            for (name, x) in [("U", &q.u), ("S", &q.s), ("K", &q.k), ("Q", &q.q)] {
                s.fmt(name, x, "");
            }
            s.fmt("X", &x, "");
            for (name, x) in [
                ("XS", &q.xs),
                ("AB", &q.ab),
                ("C", &q.c),
                ("E", &q.e),
                ("T", &q.t),
                ("Y", &q.y),
            ] {
                s.fmt(name, x, "");
            }
        }
        None => s.fmt("X", &x, ""),
    }
    s.fmt("OUT", &f.out, "");
    if let Some(pp) = &pp {
        s.int("C_SIGNED", pp.fmt.c.signed as i64, "ROM field C is signed");
        s.int(
            "REFLECTED",
            pp.reflected as i64,
            "Horner variable u = x_cut - x (cosine mode)",
        );
    }
    // The unit's points, in its order; the explog unit's own come with its section.
    for pt in Point::of(c.unit) {
        let here = match pt.place() {
            Place::Front | Place::Output | Place::In(Unit::Paper) => true,
            Place::In(Unit::Explog) => false,
        };
        if here {
            let mode = r.get(pt);
            s.int(&round_name(pt), mode.code() as i64, mode.name());
        }
    }
    s.int(
        "OVF",
        match c.overflow {
            Overflow::Saturate => 0,
            Overflow::Wrap => 1,
        },
        c.overflow.name(),
    );
    if let Some(pp) = &pp {
        s.int("K1", pp.k.0, "angle unit constant k1, format k");
        s.int("K2", pp.k.1, "angle unit constant k2, format k");
        s.int(
            "ROM_W",
            pp.rom.width as i64,
            "ROM word bits: a | b | c | e | x_cut",
        );
        s.int(
            "ROM_DIGITS",
            pp.rom.hex_digits as i64,
            "hex digits per rom.hex line",
        );
    }
    s.int("LATENCY", d.latency() as i64, "cycles from input to output");
    s.int(
        "INTERVAL",
        crate::hw::clock::initiation_interval(&d) as i64,
        "initiation interval",
    );
    s.int(
        "CYCLES",
        counts.cycles as i64,
        "lines of stim.hex and expect.hex",
    );
    s.int("SAMPLES", counts.samples as i64, "samples offered");
    s.int(
        "OUTPUTS",
        counts.outputs as i64,
        "outputs taken (flushed ones excluded)",
    );
    s.int("STIM_W", stim.width as i64, "stim.hex word bits");
    s.int(
        "STIM_DIGITS",
        stim.hex_digits as i64,
        "hex digits per stim.hex line",
    );
    s.int("EXPECT_W", exp.width as i64, "expect.hex word bits");
    s.int(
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
        s.int(
            &format!("HAS_{up}"),
            field.is_some() as i64,
            "field present in stim.hex",
        );
        s.int(
            &format!("POS_{up}"),
            field.map_or(0, |f| f.lsb) as i64,
            "its lsb in the stim word",
        );
    }
    for port in ["in_ready", "out_valid", "out"] {
        let f = exp.field(port).expect("expect field");
        s.int(
            &format!("POS_{}", port.to_uppercase()),
            f.lsb as i64,
            "its lsb in the expect word",
        );
    }
    match &d.back {
        Back::Paper(_) => {}
        Back::Explog(x) => explog_params(d, x, &mut s),
    }
    if super::has_cuts(d) {
        cut_params(d, &mut s);
    }
    if c.dot_form == crate::device::config::DotForm::Distance {
        // Only then: the bytes of every product-form set stay as they were.
        let _ = writeln!(
            s,
            "// The dot product's distance form (dot_form = distance): 1 - |N - H|^2 / 2."
        );
        let _ = writeln!(s, "`define CHEBRDF_DOT_FORM");
        let _ = writeln!(
            s,
            "localparam integer {:<16} = {:>10};  // 0: N . H, 1: 1 - |N - H|^2 / 2",
            "DOT_FORM", 1
        );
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
    head.push_str(&s.0);
    head
}

/// The cuts' part of `params.vh` (docs/vectors.md, "Pipelined sets"): the define that
/// makes `tb_brdf` pass them on, and the `CUT_*` mask(s) and `DEPTH_*` of every stage the
/// unit can have (those this configuration does not have: 0 and 1). A paper set names
/// the explog unit's stages too, as it always has (its bytes stay as they were); an explog
/// set names the front end's and its own only.
fn cut_params(d: &Design, s: &mut Vh) {
    use crate::device::datapath::{Owner, STAGES};
    let _ = writeln!(
        s,
        "// The pipeline's cuts (target_mhz): registers inside the blocks (cost::cuts)."
    );
    let _ = writeln!(s, "`define CHEBRDF_CUTS");
    // The stages a unit's set names: a paper set every stage (so its bytes stay as they
    // were when the explog unit came), an explog set the front end's and its own.
    let named = |o: Owner| match d.back {
        Back::Paper(_) => true,
        Back::Explog(_) => matches!(o, Owner::Front | Owner::Explog),
    };
    for info in STAGES.iter().filter(|i| named(i.owner)) {
        let k = info.kind;
        let (cut, masks) = match d.stages.iter().position(|s| *s == k) {
            Some(i) => (d.cuts[i].clone(), d.rtl_masks(i)),
            None => {
                let c = crate::cost::cuts::Cut::none(k.paths());
                let m = c.masks.clone();
                (c, m)
            }
        };
        // A stage whose masks came after pipelined sets were published names them only
        // when set (behind its define), so that those sets keep their bytes.
        let named = !info.masks_when_set || masks.iter().any(|&m| m != 0);
        if named && info.masks_when_set {
            let _ = writeln!(s, "`define CHEBRDF_CUT_{}", k.name().to_uppercase());
        }
        for (&(name, what), &mask) in info.cut_masks.iter().zip(&masks) {
            if named {
                s.int(name, mask, what);
            }
        }
        let up = k.name().to_uppercase();
        s.int(&format!("DEPTH_{up}"), cut.depth as u64, "its registers");
    }
}

/// The explog unit's part of `params.vh` (docs/vectors.md, "Explog sets"): the define that
/// makes `tb_brdf` instantiate `brdf_explog`, the formats of its signals and tables, and the
/// rounding of its own points (the front end's, the ports' and the vector files' are above).
fn explog_params(d: &Design, x: &Explog, s: &mut Vh) {
    let f = &x.fmt;
    let r = &d.cfg.rounding;
    let _ = writeln!(
        s,
        "// The explog unit (unit = explog): tb_brdf instantiates brdf_explog."
    );
    let _ = writeln!(s, "`define CHEBRDF_EXPLOG");
    let fields = |t: &crate::device::blocks::seg_table::SegLayout| {
        [t.seg_bits, t.fr, t.fc, t.w_a, t.w_b, t.w_c]
    };
    for (pre, t, file) in [
        ("LOG", &f.log, super::LOG_ROM_HEX),
        ("EXP", &f.exp, super::EXP_ROM_HEX),
    ] {
        let [seg_bits, fr, fc, w_a, w_b, w_c] = fields(t);
        let word = seg_layout(t);
        s.int(
            &format!("{pre}_SEG_BITS"),
            seg_bits as i64,
            &format!("{file}: 2^this segments"),
        );
        s.int(
            &format!("{pre}_SEGMENTS"),
            1i64 << seg_bits,
            &format!("lines of {file}"),
        );
        s.int(
            &format!("{pre}_FR"),
            fr as i64,
            "fraction bits of the Horner variable r",
        );
        s.int(
            &format!("{pre}_FC"),
            fc as i64,
            "the coefficients' grid: a, b, c have FC fraction bits (t: F_<pre>_T >= FC)",
        );
        s.int(
            &format!("{pre}_W_A"),
            w_a as i64,
            "stored width of a (two's complement)",
        );
        s.int(&format!("{pre}_W_B"), w_b as i64, "stored width of b");
        s.int(&format!("{pre}_W_C"), w_c as i64, "stored width of c");
        s.int(
            &format!("{pre}_ROM_W"),
            word.width as i64,
            &format!("{file} word bits: a | b | c"),
        );
        s.int(
            &format!("{pre}_ROM_DIGITS"),
            word.hex_digits as i64,
            &format!("hex digits per {file} line"),
        );
    }
    s.fmt("LOG_K", &f.k, "normalising shift k: c = m 2^-k");
    s.fmt("LOG_R", &f.r_log, "log Horner variable r (low bits of m)");
    s.fmt("LOG_T", &f.log.t, "log Horner step 1, t = a r + b");
    s.fmt("LOG_L", &f.log.y, "log Horner step 2, l = t r + c = log2 m");
    s.fmt("L", &f.l, "L = l - k = log2 c");
    s.fmt("P", &f.p, "P = n L, clamped at -(I_MAX + 1)");
    s.fmt("EXP_R", &f.r_exp, "exp Horner variable r (low bits of P)");
    s.fmt("EXP_T", &f.exp.t, "exp Horner step 1, t = a r + b");
    s.fmt("EXP_E", &f.exp.y, "exp Horner step 2, e = t r + c = 2^f");
    s.fmt("EXP_I", &f.i, "integer part I = -floor(P)");
    s.fmt("EXP_Y", &f.y, "y = e 2^-I rounded, before the clamp");
    s.int(
        "I_MAX",
        x.exp.i_max as i64,
        "largest I with a visible output: w_out + 1",
    );
    for pt in Point::of(Unit::Explog) {
        if pt.place() == Place::In(Unit::Explog) {
            let mode = r.get(pt);
            s.int(&round_name(pt), mode.code() as i64, mode.name());
        }
    }
}

/// The unit of a set from its `params.vh` text, as `tb_brdf.v` reads it: the explog unit's
/// define picks `brdf_explog`, and without a unit's define the top is the paper unit's
/// (a new unit's define goes here as it goes in the testbench's `ifdef`).
pub fn unit_of_params(text: &str) -> Unit {
    if text.contains("`define CHEBRDF_EXPLOG") {
        Unit::Explog
    } else {
        Unit::Paper
    }
}

/// The `params.vh` name of a point's rounding code (`R_SQRT`), the RTL parameter's.
fn round_name(p: Point) -> String {
    format!("R_{}", p.name().to_uppercase())
}

/// The text of a `params.vh` being written, a line per call.
#[derive(Default)]
struct Vh(String);

impl Vh {
    /// `localparam integer NAME = V;`, then `// what` unless it is empty.
    fn int(&mut self, name: &str, v: impl std::fmt::Display, what: &str) {
        let _ = if what.is_empty() {
            writeln!(self, "localparam integer {name:<16} = {v:>10};")
        } else {
            writeln!(self, "localparam integer {name:<16} = {v:>10};  // {what}")
        };
    }

    /// `W_<name>` and `F_<name>`: the width and fraction bits of a format, the width's
    /// line commented with the format and `what`.
    fn fmt(&mut self, name: &str, f: &Format, what: &str) {
        let w = f.width();
        let _ = if what.is_empty() {
            writeln!(self, "localparam integer W_{name:<14} = {w:>10};  // {f}")
        } else {
            writeln!(
                self,
                "localparam integer W_{name:<14} = {w:>10};  // {f} {what}"
            )
        };
        let _ = writeln!(
            self,
            "localparam integer F_{name:<14} = {:>10};",
            f.frac_bits
        );
    }
}

impl std::fmt::Write for Vh {
    fn write_str(&mut self, text: &str) -> std::fmt::Result {
        self.0.push_str(text);
        Ok(())
    }
}
