// brdf_clamp: the output clamp (clamp::clamp): 0 for back-facing samples and arguments
// beyond the cut, else y clamped to the code range [0, 2^W_OUT - 1]. Combinational.
//
//   y sQ.W_OUT --clamp[0, 2^W_OUT - 1]--+
//   kill ------------------------------[mux 0]--> out uQ0.W_OUT
//
// The clamp is part of the design (a parabola past its zero crossing is negative by
// construction), not an overflow event.
`timescale 1ns / 1ps
module brdf_clamp #(
    parameter integer W_Y = 10,
    parameter integer W_OUT = 8
) (
    input  wire [W_Y-1:0]   y,
    input  wire             kill,
    output wire [W_OUT-1:0] out
);
    wire neg = y[W_Y-1];
    wire high = |y[W_Y-1:W_OUT];  // with neg low: y >= 2^W_OUT
    assign out = (kill || neg) ? {W_OUT{1'b0}} : (high ? {W_OUT{1'b1}} : y[W_OUT-1:0]);
endmodule
