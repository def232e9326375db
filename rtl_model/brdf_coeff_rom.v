// brdf_coeff_rom: the coefficient ROM (coeff_rom::Rom), one word per exponent n in
// 1..N_MAX, read synchronously: the word is registered on the clock edge that loads the
// stage register it belongs to (en), as a block RAM's output register would be. With an
// exponent set (chebrdf --n-set, N_BASE = 0) it holds N_WORDS words and n is the material
// index: word i at address i, and an index >= N_WORDS reads the all-zero word.
//
//   word(n) = | a (W_AB) | b (W_AB) | c (W_C) | e (W_E) | x_cut (W_X) |   MSB ... LSB
//
//   n --[1 <= n <= N_MAX ?]--+--> addr n - 1 --> mem --|q|--+
//                            +-----------------> bad --|r|--+--[bad ? 0]--> word
//
// An exponent outside 1..N_MAX reads the all-zero word (x_cut = 0: every argument lies
// beyond the cut, so the output is 0). The contents come from rom.hex ($readmemh), either
// here through ROM_FILE or, when ROM_FILE is "", by whoever instantiates the unit
// (tb_brdf loads <vectors>/rom.hex into u_rom.mem at time 0).
`timescale 1ns / 1ps
module brdf_coeff_rom #(
    parameter integer N_MAX = 1000,
    parameter integer W_N = 10,
    parameter integer ROM_W = 67,
    parameter ROM_FILE = "rom.hex",
    parameter integer N_WORDS = N_MAX,  // words held
    parameter integer N_BASE = 1        // the code of word 0: 1 (n), 0 (an index)
) (
    input  wire             clk,
    input  wire             en,
    input  wire [W_N-1:0]   n,
    output wire [ROM_W-1:0] word
);
    reg [ROM_W-1:0] mem [0:N_WORDS-1];
    generate
        if (ROM_FILE != "") begin : g_load
            initial $readmemh(ROM_FILE, mem);
        end
    endgenerate

    // The memory's address width; W_N can be one bit wider (n_max a power of two).
    localparam integer AW = (N_WORDS > 1) ? $clog2(N_WORDS) : 1;
    wire ok;
    /* verilator lint_off UNUSEDSIGNAL */
    wire [W_N-1:0] idx;  // < N_WORDS: the bits above AW are 0
    /* verilator lint_on UNUSEDSIGNAL */
    generate
        if (N_BASE == 0) begin : g_index
            // 0 <= index < N_WORDS; when N_WORDS = 2^W_N every code is in the set.
            if (N_WORDS >= (1 << W_N)) begin : g_full
                assign ok = 1'b1;
            end else begin : g_partial
                assign ok = n < N_WORDS[W_N-1:0];
            end
            assign idx = ok ? n : {W_N{1'b0}};
        end else begin : g_exp
            // 1 <= n <= N_MAX; when N_MAX = 2^W_N - 1 every nonzero n is in range (and a
            // comparison with it would be constant).
            if (N_MAX == (1 << W_N) - 1) begin : g_full
                assign ok = n != {W_N{1'b0}};
            end else begin : g_partial
                assign ok = (n != {W_N{1'b0}}) && (n <= N_MAX[W_N-1:0]);
            end
            assign idx = ok ? n - 1'b1 : {W_N{1'b0}};
        end
    endgenerate
    wire [AW-1:0] addr = idx[AW-1:0];
    reg [ROM_W-1:0] q = {ROM_W{1'b0}};
    reg bad = 1'b0;
    always @(posedge clk) begin
        if (en) begin
            q <= mem[addr];
            bad <= !ok;
        end
    end
    assign word = bad ? {ROM_W{1'b0}} : q;
endmodule
