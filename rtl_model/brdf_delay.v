// brdf_delay: the side fields of a stage cut into DEPTH sub-stages (SPEC section 11):
// DEPTH - 1 registers in a row, loading on every enabled edge (en = ce && !rst), so a
// field leaves the stage's last sub-stage together with the data it belongs to. DEPTH 1
// (an uncut stage) is a wire.
//
//   din --|r|--|r|-- ... --|r|--> dout     (DEPTH - 1 registers, all power up at 0)
//
// The registers are not qualified by a valid bit: they are intermediate sub-stage
// registers, not compared in waveforms, and a bubble's garbage is never loaded by the
// stage's final register (which keeps the valid-qualified load).
`timescale 1ns / 1ps
module brdf_delay #(
    parameter integer W = 1,
    parameter integer DEPTH = 1
) (
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire         clk,  // unused when DEPTH = 1
    input  wire         en,
    /* verilator lint_on UNUSEDSIGNAL */
    input  wire [W-1:0] din,
    output wire [W-1:0] dout
);
    generate
        if (DEPTH <= 1) begin : g_wire
            assign dout = din;
        end else begin : g_regs
            // One register per cut, din first.
            reg [W*(DEPTH-1)-1:0] r = {(W * (DEPTH - 1)){1'b0}};
            if (DEPTH == 2) begin : g_one
                always @(posedge clk) if (en) r <= din;
            end else begin : g_many
                always @(posedge clk) if (en) r <= {r[W*(DEPTH-2)-1:0], din};
            end
            assign dout = r[W*(DEPTH-1)-1 -: W];
        end
    endgenerate
endmodule
