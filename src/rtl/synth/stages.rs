//! The per-stage wrappers of `synth --per-stage`: one Verilog top per pipeline stage of the
//! paper unit, generated from the design's stage list, so that nextpnr places and routes
//! each stage alone when the whole unit does not fit the part.
//!
//! ```text
//!   synth_top:  sin --> sh (shift register, every input of the stage) --+
//!               stage_unit (keep_hierarchy): [block(s) of the stage] --> |q| (its register)
//!               sout <= ^q
//! ```
//!
//! Each stage's blocks are instantiated as `rtl_model/brdf_unit.v` instantiates them, with
//! the same parameters, their inputs from the shift register (registers, as the stage
//! register before them is in the unit), their outputs and the fields the stage carries
//! along loaded into `q` on an enable (SB_DFFE, as the unit's data registers). `horner1`
//! includes the coefficient ROM (`brdf_coeff_rom`, the set's rom.hex): its path starts at
//! the block RAM's output, and the read's clock-to-out is on it. What a stage alone leaves
//! out: the routing between stages (the unit's nets that cross from one stage's placement
//! to the next) and the congestion of the whole placement.
//!
//! Every block instance is written by [`instance`], the one place where the cut
//! parameters of pipelined blocks (`.clk(clk), .en(1'b1), .CUT_*(..)`) are to be passed.

use crate::device::config::Micro;
use crate::device::datapath::StageKind;
use crate::device::design::Design;

/// A port of the stage: a name and its width (a Verilog expression over params.vh).
#[derive(Clone, Copy)]
struct Port {
    name: &'static str,
    width: &'static str,
}

const fn p(name: &'static str, width: &'static str) -> Port {
    Port { name, width }
}

/// One stage as a wrapper: the inputs the shift register drives, the blocks, and what the
/// stage register loads (inputs named here are carried along unchanged).
struct StageRtl {
    inputs: Vec<Port>,
    body: String,
    outputs: Vec<Port>,
}

/// A block instance, `module #(params) name (ports)`: the one place instances are written.
fn instance(module: &str, params: &str, name: &str, ports: &[(&str, &str)]) -> String {
    let ports: Vec<String> = ports.iter().map(|(p, s)| format!(".{p}({s})")).collect();
    format!(
        "    {module} #(\n        {params}\n    ) {name} (\n        {}\n    );\n",
        ports.join(", ")
    )
}

/// A cuttable block's instance (`CUT_*` of a pipelined set, docs/design.md section 8a): its
/// parameters, then `cuts` (`.CUT(CUT_DOT)`, ...) when params.vh defines them, and the
/// clock of its cut registers (enabled every cycle, as the stage is timed alone).
fn cut_instance(
    module: &str,
    params: &str,
    cuts: &str,
    name: &str,
    ports: &[(&str, &str)],
) -> String {
    let params = format!("{params}\n`ifdef CHEBRDF_CUTS\n        , {cuts}\n`endif");
    let mut all = vec![("clk", "clk"), ("en", "1'b1")];
    all.extend_from_slice(ports);
    instance(module, &params, name, &all)
}

const DOT_PARAMS: &str = ".W_IN(W_IN), .F_IN(F_IN), .W_D(W_D), .F_D(F_D), .ROUND(R_DOT), .OVF(OVF)";
const HORNER_PARAMS: &str = ".MICRO(MICRO), .REFLECTED(REFLECTED), .W_X(W_X), .F_X(F_X), .W_XS(W_XS),\n        .W_AB(W_AB), .F_AB(F_AB), .W_C(W_C), .C_SIGNED(C_SIGNED), .W_E(W_E), .W_T(W_T),\n        .W_Y(W_Y), .W_OUT(W_OUT), .R_T(R_T), .R_OUT(R_OUT), .OVF(OVF)";

/// `brdf_dot_product`'s operand ports, the components of `a` then of `b`.
const DOT_PORTS: [&str; 6] = ["a_x", "a_y", "a_z", "b_x", "b_y", "b_z"];

fn dot(cut: &str, a: [&str; 3], b: [&str; 3]) -> String {
    cut_instance(
        "brdf_dot_product",
        DOT_PARAMS,
        &format!(".CUT({cut})"),
        "u_dot",
        &DOT_PORTS
            .into_iter()
            .zip(a.into_iter().chain(b))
            .chain([("d", "d_n")])
            .collect::<Vec<_>>(),
    )
}

