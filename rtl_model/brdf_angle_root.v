// brdf_angle_root: stage 1 of the angle unit (angle_unit::AngleUnit::root): the clamp of
// d to [0, 1], u = 1 - d, the chord s = sqrt(2 u) and the correction polynomial
// q = (k1 + k2 s^2) s^2, with s^2 = 2 u known exactly. Combinational.
//
//   d --clamp[0,1]--> u = 1 - d --+--> radicand = u << (2 F_S + 1 - F_D) --[isqrt `sqrt`]--> s
//   (sQ1.F_D)         F_D+1 bits  +--> p = k1 + k2 (2u) ----------[requant `poly`]--> p uQ0.F_K
//                                 +--> q = p (2u) ----------------[requant `poly`]--> q uQ0.F_Q
//   d <= 0 --> back
//
// u reaches 1.0 (F_D + 1 bits) only for back-facing samples, whose output is forced to 0;
// it is still computed as the model does, so the registers compare in a waveform.
`timescale 1ns / 1ps
module brdf_angle_root #(
    parameter integer W_D = 24,
    parameter integer F_D = 22,
    parameter integer W_S = 16,
    parameter integer F_S = 15,
    parameter integer W_K = 18,
    parameter integer F_K = 18,
    parameter integer W_Q = 16,
    parameter integer F_Q = 16,
    parameter integer K1 = 10158,
    parameter integer K2 = 2154,
    parameter integer R_SQRT = 1,
    parameter integer R_POLY = 1,
    parameter integer OVF = 0
) (
    input  wire [W_D-1:0] d,
    output wire [W_S-1:0] s,
    output wire [W_Q-1:0] q,
    output wire           back
);
    localparam integer UW = F_D + 1;
    // The radicand carries s^2 = 2u <= 2 with 2 F_S fraction bits: 2 F_S + 2 bits, an even
    // width whose root has W_S = F_S + 1 bits (the largest, sqrt 2, rounds to well below
    // 2^W_S - 1).
    localparam integer RW = 2 * F_S + 2;
    localparam integer RSH = 2 * F_S + 1 - F_D;

    wire [W_D-1:0] one_d = {2'b01, {F_D{1'b0}}};
    wire [UW-1:0] one_u = {1'b1, {F_D{1'b0}}};
    assign back = d[W_D-1] | ~(|d);
    wire above = !back && (d > one_d);
    wire [UW-1:0] u = back ? one_u : (above ? {UW{1'b0}} : one_u - d[UW-1:0]);

    // RW - UW = RSH may be 0: a zero replication inside a concatenation is legal (and
    // accepted by Icarus, Verilator and Yosys).
    wire [RW-1:0] radicand = {{(RW - UW){1'b0}}, u} << RSH;
    brdf_isqrt #(.W(RW), .ROUND(R_SQRT)) u_sqrt (.v(radicand), .root(s));

    // p = k1 + k2 s^2 with frac F_K + F_D - 1 (u read with F_D - 1 fraction bits is 2u).
    localparam integer PW = F_K + F_D + 2;
    wire [W_K-1:0] k1 = K1[W_K-1:0];
    wire [W_K-1:0] k2 = K2[W_K-1:0];
    wire signed [PW-1:0] k1x = {{(PW - W_K){1'b0}}, k1};
    wire signed [PW-1:0] k2x = {{(PW - W_K){1'b0}}, k2};
    wire signed [PW-1:0] ux = {{(PW - UW){1'b0}}, u};
    wire signed [PW-1:0] p_full = (k1x <<< (F_D - 1)) + k2x * ux;
    wire [W_K-1:0] p;
    brdf_requant #(
        .IN_W(PW), .SHIFT(F_D - 1), .OUT_W(W_K), .OUT_SIGNED(0), .ROUND(R_POLY), .OVF(OVF)
    ) u_p (
        .din(p_full), .dout(p)
    );

    // q = p s^2, frac F_K + F_D - 1.
    wire signed [PW-1:0] px = {{(PW - W_K){1'b0}}, p};
    wire signed [PW-1:0] q_full = px * ux;
    brdf_requant #(
        .IN_W(PW), .SHIFT(F_K + F_D - 1 - F_Q), .OUT_W(W_Q), .OUT_SIGNED(0), .ROUND(R_POLY), .OVF(OVF)
    ) u_q (
        .din(q_full), .dout(q)
    );
endmodule
