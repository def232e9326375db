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
`timescale 1ns / 1ps
module brdf_isqrt #(
    parameter integer W = 8,
    parameter integer ROUND = 1
) (
    input  wire [W-1:0]   v,
    output reg  [W/2-1:0] root
);
    localparam integer H = W / 2;
    // rem <= 2 r < 2^(H+1) after each step; 4 rem + 3 before the subtraction needs H + 2 bits.
    reg [H+1:0] rem;
    reg [H+1:0] trial;
    reg [H-1:0] r;
    integer i;

    always @* begin
        rem = {(H + 2){1'b0}};
        r = {H{1'b0}};
        for (i = H - 1; i >= 0; i = i - 1) begin
            rem = {rem[H-1:0], v[2*i+1], v[2*i]};
            trial = {r, 2'b01};
            if (rem >= trial) begin
                rem = rem - trial;
                r = {r[H-2:0], 1'b1};
            end else begin
                r = {r[H-2:0], 1'b0};
            end
        end
        root = (ROUND != 0 && rem > {2'b00, r}) ? r + 1'b1 : r;
    end
endmodule
