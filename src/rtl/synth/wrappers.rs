//! The Verilog text `synth` writes around the unit: the wrappers `synth_top` (one shift
//! register drives every input port, the outputs fold into one XOR) of `brdf_unit` and of
//! `brdf_explog`, and the ROM stubs that make the tables black boxes in the CMOS run. Apart
//! from `mod.rs` because it is Verilog, not the flow.

// The text both wrappers share, written once: the shift register and the XOR (the two
// tops have the same ports), and the front end's CUT_/DEPTH_ parameters (its stages are
// the same in both units). Macros, so that each wrapper stays one `concat!` constant.
macro_rules! shift_register {
    () => {
        r#"    localparam integer NIN = 3 + W_N + 12 * W_IN + W_X;
    reg [NIN-1:0] sh = {NIN{1'b0}};
    always @(posedge clk) sh <= {sh[NIN-2:0], sin};
    wire in_ready, out_valid;
    wire [W_OUT-1:0] out;
    (* keep_hierarchy *)
"#
    };
}

macro_rules! front_cuts {
    () => {
        r#"`ifdef CHEBRDF_CUTS
        , .CUT_DOT(CUT_DOT), .CUT_DOT_LN(CUT_DOT_LN), .CUT_REFLECT(CUT_REFLECT),
        .CUT_DOT_VR(CUT_DOT_VR), "#
    };
}

macro_rules! front_depths {
    () => {
        r#"        .DEPTH_DOT(DEPTH_DOT), .DEPTH_DOT_LN(DEPTH_DOT_LN), .DEPTH_REFLECT(DEPTH_REFLECT),
        .DEPTH_DOT_VR(DEPTH_DOT_VR), "#
    };
}

macro_rules! ports {
    () => {
        r#"    ) u (
        .clk(clk), .rst(sh[0]), .ce(sh[1]), .in_valid(sh[2]), .in_ready(in_ready),
        .in_exp(sh[3 +: W_N]),
        .in_n_x(sh[3 + W_N + 0 * W_IN +: W_IN]), .in_n_y(sh[3 + W_N + 1 * W_IN +: W_IN]),
        .in_n_z(sh[3 + W_N + 2 * W_IN +: W_IN]), .in_h_x(sh[3 + W_N + 3 * W_IN +: W_IN]),
        .in_h_y(sh[3 + W_N + 4 * W_IN +: W_IN]), .in_h_z(sh[3 + W_N + 5 * W_IN +: W_IN]),
        .in_l_x(sh[3 + W_N + 6 * W_IN +: W_IN]), .in_l_y(sh[3 + W_N + 7 * W_IN +: W_IN]),
        .in_l_z(sh[3 + W_N + 8 * W_IN +: W_IN]), .in_v_x(sh[3 + W_N + 9 * W_IN +: W_IN]),
        .in_v_y(sh[3 + W_N + 10 * W_IN +: W_IN]), .in_v_z(sh[3 + W_N + 11 * W_IN +: W_IN]),
        .in_x(sh[3 + W_N + 12 * W_IN +: W_X]),
        .out_valid(out_valid), .out(out)
    );
    always @(posedge clk) sout <= ^{in_ready, out_valid, out};
endmodule
"#
    };
}

/// The wrapper: one shift register drives every input port; the outputs fold into one bit.
pub(super) const WRAPPER: &str = concat!(
    r#"// synth_top: the synthesis wrapper of brdf_unit (chebrdf synth). One shift register
// drives every input port and the outputs fold into one XOR, so that the part's pins do
// not limit the configuration and every path starts and ends at a register.
module synth_top (input wire clk, input wire sin, output reg sout);
`include "params.vh"
`ifndef CHEBRDF_NSET
    // A full-range set: one word per n in 1..N_MAX (an exponent set's params.vh defines
    // CHEBRDF_NSET and gives N_WORDS = k, N_BASE = 0).
    localparam integer N_WORDS = N_MAX;
    localparam integer N_BASE = 1;
`endif
"#,
    shift_register!(),
    r#"    brdf_unit #(
        .ARG(ARG), .MODEL(MODEL), .MICRO(MICRO), .N_MAX(N_MAX), .W_N(W_N),
        .W_IN(W_IN), .F_IN(F_IN), .W_D(W_D), .F_D(F_D), .W_S(W_S), .F_S(F_S),
        .W_K(W_K), .F_K(F_K), .W_Q(W_Q), .F_Q(F_Q), .W_X(W_X), .F_X(F_X), .W_XS(W_XS),
        .W_AB(W_AB), .F_AB(F_AB), .W_C(W_C), .C_SIGNED(C_SIGNED), .W_E(W_E), .W_T(W_T),
        .W_Y(W_Y), .W_OUT(W_OUT), .REFLECTED(REFLECTED),
        .R_DOT(R_DOT), .R_REFLECT(R_REFLECT), .R_SQRT(R_SQRT), .R_POLY(R_POLY), .R_X(R_X),
        .R_T(R_T), .R_OUT(R_OUT), .OVF(OVF), .K1(K1), .K2(K2), .ROM_W(ROM_W),
        .ROM_FILE(`ROM_PATH), .N_WORDS(N_WORDS), .N_BASE(N_BASE)
"#,
    front_cuts!(),
    r#".CUT_SQRT(CUT_SQRT), .CUT_POLY(CUT_POLY),
        .CUT_ANGLE_X(CUT_ANGLE_X), .CUT_HORNER1(CUT_HORNER1), .CUT_HORNER2(CUT_HORNER2),
"#,
    front_depths!(),
    r#".DEPTH_ANGLE_ROOT(DEPTH_ANGLE_ROOT),
        .DEPTH_ANGLE_X(DEPTH_ANGLE_X), .DEPTH_HORNER1(DEPTH_HORNER1),
        .DEPTH_HORNER2(DEPTH_HORNER2)
`endif
"#,
    ports!()
);

/// The wrapper of the explog unit: the same shift register and XOR around `brdf_explog`
/// (the same ports as `brdf_unit`), its two tables from the set's hex files.
pub(super) const WRAPPER_EXPLOG: &str = concat!(
    r#"// synth_top: the synthesis wrapper of brdf_explog (chebrdf synth --unit explog). One
// shift register drives every input port and the outputs fold into one XOR, so that the
// part's pins do not limit the configuration and every path starts and ends at a register.
module synth_top (input wire clk, input wire sin, output reg sout);
`include "params.vh"
"#,
    shift_register!(),
    r#"    brdf_explog #(
        .MODEL(MODEL), .N_MAX(N_MAX), .W_N(W_N), .W_IN(W_IN), .F_IN(F_IN), .W_D(W_D),
        .F_D(F_D), .W_X(W_X), .W_OUT(W_OUT), .R_DOT(R_DOT), .R_REFLECT(R_REFLECT),
        .R_OUT(R_OUT), .R_LOG(R_LOG), .R_P(R_P), .R_EXP(R_EXP), .OVF(OVF),
        .LOG_SEG_BITS(LOG_SEG_BITS), .LOG_FR(LOG_FR), .LOG_FC(LOG_FC), .LOG_W_A(LOG_W_A),
        .LOG_W_B(LOG_W_B), .LOG_W_C(LOG_W_C), .LOG_ROM_W(LOG_ROM_W), .W_LOG_K(W_LOG_K),
        .W_LOG_T(W_LOG_T), .F_LOG_T(F_LOG_T), .W_LOG_L(W_LOG_L), .W_L(W_L), .F_L(F_L), .W_P(W_P), .F_P(F_P),
        .EXP_SEG_BITS(EXP_SEG_BITS), .EXP_FR(EXP_FR), .EXP_FC(EXP_FC), .EXP_W_A(EXP_W_A),
        .EXP_W_B(EXP_W_B), .EXP_W_C(EXP_W_C), .EXP_ROM_W(EXP_ROM_W), .W_EXP_T(W_EXP_T), .F_EXP_T(F_EXP_T),
        .W_EXP_E(W_EXP_E), .F_EXP_E(F_EXP_E), .W_EXP_I(W_EXP_I), .W_EXP_Y(W_EXP_Y),
        .I_MAX(I_MAX), .LOG_ROM_FILE(`LOG_ROM_PATH), .EXP_ROM_FILE(`EXP_ROM_PATH)
"#,
    front_cuts!(),
    r#".CUT_LOG_T(CUT_LOG_T), .CUT_LOG_L(CUT_LOG_L),
        .CUT_MUL_N(CUT_MUL_N), .CUT_EXP_T(CUT_EXP_T), .CUT_EXP_Y(CUT_EXP_Y),
"#,
    front_depths!(),
    r#".DEPTH_LOG_T(DEPTH_LOG_T), .DEPTH_LOG_L(DEPTH_LOG_L),
        .DEPTH_MUL_N(DEPTH_MUL_N), .DEPTH_EXP_T(DEPTH_EXP_T), .DEPTH_EXP_Y(DEPTH_EXP_Y)
`endif
`ifdef CHEBRDF_CUT_LOG_NORM
        , .CUT_LOG_NORM(CUT_LOG_NORM), .DEPTH_LOG_NORM(DEPTH_LOG_NORM)
`endif
`ifdef CHEBRDF_DOT_FORM
        , .DOT_FORM(DOT_FORM)
`endif
"#,
    ports!()
);

/// The explog unit's segment tables as black boxes for the CMOS run (as the paper unit's ROM).
pub(super) const SEG_ROM_STUB: &str = r#"(* blackbox *)
module brdf_seg_rom #(
    parameter integer SEG_BITS = 5,
    parameter integer FR = 17,
    parameter integer W_A = 14,
    parameter integer W_B = 20,
    parameter integer W_C = 24,
    parameter integer ROM_W = 58,
    parameter ROM_FILE = ""
) (
    input  wire [SEG_BITS+FR-1:0] f,
    output wire [FR-1:0]  r,
    output wire [W_A-1:0] a,
    output wire [W_B-1:0] b,
    output wire [W_C-1:0] c
);
endmodule
"#;

/// The ROM as a black box for the CMOS run (same parameters and ports).
pub(super) const ROM_STUB: &str = r#"(* blackbox *)
module brdf_coeff_rom #(
    parameter integer N_MAX = 1000,
    parameter integer W_N = 10,
    parameter integer ROM_W = 67,
    parameter ROM_FILE = "rom.hex",
    parameter integer N_WORDS = N_MAX,
    parameter integer N_BASE = 1
) (
    input  wire             clk,
    input  wire             en,
    input  wire [W_N-1:0]   n,
    output wire [ROM_W-1:0] word
);
endmodule
"#;
