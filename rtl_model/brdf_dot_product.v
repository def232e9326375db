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
//
// FORM = 1, the distance form (dot_form = distance, blinn): full = 1 - |a - b|^2 / 2 at
// frac 2 F_IN + 1, which equals a . b for unit vectors and errs by O(h |a - b|) for their
// rounded codes (runs/certify/front.rs). Each difference's magnitude is squared by its
// W_IN (W_IN + 1) / 2 partial products written out (a square's symmetric half), the three
// squares in one sum; CUT bit 0 registers the three squares (the sum after it).
`timescale 1ns / 1ps
module brdf_dot_product #(
    parameter integer W_IN = 20,
    parameter integer F_IN = 18,
    parameter integer W_D = 24,
    parameter integer F_D = 22,
    parameter integer ROUND = 1,
    parameter integer OVF = 0,
    parameter [31:0] CUT = 0,
    parameter integer FORM = 0         // 0: a . b; 1: 1 - |a - b|^2 / 2
) (
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire            clk,  // used by the cut register only
    input  wire            en,
    /* verilator lint_on UNUSEDSIGNAL */
    input  wire [W_IN-1:0] a_x, a_y, a_z,
    input  wire [W_IN-1:0] b_x, b_y, b_z,
    output wire [W_D-1:0]  d
);
    localparam integer PW = 2 * W_IN + 1;   // the product form's sum
    localparam integer FW = (FORM == 1) ? 2 * W_IN + 4 : PW;
    localparam integer SQW = 2 * W_IN;
    wire signed [FW-1:0] full;  // frac 2 F_IN (+ 1 in the distance form)
    // Sign-extended to the full width, so every product and sum is formed at PW bits (the
    // distance form reads the ports themselves).
    /* verilator lint_off UNUSEDSIGNAL */
    wire signed [PW-1:0] ax = {{(PW - W_IN){a_x[W_IN-1]}}, a_x};
    wire signed [PW-1:0] ay = {{(PW - W_IN){a_y[W_IN-1]}}, a_y};
    wire signed [PW-1:0] az = {{(PW - W_IN){a_z[W_IN-1]}}, a_z};
    wire signed [PW-1:0] bx = {{(PW - W_IN){b_x[W_IN-1]}}, b_x};
    wire signed [PW-1:0] by = {{(PW - W_IN){b_y[W_IN-1]}}, b_y};
    wire signed [PW-1:0] bz = {{(PW - W_IN){b_z[W_IN-1]}}, b_z};
    /* verilator lint_on UNUSEDSIGNAL */

    generate
        if (FORM == 0 && CUT[0]) begin : g_cut
            reg signed [PW-1:0] px_q = 0, py_q = 0, pz_q = 0;
            always @(posedge clk) if (en) {px_q, py_q, pz_q} <= {ax * bx, ay * by, az * bz};
            assign full = px_q + py_q + pz_q;
        end else if (FORM == 0) begin : g_comb
            // Uncut: the sum of products in one expression, as before the cuts (Yosys maps
            // it to one multiply-accumulate).
            assign full = ax * bx + ay * by + az * bz;
        end else begin : g_distance
            // The functions live in this branch so that a product-form unit does not
            // elaborate them (line coverage would count their never-called bodies).
            // The distance form's square of an unsigned W_IN-bit m: row i is m[i] times
            // {m[W_IN-1:i+1], 0, 1} << 2 i (m[i] m[j] twice for each j > i, m[i] once).
            function automatic [SQW-1:0] square(input [W_IN-1:0] m);
                integer i;
                reg [SQW-1:0] acc, wide;
                begin
                    acc = {SQW{1'b0}};
                    wide = {{(SQW - W_IN){1'b0}}, m};
                    for (i = 0; i < W_IN; i = i + 1)
                        acc = acc + ((((wide >> (i + 1)) << (2 * i + 2))
                                      | ({{(SQW - 1){1'b0}}, 1'b1} << (2 * i)))
                                     & {SQW{m[i]}});
                    square = acc;
                end
            endfunction

            // |a - b| in W_IN bits: the difference lies in (-2^W_IN, 2^W_IN).
            function automatic [W_IN-1:0] magnitude(input [W_IN-1:0] a, input [W_IN-1:0] b);
                reg signed [W_IN:0] e;
                begin
                    e = $signed({a[W_IN-1], a}) - $signed({b[W_IN-1], b});
                    magnitude = e[W_IN] ? (~e[W_IN-1:0] + {{(W_IN - 1){1'b0}}, 1'b1})
                                        : e[W_IN-1:0];
                end
            endfunction

            wire [SQW-1:0] sx = square(magnitude(a_x, b_x));
            wire [SQW-1:0] sy = square(magnitude(a_y, b_y));
            wire [SQW-1:0] sz = square(magnitude(a_z, b_z));
            wire [FW-1:0] sum;
            if (CUT[0]) begin : g_cut
                // The three squares registered, their sum after the cut: the product
                // form's split (dot_product.rs costs both forms' first segment as the
                // squares alone). Registering the sum instead put the 3-input adder on
                // the first segment's path, which placed 4 ns past the estimate.
                reg [SQW-1:0] sx_q = 0, sy_q = 0, sz_q = 0;
                always @(posedge clk) if (en) {sx_q, sy_q, sz_q} <= {sx, sy, sz};
                assign sum = {4'b0, sx_q} + {4'b0, sy_q} + {4'b0, sz_q};
            end else begin : g_comb
                assign sum = {4'b0, sx} + {4'b0, sy} + {4'b0, sz};
            end
            // 1 at frac 2 F_IN + 1 is 2 at frac 2 F_IN: full = 2 - sum at frac 2 F_IN.
            assign full = $signed({{(FW - 2 * F_IN - 2){1'b0}}, 1'b1, {(2 * F_IN + 1){1'b0}}})
                        - $signed(sum);
        end
    endgenerate

    brdf_requant #(
        .IN_W(FW), .SHIFT(2 * F_IN + FORM - F_D), .OUT_W(W_D), .OUT_SIGNED(1), .ROUND(ROUND),
        .OVF(OVF)
    ) u_dot (
        .din(full), .dout(d)
    );
endmodule
