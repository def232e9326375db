// brdf_angle_x: stage 2 of the angle unit (angle_unit::AngleUnit::angle): x = s (1 + q),
// one multiplier and the requantisation point `x`. Combinational.
//
//   s (uQ1.F_S) ------------*--[requant `x`]--> x  uQ1.F_X
//   q (uQ0.F_Q) --(1 + q)---/
`timescale 1ns / 1ps
module brdf_angle_x #(
    parameter integer W_S = 16,
    parameter integer F_S = 15,
    parameter integer W_Q = 16,
    parameter integer F_Q = 16,
    parameter integer W_X = 16,
    parameter integer F_X = 15,
    parameter integer R_X = 1,
    parameter integer OVF = 0
) (
    input  wire [W_S-1:0] s,
    input  wire [W_Q-1:0] q,
    output wire [W_X-1:0] x
);
    localparam integer FW = W_S + W_Q + 2;  // unsigned product of W_S and W_Q + 1 bits, and a sign
    wire signed [FW-1:0] sx = {{(FW - W_S){1'b0}}, s};
    wire signed [FW-1:0] one_q = {{(FW - W_Q - 1){1'b0}}, 1'b1, q};  // 1 + q, uQ1.F_Q
    wire signed [FW-1:0] full = sx * one_q;  // frac F_S + F_Q
    brdf_requant #(
        .IN_W(FW), .SHIFT(F_S + F_Q - F_X), .OUT_W(W_X), .OUT_SIGNED(0), .ROUND(R_X), .OVF(OVF)
    ) u_x (
        .din(full), .dout(x)
    );
endmodule
