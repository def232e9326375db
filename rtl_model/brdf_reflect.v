// brdf_reflect: the Phong mirror vector R = 2 (L . N) N - L (reflect::reflect): three
// multipliers, three subtractors, one requantisation point (`reflect`) per component.
// Combinational when CUT = 0.
//
//   ln (sQ1.F_D) --*-- <<1 --(-)-- full sQ3.(F_D + F_IN) --[requant `reflect`]--> r_i  sQ1.F_IN
//   n_i (W_IN) ----/         |
//   l_i (W_IN) --<< F_D -----+
//
// CUT bit 0 (SPEC section 11, CUT_REFLECT): a register after the products ln n_i (l_i
// registered beside them; loading on every en = ce && !rst edge), before the shift, the
// subtraction and the requantisation; the stage then takes two sub-stages.
//
// Dropping F_D fraction bits brings the product back to the input format, whatever F_IN.
`timescale 1ns / 1ps
module brdf_reflect #(
    parameter integer W_IN = 20,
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
    input  wire [W_D-1:0]  ln,
    input  wire [W_IN-1:0] n_x, n_y, n_z,
    input  wire [W_IN-1:0] l_x, l_y, l_z,
    output wire [W_IN-1:0] r_x, r_y, r_z
);
    // |2 ln n_i| < 8 and |l_i| < 2: W_D + W_IN + 1 bits hold the difference exactly.
    localparam integer FW = W_D + W_IN + 1;
    wire [3*W_IN-1:0] n_all = {n_x, n_y, n_z};
    wire [3*W_IN-1:0] l_all = {l_x, l_y, l_z};
    wire [3*W_IN-1:0] r_all;
    wire signed [FW-1:0] lnx = {{(FW - W_D){ln[W_D-1]}}, ln};

    genvar i;
    generate
        for (i = 0; i < 3; i = i + 1) begin : g_comp
            wire [W_IN-1:0] n_i = n_all[i*W_IN +: W_IN];
            wire [W_IN-1:0] l_i = l_all[i*W_IN +: W_IN];
            wire signed [FW-1:0] nx = {{(FW - W_IN){n_i[W_IN-1]}}, n_i};
            wire signed [FW-1:0] lx = {{(FW - W_IN){l_i[W_IN-1]}}, l_i};
            wire signed [FW-1:0] prod_n = lnx * nx;
            wire signed [FW-1:0] prod, lc;
            if (CUT[0]) begin : g_cut
                reg signed [FW-1:0] prod_q = 0, l_q = 0;
                always @(posedge clk) if (en) {prod_q, l_q} <= {prod_n, lx};
                assign {prod, lc} = {prod_q, l_q};
            end else begin : g_comb
                assign {prod, lc} = {prod_n, lx};
            end
            wire signed [FW-1:0] full = (prod <<< 1) - (lc <<< F_D);  // frac F_D + F_IN
            brdf_requant #(
                .IN_W(FW), .SHIFT(F_D), .OUT_W(W_IN), .OUT_SIGNED(1), .ROUND(ROUND), .OVF(OVF)
            ) u_r (
                .din(full), .dout(r_all[i*W_IN +: W_IN])
            );
        end
    endgenerate
    assign {r_x, r_y, r_z} = r_all;
endmodule
