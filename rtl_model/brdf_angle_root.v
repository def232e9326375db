// brdf_angle_root: stage 1 of the angle unit (angle_unit::AngleUnit::root): the clamp of
// d to [0, 1], u = 1 - d, the chord s = sqrt(2 u) and the correction polynomial
// q = (k1 + k2 s^2) s^2, with s^2 = 2 u known exactly. Combinational when the cuts are 0.
//
//   d --clamp[0,1]--> u = 1 - d --+--> radicand = u << (2 F_S + 1 - F_D) --[isqrt `sqrt`]--> s
//   (sQ1.F_D)         F_D+1 bits  +--> p = k1 + k2 (2u) ----------[requant `poly`]--> p uQ0.F_K
//                                 +--> q = p (2u) ----------------[requant `poly`]--> q uQ0.F_Q
//   d <= 0 --> back
//
// Cuts (SPEC section 11; registers load on every en = ce && !rst edge). u is computed once,
// in the first sub-stage; both paths start from it:
//   sqrt path, CUT_SQRT (H + 1 bits, H = W_S = RW / 2 steps): bit 0 = a register after the
//     radicand, bit j (1 <= j <= H) = after step j of the recurrence (brdf_isqrt), bit H
//     before the rounding correction;
//   poly path, CUT_POLY (3 bits): bit 0 = after p_full (p_full and u), bit 1 = after p's
//     requantisation (p and u), bit 2 = after q_full = p u (before q's requantisation).
// DEPTH = 1 + max(popcount CUT_SQRT, popcount CUT_POLY) sub-stages: the shorter path is
// padded with brdf_delay registers at its end, and back travels DEPTH - 1 registers.
//
//   u --[CUT_SQRT 0]--radicand--isqrt step 1--[CUT_SQRT 1]-- .. step H--[CUT_SQRT H]--round--pad--> s
//   u --p_full--[CUT_POLY 0]--requant p--[CUT_POLY 1]--q_full--[CUT_POLY 2]--requant q--pad--> q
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
    parameter integer OVF = 0,
    parameter [31:0] CUT_SQRT = 0,
    parameter [31:0] CUT_POLY = 0,
    parameter [31:0] DEPTH = 1
) (
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire           clk,  // used by the cut registers only
    input  wire           en,
    /* verilator lint_on UNUSEDSIGNAL */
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
    wire back_n = d[W_D-1] | ~(|d);
    wire above = !back_n && (d > one_d);
    wire [UW-1:0] u = back_n ? one_u : (above ? {UW{1'b0}} : one_u - d[UW-1:0]);

    // The sub-stages each path takes, and the padding that brings both to DEPTH. The
    // popcounts are the usual constant expression (pairs, nibbles, then the bytes summed by
    // a multiply) rather than a function: Verilator's line coverage counts an elaboration-time
    // function's body as a line point that no vector can reach.
    localparam [31:0] S2 = CUT_SQRT - ((CUT_SQRT >> 1) & 32'h5555_5555);
    localparam [31:0] S4 = (S2 & 32'h3333_3333) + ((S2 >> 2) & 32'h3333_3333);
    localparam [31:0] S8 = (S4 + (S4 >> 4)) & 32'h0F0F_0F0F;
    localparam [31:0] POP_SQRT = (S8 * 32'h0101_0101) >> 24;
    localparam [31:0] Q2 = CUT_POLY - ((CUT_POLY >> 1) & 32'h5555_5555);
    localparam [31:0] Q4 = (Q2 & 32'h3333_3333) + ((Q2 >> 2) & 32'h3333_3333);
    localparam [31:0] Q8 = (Q4 + (Q4 >> 4)) & 32'h0F0F_0F0F;
    localparam [31:0] POP_POLY = (Q8 * 32'h0101_0101) >> 24;
    localparam integer PAD_S = DEPTH - 1 - POP_SQRT;
    localparam integer PAD_Q = DEPTH - 1 - POP_POLY;
    brdf_delay #(.W(1), .DEPTH(DEPTH)) u_back_d (.clk(clk), .en(en), .din(back_n), .dout(back));

    // RW - UW = RSH may be 0: a zero replication inside a concatenation is legal (and
    // accepted by Icarus, Verilator and Yosys).
    wire [RW-1:0] radicand_n = {{(RW - UW){1'b0}}, u} << RSH;
    wire [RW-1:0] radicand;
    brdf_delay #(.W(RW), .DEPTH(CUT_SQRT[0] ? 2 : 1)) u_rad_d (
        .clk(clk), .en(en), .din(radicand_n), .dout(radicand)
    );
    wire [W_S-1:0] s_n;
    brdf_isqrt #(.W(RW), .ROUND(R_SQRT), .CUT(CUT_SQRT >> 1)) u_sqrt (
        .clk(clk), .en(en), .v(radicand), .root(s_n)
    );
    brdf_delay #(.W(W_S), .DEPTH(PAD_S + 1)) u_s_pad (.clk(clk), .en(en), .din(s_n), .dout(s));

    // p = k1 + k2 s^2 with frac F_K + F_D - 1 (u read with F_D - 1 fraction bits is 2u).
    localparam integer PW = F_K + F_D + 2;
    wire [W_K-1:0] k1 = K1[W_K-1:0];
    wire [W_K-1:0] k2 = K2[W_K-1:0];
    wire signed [PW-1:0] k1x = {{(PW - W_K){1'b0}}, k1};
    wire signed [PW-1:0] k2x = {{(PW - W_K){1'b0}}, k2};
    wire signed [PW-1:0] ux0 = {{(PW - UW){1'b0}}, u};
    wire signed [PW-1:0] p_full_n = (k1x <<< (F_D - 1)) + k2x * ux0;
    // CUT_POLY bit 0: p_full and u (q's multiplier needs it) registered.
    wire signed [PW-1:0] p_full, ux1;
    brdf_delay #(.W(2 * PW), .DEPTH(CUT_POLY[0] ? 2 : 1)) u_poly_c0 (
        .clk(clk), .en(en), .din({p_full_n, ux0}), .dout({p_full, ux1})
    );
    wire [W_K-1:0] p_n;
    brdf_requant #(
        .IN_W(PW), .SHIFT(F_D - 1), .OUT_W(W_K), .OUT_SIGNED(0), .ROUND(R_POLY), .OVF(OVF)
    ) u_p (
        .din(p_full), .dout(p_n)
    );
    // CUT_POLY bit 1: p and u registered.
    wire [W_K-1:0] p;
    wire signed [PW-1:0] ux;
    brdf_delay #(.W(W_K + PW), .DEPTH(CUT_POLY[1] ? 2 : 1)) u_poly_c1 (
        .clk(clk), .en(en), .din({p_n, ux1}), .dout({p, ux})
    );

    // q = p s^2, frac F_K + F_D - 1.
    wire signed [PW-1:0] px = {{(PW - W_K){1'b0}}, p};
    wire signed [PW-1:0] q_full_n = px * ux;
    // CUT_POLY bit 2: q_full registered.
    wire signed [PW-1:0] q_full;
    brdf_delay #(.W(PW), .DEPTH(CUT_POLY[2] ? 2 : 1)) u_poly_c2 (
        .clk(clk), .en(en), .din(q_full_n), .dout(q_full)
    );
    wire [W_Q-1:0] q_n;
    brdf_requant #(
        .IN_W(PW), .SHIFT(F_K + F_D - 1 - F_Q), .OUT_W(W_Q), .OUT_SIGNED(0), .ROUND(R_POLY), .OVF(OVF)
    ) u_q (
        .din(q_full), .dout(q_n)
    );
    brdf_delay #(.W(W_Q), .DEPTH(PAD_Q + 1)) u_q_pad (.clk(clk), .en(en), .din(q_n), .dout(q));
endmodule
