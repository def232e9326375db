// brdf_log2: stage log_norm of the explog unit (log2_unit::Log2Unit::norm): the clamp of d
// to (0, 1], the normaliser c = m 2^-k with m in [1, 2), and the read of the log2 segment
// table addressed by the top bits of m's fraction. Combinational: brdf_explog registers the
// outputs in log_norm_*; the two Horner steps follow in stages log_t and log_l.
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
    parameter ROM_FILE = ""
) (
    input  wire [W_D-1:0] d,
    output wire [W_K-1:0] k,
    output wire [FR-1:0]  r,
    output wire [W_A-1:0] a,
    output wire [W_B-1:0] b,
    output wire [W_C-1:0] c,
    output wire           back
);
    localparam integer MW = F_D + 1;  // m, c: uQ1.F_D
    wire signed [W_D-1:0] ds = d;
    wire signed [W_D-1:0] one = 1 <<< F_D;
    assign back = ds <= 0;
    wire above = ds > one;
    // The clamp: d <= 0 reads as 1 LSB, d > 1 as 1; in between d's low bits as they stand.
    wire [MW-1:0] c0 = back ? {{(MW - 1){1'b0}}, 1'b1}
                            : (above ? {1'b1, {(MW - 1){1'b0}}} : d[MW-1:0]);

    // The normaliser, steps 16, 8, 4, 2, 1 (those up to F_D); the loop unrolls. Each step
    // is a select, not an `if`: Verilator 5.006 counts the `if` branch of such a loop with
    // its condition evaluated after the loop (on the normalised m, never taken), so line
    // coverage listed a step every sample takes as never reached.
    function automatic [W_K+MW-1:0] normalise(input [MW-1:0] v);
        reg [MW-1:0] mm;
        reg [W_K-1:0] kk;
        reg [W_K-1:0] one_k;
        reg sh;
        integer j;
        begin
            mm = v;
            kk = {W_K{1'b0}};
            one_k = {{(W_K - 1){1'b0}}, 1'b1};
            for (j = 4; j >= 0; j = j - 1) begin
                // m < 2^(F_D + 1 - s), s = 2^j: its top s bits are zero, so m << s loses
                // nothing.
                sh = (1 << j) <= F_D && (mm >> (MW - (1 << j))) == {MW{1'b0}};
                mm = sh ? mm << (1 << j) : mm;
                kk = sh ? kk + (one_k << j) : kk;
            end
            normalise = {kk, mm};
        end
    endfunction
    /* verilator lint_off UNUSEDSIGNAL */
    wire [MW-1:0] m;  // m[F_D] is the leading 1
    /* verilator lint_on UNUSEDSIGNAL */
    assign {k, m} = normalise(c0);

    // The segment: the SEG_BITS bits below the leading 1, r the bits below them.
    brdf_seg_rom #(
        .SEG_BITS(SEG_BITS), .FR(FR), .W_A(W_A), .W_B(W_B), .W_C(W_C), .ROM_W(ROM_W),
        .ROM_FILE(ROM_FILE)
    ) u_rom (
        .f(m[F_D-1:0]), .r(r), .a(a), .b(b), .c(c)
    );
endmodule
