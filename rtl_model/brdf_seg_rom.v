// brdf_seg_rom: a segment table of the explog unit (seg_table::SegTable), one word
// a | b | c per segment, read COMBINATIONALLY in the stage that addresses it.
//
//   idx (SEG_BITS) --> mem[idx] --> word = | a (W_A) | b (W_B) | c (W_C) |   MSB ... LSB
//
// Why combinational: the tables are small (a few dozen words) and the issue allows the
// explog unit at most two block RAMs; an asynchronous read cannot go into an iCE40 block
// RAM, so Yosys builds it from LUTs (a 5-input function per bit for 32 words). It also
// keeps the table read in the same stage as the address logic, as the model has it.
// The contents come from log_rom.hex / exp_rom.hex ($readmemh), either here through
// ROM_FILE or, when ROM_FILE is "", by whoever instantiates the unit (tb_brdf loads them
// into u_log2.u_rom.mem and u_exp2.u_rom.mem at time 0).
`timescale 1ns / 1ps
module brdf_seg_rom #(
    parameter integer SEG_BITS = 5,
    parameter integer ROM_W = 58,
    parameter ROM_FILE = ""
) (
    // One bit wide when the table has a single segment (the address is then unused).
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire [((SEG_BITS > 0) ? SEG_BITS : 1)-1:0] idx,
    /* verilator lint_on UNUSEDSIGNAL */
    output wire [ROM_W-1:0] word
);
    reg [ROM_W-1:0] mem [0:(1 << SEG_BITS)-1];
    generate
        if (ROM_FILE != "") begin : g_load
            initial $readmemh(ROM_FILE, mem);
        end
        if (SEG_BITS > 0) begin : g_read
            assign word = mem[idx];
        end else begin : g_one
            assign word = mem[0];
        end
    endgenerate
endmodule
