// brdf_seg_step: one Horner step of a segment table (horner::mac, seg_table step1/step2):
// y = m r + (k << K_SHIFT), rounded by one requantisation point. Combinational when CUT = 0.
//
//   m (sQ, W_M) ---*--(+)-- full (frac FM + FR) --[requant: SHIFT, ROUND, OVF]--> y  sQ, OUT_W
//   r (uQ0.FR) ----/   |
//   k (sQ, W_K) --<< K_SHIFT
//
// r has FR fraction bits; k is aligned to the product m r by K_SHIFT: FR when m and k are on
// the same grid (step 1: a and b), FR + FT - FC in step 2, where t keeps FT >= FC fraction
// bits (seg_table::SegTable::build says why) and c is on the coefficients' grid FC. The product and the sum are exact (the operands keep their own widths,
// so Yosys builds a W_M x (FR + 1) multiplier, not one of the sum's width); only the
// requantiser drops bits. Step 1 (t = a r + b) and step 2 (l or 2^f = t r + c) of both tables
// are instances of this module with their own widths.
//
// CUT bit 0 (SPEC section 11: CUT_LOG_T, CUT_LOG_L, CUT_EXP_T, CUT_EXP_Y): a register after
// the product m r (k registered beside it; loading on every en = ce && !rst edge), before
// the addend and the requantisation: two sub-stages.
//
// CUT bit 8 (with bit 0; set only for the UP5K, cost::dsp::CUT_SLICES_BIT): m wider than a
// SB_MAC16 (17 to 32 bits, r at most 15) is cut into its low 16 bits (unsigned) and its
// high bits (signed), each product its own block as mul2dsp would slice it, registered apart; their sum moves after
// the register, beside the addend. Same values, same latency: only where the sum is. Yosys
// 0.23 otherwise sums the slices in the second block's adder, fed by the first block
// (multiplier, a DSP-to-DSP net and the adder on one path; docs/calibration.md, "SB_MAC16
// timing").
`timescale 1ns / 1ps
module brdf_seg_step #(
    parameter integer W_M = 14,
    parameter integer FR = 17,
    parameter integer W_K = 20,
    parameter integer K_SHIFT = 17,
    parameter integer SHIFT = 17,
    parameter integer OUT_W = 24,
    parameter integer ROUND = 1,
    parameter integer OVF = 0,
    parameter [31:0] CUT = 0
) (
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire             clk,  // used by the cut register only
    input  wire             en,
    /* verilator lint_on UNUSEDSIGNAL */
    input  wire [W_M-1:0]   m,
    input  wire [FR-1:0]    r,
    input  wire [W_K-1:0]   k,
    output wire [OUT_W-1:0] y
);
    // |m r| < 2^(W_M + FR - 1) and |k << K_SHIFT| <= 2^(W_K + K_SHIFT - 1): the sum fits FW bits.
    localparam integer PW = W_M + FR + 1;
    localparam integer KW = W_K + K_SHIFT;
    localparam integer FW = ((PW > KW) ? PW : KW) + 1;
    wire signed [W_M-1:0] ms = m;
    wire signed [FR:0] rs = {1'b0, r};  // unsigned r, a sign bit added
    // Unread where CUT bit 8 takes the slices apart.
    /* verilator lint_off UNUSEDSIGNAL */
    wire signed [PW-1:0] prod_n = ms * rs;
    /* verilator lint_on UNUSEDSIGNAL */
    wire signed [PW-1:0] prod;
    wire [W_K-1:0] kc;
    // The slices of CUT bit 8: m's low SL bits times r (unsigned, one block, as mul2dsp
    // cuts a signed product) and its high bits times r with a sign bit (signed).
    localparam integer SL = 16;
    localparam integer LW = SL + FR;  // m[SL-1:0] x r
    localparam integer HW = W_M - SL + FR + 1;  // m[W_M-1:SL] x rs
    generate
        if (CUT[0] && CUT[8] && W_M > 16 && W_M <= 32 && FR <= 15) begin : g_slices
            wire [SL-1:0] m_lo = m[SL-1:0];
            wire signed [W_M-SL-1:0] m_hi = ms[W_M-1:SL];
            // Kept: each slice's register stays in the fabric (see g_cut).
            (* keep *) wire [LW-1:0] p_lo;
            (* keep *) wire signed [HW-1:0] p_hi;
            assign p_lo = m_lo * r;
            assign p_hi = m_hi * rs;
            reg [LW-1:0] p_lo_q = 0;
            reg signed [HW-1:0] p_hi_q = 0;
            reg [W_K-1:0] k_q = 0;
            always @(posedge clk) if (en) {p_lo_q, p_hi_q, k_q} <= {p_lo, p_hi, k};
            wire signed [PW-1:0] lo_x = {{(PW - LW){1'b0}}, p_lo_q};
            wire signed [PW-1:0] hi_x = {{(PW - HW){p_hi_q[HW-1]}}, p_hi_q};
            assign prod = (hi_x <<< SL) + lo_x;
            assign kc = k_q;
        end else if (CUT[0]) begin : g_cut
            reg signed [PW-1:0] prod_q = 0;
            reg [W_K-1:0] k_q = 0;
            // Kept: Yosys's ice40_dsp would pack this register into the SB_MAC16
            // (its output register, behind the block's adder), a configuration
            // iCEcube2 has no delay for (docs/calibration.md, "SB_MAC16 timing").
            (* keep *) wire signed [PW-1:0] prod_k;
            assign prod_k = prod_n;
            always @(posedge clk) if (en) {prod_q, k_q} <= {prod_k, k};
            assign {prod, kc} = {prod_q, k_q};
        end else begin : g_comb
            assign {prod, kc} = {prod_n, k};
        end
    endgenerate
    wire signed [FW-1:0] prod_x = {{(FW - PW){prod[PW-1]}}, prod};
    wire signed [FW-1:0] k_x = {{(FW - W_K){kc[W_K-1]}}, kc};
    wire signed [FW-1:0] full = prod_x + (k_x <<< K_SHIFT);

    brdf_requant #(
        .IN_W(FW), .SHIFT(SHIFT), .OUT_W(OUT_W), .OUT_SIGNED(1), .ROUND(ROUND), .OVF(OVF)
    ) u_rq (
        .din(full), .dout(y)
    );
endmodule