/// The two vectors of a dot product as the stage's inputs (or outputs, carried along).
fn vec_ports() -> [Port; 6] {
    DOT_PORTS.map(|n| p(n, "W_IN"))
}

/// Blinn `d = N . H`, Phong `d = V . R`: a dot product, the exponent carried along.
/// `cut`: the stage's mask in params.vh (`CUT_DOT`, `CUT_DOT_VR`, `CUT_DOT_LN`).
fn stage_dot(cut: &str) -> StageRtl {
    let mut inputs: Vec<Port> = vec_ports().to_vec();
    inputs.push(p("exp", "W_N"));
    StageRtl {
        inputs,
        body: dot(cut, ["a_x", "a_y", "a_z"], ["b_x", "b_y", "b_z"]),
        outputs: vec![p("d_n", "W_D"), p("exp", "W_N")],
    }
}

/// Phong `d = V . R`, or 0 where reflect flagged the light behind the surface
/// (`brdf_front.v`'s cull).
fn stage_dot_vr() -> StageRtl {
    let mut s = stage_dot("CUT_DOT_VR");
    s.inputs.push(p("behind", "1"));
    s.body += "    wire [W_D-1:0] d_c = behind ? {W_D{1'b0}} : d_n;\n";
    s.outputs[0] = p("d_c", "W_D");
    s
}

/// Phong `ln = L . N`: the dot product, N, L, V and the exponent carried along.
fn stage_dot_ln() -> StageRtl {
    let mut s = stage_dot("CUT_DOT_LN");
    s.inputs.extend([p("v_all", "3 * W_IN")]);
    s.outputs.extend(vec_ports());
    s.outputs.push(p("v_all", "3 * W_IN"));
    s
}

/// Phong `R = 2 ln N - L` and the flag `ln <= 0`, V and the exponent carried along.
fn stage_reflect() -> StageRtl {
    let inputs = vec![
        p("ln", "W_D"),
        p("n_x", "W_IN"),
        p("n_y", "W_IN"),
        p("n_z", "W_IN"),
        p("l_x", "W_IN"),
        p("l_y", "W_IN"),
        p("l_z", "W_IN"),
        p("v_all", "3 * W_IN"),
        p("exp", "W_N"),
    ];
    let body = cut_instance(
        "brdf_reflect",
        ".W_IN(W_IN), .W_D(W_D), .F_D(F_D), .ROUND(R_REFLECT), .OVF(OVF)",
        ".CUT(CUT_REFLECT)",
        "u_reflect",
        &[
            ("ln", "ln"),
            ("n_x", "n_x"),
            ("n_y", "n_y"),
            ("n_z", "n_z"),
            ("l_x", "l_x"),
            ("l_y", "l_y"),
            ("l_z", "l_z"),
            ("r_x", "r_x_n"),
            ("r_y", "r_y_n"),
            ("r_z", "r_z_n"),
        ],
    ) + "    wire behind_n = ln[W_D-1] || (ln == {W_D{1'b0}});\n";
    StageRtl {
        inputs,
        body,
        outputs: vec![
            p("behind_n", "1"),
            p("r_x_n", "W_IN"),
            p("r_y_n", "W_IN"),
            p("r_z_n", "W_IN"),
            p("v_all", "3 * W_IN"),
            p("exp", "W_N"),
        ],
    }
}

/// A stage that is one block: the block's instance (`cuts`: its `CUT_*`/`DEPTH` parameters
/// where it is cuttable), what the shift register drives and what the stage register loads.
struct OneBlock {
    module: &'static str,
    params: &'static str,
    cuts: Option<&'static str>,
    name: &'static str,
    ports: &'static [(&'static str, &'static str)],
    inputs: &'static [Port],
    outputs: &'static [Port],
}

impl OneBlock {
    fn rtl(&self) -> StageRtl {
        let body = match self.cuts {
            Some(cuts) => cut_instance(self.module, self.params, cuts, self.name, self.ports),
            None => instance(self.module, self.params, self.name, self.ports),
        };
        StageRtl {
            inputs: self.inputs.to_vec(),
            body,
            outputs: self.outputs.to_vec(),
        }
    }
}

