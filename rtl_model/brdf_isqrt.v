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

    // Step j reads step j - 1's state (rem, r and v after it: the g_step[j - 1] outputs, or
    // 0, 0, v before the first step). Per-step signals rather than one vector sliced by
    // step: an event simulator then re-evaluates only the steps downstream of a change.
    genvar j;
    generate
        if (CUT == 0) begin : g_comb_all
            // Uncut: the recurrence as one combinational loop (the netlist of the RTL before
            // the cuts).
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
            end
            assign root = (ROUND != 0 && rem > {2'b00, r}) ? r + 1'b1 : r;
        end else begin : g_cuts
            for (j = 1; j <= H; j = j + 1) begin : g_step
                localparam integer I = H - j;  // the bit pair this step brings down
                /* verilator lint_off UNUSEDSIGNAL */
                // The shift keeps rem's low H bits; v keeps the bit pairs already brought down.
                wire [RMW-1:0] rem_p;
                wire [H-1:0] r_p;
                wire [W-1:0] v_p;
                /* verilator lint_on UNUSEDSIGNAL */
                if (j == 1) begin : g_first
                    assign rem_p = {RMW{1'b0}};
                    assign r_p = {H{1'b0}};
                    assign v_p = v;
                end else begin : g_next
                    assign rem_p = g_step[j-1].rem_o;
                    assign r_p = g_step[j-1].r_o;
                    assign v_p = g_step[j-1].v_o;
                end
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
                wire [RMW-1:0] rem_o;
                wire [H-1:0] r_o;
                wire [W-1:0] v_o;
                if (CUT[j-1]) begin : g_cut
                    reg [RMW-1:0] rem_q = {RMW{1'b0}};
                    reg [H-1:0] r_q = {H{1'b0}};
                    reg [W-1:0] v_q = {W{1'b0}};
                    always @(posedge clk) if (en) {rem_q, r_q, v_q} <= {rem_n, r_n, v_p};
                    assign {rem_o, r_o, v_o} = {rem_q, r_q, v_q};
                end else begin : g_comb
                    assign {rem_o, r_o, v_o} = {rem_n, r_n, v_p};
                end
            end

            /* verilator lint_off UNUSEDSIGNAL */
            wire [W-1:0] v_last = g_step[H].v_o;  // every bit pair used
            /* verilator lint_on UNUSEDSIGNAL */
            wire [RMW-1:0] rem = g_step[H].rem_o;
            wire [H-1:0] r = g_step[H].r_o;
            assign root = (ROUND != 0 && rem > {2'b00, r}) ? r + 1'b1 : r;
        end
    endgenerate
endmodule
