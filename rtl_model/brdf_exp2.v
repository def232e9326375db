// brdf_exp2: the exp2 unit's address and output logic (exp2_unit::Exp2Unit): in stage exp_t
// the split of P = -I + f and the read of the exp2 segment table addressed by the top bits
// of f; in stage exp_y the shift of e = 2^f by I and the output rounding. Combinational:
// brdf_explog runs the two Horner steps between (brdf_seg_step) and the registers.
//
//   stage exp_t (from mul_n_p)                          stage exp_y (from the exp_t register)
//   P sQ.F_P = | -I | idx (SEG_BITS) | r (FR) |         e sQ1.F_E --[<< (I_MAX - min(I, I_MAX))]--+
//                |         '--[brdf_seg_rom]--> a, b, c                                         |
//                |                                 r --> r    --[requant `out`: frac F_E + I_MAX -> W_OUT]--> y
//                '--> I = -floor(P), I > I_MAX --> beyond
//
// The right shift by I is done as an exact left shift by I_MAX - I into F_E + I_MAX fraction
// bits and one fixed requantiser, so no rounding mode needs variable-position logic (as the
// model does it). P <= 0, so I lies in 0..I_MAX + 1.
`timescale 1ns / 1ps
module brdf_exp2 #(
    parameter integer W_P = 19,
    parameter integer F_P = 14,
    parameter integer W_I = 4,
    parameter integer I_MAX = 9,
    parameter integer SEG_BITS = 4,
    parameter integer FR = 10,       // F_P - SEG_BITS
    parameter integer W_A = 7,
    parameter integer W_B = 13,
    parameter integer W_C = 17,
    parameter integer ROM_W = 37,    // W_A + W_B + W_C
    parameter integer W_E = 15,      // e = 2^f, sQ1.F_E
    parameter integer F_E = 13,
    parameter integer W_Y = 10,      // y sQ1.W_OUT
    parameter integer W_OUT = 8,
    parameter integer ROUND = 1,     // the output's rounding (R_OUT)
    parameter integer OVF = 0,
    parameter ROM_FILE = ""
) (
    // stage exp_t
    input  wire [W_P-1:0] p,
    output wire [W_I-1:0] i,
    output wire [FR-1:0]  r,
    output wire [W_A-1:0] a,
    output wire [W_B-1:0] b,
    output wire [W_C-1:0] c,
    output wire           beyond,
    // stage exp_y
    input  wire [W_I-1:0] i_q,
    input  wire [W_E-1:0] e,
    output wire [W_Y-1:0] y
);
    // ---------------------------------------------------------------- split and read
    localparam integer WIP = W_P - F_P;  // floor(P), signed
    wire signed [WIP-1:0] ip = p[W_P-1:F_P];
    /* verilator lint_off UNUSEDSIGNAL */
    wire signed [WIP:0] i_full = -ip;  // 0..I_MAX + 1 (P <= 0): its low W_I bits are I
    /* verilator lint_on UNUSEDSIGNAL */
    assign i = i_full[W_I-1:0];
    wire signed [WIP:0] i_max_s = I_MAX[WIP:0];
    assign beyond = i_full > i_max_s;
    // f = | idx | r |: the table's segment and the offset in it.
    brdf_seg_rom #(
        .SEG_BITS(SEG_BITS), .FR(FR), .W_A(W_A), .W_B(W_B), .W_C(W_C), .ROM_W(ROM_W),
        .ROM_FILE(ROM_FILE)
    ) u_rom (
        .f(p[F_P-1:0]), .r(r), .a(a), .b(b), .c(c)
    );

    // ---------------------------------------------------------------- shift and round
    localparam integer SW = W_E + I_MAX;  // e << (I_MAX - I), exact
    wire [W_I-1:0] i_cap = (i_q > I_MAX[W_I-1:0]) ? I_MAX[W_I-1:0] : i_q;
    wire [W_I-1:0] sh = I_MAX[W_I-1:0] - i_cap;
    wire signed [SW-1:0] e_ext = {{(SW - W_E){e[W_E-1]}}, e};
    wire signed [SW-1:0] shifted = e_ext <<< sh;
    brdf_requant #(
        .IN_W(SW), .SHIFT(F_E + I_MAX - W_OUT), .OUT_W(W_Y), .OUT_SIGNED(1), .ROUND(ROUND),
        .OVF(OVF)
    ) u_out (
        .din(shifted), .dout(y)
    );
endmodule