/// Angle unit stage 1: clamp, square root, correction polynomial.
const ANGLE_ROOT: OneBlock = OneBlock {
    module: "brdf_angle_root",
    params: ".W_D(W_D), .F_D(F_D), .W_S(W_S), .F_S(F_S), .W_K(W_K), .F_K(F_K),\n        .W_Q(W_Q), .F_Q(F_Q), .K1(K1), .K2(K2),\n        .R_SQRT(R_SQRT), .R_POLY(R_POLY), .OVF(OVF)",
    cuts: Some(".CUT_SQRT(CUT_SQRT), .CUT_POLY(CUT_POLY), .DEPTH(DEPTH_ANGLE_ROOT)"),
    name: "u_angle_root",
    ports: &[("d", "d"), ("s", "s_n"), ("q", "q_n"), ("back", "back_n")],
    inputs: &[p("d", "W_D"), p("exp", "W_N")],
    outputs: &[
        p("s_n", "W_S"),
        p("q_n", "W_Q"),
        p("back_n", "1"),
        p("exp", "W_N"),
    ],
};

/// Angle unit stage 2: `x = s (1 + q)` (the ROM read's address is a register: its path is
/// horner1's).
const ANGLE_X: OneBlock = OneBlock {
    module: "brdf_angle_x",
    params: ".W_S(W_S), .F_S(F_S), .W_Q(W_Q), .F_Q(F_Q), .W_X(W_X), .F_X(F_X),\n        .R_X(R_X), .OVF(OVF)",
    cuts: Some(".CUT(CUT_ANGLE_X)"),
    name: "u_angle_x",
    ports: &[("s", "s"), ("q", "q"), ("x", "x_n")],
    inputs: &[p("s", "W_S"), p("q", "W_Q"), p("back", "1")],
    outputs: &[p("x_n", "W_X"), p("back", "1")],
};

/// Cosine unit: `t = 1 - d`.
const COSINE_T: OneBlock = OneBlock {
    module: "brdf_cosine_unit",
    params: ".W_D(W_D), .F_D(F_D), .W_X(W_X), .F_X(F_X), .R_X(R_X), .OVF(OVF)",
    cuts: None,
    name: "u_cosine",
    ports: &[("d", "d"), ("t", "t_n"), ("back", "back_n")],
    inputs: &[p("d", "W_D")],
    outputs: &[p("t_n", "W_X"), p("back_n", "1")],
};

/// Core mode: the `x` port registered.
fn stage_fetch() -> StageRtl {
    StageRtl {
        inputs: vec![p("x", "W_X")],
        body: String::new(),
        outputs: vec![p("x", "W_X")],
    }
}

/// `brdf_horner`'s step-1 operand ports: the argument, the ROM word's fields.
const STEP1_PORTS: [&str; 6] = ["x", "a", "b", "c", "e", "x_cut"];

/// The Horner instance of both steps (in the shared micro-architecture the multiplier's
/// operand mux is on both stages' paths).
/// `step1`: the signals of [`STEP1_PORTS`], in its order.
fn horner(step1: [&str; 6]) -> String {
    cut_instance(
        "brdf_horner",
        HORNER_PARAMS,
        ".CUT1(CUT_HORNER1), .CUT2(CUT_HORNER2)",
        "u_horner",
        &[("sel", "sel")]
            .into_iter()
            .chain(STEP1_PORTS.into_iter().zip(step1))
            .chain([
                ("xs", "xs_n"),
                ("beyond", "beyond_n"),
                ("t", "t_n"),
                ("t_q", "t_q"),
                ("xs_q", "xs_q"),
                ("c_q", "c_q"),
                ("y", "y_n"),
            ])
            .collect::<Vec<_>>(),
    )
}

