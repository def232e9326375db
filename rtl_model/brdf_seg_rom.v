// brdf_seg_rom: a segment table of the explog unit (seg_table::SegTable), one word
// a | b | c per segment, read COMBINATIONALLY in the stage that addresses it, and the split
// of the fraction that addresses it (both tables split theirs the same way).
//
//   f = | idx (SEG_BITS) | r (FR) |   --> r
//          '--> mem[idx] --> word = | a (W_A) | b (W_B) | c (W_C) |   MSB ... LSB
//
// Why combinational: the tables are small (a few dozen words) and the issue allows the
// explog unit at most two block RAMs; an asynchronous read cannot go into an iCE40 block
// RAM, so Yosys builds it from LUTs (a 5-input function per bit for 32 words). It also
// keeps the table read in the same stage as the address logic, as the model has it.
// The contents come from log_rom.hex / exp_rom.hex ($readmemh), either here through
// ROM_FILE or, when ROM_FILE is "", by whoever instantiates the unit (tb_brdf loads them
// into u_log2.u_rom.mem and u_exp_rom.mem at time 0).
`timescale 1ns / 1ps
module brdf_seg_rom #(
    parameter integer SEG_BITS = 5,
    parameter integer FR = 17,
    parameter integer W_A = 14,
    parameter integer W_B = 20,
    parameter integer W_C = 24,
    parameter integer ROM_W = 58,    // W_A + W_B + W_C
    parameter ROM_FILE = ""
) (
    input  wire [SEG_BITS+FR-1:0] f,
    output wire [FR-1:0]  r,
    output wire [W_A-1:0] a,
    output wire [W_B-1:0] b,
    output wire [W_C-1:0] c
);
    reg [ROM_W-1:0] mem [0:(1 << SEG_BITS)-1];
    wire [ROM_W-1:0] word;
    // One bit wide when the table has a single segment (the address is then unused).
    localparam integer IW = (SEG_BITS > 0) ? SEG_BITS : 1;
    generate
        if (ROM_FILE != "") begin : g_load
            initial $readmemh(ROM_FILE, mem);
        end
        if (SEG_BITS > 0) begin : g_read
            wire [IW-1:0] idx = f[SEG_BITS+FR-1 -: IW];
            assign word = mem[idx];
        end else begin : g_one
            assign word = mem[0];
        end
    endgenerate
    assign r = f[FR-1:0];
    assign a = word[ROM_W-1 -: W_A];
    assign b = word[W_B + W_C - 1 -: W_B];
    assign c = word[W_C-1:0];
endmodule
