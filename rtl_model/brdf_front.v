// brdf_front: the front end both units share (brdf_unit, brdf_explog): the dot product(s)
// that turn the input vectors into d, and their registers, with the pipeline cuts of SPEC
// section 11 (CUT_*, DEPTH_*: sub-stages inside the dot products and reflect, the fields
// beside them delayed by brdf_delay). Written once, so that the two units' front ends
// cannot drift apart.
//
//  blinn:  N,H,n --[dot]--|r|--> d, n
//  phong:  N,L,V,n --[dot_ln]--|r|--[reflect, behind = ln <= 0]--|r|--[dot_vr, behind ? 0]--|r|--> d, n
//  ENABLE 0 (the paper unit's core mode): no front end, its outputs tied to 0.
//
// Phong, a light behind the surface (ln = L.N <= 0: its sign bit, or all bits 0) lights
// nothing: reflect registers the flag beside R (reflect_behind), and dot_vr gives d = 0 for
// it, the back-facing code, so either unit outputs 0 (front.rs, datapath::flag::LIGHT_BEHIND).
//
// Clocking as the units': rst is synchronous and wins over ce and clears the valid bits;
// ce low holds every register; a data register loads only on an enabled edge with its
// incoming valid bit set (the first stage: `take`). The registers are named <stage>_valid
// and <stage>_<field> as cycle::signals lists them; those of the absent front end are
// tied to 0. All power up at 0.
`timescale 1ns / 1ps
module brdf_front #(
    parameter integer ENABLE = 1,     // 0: no front end (core mode)
    parameter integer MODEL = 0,      // 0 blinn, 1 phong
    parameter integer W_N = 10,
    parameter integer W_IN = 20,      // vector components sQ1.F_IN
    parameter integer F_IN = 18,
    parameter integer W_D = 24,       // dot products sQ1.F_D
    parameter integer F_D = 22,
    parameter integer R_DOT = 1,
    parameter integer R_REFLECT = 1,
    parameter integer OVF = 0,
    parameter integer DOT_FORM = 0,   // blinn's dot: 0 N . H, 1 1 - |N - H|^2 / 2
    parameter [31:0] CUT_DOT = 0,     // bit 0: after the three products (distance form:
                                      // squares); 1 magnitudes, 2 row groups, 3 sum,
                                      // 4 the sum's compressors (before its chain)
    parameter [31:0] CUT_DOT_LN = 0,
    parameter [31:0] CUT_REFLECT = 0, // bit 0: after the products ln n_i
    parameter [31:0] CUT_DOT_VR = 0,
    parameter [31:0] DEPTH_DOT = 1,   // 1 + popcount of the mask
    parameter [31:0] DEPTH_DOT_LN = 1,
    parameter [31:0] DEPTH_REFLECT = 1,
    parameter [31:0] DEPTH_DOT_VR = 1
) (
    /* verilator lint_off UNUSEDSIGNAL */
    // Blinn ignores L and V, phong H; with ENABLE 0 every input is unused.
    input  wire            clk,
    input  wire            rst,
    input  wire            ce,
    input  wire            take,      // the input port is taken this cycle
    input  wire [W_N-1:0]  in_exp,
    input  wire [W_IN-1:0] in_n_x, in_n_y, in_n_z,
    input  wire [W_IN-1:0] in_h_x, in_h_y, in_h_z,
    input  wire [W_IN-1:0] in_l_x, in_l_y, in_l_z,
    input  wire [W_IN-1:0] in_v_x, in_v_y, in_v_z,
    /* verilator lint_on UNUSEDSIGNAL */
    output wire            fe_valid,  // d and n of the front end's last register
    output wire [W_D-1:0]  fe_d,
    output wire [W_N-1:0]  fe_exp,
    output wire            first_valid // the first register's valid bit (a token was taken)
);
    localparam integer MODEL_PHONG = 1;
    /* verilator lint_off UNUSEDSIGNAL */
    // An edge that moves tokens: not in reset, clock enabled (unused with ENABLE 0).
    wire adv = ce && !rst;

    reg dot_valid = 1'b0;
    reg [W_D-1:0] dot_d = {W_D{1'b0}};
    reg [W_N-1:0] dot_exp = {W_N{1'b0}};

    reg dot_ln_valid = 1'b0;
    reg [W_D-1:0] dot_ln_ln = {W_D{1'b0}};
    reg [W_N-1:0] dot_ln_exp = {W_N{1'b0}};
    reg [W_IN-1:0] dot_ln_n_x = 0, dot_ln_n_y = 0, dot_ln_n_z = 0;
    reg [W_IN-1:0] dot_ln_l_x = 0, dot_ln_l_y = 0, dot_ln_l_z = 0;
    reg [W_IN-1:0] dot_ln_v_x = 0, dot_ln_v_y = 0, dot_ln_v_z = 0;

    reg reflect_valid = 1'b0;
    reg [W_IN-1:0] reflect_r_x = 0, reflect_r_y = 0, reflect_r_z = 0;
    reg [W_N-1:0] reflect_exp = {W_N{1'b0}};
    reg [W_IN-1:0] reflect_v_x = 0, reflect_v_y = 0, reflect_v_z = 0;
    reg reflect_behind = 1'b0;

    reg dot_vr_valid = 1'b0;
    reg [W_D-1:0] dot_vr_d = {W_D{1'b0}};
    reg [W_N-1:0] dot_vr_exp = {W_N{1'b0}};

    // The valid bits of the intermediate sub-stages (<S>_c1_valid); unused ones stay 0.
    // Each is loaded in a generate branch of its own, elaborated only when its stage is
    // cut: an uncut stage's branch holds it at 0, so no load that can never happen is
    // elaborated (a line that no vector could reach in line coverage).
    reg dot_c1_valid = 1'b0;
    reg dot_c2_valid = 1'b0;  // dot's sub-stages 3 to 6: the distance form's CUT_DOT bits
    reg dot_c3_valid = 1'b0;
    reg dot_c4_valid = 1'b0;
    reg dot_c5_valid = 1'b0;
    reg dot_ln_c1_valid = 1'b0;
    reg reflect_c1_valid = 1'b0;
    reg dot_vr_c1_valid = 1'b0;
    /* verilator lint_on UNUSEDSIGNAL */

    generate
        if (ENABLE != 0 && MODEL != MODEL_PHONG) begin : g_blinn
            wire [W_D-1:0] d_n;
            brdf_dot_product #(
                .W_IN(W_IN), .F_IN(F_IN), .W_D(W_D), .F_D(F_D), .ROUND(R_DOT), .OVF(OVF),
                .CUT(CUT_DOT), .FORM(DOT_FORM)
            ) u_dot (
                .clk(clk), .en(adv),
                .a_x(in_n_x), .a_y(in_n_y), .a_z(in_n_z),
                .b_x(in_h_x), .b_y(in_h_y), .b_z(in_h_z),
                .d(d_n)
            );
            // The final register's incoming valid bit, and n beside the cut.
            wire v_last = (DEPTH_DOT > 5) ? dot_c5_valid
                        : (DEPTH_DOT > 4) ? dot_c4_valid : (DEPTH_DOT > 3) ? dot_c3_valid
                        : (DEPTH_DOT > 2) ? dot_c2_valid : (DEPTH_DOT > 1) ? dot_c1_valid
                        : take;
            wire [W_N-1:0] exp_last;
            brdf_delay #(.W(W_N), .DEPTH(DEPTH_DOT)) u_exp_d (
                .clk(clk), .en(adv), .din(in_exp), .dout(exp_last)
            );
            if (DEPTH_DOT > 1) begin : g_dot_c1
                always @(posedge clk)
                    if (rst) dot_c1_valid <= 1'b0;
                    else if (ce) dot_c1_valid <= take;
            end else begin : g_dot_c1_off
                always @(posedge clk) dot_c1_valid <= 1'b0;
            end
            if (DEPTH_DOT > 2) begin : g_dot_c2
                always @(posedge clk)
                    if (rst) dot_c2_valid <= 1'b0;
                    else if (ce) dot_c2_valid <= dot_c1_valid;
            end else begin : g_dot_c2_off
                always @(posedge clk) dot_c2_valid <= 1'b0;
            end
            if (DEPTH_DOT > 3) begin : g_dot_c3
                always @(posedge clk)
                    if (rst) dot_c3_valid <= 1'b0;
                    else if (ce) dot_c3_valid <= dot_c2_valid;
            end else begin : g_dot_c3_off
                always @(posedge clk) dot_c3_valid <= 1'b0;
            end
            if (DEPTH_DOT > 4) begin : g_dot_c4
                always @(posedge clk)
                    if (rst) dot_c4_valid <= 1'b0;
                    else if (ce) dot_c4_valid <= dot_c3_valid;
            end else begin : g_dot_c4_off
                always @(posedge clk) dot_c4_valid <= 1'b0;
            end
            if (DEPTH_DOT > 5) begin : g_dot_c5
                always @(posedge clk)
                    if (rst) dot_c5_valid <= 1'b0;
                    else if (ce) dot_c5_valid <= dot_c4_valid;
            end else begin : g_dot_c5_off
                always @(posedge clk) dot_c5_valid <= 1'b0;
            end
            always @(posedge clk) begin
                if (rst) dot_valid <= 1'b0;
                else if (ce) dot_valid <= v_last;
                if (adv && v_last) begin
                    dot_d <= d_n;
                    dot_exp <= exp_last;
                end
            end
            assign fe_valid = dot_valid;
            assign fe_d = dot_d;
            assign fe_exp = dot_exp;
        end else begin : g_no_blinn
            always @(posedge clk) begin
                {dot_c1_valid, dot_c2_valid, dot_c3_valid, dot_c4_valid, dot_c5_valid} <= 5'b0;
                dot_valid <= 1'b0;
                dot_d <= {W_D{1'b0}};
                dot_exp <= {W_N{1'b0}};
            end
        end

        if (ENABLE != 0 && MODEL == MODEL_PHONG) begin : g_phong
            wire [W_D-1:0] ln_n;
            // ln = L . N
            brdf_dot_product #(
                .W_IN(W_IN), .F_IN(F_IN), .W_D(W_D), .F_D(F_D), .ROUND(R_DOT), .OVF(OVF),
                .CUT(CUT_DOT_LN)
            ) u_dot_ln (
                .clk(clk), .en(adv),
                .a_x(in_l_x), .a_y(in_l_y), .a_z(in_l_z),
                .b_x(in_n_x), .b_y(in_n_y), .b_z(in_n_z),
                .d(ln_n)
            );
            // n, N, L, V beside dot_ln's cut.
            wire ln_v_last = (DEPTH_DOT_LN > 1) ? dot_ln_c1_valid : take;
            wire [W_N-1:0] ln_exp_last;
            wire [9*W_IN-1:0] ln_vec_last;
            brdf_delay #(.W(W_N + 9 * W_IN), .DEPTH(DEPTH_DOT_LN)) u_ln_d (
                .clk(clk), .en(adv),
                .din({in_exp, in_n_x, in_n_y, in_n_z, in_l_x, in_l_y, in_l_z,
                      in_v_x, in_v_y, in_v_z}),
                .dout({ln_exp_last, ln_vec_last})
            );
            if (DEPTH_DOT_LN > 1) begin : g_dot_ln_c1
                always @(posedge clk)
                    if (rst) dot_ln_c1_valid <= 1'b0;
                    else if (ce) dot_ln_c1_valid <= take;
            end else begin : g_dot_ln_c1_off
                always @(posedge clk) dot_ln_c1_valid <= 1'b0;
            end
            always @(posedge clk) begin
                if (rst) dot_ln_valid <= 1'b0;
                else if (ce) dot_ln_valid <= ln_v_last;
                if (adv && ln_v_last) begin
                    dot_ln_ln <= ln_n;
                    dot_ln_exp <= ln_exp_last;
                    {dot_ln_n_x, dot_ln_n_y, dot_ln_n_z, dot_ln_l_x, dot_ln_l_y, dot_ln_l_z,
                     dot_ln_v_x, dot_ln_v_y, dot_ln_v_z} <= ln_vec_last;
                end
            end

            wire [W_IN-1:0] r_x_n, r_y_n, r_z_n;
            brdf_reflect #(
                .W_IN(W_IN), .W_D(W_D), .F_D(F_D), .ROUND(R_REFLECT), .OVF(OVF),
                .CUT(CUT_REFLECT)
            ) u_reflect (
                .clk(clk), .en(adv),
                .ln(dot_ln_ln),
                .n_x(dot_ln_n_x), .n_y(dot_ln_n_y), .n_z(dot_ln_n_z),
                .l_x(dot_ln_l_x), .l_y(dot_ln_l_y), .l_z(dot_ln_l_z),
                .r_x(r_x_n), .r_y(r_y_n), .r_z(r_z_n)
            );
            // The light's side: ln <= 0.
            wire behind_n = dot_ln_ln[W_D-1] || (dot_ln_ln == {W_D{1'b0}});
            // n, the flag and V beside reflect's cut.
            wire rf_v_last = (DEPTH_REFLECT > 1) ? reflect_c1_valid : dot_ln_valid;
            wire [W_N-1:0] rf_exp_last;
            wire rf_behind_last;
            wire [3*W_IN-1:0] rf_v_vec_last;
            brdf_delay #(.W(W_N + 1 + 3 * W_IN), .DEPTH(DEPTH_REFLECT)) u_rf_d (
                .clk(clk), .en(adv),
                .din({dot_ln_exp, behind_n, dot_ln_v_x, dot_ln_v_y, dot_ln_v_z}),
                .dout({rf_exp_last, rf_behind_last, rf_v_vec_last})
            );
            if (DEPTH_REFLECT > 1) begin : g_reflect_c1
                always @(posedge clk)
                    if (rst) reflect_c1_valid <= 1'b0;
                    else if (ce) reflect_c1_valid <= dot_ln_valid;
            end else begin : g_reflect_c1_off
                always @(posedge clk) reflect_c1_valid <= 1'b0;
            end
            always @(posedge clk) begin
                if (rst) reflect_valid <= 1'b0;
                else if (ce) reflect_valid <= rf_v_last;
                if (adv && rf_v_last) begin
                    {reflect_r_x, reflect_r_y, reflect_r_z} <= {r_x_n, r_y_n, r_z_n};
                    reflect_exp <= rf_exp_last;
                    reflect_behind <= rf_behind_last;
                    {reflect_v_x, reflect_v_y, reflect_v_z} <= rf_v_vec_last;
                end
            end

            wire [W_D-1:0] d_n;
            // d = V . R
            brdf_dot_product #(
                .W_IN(W_IN), .F_IN(F_IN), .W_D(W_D), .F_D(F_D), .ROUND(R_DOT), .OVF(OVF),
                .CUT(CUT_DOT_VR)
            ) u_dot_vr (
                .clk(clk), .en(adv),
                .a_x(reflect_v_x), .a_y(reflect_v_y), .a_z(reflect_v_z),
                .b_x(reflect_r_x), .b_y(reflect_r_y), .b_z(reflect_r_z),
                .d(d_n)
            );
            wire vr_v_last = (DEPTH_DOT_VR > 1) ? dot_vr_c1_valid : reflect_valid;
            wire [W_N-1:0] vr_exp_last;
            wire vr_behind_last;
            brdf_delay #(.W(W_N + 1), .DEPTH(DEPTH_DOT_VR)) u_vr_d (
                .clk(clk), .en(adv), .din({reflect_exp, reflect_behind}),
                .dout({vr_exp_last, vr_behind_last})
            );
            if (DEPTH_DOT_VR > 1) begin : g_dot_vr_c1
                always @(posedge clk)
                    if (rst) dot_vr_c1_valid <= 1'b0;
                    else if (ce) dot_vr_c1_valid <= reflect_valid;
            end else begin : g_dot_vr_c1_off
                always @(posedge clk) dot_vr_c1_valid <= 1'b0;
            end
            always @(posedge clk) begin
                if (rst) dot_vr_valid <= 1'b0;
                else if (ce) dot_vr_valid <= vr_v_last;
                if (adv && vr_v_last) begin
                    dot_vr_d <= vr_behind_last ? {W_D{1'b0}} : d_n;
                    dot_vr_exp <= vr_exp_last;
                end
            end
            assign fe_valid = dot_vr_valid;
            assign fe_d = dot_vr_d;
            assign fe_exp = dot_vr_exp;
        end else begin : g_no_phong
            always @(posedge clk) begin
                dot_ln_c1_valid <= 1'b0;
                reflect_c1_valid <= 1'b0;
                dot_vr_c1_valid <= 1'b0;
                dot_ln_valid <= 1'b0;
                dot_ln_ln <= {W_D{1'b0}};
                dot_ln_exp <= {W_N{1'b0}};
                {dot_ln_n_x, dot_ln_n_y, dot_ln_n_z} <= {(3 * W_IN){1'b0}};
                {dot_ln_l_x, dot_ln_l_y, dot_ln_l_z} <= {(3 * W_IN){1'b0}};
                {dot_ln_v_x, dot_ln_v_y, dot_ln_v_z} <= {(3 * W_IN){1'b0}};
                reflect_valid <= 1'b0;
                {reflect_r_x, reflect_r_y, reflect_r_z} <= {(3 * W_IN){1'b0}};
                reflect_exp <= {W_N{1'b0}};
                {reflect_v_x, reflect_v_y, reflect_v_z} <= {(3 * W_IN){1'b0}};
                reflect_behind <= 1'b0;
                dot_vr_valid <= 1'b0;
                dot_vr_d <= {W_D{1'b0}};
                dot_vr_exp <= {W_N{1'b0}};
            end
        end

        if (ENABLE == 0) begin : g_no_front
            assign fe_valid = 1'b0;
            assign fe_d = {W_D{1'b0}};
            assign fe_exp = {W_N{1'b0}};
        end
    endgenerate

    // The first sub-stage's valid bit: a token was taken on the last enabled edge.
    assign first_valid = (ENABLE == 0) ? 1'b0
                       : (MODEL == MODEL_PHONG) ? ((DEPTH_DOT_LN > 1) ? dot_ln_c1_valid : dot_ln_valid)
                       : ((DEPTH_DOT > 1) ? dot_c1_valid : dot_valid);
endmodule