/// Horner step 1 from the coefficient ROM's output: the block RAM (the set's rom.hex,
/// read at the address `rom_n` on `rom_en`), the cut comparator, the scale and
/// `t = A x' + B`; C and the back flag carried along.
fn stage_horner1() -> StageRtl {
    let mut body = String::from("    wire [ROM_W-1:0] rom_word;\n");
    body += &instance(
        "brdf_coeff_rom",
        ".N_MAX(N_MAX), .W_N(W_N), .ROM_W(ROM_W), .ROM_FILE(`ROM_PATH)",
        "u_rom",
        &[
            ("clk", "clk"),
            ("en", "rom_en"),
            ("n", "rom_n"),
            ("word", "rom_word"),
        ],
    );
    body += "    wire [W_X-1:0] rom_x_cut = rom_word[0 +: W_X];\n\
             \x20   wire [W_E-1:0] rom_e = rom_word[W_X +: W_E];\n\
             \x20   wire [W_C-1:0] rom_c = rom_word[W_X + W_E +: W_C];\n\
             \x20   wire [W_AB-1:0] rom_b = rom_word[W_X + W_E + W_C +: W_AB];\n\
             \x20   wire [W_AB-1:0] rom_a = rom_word[W_X + W_E + W_C + W_AB +: W_AB];\n\
             \x20   wire [W_Y-1:0] y_n;\n";
    body += &horner(["x", "rom_a", "rom_b", "rom_c", "rom_e", "rom_x_cut"]);
    StageRtl {
        inputs: vec![
            p("rom_en", "1"),
            p("rom_n", "W_N"),
            p("x", "W_X"),
            p("sel", "1"),
            p("t_q", "W_T"),
            p("xs_q", "W_XS"),
            p("c_q", "W_C"),
            p("back", "1"),
        ],
        body,
        outputs: vec![
            p("xs_n", "W_XS"),
            p("t_n", "W_T"),
            p("beyond_n", "1"),
            p("back", "1"),
            p("rom_c", "W_C"),
        ],
    }
}

/// Horner step 2 and the clamp: `y = t x' + C` from the horner1 register. In the shared
/// micro-architecture step 1's operands enter the multiplier's mux: here from the shift
/// register (in the unit, from the block RAM; that path is horner1's).
fn stage_horner2() -> StageRtl {
    let mut body = String::from(
        "    wire [W_XS-1:0] xs_n;\n    wire beyond_n;\n    wire [W_T-1:0] t_n;\n    wire [W_Y-1:0] y_n;\n",
    );
    body += &horner(["x", "a", "b", "c_q", "e", "x_cut"]);
    body += &instance(
        "brdf_clamp",
        ".W_Y(W_Y), .W_OUT(W_OUT)",
        "u_clamp",
        &[("y", "y_n"), ("kill", "kill"), ("out", "out_n")],
    );
    StageRtl {
        inputs: vec![
            p("t_q", "W_T"),
            p("xs_q", "W_XS"),
            p("c_q", "W_C"),
            p("kill", "1"),
            p("sel", "1"),
            p("x", "W_X"),
            p("a", "W_AB"),
            p("b", "W_AB"),
            p("e", "W_E"),
            p("x_cut", "W_X"),
        ],
        body,
        outputs: vec![p("out_n", "W_OUT")],
    }
}

/// The wrapper of one stage kind, `None` for the explog unit's stages (not generated yet).
fn stage_rtl(kind: StageKind) -> Option<StageRtl> {
    Some(match kind {
        StageKind::Dot => stage_dot("CUT_DOT"),
        StageKind::DotVr => stage_dot_vr(),
        StageKind::DotLn => stage_dot_ln(),
        StageKind::Reflect => stage_reflect(),
        StageKind::AngleRoot => ANGLE_ROOT.rtl(),
        StageKind::AngleX => ANGLE_X.rtl(),
        StageKind::CosineT => COSINE_T.rtl(),
        StageKind::Fetch => stage_fetch(),
        StageKind::Horner1 => stage_horner1(),
        StageKind::Horner2 => stage_horner2(),
        StageKind::LogNorm
        | StageKind::LogT
        | StageKind::LogL
        | StageKind::MulN
        | StageKind::ExpT
        | StageKind::ExpY => return None,
    })
}

