// brdf_dot_product: the dot-product unit (dot_product::dot): three multipliers, an adder
// tree and one requantisation point (`dot`). Combinational when CUT = 0.
//
//   a_x --*--+
//   b_x -/   |
//   a_y --*--+--(+)-- full sQ4.(2 F_IN), 2 W_IN + 1 bits --[requant `dot`]--> d  sQ1.F_D
//   b_y -/   |
//   a_z --*--+
//   b_z -/
//
// CUT bit 0 (SPEC section 11, CUT_DOT / CUT_DOT_LN / CUT_DOT_VR): a register after the
// three products (loading on every en = ce && !rst edge), before their sum and the
// requantisation; the stage then takes two sub-stages.
//
// The products and their sum are exact: each |product| <= 2^(2 W_IN - 2), the sum of three
// stays below 2^(2 W_IN).
`timescale 1ns / 1ps
module brdf_dot_product #(
    parameter integer W_IN = 20,
    parameter integer F_IN = 18,
    parameter integer W_D = 24,
    parameter integer F_D = 22,
    parameter integer ROUND = 1,
    parameter integer OVF = 0,
    parameter [31:0] CUT = 0
) (
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire            clk,  // used by the cut register only
    input  wire            en,
    /* verilator lint_on UNUSEDSIGNAL */
    input  wire [W_IN-1:0] a_x, a_y, a_z,
    input  wire [W_IN-1:0] b_x, b_y, b_z,
    output wire [W_D-1:0]  d
);
    localparam integer FW = 2 * W_IN + 1;
    // Sign-extended to the full width, so every product and sum is formed at FW bits.
    wire signed [FW-1:0] ax = {{(FW - W_IN){a_x[W_IN-1]}}, a_x};
    wire signed [FW-1:0] ay = {{(FW - W_IN){a_y[W_IN-1]}}, a_y};
    wire signed [FW-1:0] az = {{(FW - W_IN){a_z[W_IN-1]}}, a_z};
    wire signed [FW-1:0] bx = {{(FW - W_IN){b_x[W_IN-1]}}, b_x};
    wire signed [FW-1:0] by = {{(FW - W_IN){b_y[W_IN-1]}}, b_y};
    wire signed [FW-1:0] bz = {{(FW - W_IN){b_z[W_IN-1]}}, b_z};
    wire signed [FW-1:0] full;  // frac 2 F_IN
    generate
        if (CUT[0]) begin : g_cut
            reg signed [FW-1:0] px_q = 0, py_q = 0, pz_q = 0;
            always @(posedge clk) if (en) {px_q, py_q, pz_q} <= {ax * bx, ay * by, az * bz};
            assign full = px_q + py_q + pz_q;
        end else begin : g_comb
            // Uncut: the sum of products in one expression, as before the cuts (Yosys maps
            // it to one multiply-accumulate).
            assign full = ax * bx + ay * by + az * bz;
        end
    endgenerate

    brdf_requant #(
        .IN_W(FW), .SHIFT(2 * F_IN - F_D), .OUT_W(W_D), .OUT_SIGNED(1), .ROUND(ROUND), .OVF(OVF)
    ) u_dot (
        .din(full), .dout(d)
    );
endmodule
