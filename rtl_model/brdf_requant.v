// brdf_requant: a requantisation point (fixed_point::requantize in the Rust model), the
// only place where the datapath drops precision or range.
//
//   din (signed, IN_W bits, frac f_in) --[round off SHIFT = f_in - f_out bits]--+
//                                                                              |
//        +-------------------------------------------------------------------+
//        +--[fit OUT_W bits: saturate | wrap]--> dout (OUT_SIGNED ? sQ : uQ, frac f_out)
//
// Rounding (ROUND, Rounding::code): 0 trunc (toward minus infinity: an arithmetic shift),
// 1 half-up ((v + half) >>> k), 2 half-even ((v + half - 1 + v[k]) >>> k: the kept LSB,
// added before the shift, turns exact ties toward the even neighbour). A negative SHIFT gains
// fraction bits: an exact left shift. Overflow (OVF): 0 saturates to the nearest end of the
// output range, 1 keeps the low OUT_W bits (two's complement wrap). Combinational.
`timescale 1ns / 1ps
module brdf_requant #(
    parameter integer IN_W = 16,
    parameter integer SHIFT = 0,
    parameter integer OUT_W = 8,
    parameter integer OUT_SIGNED = 1,
    parameter integer ROUND = 1,
    parameter integer OVF = 0
) (
    input  wire signed [IN_W-1:0]  din,
    output wire        [OUT_W-1:0] dout
);
    localparam integer RS = (SHIFT > 0) ? SHIFT : 0;
    localparam integer LS = (SHIFT < 0) ? -SHIFT : 0;
    // Working width: the input (at least RS + 1 bits, so v[RS] exists), one bit for the
    // rounding carry, the left shift, and two bits above the output's range so that the
    // range check below sees every overflow.
    localparam integer W0 = ((IN_W > RS + 1) ? IN_W : RS + 1) + 1 + LS;
    localparam integer EW = ((W0 > OUT_W + 1) ? W0 : OUT_W + 1) + 1;

    wire signed [EW-1:0] ext = {{(EW - IN_W){din[IN_W-1]}}, din};
    wire signed [EW-1:0] rnd;

    generate
        if (RS == 0) begin : g_exact
            assign rnd = ext <<< LS;
        end else if (ROUND == 0) begin : g_trunc
            assign rnd = ext >>> RS;
        end else if (ROUND == 1) begin : g_half_up
            wire signed [EW-1:0] one = {{(EW - 1){1'b0}}, 1'b1};
            wire signed [EW-1:0] half = one <<< (RS - 1);
            assign rnd = (ext + half) >>> RS;
        end else begin : g_half_even
            wire signed [EW-1:0] one = {{(EW - 1){1'b0}}, 1'b1};
            wire signed [EW-1:0] half = one <<< (RS - 1);
            wire signed [EW-1:0] odd = {{(EW - 1){1'b0}}, ext[RS]};
            assign rnd = (ext + half - one + odd) >>> RS;
        end

        if (OUT_SIGNED != 0) begin : g_fit_signed
            // In range when every bit from the output's sign bit up is a copy of it.
            wire in_range = (&rnd[EW-1:OUT_W-1]) | ~(|rnd[EW-1:OUT_W-1]);
            wire [OUT_W-1:0] sat = rnd[EW-1] ? {1'b1, {(OUT_W - 1){1'b0}}}
                                             : {1'b0, {(OUT_W - 1){1'b1}}};
            assign dout = (in_range || OVF != 0) ? rnd[OUT_W-1:0] : sat;
        end else begin : g_fit_unsigned
            wire in_range = ~(|rnd[EW-1:OUT_W]);
            wire [OUT_W-1:0] sat = rnd[EW-1] ? {OUT_W{1'b0}} : {OUT_W{1'b1}};
            assign dout = (in_range || OVF != 0) ? rnd[OUT_W-1:0] : sat;
        end
    endgenerate
endmodule
