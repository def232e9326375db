// brdf_log2: stage log_norm of the explog unit (log2_unit::Log2Unit::norm): the clamp of d
// to (0, 1], the normaliser c = m 2^-k with m in [1, 2), and the read of the log2 segment
// table addressed by the top bits of m's fraction. Combinational when CUT = 0: brdf_explog
// registers the outputs in log_norm_*; the two Horner steps follow in stages log_t and log_l.
//
//   d sQ1.F_D --clamp[1 LSB, 1]--> c uQ1.F_D --[<< 16 | 8 | 4 | 2 | 1 while below 2^F_D]--> m, k
//   d <= 0 --> back                               m = 1.| idx (SEG_BITS) | r (FR) |
//                                                            |               '--> r
//                                                            '--[brdf_seg_rom]--> a, b, c
//
// A back-facing d reads as one LSB (its output is killed later; the normaliser then sees a
// value it handles like any other). The normaliser is a logarithmic shifter: each step
// shifts by s when the top s bits of m are all zero, and adds s to k. Only the steps with
// s <= F_D exist (as in the model), and since c >= 1 LSB, k <= F_D fits W_K bits.
//
// CUT (SPEC section 11, CUT_LOG_NORM; log2_unit::Log2Unit::cost names the same places):
// bit 0 a register after the clamp, bit 1 + i after the normaliser's step i (i = 0 the
// largest step, 16 when F_D >= 16), so the last bit stands before the table read. Each
// register holds {back, k, m} and loads on every en = ce && !rst edge; a bit set elaborates
// its register (generate), a bit clear a wire.
//
//   d --clamp--|0|--step 16--|1|--step 8--|2|-- .. --step 1--|NS|--[table read]--> a, b, c
`timescale 1ns / 1ps
module brdf_log2 #(
    parameter integer W_D = 24,
    parameter integer F_D = 22,
    parameter integer W_K = 5,
    parameter integer SEG_BITS = 5,
    parameter integer FR = 17,       // F_D - SEG_BITS
    parameter integer W_A = 14,
    parameter integer W_B = 20,
    parameter integer W_C = 24,
    parameter integer ROM_W = 58,    // W_A + W_B + W_C
    parameter ROM_FILE = "",
    parameter [31:0] CUT = 0
) (
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire           clk,  // used by the cut registers only
    input  wire           en,
    /* verilator lint_on UNUSEDSIGNAL */
    input  wire [W_D-1:0] d,
    output wire [W_K-1:0] k,
    output wire [FR-1:0]  r,
    output wire [W_A-1:0] a,
    output wire [W_B-1:0] b,
    output wire [W_C-1:0] c,
    output wire           back
);
    localparam integer MW = F_D + 1;  // m, c: uQ1.F_D
    // The normaliser's steps: 2^(NS-1) .. 1, those up to F_D.
    localparam integer NS = (F_D >= 16) ? 5 : (F_D >= 8) ? 4 : (F_D >= 4) ? 3 : (F_D >= 2) ? 2 : 1;
    localparam integer SW = 1 + W_K + MW;  // a cut register: {back, k, m}
    // back: d <= 0; above: d > 1. As bit tests (the sign, d's integer bits, any fraction
    // bit), not compares: Yosys builds a compare with a constant as a carry chain over
    // all of d, the longest part of the clamp on the placed path.
    wire neg = d[W_D-1];
    wire frac = |d[F_D-1:0];
    wire back0 = neg || (d[W_D-2:F_D] == {(W_D - 1 - F_D){1'b0}} && !frac);
    wire above;
    generate
        if (W_D == F_D + 2) begin : g_above_one
            assign above = !neg && d[F_D] && frac;  // 1.x with x > 0
        end else begin : g_above
            assign above = !neg && (d[W_D-2:F_D+1] != {(W_D - 2 - F_D){1'b0}} || (d[F_D] && frac));
        end
    endgenerate
    // The clamp: d <= 0 reads as 1 LSB, d > 1 as 1; in between d's low bits as they stand.
    wire [MW-1:0] c0 = back0 ? {{(MW - 1){1'b0}}, 1'b1}
                             : (above ? {1'b1, {(MW - 1){1'b0}}} : d[MW-1:0]);

    // Point i (0 .. NS): {back, k, m} after the clamp (i = 0) or after step i - 1, before
    // (s_*) and after (q_*) its cut bit. Marked split_var, so that the linter and the
    // simulator see each point as its own signal (one vector reads as a loop through
    // its own bits, UNOPTFLAT).
    wire [SW*(NS+1)-1:0] s_pts /*verilator split_var*/;
    wire [SW*(NS+1)-1:0] q_pts /*verilator split_var*/;
    assign s_pts[SW-1:0] = {back0, {W_K{1'b0}}, c0};
    genvar i;
    generate
        for (i = 0; i <= NS; i = i + 1) begin : g_pt
            if (CUT[i]) begin : g_cut
                reg [SW-1:0] q = {SW{1'b0}};
                always @(posedge clk) if (en) q <= s_pts[i*SW +: SW];
                assign q_pts[i*SW +: SW] = q;
            end else begin : g_wire
                assign q_pts[i*SW +: SW] = s_pts[i*SW +: SW];
            end
            if (i < NS) begin : g_step
                // Step i shifts by 2^(NS-1-i) when m's top that many bits are zero (m <
                // 2^(F_D + 1 - s): the shift loses nothing).
                localparam integer S = 1 << (NS - 1 - i);
                wire [SW-1:0] pt = q_pts[i*SW +: SW];
                wire [MW-1:0] mm = pt[MW-1:0];
                wire [W_K-1:0] kk = pt[MW +: W_K];
                wire [W_K-1:0] s_k = {{(W_K - 1){1'b0}}, 1'b1} << (NS - 1 - i);
                wire sh = mm[MW-1 -: S] == {S{1'b0}};
                assign s_pts[(i+1)*SW +: SW] = {pt[SW-1], sh ? kk + s_k : kk, sh ? mm << S : mm};
            end
        end
    endgenerate
    /* verilator lint_off UNUSEDSIGNAL */
    wire [MW-1:0] m;  // m[F_D] is the leading 1
    /* verilator lint_on UNUSEDSIGNAL */
    assign {back, k, m} = q_pts[NS*SW +: SW];

    // The segment: the SEG_BITS bits below the leading 1, r the bits below them.
    brdf_seg_rom #(
        .SEG_BITS(SEG_BITS), .FR(FR), .W_A(W_A), .W_B(W_B), .W_C(W_C), .ROM_W(ROM_W),
        .ROM_FILE(ROM_FILE)
    ) u_rom (
        .f(m[F_D-1:0]), .r(r), .a(a), .b(b), .c(c)
    );
endmodule
