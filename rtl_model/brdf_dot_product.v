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
// squares in one sum; CUT bit 0 registers the three squares (the sum after it). The bits
// added for the UP5K (whose LUTs are 2.55 times the HX8K's, and whose SB_MAC16 cannot take
// these squares: Yosys maps only a `$mul` to them) cut the rest of the stage:
//
//   |a - b| --|1|-- rows in groups of 3, each summed --|2|-- squares --|0|--
//     2 + half - sum of the three as 3:2 compressors --|4|-- their carry chain --|3|-- requant --> d
//
// bit 1: the three magnitudes; bit 2: each square's partial-product rows in G groups of
// Q = 3, each group's sum registered (3 G values; the squares, their sums, after the cut);
// bit 3: full = 2 - sum before the requantisation, with half-up's half added there (the
// requantiser then truncates: same value, its carry chain out of the last sub-stage);
// bit 4: the two values the compressors leave, before the carry chain that sums them
// (the newest bit; between bits 0 and 3). Why bit 4: on the UP5K at 40 MHz (teapot unit,
// w_in 17) the compressors and the chain placed 24.8 ns, 0.2 under the period, the
// unit's critical path. Each is a generate branch of its own, elaborated only when its
// bit is set; bit 4 or 3 selects the compressors' form of the sum.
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
    localparam integer SHIFT = 2 * F_IN + FORM - F_D;  // `dot`'s: frac of full to F_D
    localparam integer RS = (SHIFT > 0) ? SHIFT : 0;
    // The requantiser's rounding: truncation where the distance form's CUT bit 3 has added
    // half-up's half before its register.
    localparam integer R_EFF = (FORM == 1 && (CUT[3] || CUT[4]) && ROUND == 1) ? 0 : ROUND;
    // The distance form's row groups of CUT bit 2: groups of Q = 3 rows (one full adder's
    // worth: a group is one level of 3:2 compressors and its carry chain), G of them.
    localparam integer Q = 3;
    localparam integer G = (W_IN + Q - 1) / Q;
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
            // |a - b| in W_IN bits: the difference lies in (-2^W_IN, 2^W_IN).
            function automatic [W_IN-1:0] magnitude(input [W_IN-1:0] a, input [W_IN-1:0] b);
                reg signed [W_IN:0] e;
                begin
                    e = $signed({a[W_IN-1], a}) - $signed({b[W_IN-1], b});
                    magnitude = e[W_IN] ? (~e[W_IN-1:0] + {{(W_IN - 1){1'b0}}, 1'b1})
                                        : e[W_IN-1:0];
                end
            endfunction

            // The distance form's square of an unsigned W_IN-bit m as partial-product rows:
            // row i is m[i] times {m[W_IN-1:i+1], 0, 1} << 2 i (m[i] m[j] twice for each
            // j > i, m[i] once). rows(m, g) sums the rows i with i / Q == g (CUT bit 2's
            // groups), rows(m, -1) every row (the square).
            function automatic [SQW-1:0] rows(input [W_IN-1:0] m, input integer g);
                integer i;
                reg [SQW-1:0] acc, wide;
                begin
                    acc = {SQW{1'b0}};
                    wide = {{(SQW - W_IN){1'b0}}, m};
                    for (i = 0; i < W_IN; i = i + 1)
                        acc = acc + ((((wide >> (i + 1)) << (2 * i + 2))
                                      | ({{(SQW - 1){1'b0}}, 1'b1} << (2 * i)))
                                     & {SQW{m[i] && (g < 0 || i / Q == g)}});
                    rows = acc;
                end
            endfunction

            wire [W_IN-1:0] mx, my, mz;
            if (CUT[1]) begin : g_cut_mag
                reg [W_IN-1:0] mx_q = 0, my_q = 0, mz_q = 0;
                always @(posedge clk)
                    if (en) {mx_q, my_q, mz_q} <= {magnitude(a_x, b_x), magnitude(a_y, b_y),
                                                   magnitude(a_z, b_z)};
                assign {mx, my, mz} = {mx_q, my_q, mz_q};
            end else begin : g_mag
                assign mx = magnitude(a_x, b_x);
                assign my = magnitude(a_y, b_y);
                assign mz = magnitude(a_z, b_z);
            end
            wire [SQW-1:0] sx, sy, sz;
            if (CUT[2]) begin : g_cut_rows
                // Each square's rows in G groups of Q, each group's sum registered (a tree
                // of Q rows and its carry chain), the square the sum of its G after the
                // cut. Larger groups took longer than a 40 MHz period on the UP5K: two of
                // half the rows each 30.7 ns placed (4 LUT levels and a 26-bit carry chain),
                // four of 5 rows 27.2 ns.
                reg [G*SQW-1:0] gx_q = 0, gy_q = 0, gz_q = 0;
                genvar g;
                for (g = 0; g < G; g = g + 1) begin : g_group
                    always @(posedge clk)
                        if (en) begin
                            gx_q[g*SQW +: SQW] <= rows(mx, g);
                            gy_q[g*SQW +: SQW] <= rows(my, g);
                            gz_q[g*SQW +: SQW] <= rows(mz, g);
                        end
                end
                // The sum of the G groups of a square.
                function automatic [SQW-1:0] groups(input [G*SQW-1:0] v);
                    integer k;
                    begin
                        groups = {SQW{1'b0}};
                        for (k = 0; k < G; k = k + 1) groups = groups + v[k*SQW +: SQW];
                    end
                endfunction
                assign sx = groups(gx_q);
                assign sy = groups(gy_q);
                assign sz = groups(gz_q);
            end else begin : g_square
                // The whole square: every row.
                assign sx = rows(mx, -1);
                assign sy = rows(my, -1);
                assign sz = rows(mz, -1);
            end
            wire [SQW-1:0] qx, qy, qz;  // the squares, after bit 0's cut when it is set
            if (CUT[0]) begin : g_cut
                // The three squares registered, their sum after the cut: the product
                // form's split (dot_product.rs costs both forms' first segment as the
                // squares alone). Registering the sum instead put the 3-input adder on
                // the first segment's path, which placed 4 ns past the estimate.
                reg [SQW-1:0] sx_q = 0, sy_q = 0, sz_q = 0;
                always @(posedge clk) if (en) {sx_q, sy_q, sz_q} <= {sx, sy, sz};
                assign {qx, qy, qz} = {sx_q, sy_q, sz_q};
            end else begin : g_comb
                assign {qx, qy, qz} = {sx, sy, sz};
            end
            // 1 at frac 2 F_IN + 1 is 2 at frac 2 F_IN: full = 2 - sum at frac 2 F_IN.
            wire signed [FW-1:0] two = $signed({{(FW - 2 * F_IN - 2){1'b0}}, 1'b1,
                                                {(2 * F_IN + 1){1'b0}}});
            wire [FW-1:0] xs = {4'b0, qx}, ys = {4'b0, qy}, zs = {4'b0, qz};
            if (CUT[3] || CUT[4]) begin : g_cut_full
                // The sum registered before the requantisation (bit 3). Half-up's half is
                // added here, in the sum's tree (one constant with the 2), and the
                // requantiser after the cut truncates: (v + half) >> s either way, and the
                // rounding's carry chain leaves the last sub-stage (41 MHz placed with it
                // there).
                // 2 + half - (x + y + z) as two levels of 3:2 compressors and one carry
                // chain, mod 2^FW: x + y + z = s1 + c1, -(s1 + c1) = ~s1 + ~c1 + 2. Written
                // as sums, Yosys built the sum of three and the difference as two carry
                // chains in a row (26.2 ns placed on the UP5K at w_in 17; 24.6 this way).
                wire signed [FW-1:0] half = (ROUND == 1 && RS > 0)
                    ? $signed({{(FW - 1){1'b0}}, 1'b1}) <<< (RS - 1) : {FW{1'b0}};
                wire [FW-1:0] s1 = xs ^ ys ^ zs;
                wire [FW-1:0] c1 = ((xs & ys) | (xs & zs) | (ys & zs)) << 1;
                wire [FW-1:0] k = $unsigned(two + half) + 2;
                wire [FW-1:0] s2 = k ^ ~s1 ^ ~c1;
                wire [FW-1:0] c2 = ((k & ~s1) | (k & ~c1) | (~s1 & ~c1)) << 1;
                // Bit 4: s2 and c2 registered, their carry chain after the cut.
                wire [FW-1:0] s2c, c2c;
                if (CUT[4]) begin : g_cut_csa
                    reg [FW-1:0] s2_q = 0, c2_q = 0;
                    always @(posedge clk) if (en) {s2_q, c2_q} <= {s2, c2};
                    assign {s2c, c2c} = {s2_q, c2_q};
                end else begin : g_csa
                    assign {s2c, c2c} = {s2, c2};
                end
                wire signed [FW-1:0] full_n = s2c + c2c;
                if (CUT[3]) begin : g_full_q
                    reg signed [FW-1:0] full_q = 0;
                    always @(posedge clk) if (en) full_q <= full_n;
                    assign full = full_q;
                end else begin : g_full_n
                    assign full = full_n;
                end
            end else begin : g_full
                assign full = two - $signed(xs + ys + zs);
            end
        end
    endgenerate

    brdf_requant #(
        .IN_W(FW), .SHIFT(SHIFT), .OUT_W(W_D), .OUT_SIGNED(1), .ROUND(R_EFF), .OVF(OVF)
    ) u_dot (
        .din(full), .dout(d)
    );
endmodule
