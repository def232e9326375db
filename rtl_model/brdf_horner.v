// brdf_horner: the Horner evaluation y = (A x' + B) x' + C in the per-n scaled argument
// x' = u 2^e, with the cut comparator (horner::Horner). Combinational when CUT1 = CUT2 = 0:
// brdf_unit registers step 1's outputs in horner1_* and step 2's (after the clamp) in
// horner2_out.
//
//   step 1 (stage horner1)                                  step 2 (stage horner2)
//   x --(x_cut - x if REFLECTED)--<< e--[beyond ? 0]--> xs -----------------------------+
//   x_cut --(x >= x_cut)--> beyond                                                      |
//   a --*--(+)--[requant `t`]--> t  sQ.F_AB       t_q --*--(+)--[requant `out`]--> y  sQ.W_OUT
//   xs -/   |                                     xs_q -/   |
//   b --<< F_X                                    c_q --<< F_X
//
// MICRO = 0 (parallel): one multiplier per step. MICRO = 1 (shared): one multiplier, its
// operands muxed by sel (step 1 busy: the register before horner1 holds a valid token).
// The pipeline accepts an input every second clock, so steps 1 and 2 never need it in the
// same cycle; the step whose stage is idle computes garbage that no register loads.
//
// Cuts (SPEC section 11, parallel only: the shared multiplier needs the two steps in adjacent
// cycles, so MICRO = 1 requires CUT1 = CUT2 = 0). Registers load on every en = ce && !rst:
//   CUT1 (CUT_HORNER1) bit 0: after xs and beyond (the ROM fields a, b, c registered beside
//     them); bit 1: after the product a xs (b, xs, beyond, c beside it), before + (b << F_X)
//     and the requantisation of t. xs, beyond and c leave step 1 with t (the outputs xs, beyond, c_o).
//   CUT2 (CUT_HORNER2) bit 0: after the product t_q xs_q (c_q beside it), before + (c << F_X)
//     and the requantisation (the clamp after it is brdf_unit's, in the same sub-stage).
`timescale 1ns / 1ps
module brdf_horner #(
    parameter integer MICRO = 0,
    parameter integer REFLECTED = 0,
    parameter integer W_X = 16,
    parameter integer F_X = 15,
    parameter integer W_XS = 17,
    parameter integer W_AB = 16,
    parameter integer F_AB = 15,
    parameter integer W_C = 16,
    parameter integer C_SIGNED = 0,
    parameter integer W_E = 3,
    parameter integer W_T = 16,
    parameter integer W_Y = 10,
    parameter integer W_OUT = 8,
    parameter integer R_T = 1,
    parameter integer R_OUT = 1,
    parameter integer OVF = 0,
    parameter [31:0] CUT1 = 0,
    parameter [31:0] CUT2 = 0
) (
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire            clk,  // used by the cut registers only
    input  wire            en,
    input  wire            sel,  // used by the shared multiplier only
    /* verilator lint_on UNUSEDSIGNAL */
    // step 1
    input  wire [W_X-1:0]  x,
    input  wire [W_AB-1:0] a,
    input  wire [W_AB-1:0] b,
    input  wire [W_C-1:0]  c,
    input  wire [W_E-1:0]  e,
    input  wire [W_X-1:0]  x_cut,
    output wire [W_XS-1:0] xs,
    output wire            beyond,
    output wire [W_C-1:0]  c_o,  // c at step 1's last sub-stage
    output wire [W_T-1:0]  t,
    // step 2, from the horner1 register
    input  wire [W_T-1:0]  t_q,
    input  wire [W_XS-1:0] xs_q,
    input  wire [W_C-1:0]  c_q,
    output wire [W_Y-1:0]  y
);
    wire beyond_n = x >= x_cut;
    // The Horner variable; short of the cut, u 2^e fits W_XS bits (the ROM chose e so).
    wire [W_X-1:0] u = (REFLECTED != 0) ? x_cut - x : x;
    wire [W_XS-1:0] u_ext = {{(W_XS - W_X){1'b0}}, u};
    wire [W_XS-1:0] xs_n = beyond_n ? {W_XS{1'b0}} : u_ext << e;
    // CUT1 bit 0: xs, beyond and the ROM fields a, b, c that step 1 still needs.
    wire [W_XS-1:0] xs1;
    wire beyond1;
    wire [W_AB-1:0] a1, b1;
    wire [W_C-1:0] c1;
    brdf_delay #(.W(W_XS + 1 + 2 * W_AB + W_C), .DEPTH(CUT1[0] ? 2 : 1)) u_c1_0 (
        .clk(clk), .en(en), .din({xs_n, beyond_n, a, b, c}), .dout({xs1, beyond1, a1, b1, c1})
    );

    // Operand and product widths: a signed operand of MW bits times xs (unsigned, a sign
    // bit added), then the addend, with a bit to spare.
    localparam integer MW = (W_AB > W_T) ? W_AB : W_T;
    localparam integer PW = MW + W_XS + 2;
    wire signed [PW-1:0] a_x = {{(PW - W_AB){a1[W_AB-1]}}, a1};
    wire signed [PW-1:0] t_x = {{(PW - W_T){t_q[W_T-1]}}, t_q};
    wire signed [PW-1:0] xs_x = {{(PW - W_XS){1'b0}}, xs1};
    wire signed [PW-1:0] xs_qx = {{(PW - W_XS){1'b0}}, xs_q};
    wire signed [PW-1:0] prod1_n, prod2_n;
    generate
        if (MICRO == 0) begin : g_parallel
            assign prod1_n = a_x * xs_x;
            assign prod2_n = t_x * xs_qx;
        end else begin : g_shared
            wire signed [PW-1:0] op_m = sel ? a_x : t_x;
            wire signed [PW-1:0] op_x = sel ? xs_x : xs_qx;
            wire signed [PW-1:0] prod = op_m * op_x;
            assign prod1_n = prod;
            assign prod2_n = prod;
        end
    endgenerate
    // CUT1 bit 1: the product, and b, xs, beyond, c beside it.
    wire signed [PW-1:0] prod1;
    wire [W_AB-1:0] b2;
    brdf_delay #(.W(PW + W_AB + W_XS + 1 + W_C), .DEPTH(CUT1[1] ? 2 : 1)) u_c1_1 (
        .clk(clk), .en(en), .din({prod1_n, b1, xs1, beyond1, c1}),
        .dout({prod1, b2, xs, beyond, c_o})
    );
    // CUT2 bit 0: the product and c_q.
    wire signed [PW-1:0] prod2;
    wire [W_C-1:0] c_q2;
    brdf_delay #(.W(PW + W_C), .DEPTH(CUT2[0] ? 2 : 1)) u_c2_0 (
        .clk(clk), .en(en), .din({prod2_n, c_q}), .dout({prod2, c_q2})
    );

    wire signed [PW-1:0] b_x = {{(PW - W_AB){b2[W_AB-1]}}, b2};
    wire c_sign = (C_SIGNED != 0) & c_q2[W_C-1];
    wire signed [PW-1:0] c_x = {{(PW - W_C){c_sign}}, c_q2};
    wire signed [PW-1:0] full1 = prod1 + (b_x <<< F_X);  // frac F_AB + F_X
    wire signed [PW-1:0] full2 = prod2 + (c_x <<< F_X);  // frac F_AB + F_X

    brdf_requant #(
        .IN_W(PW), .SHIFT(F_X), .OUT_W(W_T), .OUT_SIGNED(1), .ROUND(R_T), .OVF(OVF)
    ) u_t (
        .din(full1), .dout(t)
    );
    brdf_requant #(
        .IN_W(PW), .SHIFT(F_AB + F_X - W_OUT), .OUT_W(W_Y), .OUT_SIGNED(1), .ROUND(R_OUT), .OVF(OVF)
    ) u_y (
        .din(full2), .dout(y)
    );
endmodule
