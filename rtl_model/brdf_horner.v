// brdf_horner: the Horner evaluation y = (A x' + B) x' + C in the per-n scaled argument
// x' = u 2^e, with the cut comparator (horner::Horner). Combinational: brdf_unit registers
// step 1's outputs in horner1_* and step 2's (after the clamp) in horner2_out.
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
    parameter integer OVF = 0
) (
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire            sel,  // used by the shared multiplier only
    /* verilator lint_on UNUSEDSIGNAL */
    // step 1
    input  wire [W_X-1:0]  x,
    input  wire [W_AB-1:0] a,
    input  wire [W_AB-1:0] b,
    input  wire [W_E-1:0]  e,
    input  wire [W_X-1:0]  x_cut,
    output wire [W_XS-1:0] xs,
    output wire            beyond,
    output wire [W_T-1:0]  t,
    // step 2, from the horner1 register
    input  wire [W_T-1:0]  t_q,
    input  wire [W_XS-1:0] xs_q,
    input  wire [W_C-1:0]  c_q,
    output wire [W_Y-1:0]  y
);
    assign beyond = x >= x_cut;
    // The Horner variable; short of the cut, u 2^e fits W_XS bits (the ROM chose e so).
    wire [W_X-1:0] u = (REFLECTED != 0) ? x_cut - x : x;
    wire [W_XS-1:0] u_ext = {{(W_XS - W_X){1'b0}}, u};
    assign xs = beyond ? {W_XS{1'b0}} : u_ext << e;

    // Operand and product widths: a signed operand of MW bits times xs (unsigned, a sign
    // bit added), then the addend, with a bit to spare.
    localparam integer MW = (W_AB > W_T) ? W_AB : W_T;
    localparam integer PW = MW + W_XS + 2;
    wire signed [PW-1:0] a_x = {{(PW - W_AB){a[W_AB-1]}}, a};
    wire signed [PW-1:0] t_x = {{(PW - W_T){t_q[W_T-1]}}, t_q};
    wire signed [PW-1:0] xs_x = {{(PW - W_XS){1'b0}}, xs};
    wire signed [PW-1:0] xs_qx = {{(PW - W_XS){1'b0}}, xs_q};
    wire signed [PW-1:0] prod1, prod2;
    generate
        if (MICRO == 0) begin : g_parallel
            assign prod1 = a_x * xs_x;
            assign prod2 = t_x * xs_qx;
        end else begin : g_shared
            wire signed [PW-1:0] op_m = sel ? a_x : t_x;
            wire signed [PW-1:0] op_x = sel ? xs_x : xs_qx;
            wire signed [PW-1:0] prod = op_m * op_x;
            assign prod1 = prod;
            assign prod2 = prod;
        end
    endgenerate

    wire signed [PW-1:0] b_x = {{(PW - W_AB){b[W_AB-1]}}, b};
    wire c_sign = (C_SIGNED != 0) & c_q[W_C-1];
    wire signed [PW-1:0] c_x = {{(PW - W_C){c_sign}}, c_q};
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
