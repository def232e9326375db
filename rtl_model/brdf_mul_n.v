// brdf_mul_n: stage mul_n of the explog unit (mul_n::MulN): P = n L, the exp2 unit's
// argument, and the range check of n. Combinational when CUT = 0.
//
//   L sQ.F_L (W_L) --*--[max(., -(I_MAX + 1))]-- full (frac F_L) --[requant `p`]--> P sQ.F_P (W_P)
//   n uQ.0 (W_N) ----/
//   n = 0 or n > N_MAX --> bad (output 0, as the paper unit's zero ROM word gives)
//
// The clamp from below at -(I_MAX + 1), where the output is 0 whatever the fraction, keeps
// CUT bit 0 (SPEC section 11, CUT_MUL_N): a register after the product l n (n registered
// beside it for the range check; loading on every en = ce && !rst edge), before the clamp
// and the requantisation: two sub-stages.
//
// P's narrow format from overflowing. The product keeps its operands' widths (a W_L x
// (W_N + 1) multiplier; L <= 0 and n >= 0, so no wider sum is needed).
`timescale 1ns / 1ps
module brdf_mul_n #(
    parameter integer N_MAX = 1000,
    parameter integer W_N = 10,
    parameter integer W_L = 27,
    parameter integer F_L = 21,
    parameter integer W_P = 19,
    parameter integer F_P = 14,
    parameter integer I_MAX = 9,
    parameter integer ROUND = 1,
    parameter integer OVF = 0,
    parameter [31:0] CUT = 0
) (
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire           clk,  // used by the cut register only
    input  wire           en,
    /* verilator lint_on UNUSEDSIGNAL */
    input  wire [W_L-1:0] l,
    input  wire [W_N-1:0] n,
    output wire [W_P-1:0] p,
    output wire           bad
);
    // Wide enough for the product and for the clamp's bound -(I_MAX + 1) 2^F_L.
    localparam integer PW = W_L + W_N + 1;
    localparam integer LOW = $clog2(I_MAX + 2) + F_L + 1;
    localparam integer FW = (PW > LOW) ? PW : LOW;
    wire signed [W_L-1:0] ls = l;
    wire signed [W_N:0] ns = {1'b0, n};
    wire signed [PW-1:0] prod_n = ls * ns;
    wire signed [PW-1:0] prod;
    wire [W_N-1:0] nc;
    generate
        if (CUT[0]) begin : g_cut
            reg signed [PW-1:0] prod_q = 0;
            reg [W_N-1:0] n_q = 0;
            always @(posedge clk) if (en) {prod_q, n_q} <= {prod_n, n};
            assign {prod, nc} = {prod_q, n_q};
        end else begin : g_comb
            assign {prod, nc} = {prod_n, n};
        end
    endgenerate
    wire signed [FW-1:0] prod_x = {{(FW - PW){prod[PW-1]}}, prod};
    localparam integer W_IM = LOW - F_L;  // I_MAX + 1 and a sign bit
    localparam integer IM1 = I_MAX + 1;
    wire signed [FW-1:0] lo_mag = {{(FW - W_IM){1'b0}}, IM1[W_IM-1:0]} <<< F_L;
    wire signed [FW-1:0] lo = -lo_mag;
    wire signed [FW-1:0] full = (prod_x < lo) ? lo : prod_x;

    brdf_requant #(
        .IN_W(FW), .SHIFT(F_L - F_P), .OUT_W(W_P), .OUT_SIGNED(1), .ROUND(ROUND), .OVF(OVF)
    ) u_p (
        .din(full), .dout(p)
    );

    // 1 <= n <= N_MAX; when N_MAX = 2^W_N - 1 every nonzero n is in range (and a comparison
    // with it would be constant).
    generate
        if (N_MAX == (1 << W_N) - 1) begin : g_full
            assign bad = nc == {W_N{1'b0}};
        end else begin : g_partial
            assign bad = (nc == {W_N{1'b0}}) || (nc > N_MAX[W_N-1:0]);
        end
    endgenerate
endmodule
