// brdf_cosine_unit: the cosine argument t = 1 - d (cosine_unit::cosine_arg): one
// subtractor and the requantisation point `x`. Combinational.
//
//   d (sQ1.F_D) --clamp[., 1]--> 1 - d (0 if d <= 0)  uQ0.F_D --[requant `x`]--> t  uQ0.F_X
//   d <= 0 --> back
//
// Back-facing samples feed 0, as the model does: their output is forced to 0 anyway, and a
// rounding of 1 - d near 1 would otherwise saturate.
`timescale 1ns / 1ps
module brdf_cosine_unit #(
    parameter integer W_D = 24,
    parameter integer F_D = 22,
    parameter integer W_X = 22,
    parameter integer F_X = 22,
    parameter integer R_X = 1,
    parameter integer OVF = 0
) (
    input  wire [W_D-1:0] d,
    output wire [W_X-1:0] t,
    output wire           back
);
    localparam integer UW = F_D + 2;  // u < 1 in F_D bits, a spare bit and a sign
    wire [W_D-1:0] one_d = {2'b01, {F_D{1'b0}}};
    assign back = d[W_D-1] | ~(|d);
    wire above = !back && (d > one_d);
    wire [UW-1:0] one_u = {2'b01, {F_D{1'b0}}};
    wire [UW-1:0] u = (back || above) ? {UW{1'b0}} : one_u - {1'b0, d[F_D:0]};
    brdf_requant #(
        .IN_W(UW), .SHIFT(F_D - F_X), .OUT_W(W_X), .OUT_SIGNED(0), .ROUND(R_X), .OVF(OVF)
    ) u_t (
        .din(u), .dout(t)
    );
endmodule
