// brdf_exp2: the exp2 unit's split and output logic (exp2_unit::Exp2Unit): in stage exp_t
// the split of P = -I + f (f addresses the exp2 segment table, which brdf_explog reads
// beside the Horner step it feeds); in stage exp_y the shift of e = 2^f by I and the output
// rounding. Combinational: brdf_explog runs the table read and the two Horner steps between
// (brdf_seg_rom, brdf_seg_step) and the registers.
//
//   stage exp_t (from mul_n_p)                 stage exp_y (from the exp_t register)
//   P sQ.F_P = | -I | f (F_P) |                e sQ1.F_E --[<< (I_MAX - min(I, I_MAX))]--+
//                |     '--> f (the table's address)                                      |
//                |                   y <--[requant `out`: frac F_E + I_MAX -> W_OUT]-----+
//                '--> I = -floor(P), I > I_MAX --> beyond
//
// The right shift by I is done as an exact left shift by I_MAX - I into F_E + I_MAX fraction
// bits and one fixed requantiser, so no rounding mode needs variable-position logic (as the
// model does it). P <= 0, so I lies in 0..I_MAX + 1. The table is not read here: this
// block needs none of its widths, and the stage's table read and step 1 stand together.
//
// CUT (CUT_EXP_Y, SPEC section 11): bit 1 a register on e before the shift (I comes
// delayed beside it from brdf_explog), bit 2 one on the shifted value before the output's
// requantiser; bit 0 (after the product t r) is brdf_seg_step u_exp_e's. Each is a
// brdf_delay of depth 1 + its bit (a register loading on every en = ce && !rst edge when
// the bit is set, a wire otherwise), the module every side field of a cut uses.
`timescale 1ns / 1ps
module brdf_exp2 #(
    parameter integer W_P = 19,
    parameter integer F_P = 14,
    parameter integer W_I = 4,
    parameter integer I_MAX = 9,
    parameter integer W_E = 15,      // e = 2^f, sQ1.F_E
    parameter integer F_E = 13,
    parameter integer W_Y = 10,      // y sQ1.W_OUT
    parameter integer W_OUT = 8,
    parameter integer ROUND = 1,     // the output's rounding (R_OUT)
    parameter integer OVF = 0,
    parameter [31:0] CUT = 0         // CUT_EXP_Y: bits 1 and 2 are read here
) (
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire           clk,  // used by the cut registers only
    input  wire           en,
    /* verilator lint_on UNUSEDSIGNAL */
    // stage exp_t
    input  wire [W_P-1:0] p,
    output wire [W_I-1:0] i,
    output wire [F_P-1:0] f,
    output wire           beyond,
    // stage exp_y
    input  wire [W_I-1:0] i_q,
    input  wire [W_E-1:0] e,
    output wire [W_Y-1:0] y
);
    // ---------------------------------------------------------------- split
    localparam integer WIP = W_P - F_P;  // floor(P), signed
    wire signed [WIP-1:0] ip = p[W_P-1:F_P];
    /* verilator lint_off UNUSEDSIGNAL */
    wire signed [WIP:0] i_full = -ip;  // 0..I_MAX + 1 (P <= 0): its low W_I bits are I
    /* verilator lint_on UNUSEDSIGNAL */
    assign i = i_full[W_I-1:0];
    wire signed [WIP:0] i_max_s = I_MAX[WIP:0];
    assign beyond = i_full > i_max_s;
    assign f = p[F_P-1:0];

    // ---------------------------------------------------------------- shift and round
    localparam integer SW = W_E + I_MAX;  // e << (I_MAX - I), exact
    wire [W_I-1:0] i_cap = (i_q > I_MAX[W_I-1:0]) ? I_MAX[W_I-1:0] : i_q;
    wire [W_I-1:0] sh = I_MAX[W_I-1:0] - i_cap;
    wire [W_E-1:0] e_s;
    brdf_delay #(.W(W_E), .DEPTH(1 + CUT[1])) u_cut1 (
        .clk(clk), .en(en), .din(e), .dout(e_s)
    );
    wire signed [SW-1:0] e_ext = {{(SW - W_E){e_s[W_E-1]}}, e_s};
    wire signed [SW-1:0] shifted_n = e_ext <<< sh;
    wire signed [SW-1:0] shifted;
    brdf_delay #(.W(SW), .DEPTH(1 + CUT[2])) u_cut2 (
        .clk(clk), .en(en), .din(shifted_n), .dout(shifted)
    );
    brdf_requant #(
        .IN_W(SW), .SHIFT(F_E + I_MAX - W_OUT), .OUT_W(W_Y), .OUT_SIGNED(1), .ROUND(ROUND),
        .OVF(OVF)
    ) u_out (
        .din(shifted), .dout(y)
    );
endmodule