/// The Verilog of the wrapper of `kind` (`synth_top` and `stage_unit`), `None` where the
/// stage has no generator (the explog unit's).
pub(super) fn wrapper(kind: StageKind) -> Option<String> {
    let s = stage_rtl(kind)?;
    let nin = {
        let w: Vec<String> = s.inputs.iter().map(|p| format!("({})", p.width)).collect();
        format!("1 + {}", w.join(" + "))
    };
    let nout = {
        let w: Vec<String> = s.outputs.iter().map(|p| format!("({})", p.width)).collect();
        w.join(" + ")
    };
    let mut u = String::from(
        "module stage_unit (input wire clk, input wire [NIN-1:0] din, output reg [NOUT-1:0] stage_q);\n\
         `include \"params.vh\"\n",
    );
    // din[0] is the register's load enable; the inputs follow.
    u += "    wire ld = din[0];\n";
    let mut off = String::from("1");
    for i in &s.inputs {
        u += &format!(
            "    wire [({w})-1:0] {n} = din[{off} +: ({w})];\n",
            w = i.width,
            n = i.name
        );
        off = format!("{off} + ({})", i.width);
    }
    for o in &s.outputs {
        let declared =
            s.body.contains(&format!(" {};", o.name)) || s.body.contains(&format!(" {} =", o.name));
        if !s.inputs.iter().any(|i| i.name == o.name) && !declared {
            u += &format!("    wire [({})-1:0] {};\n", o.width, o.name);
        }
    }
    u += &s.body;
    let outs: Vec<&str> = s.outputs.iter().map(|o| o.name).collect();
    u += &format!(
        "    initial stage_q = {{NOUT{{1'b0}}}};\n    always @(posedge clk) if (ld) stage_q <= {{{}}};\nendmodule\n",
        outs.join(", ")
    );
    let u = u
        .replace("[NIN-1:0]", &format!("[({nin})-1:0]"))
        .replace("[NOUT-1:0]", &format!("[({nout})-1:0]"))
        .replace("{NOUT{", &format!("{{({nout}){{"));
    Some(format!(
        "// synth_top: one stage ({}) of brdf_unit alone (chebrdf synth --per-stage). One shift\n\
         // register drives its inputs, its register folds into one XOR.\n\
         module synth_top (input wire clk, input wire sin, output reg sout);\n\
         `include \"params.vh\"\n\
         \x20   localparam integer NIN = {nin};\n\
         \x20   localparam integer NOUT = {nout};\n\
         \x20   reg [NIN-1:0] sh = {{NIN{{1'b0}}}};\n\
         \x20   always @(posedge clk) sh <= {{sh[NIN-2:0], sin}};\n\
         \x20   wire [NOUT-1:0] q;\n\
         \x20   (* keep_hierarchy *)\n\
         \x20   stage_unit u (.clk(clk), .din(sh), .stage_q(q));\n\
         \x20   always @(posedge clk) sout <= ^q;\n\
         endmodule\n\n{u}",
        kind.name()
    ))
}

/// Whether `synth --per-stage` can wrap every stage of `d`.
pub fn supported(d: &Design) -> bool {
    d.stages.iter().all(|&k| stage_rtl(k).is_some())
}

/// What a stage's wrapper does differently from the unit, for the report.
pub(super) fn note(d: &Design, kind: StageKind) -> Option<&'static str> {
    match kind {
        StageKind::Horner2 if d.cfg.micro == Micro::Shared => {
            Some("step 1's multiplier operands from registers, not the block RAM")
        }
        _ if kind.info().reads_rom => {
            Some("the ROM read is counted in horner1 (its path starts at the block RAM)")
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_paper_stage_has_a_wrapper_and_horner1_reads_the_rom() {
        use StageKind::*;
        for k in [
            Dot, DotLn, Reflect, DotVr, AngleRoot, AngleX, CosineT, Fetch, Horner1, Horner2,
        ] {
            let v = wrapper(k).unwrap();
            assert_eq!(v.matches("module synth_top").count(), 1, "{k:?}");
            assert_eq!(v.matches("module stage_unit").count(), 1, "{k:?}");
            assert_eq!(v.contains("brdf_coeff_rom"), k == Horner1, "{k:?}");
            // The stage's own modules, as the table of stages names them.
            for m in k.info().rtl {
                assert!(v.contains(&format!("{m} #(")), "{k:?}: {m}");
            }
        }
        assert!(wrapper(MulN).is_none());
    }
}
