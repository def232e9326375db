// brdf_mul_n: stage mul_n of the explog unit (mul_n::MulN): P = n L, the exp2 unit's
// argument, and the range check of n. Combinational when CUT = 0.
//
//   L sQ.F_L (W_L) --*--|0|--[sum]--|2|--[max(., -(I_MAX + 1))]--|1|-- full (frac F_L) --[requant `p`]--> P sQ.F_P (W_P)
//   n uQ.0 (W_N) ----/
//   n = 0 or n > N_MAX --> bad (output 0, as the paper unit's zero ROM word gives)
//
// The clamp from below at -(I_MAX + 1), where the output is 0 whatever the fraction, keeps
// P's narrow format from overflowing. The product keeps its operands' widths (a W_L x
// (W_N + 1) multiplier; L <= 0 and n >= 0, so no wider sum is needed).
//
// CUT (SPEC section 11, CUT_MUL_N; mul_n::MulN::cost names the same places), each register
// loading on every en = ce && !rst edge: bit 0 after the product l n (n registered beside
// it for the range check), bit 2 after the slices' sum of bit 8 (the product itself
// without it), before the clamp's compare (n beside it), bit 1 after the clamp (the range
// check's flag beside it; with bit 2, after the compare, the outcome registered and the
// mux after it), before the requantisation. Bit 2 is the newest: its place is
// between bits 0 and 1, its number the next free one, so that every configuration built
// with bits 0 and 1 keeps its CUT_MUL_N value. Why bit 2: on the UP5K the slices' sum (a
// carry chain) and the compare (another) with the mux into bit 1's register (its clamp
// reaches the register's reset through a global buffer) placed 28.96 ns in one cycle (the
// teapot unit at 40 MHz's cuts, seed 1), over 40 MHz's 25 ns; bit 2 puts them in two.
// Bit 8 (with bit 0; set only for the UP5K, cost::dsp::CUT_SLICES_BIT):
// L wider than a SB_MAC16 (17 to 32 bits, n at most 15) is cut into its low 16 bits
// (unsigned) and its high bits (signed), each product its own block as mul2dsp would slice
// it, registered apart, their sum after the register (as in brdf_seg_step; same values
// and latency).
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
    // Unread where CUT bit 8 takes the slices apart.
    /* verilator lint_off UNUSEDSIGNAL */
    wire signed [PW-1:0] prod_n = ls * ns;
    /* verilator lint_on UNUSEDSIGNAL */
    // The product (after bit 0's register and the slices' sum) and n beside it, before
    // bit 2's register; prod and nc after it.
    wire signed [PW-1:0] prod_s;
    wire [W_N-1:0] nc_s;
    wire signed [PW-1:0] prod;
    wire [W_N-1:0] nc;
    // The slices of CUT bit 8: L's low SL bits times n (unsigned, one block, as mul2dsp
    // cuts a signed product) and its high bits times n with a sign bit (signed).
    localparam integer SL = 16;
    localparam integer LW = SL + W_N;  // l[SL-1:0] x n
    localparam integer HW = W_L - SL + W_N + 1;  // l[W_L-1:SL] x ns
    generate
        if (CUT[0] && CUT[8] && W_L > 16 && W_L <= 32 && W_N <= 15) begin : g_slices
            wire [SL-1:0] l_lo = l[SL-1:0];
            wire signed [W_L-SL-1:0] l_hi = ls[W_L-1:SL];
            // Kept: each slice's register stays in the fabric (see g_cut).
            (* keep *) wire [LW-1:0] p_lo;
            (* keep *) wire signed [HW-1:0] p_hi;
            assign p_lo = l_lo * n;
            assign p_hi = l_hi * ns;
            reg [LW-1:0] p_lo_q = 0;
            reg signed [HW-1:0] p_hi_q = 0;
            reg [W_N-1:0] n_q = 0;
            always @(posedge clk) if (en) {p_lo_q, p_hi_q, n_q} <= {p_lo, p_hi, n};
            wire signed [PW-1:0] lo_x = {{(PW - LW){1'b0}}, p_lo_q};
            wire signed [PW-1:0] hi_x = {{(PW - HW){p_hi_q[HW-1]}}, p_hi_q};
            assign prod_s = (hi_x <<< SL) + lo_x;
            assign nc_s = n_q;
        end else if (CUT[0]) begin : g_cut
            reg signed [PW-1:0] prod_q = 0;
            reg [W_N-1:0] n_q = 0;
            // Kept: Yosys's ice40_dsp would pack this register into the SB_MAC16
            // (its output register, behind the block's adder), a configuration
            // iCEcube2 has no delay for (docs/calibration.md, "SB_MAC16 timing").
            (* keep *) wire signed [PW-1:0] prod_k;
            assign prod_k = prod_n;
            always @(posedge clk) if (en) {prod_q, n_q} <= {prod_k, n};
            assign {prod_s, nc_s} = {prod_q, n_q};
        end else begin : g_comb
            assign {prod_s, nc_s} = {prod_n, n};
        end
    endgenerate

    // CUT bit 2: the product (the slices' sum) and n registered before the clamp's compare.
    generate
        if (CUT[2]) begin : g_cut2
            reg signed [PW-1:0] prod_q2 = 0;
            reg [W_N-1:0] n_q2 = 0;
            // Kept, as g_cut's: without bit 0 this register follows the product directly,
            // and ice40_dsp would pack it into the SB_MAC16.
            (* keep *) wire signed [PW-1:0] prod_k2;
            assign prod_k2 = prod_s;
            always @(posedge clk) if (en) {prod_q2, n_q2} <= {prod_k2, nc_s};
            assign {prod, nc} = {prod_q2, n_q2};
        end else begin : g_comb2
            assign {prod, nc} = {prod_s, nc_s};
        end
    endgenerate
    wire signed [FW-1:0] prod_x = {{(FW - PW){prod[PW-1]}}, prod};
    localparam integer W_IM = LOW - F_L;  // I_MAX + 1 and a sign bit
    localparam integer IM1 = I_MAX + 1;
    wire signed [FW-1:0] lo_mag = {{(FW - W_IM){1'b0}}, IM1[W_IM-1:0]} <<< F_L;
    wire signed [FW-1:0] lo = -lo_mag;
    // prod < -(I_MAX + 1) 2^F_L exactly when floor(prod 2^-F_L) < -(I_MAX + 1): the compare
    // on the integer bits only (a carry chain of FW - F_L bits, not FW).
    localparam integer WI = FW - F_L;
    wire signed [WI-1:0] prod_int = prod_x[FW-1:F_L];
    /* verilator lint_off UNUSEDSIGNAL */
    wire signed [WI-1:0] lo_int = lo[FW-1:F_L];  // lo's low F_L bits are 0
    /* verilator lint_on UNUSEDSIGNAL */
    // Unread where bit 1's register holds the compare's outcome (bits 1 and 2).
    /* verilator lint_off UNUSEDSIGNAL */
    wire signed [FW-1:0] full_n = (prod_int < lo_int) ? lo : prod_x;
    /* verilator lint_on UNUSEDSIGNAL */

    // 1 <= n <= N_MAX; when N_MAX = 2^W_N - 1 every nonzero n is in range (and a comparison
    // with it would be constant).
    wire bad_n;
    generate
        if (N_MAX == (1 << W_N) - 1) begin : g_full
            assign bad_n = nc == {W_N{1'b0}};
        end else begin : g_partial
            assign bad_n = (nc == {W_N{1'b0}}) || (nc > N_MAX[W_N-1:0]);
        end
    endgenerate

    // CUT bit 1: the clamped product and the flag registered, before the requantisation.
    // With bit 2 the register holds the compare's outcome and the product instead, the
    // clamp's mux after it: same values. Why: on the UP5K (teapot unit at 40 MHz, bits 0,
    // 2, 1) the compare's chain and the mux placed 25.4 ns, the mux becoming the
    // register's synchronous reset, reached through a global buffer (5.4 ns of it).
    // Without bit 2 the register is as it always was (every configuration built before
    // keeps its netlist).
    wire signed [FW-1:0] full;
    generate
        if (CUT[1] && CUT[2]) begin : g_cut1_flag
            reg signed [FW-1:0] prod_q1 = 0;
            reg below_q = 1'b0;
            reg bad_q = 1'b0;
            always @(posedge clk)
                if (en) {prod_q1, below_q, bad_q} <= {prod_x, prod_int < lo_int, bad_n};
            assign full = below_q ? lo : prod_q1;
            assign bad = bad_q;
        end else if (CUT[1]) begin : g_cut1
            reg signed [FW-1:0] full_q = 0;
            reg bad_q = 1'b0;
            always @(posedge clk) if (en) {full_q, bad_q} <= {full_n, bad_n};
            assign {full, bad} = {full_q, bad_q};
        end else begin : g_comb1
            assign {full, bad} = {full_n, bad_n};
        end
    endgenerate

    brdf_requant #(
        .IN_W(FW), .SHIFT(F_L - F_P), .OUT_W(W_P), .OUT_SIGNED(1), .ROUND(ROUND), .OVF(OVF)
    ) u_p (
        .din(full), .dout(p)
    );
endmodule
