// brdf_explog: the reference RTL of chebrdf's second unit (`--unit explog`, SPEC section
// 10): cos^n as exp2(n log2 c), bit-exact and cycle-exact with the Rust model
// (src/device/datapath.rs: the stages LogNorm .. ExpY; src/hw/clock.rs). Same ports,
// handshake and clocking as brdf_unit; the parameters are those of an explog vector set's
// params.vh (the defaults are chebrdf's default explog configuration: blinn, n_max 1000).
//
//  blinn:  N,H,n --[dot]--|r|--+
//  phong:  N,L,V,n --[dot_ln]--|r|--[reflect]--|r|--[dot_vr]--|r|--+
//                                                                  |  d, n
//   +--[log_norm: clamp, c = m 2^-k, log2 table read]--|r|--[log_t: t = a r + b]--|r|--+
//   |                                                                                 |
//   +--[log_l: l = t r + c, L = l - k]--|r|--[mul_n: P = n L]--|r|--------------------+
//   |
//   +--[exp_t: P = -I + f, exp2 table read, t = a r + b]--|r|--[exp_y: e = t r + c, y = e 2^-I, clamp]--|r|--> out
//
// Latency (cycles) = number of stages: blinn 7, phong 9. Interval 1 (parallel only):
// in_ready is always 1.
//
// Cuts (SPEC section 11): stage S may take DEPTH_S >= 1 sub-stages (latency: the sum of
// DEPTH_S). One |c| per set mask bit, inside the blocks:
//
//   dot, dot_ln, dot_vr:  products --|c|-- sum, requant            (CUT_DOT, _DOT_LN, _DOT_VR)
//   reflect:              ln n_i --|c|-- shift, subtract, requant  (CUT_REFLECT)
//   log_t:                a r --|c|-- + b, requant                 (CUT_LOG_T)
//   log_l:                t r --|c|-- + c, requant, L = l - k      (CUT_LOG_L)
//   mul_n:                n L --|c|-- clamp, requant, range check  (CUT_MUL_N)
//   exp_t:                a r --|c|-- + b, requant (the table read and P's split before it)
//   exp_y:                t r --|c|-- + c, requant, shift, clamp   (CUT_EXP_Y)
//
// Each sub-stage but the last has a valid bit <S>_c1_valid, clocked as the other valid
// bits; the intermediate data registers (in the blocks, and brdf_delay for the fields
// travelling along) load on every enabled edge; the stage's final register <S>_* loads
// when the last valid bit is set. log_norm has no cut.
//
// Clocking (clock.rs), as brdf_unit: rst is synchronous and wins over ce; it clears the
// valid bits only. With ce low every register holds. A data register loads only on an
// enabled edge with its incoming valid bit set (the first stage: in_valid && in_ready), so
// bubbles leave it as it was. All registers power up at 0, as the model's do.
//
// Registers are named <stage>_valid and <stage>_<field> as cycle::signals lists them, so
// this unit's VCD and `chebrdf export --vcd` compare signal for signal. Fields the model's
// waveform does not show: <stage>_exp (n travelling to mul_n), <stage>_back (the
// back-facing flag travelling to exp_t), log_t_k, log_t_r, log_t_c (k, r and c travelling
// to log_l) and exp_t_kill (back or n out of range: the output is 0). The front-end
// registers of the absent front end are tied to 0.
//
// The two segment tables are read combinationally (brdf_seg_rom), so they are LUTs, not
// block RAM; their contents come from LOG_ROM_FILE / EXP_ROM_FILE or, when those are "",
// from whoever instantiates the unit (tb_brdf loads log_rom.hex and exp_rom.hex).
`timescale 1ns / 1ps
module brdf_explog #(
    parameter integer MODEL = 0,        // 0 blinn, 1 phong
    parameter integer N_MAX = 1000,
    parameter integer W_N = 10,
    parameter integer W_IN = 22,        // vector components sQ1.F_IN
    parameter integer F_IN = 20,
    parameter integer W_D = 24,         // dot products sQ1.F_D
    parameter integer F_D = 22,
    parameter integer W_X = 16,         // the unused in_x port
    parameter integer W_OUT = 8,        // output code uQ0.W_OUT
    parameter integer R_DOT = 1,        // rounding per point: 0 trunc, 1 half-up, 2 half-even
    parameter integer R_REFLECT = 1,
    parameter integer R_OUT = 1,
    parameter integer R_LOG = 1,
    parameter integer R_P = 1,
    parameter integer R_EXP = 1,
    parameter integer OVF = 0,          // 0 saturate, 1 wrap
    // log2 table and its signals (params.vh: LOG_*, W_LOG_*, W_L)
    parameter integer LOG_SEG_BITS = 5,
    parameter integer LOG_FR = 17,
    parameter integer LOG_FC = 23,
    parameter integer LOG_W_A = 14,
    parameter integer LOG_W_B = 20,
    parameter integer LOG_W_C = 24,
    parameter integer LOG_ROM_W = 58,
    parameter integer W_LOG_K = 5,      // k uQ.0
    parameter integer W_LOG_T = 24,     // t sQ.F_LOG_T
    parameter integer F_LOG_T = 23,     // >= LOG_FC (seg_table::SegTable::build)
    parameter integer W_LOG_L = 23,     // l sQ1.F_L
    parameter integer W_L = 27,         // L sQ.F_L
    parameter integer F_L = 21,
    // P and the exp2 table (params.vh: W_P, EXP_*, W_EXP_*, I_MAX)
    parameter integer W_P = 19,         // P sQ.F_P
    parameter integer F_P = 14,
    parameter integer EXP_SEG_BITS = 4,
    parameter integer EXP_FR = 10,
    parameter integer EXP_FC = 15,
    parameter integer EXP_W_A = 7,
    parameter integer EXP_W_B = 13,
    parameter integer EXP_W_C = 17,
    parameter integer EXP_ROM_W = 37,
    parameter integer W_EXP_T = 16,     // t sQ.F_EXP_T
    parameter integer F_EXP_T = 15,     // >= EXP_FC
    parameter integer W_EXP_E = 15,     // e = 2^f sQ1.F_EXP_E
    parameter integer F_EXP_E = 13,
    parameter integer W_EXP_I = 4,      // I uQ.0
    parameter integer W_EXP_Y = 10,     // y sQ1.W_OUT
    parameter integer I_MAX = 9,
    parameter LOG_ROM_FILE = "log_rom.hex",  // "" leaves the tables to be loaded from outside
    parameter EXP_ROM_FILE = "exp_rom.hex",
    // Pipeline cuts (SPEC section 11, params.vh CUT_* and DEPTH_*): 0 / 1 is the uncut unit.
    // Typed [31:0] (bit masks), not integer, as in brdf_unit.
    parameter [31:0] CUT_DOT = 0,     // bit 0: after the three products
    parameter [31:0] CUT_DOT_LN = 0,
    parameter [31:0] CUT_REFLECT = 0, // bit 0: after the products ln n_i
    parameter [31:0] CUT_DOT_VR = 0,
    parameter [31:0] CUT_LOG_T = 0,   // bit 0: after the product (brdf_seg_step, brdf_mul_n)
    parameter [31:0] CUT_LOG_L = 0,
    parameter [31:0] CUT_MUL_N = 0,
    parameter [31:0] CUT_EXP_T = 0,
    parameter [31:0] CUT_EXP_Y = 0,
    // Sub-stages per stage: 1 + popcount of its mask; the unit assumes them consistent.
    parameter [31:0] DEPTH_DOT = 1,
    parameter [31:0] DEPTH_DOT_LN = 1,
    parameter [31:0] DEPTH_REFLECT = 1,
    parameter [31:0] DEPTH_DOT_VR = 1,
    /* verilator lint_off UNUSEDPARAM */
    parameter [31:0] DEPTH_LOG_NORM = 1,  // no cut: always 1
    /* verilator lint_on UNUSEDPARAM */
    parameter [31:0] DEPTH_LOG_T = 1,
    parameter [31:0] DEPTH_LOG_L = 1,
    parameter [31:0] DEPTH_MUL_N = 1,
    parameter [31:0] DEPTH_EXP_T = 1,
    parameter [31:0] DEPTH_EXP_Y = 1
) (
    input  wire             clk,
    input  wire             rst,
    input  wire             ce,
    input  wire             in_valid,
    output wire             in_ready,
    input  wire [W_N-1:0]   in_exp,
    /* verilator lint_off UNUSEDSIGNAL */
    // brdf_unit's ports; blinn ignores L and V, both ignore in_x.
    input  wire [W_IN-1:0]  in_n_x, in_n_y, in_n_z,
    input  wire [W_IN-1:0]  in_h_x, in_h_y, in_h_z,
    input  wire [W_IN-1:0]  in_l_x, in_l_y, in_l_z,
    input  wire [W_IN-1:0]  in_v_x, in_v_y, in_v_z,
    input  wire [W_X-1:0]   in_x,
    /* verilator lint_on UNUSEDSIGNAL */
    output wire             out_valid,
    output wire [W_OUT-1:0] out
);
    localparam integer MODEL_PHONG = 1;

    // Interval 1: the input port is always ready.
    wire take = in_valid;
    // An edge that moves tokens: not in reset, clock enabled.
    wire adv = ce && !rst;

    /* verilator lint_off UNUSEDSIGNAL */
    // Front-end registers, as in brdf_unit; those of the absent front end are tied to 0.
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

    reg dot_vr_valid = 1'b0;
    reg [W_D-1:0] dot_vr_d = {W_D{1'b0}};
    reg [W_N-1:0] dot_vr_exp = {W_N{1'b0}};
    /* verilator lint_on UNUSEDSIGNAL */

    /* verilator lint_off UNUSEDSIGNAL */
    // The valid bits of the intermediate sub-stages (SPEC section 11); unused ones stay 0.
    reg dot_c1_valid = 1'b0;
    reg dot_ln_c1_valid = 1'b0;
    reg reflect_c1_valid = 1'b0;
    reg dot_vr_c1_valid = 1'b0;
    reg log_t_c1_valid = 1'b0;
    reg log_l_c1_valid = 1'b0;
    reg mul_n_c1_valid = 1'b0;
    reg exp_t_c1_valid = 1'b0;
    reg exp_y_c1_valid = 1'b0;
    /* verilator lint_on UNUSEDSIGNAL */

    // What the front end hands on: d and n with their valid bit.
    wire fe_valid;
    wire [W_D-1:0] fe_d;
    wire [W_N-1:0] fe_exp;

    // ---------------------------------------------------------------- front end
    generate
        if (MODEL != MODEL_PHONG) begin : g_blinn
            wire [W_D-1:0] d_n;
            brdf_dot_product #(
                .W_IN(W_IN), .F_IN(F_IN), .W_D(W_D), .F_D(F_D), .ROUND(R_DOT), .OVF(OVF),
                .CUT(CUT_DOT)
            ) u_dot (
                .clk(clk), .en(adv),
                .a_x(in_n_x), .a_y(in_n_y), .a_z(in_n_z),
                .b_x(in_h_x), .b_y(in_h_y), .b_z(in_h_z),
                .d(d_n)
            );
            // The final register's incoming valid bit, and n beside the cut.
            wire v_last = (DEPTH_DOT > 1) ? dot_c1_valid : take;
            wire [W_N-1:0] exp_last;
            brdf_delay #(.W(W_N), .DEPTH(DEPTH_DOT)) u_exp_d (
                .clk(clk), .en(adv), .din(in_exp), .dout(exp_last)
            );
            always @(posedge clk) begin
                if (rst || DEPTH_DOT <= 1) dot_c1_valid <= 1'b0;
                else if (ce) dot_c1_valid <= take;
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
                dot_vr_valid <= 1'b0;
                dot_vr_d <= {W_D{1'b0}};
                dot_vr_exp <= {W_N{1'b0}};
            end
        end else begin : g_phong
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
            always @(posedge clk) begin
                if (rst || DEPTH_DOT_LN <= 1) dot_ln_c1_valid <= 1'b0;
                else if (ce) dot_ln_c1_valid <= take;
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
            // n and V beside reflect's cut.
            wire rf_v_last = (DEPTH_REFLECT > 1) ? reflect_c1_valid : dot_ln_valid;
            wire [W_N-1:0] rf_exp_last;
            wire [3*W_IN-1:0] rf_v_vec_last;
            brdf_delay #(.W(W_N + 3 * W_IN), .DEPTH(DEPTH_REFLECT)) u_rf_d (
                .clk(clk), .en(adv),
                .din({dot_ln_exp, dot_ln_v_x, dot_ln_v_y, dot_ln_v_z}),
                .dout({rf_exp_last, rf_v_vec_last})
            );
            always @(posedge clk) begin
                if (rst || DEPTH_REFLECT <= 1) reflect_c1_valid <= 1'b0;
                else if (ce) reflect_c1_valid <= dot_ln_valid;
                if (rst) reflect_valid <= 1'b0;
                else if (ce) reflect_valid <= rf_v_last;
                if (adv && rf_v_last) begin
                    {reflect_r_x, reflect_r_y, reflect_r_z} <= {r_x_n, r_y_n, r_z_n};
                    reflect_exp <= rf_exp_last;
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
            brdf_delay #(.W(W_N), .DEPTH(DEPTH_DOT_VR)) u_vr_d (
                .clk(clk), .en(adv), .din(reflect_exp), .dout(vr_exp_last)
            );
            always @(posedge clk) begin
                if (rst || DEPTH_DOT_VR <= 1) dot_vr_c1_valid <= 1'b0;
                else if (ce) dot_vr_c1_valid <= reflect_valid;
                if (rst) dot_vr_valid <= 1'b0;
                else if (ce) dot_vr_valid <= vr_v_last;
                if (adv && vr_v_last) begin
                    dot_vr_d <= d_n;
                    dot_vr_exp <= vr_exp_last;
                end
            end
            assign fe_valid = dot_vr_valid;
            assign fe_d = dot_vr_d;
            assign fe_exp = dot_vr_exp;
            always @(posedge clk) begin
                dot_c1_valid <= 1'b0;
                dot_valid <= 1'b0;
                dot_d <= {W_D{1'b0}};
                dot_exp <= {W_N{1'b0}};
            end
        end
    endgenerate

    // ---------------------------------------------------------------- log_norm
    reg log_norm_valid = 1'b0;
    reg [W_LOG_K-1:0] log_norm_k = {W_LOG_K{1'b0}};
    reg [LOG_FR-1:0] log_norm_r = {LOG_FR{1'b0}};
    reg [LOG_W_A-1:0] log_norm_a = {LOG_W_A{1'b0}};
    reg [LOG_W_B-1:0] log_norm_b = {LOG_W_B{1'b0}};
    reg [LOG_W_C-1:0] log_norm_c = {LOG_W_C{1'b0}};
    reg log_norm_back = 1'b0;
    reg [W_N-1:0] log_norm_exp = {W_N{1'b0}};

    wire [W_LOG_K-1:0] k_n;
    wire [LOG_FR-1:0] lr_n;
    wire [LOG_W_A-1:0] la_n;
    wire [LOG_W_B-1:0] lb_n;
    wire [LOG_W_C-1:0] lc_n;
    wire back_n;
    brdf_log2 #(
        .W_D(W_D), .F_D(F_D), .W_K(W_LOG_K), .SEG_BITS(LOG_SEG_BITS), .FR(LOG_FR),
        .W_A(LOG_W_A), .W_B(LOG_W_B), .W_C(LOG_W_C), .ROM_W(LOG_ROM_W), .ROM_FILE(LOG_ROM_FILE)
    ) u_log2 (
        .d(fe_d), .k(k_n), .r(lr_n), .a(la_n), .b(lb_n), .c(lc_n), .back(back_n)
    );
    always @(posedge clk) begin
        if (rst) log_norm_valid <= 1'b0;
        else if (ce) log_norm_valid <= fe_valid;
        if (adv && fe_valid) begin
            log_norm_k <= k_n;
            log_norm_r <= lr_n;
            log_norm_a <= la_n;
            log_norm_b <= lb_n;
            log_norm_c <= lc_n;
            log_norm_back <= back_n;
            log_norm_exp <= fe_exp;
        end
    end

    // ---------------------------------------------------------------- log_t
    reg log_t_valid = 1'b0;
    reg [W_LOG_T-1:0] log_t_t = {W_LOG_T{1'b0}};
    reg [W_LOG_K-1:0] log_t_k = {W_LOG_K{1'b0}};
    reg [LOG_FR-1:0] log_t_r = {LOG_FR{1'b0}};
    reg [LOG_W_C-1:0] log_t_c = {LOG_W_C{1'b0}};
    reg log_t_back = 1'b0;
    reg [W_N-1:0] log_t_exp = {W_N{1'b0}};

    wire [W_LOG_T-1:0] lt_n;
    // t = a r + b, from LOG_FC + LOG_FR fraction bits to F_LOG_T.
    brdf_seg_step #(
        .W_M(LOG_W_A), .FR(LOG_FR), .W_K(LOG_W_B), .K_SHIFT(LOG_FR),
        .SHIFT(LOG_FR + LOG_FC - F_LOG_T), .OUT_W(W_LOG_T),
        .ROUND(R_LOG), .OVF(OVF), .CUT(CUT_LOG_T)
    ) u_log_t (
        .clk(clk), .en(adv),
        .m(log_norm_a), .r(log_norm_r), .k(log_norm_b), .y(lt_n)
    );
    // k, r, c, back and n beside log_t's cut.
    wire lt_v_last = (DEPTH_LOG_T > 1) ? log_t_c1_valid : log_norm_valid;
    wire [W_LOG_K-1:0] lt_k_last;
    wire [LOG_FR-1:0] lt_r_last;
    wire [LOG_W_C-1:0] lt_c_last;
    wire lt_back_last;
    wire [W_N-1:0] lt_exp_last;
    brdf_delay #(.W(W_LOG_K + LOG_FR + LOG_W_C + 1 + W_N), .DEPTH(DEPTH_LOG_T)) u_lt_d (
        .clk(clk), .en(adv),
        .din({log_norm_k, log_norm_r, log_norm_c, log_norm_back, log_norm_exp}),
        .dout({lt_k_last, lt_r_last, lt_c_last, lt_back_last, lt_exp_last})
    );
    always @(posedge clk) begin
        if (rst || DEPTH_LOG_T <= 1) log_t_c1_valid <= 1'b0;
        else if (ce) log_t_c1_valid <= log_norm_valid;
        if (rst) log_t_valid <= 1'b0;
        else if (ce) log_t_valid <= lt_v_last;
        if (adv && lt_v_last) begin
            log_t_t <= lt_n;
            log_t_k <= lt_k_last;
            log_t_r <= lt_r_last;
            log_t_c <= lt_c_last;
            log_t_back <= lt_back_last;
            log_t_exp <= lt_exp_last;
        end
    end

    // ---------------------------------------------------------------- log_l
    reg log_l_valid = 1'b0;
    reg [W_L-1:0] log_l_l = {W_L{1'b0}};
    reg log_l_back = 1'b0;
    reg [W_N-1:0] log_l_exp = {W_N{1'b0}};

    wire [W_LOG_L-1:0] ll_n;
    // l = t r + c = log2 m, F_L fraction bits (the grid has two more).
    brdf_seg_step #(
        .W_M(W_LOG_T), .FR(LOG_FR), .W_K(LOG_W_C), .K_SHIFT(LOG_FR + F_LOG_T - LOG_FC),
        .SHIFT(LOG_FR + F_LOG_T - F_L),
        .OUT_W(W_LOG_L), .ROUND(R_LOG), .OVF(OVF), .CUT(CUT_LOG_L)
    ) u_log_l (
        .clk(clk), .en(adv),
        .m(log_t_t), .r(log_t_r), .k(log_t_c), .y(ll_n)
    );
    // k (for L = l - k, in the last sub-stage), back and n beside log_l's cut.
    wire ll_v_last = (DEPTH_LOG_L > 1) ? log_l_c1_valid : log_t_valid;
    wire [W_LOG_K-1:0] ll_k_last;
    wire ll_back_last;
    wire [W_N-1:0] ll_exp_last;
    brdf_delay #(.W(W_LOG_K + 1 + W_N), .DEPTH(DEPTH_LOG_L)) u_ll_d (
        .clk(clk), .en(adv), .din({log_t_k, log_t_back, log_t_exp}),
        .dout({ll_k_last, ll_back_last, ll_exp_last})
    );
    // L = l - k: l sign-extended, k on L's grid. W_L = 1 + W_LOG_K + F_L holds both.
    wire signed [W_L-1:0] l_ext = {{(W_L - W_LOG_L){ll_n[W_LOG_L-1]}}, ll_n};
    wire signed [W_L-1:0] k_sh = {1'b0, ll_k_last, {F_L{1'b0}}};
    wire [W_L-1:0] bigl_n = l_ext - k_sh;
    always @(posedge clk) begin
        if (rst || DEPTH_LOG_L <= 1) log_l_c1_valid <= 1'b0;
        else if (ce) log_l_c1_valid <= log_t_valid;
        if (rst) log_l_valid <= 1'b0;
        else if (ce) log_l_valid <= ll_v_last;
        if (adv && ll_v_last) begin
            log_l_l <= bigl_n;
            log_l_back <= ll_back_last;
            log_l_exp <= ll_exp_last;
        end
    end

    // ---------------------------------------------------------------- mul_n
    reg mul_n_valid = 1'b0;
    reg [W_P-1:0] mul_n_p = {W_P{1'b0}};
    reg mul_n_bad = 1'b0;
    reg mul_n_back = 1'b0;

    wire [W_P-1:0] p_n;
    wire bad_n;
    brdf_mul_n #(
        .N_MAX(N_MAX), .W_N(W_N), .W_L(W_L), .F_L(F_L), .W_P(W_P), .F_P(F_P), .I_MAX(I_MAX),
        .ROUND(R_P), .OVF(OVF), .CUT(CUT_MUL_N)
    ) u_mul_n (
        .clk(clk), .en(adv),
        .l(log_l_l), .n(log_l_exp), .p(p_n), .bad(bad_n)
    );
    // back beside mul_n's cut (n travels inside brdf_mul_n).
    wire mn_v_last = (DEPTH_MUL_N > 1) ? mul_n_c1_valid : log_l_valid;
    wire mn_back_last;
    brdf_delay #(.W(1), .DEPTH(DEPTH_MUL_N)) u_mn_d (
        .clk(clk), .en(adv), .din(log_l_back), .dout(mn_back_last)
    );
    always @(posedge clk) begin
        if (rst || DEPTH_MUL_N <= 1) mul_n_c1_valid <= 1'b0;
        else if (ce) mul_n_c1_valid <= log_l_valid;
        if (rst) mul_n_valid <= 1'b0;
        else if (ce) mul_n_valid <= mn_v_last;
        if (adv && mn_v_last) begin
            mul_n_p <= p_n;
            mul_n_bad <= bad_n;
            mul_n_back <= mn_back_last;
        end
    end

    // ---------------------------------------------------------------- exp_t, exp_y
    reg exp_t_valid = 1'b0;
    reg [W_EXP_I-1:0] exp_t_i = {W_EXP_I{1'b0}};
    reg [EXP_FR-1:0] exp_t_r = {EXP_FR{1'b0}};
    reg [EXP_W_C-1:0] exp_t_c = {EXP_W_C{1'b0}};
    reg [W_EXP_T-1:0] exp_t_t = {W_EXP_T{1'b0}};
    reg exp_t_beyond = 1'b0;
    reg exp_t_kill = 1'b0;

    reg exp_y_valid = 1'b0;
    reg [W_OUT-1:0] exp_y_out = {W_OUT{1'b0}};

    wire [W_EXP_I-1:0] i_n;
    wire [EXP_FR-1:0] er_n;
    wire [EXP_W_A-1:0] ea_n;
    wire [EXP_W_B-1:0] eb_n;
    wire [EXP_W_C-1:0] ec_n;
    wire beyond_n;
    wire [W_EXP_E-1:0] e_n;
    wire [W_EXP_Y-1:0] y_n;
    wire [W_EXP_I-1:0] ey_i_last;
    brdf_exp2 #(
        .W_P(W_P), .F_P(F_P), .W_I(W_EXP_I), .I_MAX(I_MAX), .SEG_BITS(EXP_SEG_BITS),
        .FR(EXP_FR), .W_A(EXP_W_A), .W_B(EXP_W_B), .W_C(EXP_W_C), .ROM_W(EXP_ROM_W),
        .W_E(W_EXP_E), .F_E(F_EXP_E), .W_Y(W_EXP_Y), .W_OUT(W_OUT), .ROUND(R_OUT), .OVF(OVF),
        .ROM_FILE(EXP_ROM_FILE)
    ) u_exp2 (
        .p(mul_n_p), .i(i_n), .r(er_n), .a(ea_n), .b(eb_n), .c(ec_n), .beyond(beyond_n),
        .i_q(ey_i_last), .e(e_n), .y(y_n)
    );
    wire [W_EXP_T-1:0] et_n;
    // t = a r + b (stage exp_t).
    brdf_seg_step #(
        .W_M(EXP_W_A), .FR(EXP_FR), .W_K(EXP_W_B), .K_SHIFT(EXP_FR),
        .SHIFT(EXP_FR + EXP_FC - F_EXP_T), .OUT_W(W_EXP_T),
        .ROUND(R_EXP), .OVF(OVF), .CUT(CUT_EXP_T)
    ) u_exp_t (
        .clk(clk), .en(adv),
        .m(ea_n), .r(er_n), .k(eb_n), .y(et_n)
    );
    // I, r, c, beyond and the kill flag beside exp_t's cut.
    wire et_v_last = (DEPTH_EXP_T > 1) ? exp_t_c1_valid : mul_n_valid;
    wire [W_EXP_I-1:0] et_i_last;
    wire [EXP_FR-1:0] et_r_last;
    wire [EXP_W_C-1:0] et_c_last;
    wire et_beyond_last, et_kill_last;
    brdf_delay #(.W(W_EXP_I + EXP_FR + EXP_W_C + 2), .DEPTH(DEPTH_EXP_T)) u_et_d (
        .clk(clk), .en(adv), .din({i_n, er_n, ec_n, beyond_n, mul_n_back | mul_n_bad}),
        .dout({et_i_last, et_r_last, et_c_last, et_beyond_last, et_kill_last})
    );
    // e = t r + c = 2^f, F_EXP_E fraction bits (stage exp_y).
    brdf_seg_step #(
        .W_M(W_EXP_T), .FR(EXP_FR), .W_K(EXP_W_C), .K_SHIFT(EXP_FR + F_EXP_T - EXP_FC),
        .SHIFT(EXP_FR + F_EXP_T - F_EXP_E),
        .OUT_W(W_EXP_E), .ROUND(R_EXP), .OVF(OVF), .CUT(CUT_EXP_Y)
    ) u_exp_e (
        .clk(clk), .en(adv),
        .m(exp_t_t), .r(exp_t_r), .k(exp_t_c), .y(e_n)
    );
    // I (the shift, in the last sub-stage) and the kill flag beside exp_y's cut.
    wire ey_v_last = (DEPTH_EXP_Y > 1) ? exp_y_c1_valid : exp_t_valid;
    wire ey_kill_last;
    brdf_delay #(.W(W_EXP_I + 1), .DEPTH(DEPTH_EXP_Y)) u_ey_d (
        .clk(clk), .en(adv), .din({exp_t_i, exp_t_kill | exp_t_beyond}),
        .dout({ey_i_last, ey_kill_last})
    );
    wire [W_OUT-1:0] out_n;
    brdf_clamp #(.W_Y(W_EXP_Y), .W_OUT(W_OUT)) u_clamp (
        .y(y_n), .kill(ey_kill_last), .out(out_n)
    );
    always @(posedge clk) begin
        if (rst || DEPTH_EXP_T <= 1) exp_t_c1_valid <= 1'b0;
        else if (ce) exp_t_c1_valid <= mul_n_valid;
        if (rst) exp_t_valid <= 1'b0;
        else if (ce) exp_t_valid <= et_v_last;
        if (adv && et_v_last) begin
            exp_t_i <= et_i_last;
            exp_t_r <= et_r_last;
            exp_t_c <= et_c_last;
            exp_t_t <= et_n;
            exp_t_beyond <= et_beyond_last;
            exp_t_kill <= et_kill_last;
        end
        if (rst || DEPTH_EXP_Y <= 1) exp_y_c1_valid <= 1'b0;
        else if (ce) exp_y_c1_valid <= exp_t_valid;
        if (rst) exp_y_valid <= 1'b0;
        else if (ce) exp_y_valid <= ey_v_last;
        if (adv && ey_v_last) exp_y_out <= out_n;
    end

    // ---------------------------------------------------------------- ports
    assign in_ready = 1'b1;
    assign out_valid = exp_y_valid;
    // The output port reads 0 while out_valid is low (CycleRecord::out).
    assign out = exp_y_valid ? exp_y_out : {W_OUT{1'b0}};
endmodule
