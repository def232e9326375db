// brdf_isqrt: integer square root by the restoring digit recurrence, unrolled into
// combinational logic (angle_unit::isqrt_round in the Rust model).
//
//   v (W bits, W even) --[H = W/2 steps: rem = 4 rem + next bit pair;
//                         if rem >= 4 r + 1: rem -= 4 r + 1, r = 2 r + 1  else r = 2 r]
//                      --> r = floor(sqrt v), rem = v - r^2
//                      --[ROUND != 0: r + (rem > r)]--> root (H bits)
//
// The correction r + (v - r^2 > r) rounds to nearest: sqrt(v) >= r + 1/2 exactly when
// v > r^2 + r, and a square root of an integer is never half-way, so half-up and half-even
// agree. The remainder of the recurrence is v - r^2, so the correction needs no multiplier.
// The caller keeps the result below 2^H - 1 (the rounding cannot carry out).
//
// CUT (SPEC section 11, CUT_SQRT >> 1): bit j - 1 set puts a register after the j-th step
// (j = 1 .. H, counted from the first one executed, the top bit pair), holding rem, r and
// v (whose low bit pairs the later steps still need), loading on every en = ce && !rst
// edge; bit H - 1 is thus before the rounding correction. CUT = 0: combinational.
`timescale 1ns / 1ps
module brdf_isqrt #(
    parameter integer W = 8,
    parameter integer ROUND = 1,
    parameter [31:0] CUT = 0
) (
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire           clk,  // used by the cut registers only
    input  wire           en,
    /* verilator lint_on UNUSEDSIGNAL */
    input  wire [W-1:0]   v,
    output wire [W/2-1:0] root
);
    localparam integer H = W / 2;
    // rem <= 2 r < 2^(H+1) after each step; 4 rem + 3 before the subtraction needs H + 2 bits.
    localparam integer RMW = H + 2;
    // The state after step j (j = 0: before the first) at slice j of each vector.
    /* verilator lint_off UNUSEDSIGNAL */
    // Slice 0's rem and r are constant 0; a step's v keeps bit pairs already used.
    // split_var: each slice is its own signal to Verilator (one vector read by step j and
    // written by step j - 1 is not a combinational loop).
    wire [RMW*(H+1)-1:0] rem_s /* verilator split_var */;
    wire [H*(H+1)-1:0] r_s /* verilator split_var */;
    wire [W*(H+1)-1:0] v_s /* verilator split_var */;
    /* verilator lint_on UNUSEDSIGNAL */
    assign rem_s[0 +: RMW] = {RMW{1'b0}};
    assign r_s[0 +: H] = {H{1'b0}};
    assign v_s[0 +: W] = v;

    genvar j;
    generate
        for (j = 1; j <= H; j = j + 1) begin : g_step
            localparam integer I = H - j;  // the bit pair this step brings down
            /* verilator lint_off UNUSEDSIGNAL */
            // The shift keeps rem's low H bits (rem <= 2 r fits them before the last step).
            wire [RMW-1:0] rem_p = rem_s[(j-1)*RMW +: RMW];
            /* verilator lint_on UNUSEDSIGNAL */
            wire [H-1:0] r_p = r_s[(j-1)*H +: H];
            wire [W-1:0] v_p = v_s[(j-1)*W +: W];
            wire [RMW-1:0] rem_a = {rem_p[H-1:0], v_p[2*I+1], v_p[2*I]};
            wire [RMW-1:0] trial = {r_p, 2'b01};
            wire ge = rem_a >= trial;
            wire [RMW-1:0] rem_n = ge ? rem_a - trial : rem_a;
            wire [H-1:0] r_n;
            if (H > 1) begin : g_shift
                assign r_n = {r_p[H-2:0], ge};
            end else begin : g_one
                assign r_n = ge;
            end
            if (CUT[j-1]) begin : g_cut
                reg [RMW-1:0] rem_q = {RMW{1'b0}};
                reg [H-1:0] r_q = {H{1'b0}};
                reg [W-1:0] v_q = {W{1'b0}};
                always @(posedge clk) if (en) {rem_q, r_q, v_q} <= {rem_n, r_n, v_p};
                assign rem_s[j*RMW +: RMW] = rem_q;
                assign r_s[j*H +: H] = r_q;
                assign v_s[j*W +: W] = v_q;
            end else begin : g_comb
                assign rem_s[j*RMW +: RMW] = rem_n;
                assign r_s[j*H +: H] = r_n;
                assign v_s[j*W +: W] = v_p;
            end
        end
    endgenerate

    wire [RMW-1:0] rem = rem_s[H*RMW +: RMW];
    wire [H-1:0] r = r_s[H*H +: H];
    assign root = (ROUND != 0 && rem > {2'b00, r}) ? r + 1'b1 : r;
endmodule
