// brdf_angle_x: stage 2 of the angle unit (angle_unit::AngleUnit::angle): x = s (1 + q),
// one multiplier and the requantisation point `x`. Combinational when CUT = 0.
//
//   s (uQ1.F_S) ------------*--[requant `x`]--> x  uQ1.F_X
//   q (uQ0.F_Q) --(1 + q)---/
//
// CUT bit 0 (SPEC section 11, CUT_ANGLE_X): a register after the product (loading on
// every en = ce && !rst edge), before the requantisation: two sub-stages.
`timescale 1ns / 1ps
module brdf_angle_x #(
    parameter integer W_S = 16,
    parameter integer F_S = 15,
    parameter integer W_Q = 16,
    parameter integer F_Q = 16,
    parameter integer W_X = 16,
    parameter integer F_X = 15,
    parameter integer R_X = 1,
    parameter integer OVF = 0,
    parameter [31:0] CUT = 0
) (
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire           clk,  // used by the cut register only
    input  wire           en,
    /* verilator lint_on UNUSEDSIGNAL */
    input  wire [W_S-1:0] s,
    input  wire [W_Q-1:0] q,
    output wire [W_X-1:0] x
);
    localparam integer FW = W_S + W_Q + 2;  // unsigned product of W_S and W_Q + 1 bits, and a sign
    wire signed [FW-1:0] sx = {{(FW - W_S){1'b0}}, s};
    wire signed [FW-1:0] one_q = {{(FW - W_Q - 1){1'b0}}, 1'b1, q};  // 1 + q, uQ1.F_Q
    wire signed [FW-1:0] full_n = sx * one_q;  // frac F_S + F_Q
    wire signed [FW-1:0] full;
    generate
        if (CUT[0]) begin : g_cut
            reg signed [FW-1:0] full_q = 0;
            always @(posedge clk) if (en) full_q <= full_n;
            assign full = full_q;
        end else begin : g_comb
            assign full = full_n;
        end
    endgenerate
    brdf_requant #(
        .IN_W(FW), .SHIFT(F_S + F_Q - F_X), .OUT_W(W_X), .OUT_SIGNED(0), .ROUND(R_X), .OVF(OVF)
    ) u_x (
        .din(full), .dout(x)
    );
endmodule
