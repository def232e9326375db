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
//   +--[exp_t: P = -I + f, exp2 table read at f, t = a r + b]--|r|--[exp_y: e = t r + c, y = e 2^-I, clamp]--|r|--> out
//
// Latency (cycles) = number of stages: blinn 7, phong 9. Interval 1 (parallel only):
// in_ready is always 1.
//
// Cuts (SPEC section 11): stage S may take DEPTH_S >= 1 sub-stages (latency: the sum of
// DEPTH_S). One |c| per set mask bit, inside the blocks:
//
//   dot, dot_ln, dot_vr:  products --|c|-- sum, requant            (CUT_DOT, _DOT_LN, _DOT_VR)
//   dot, distance form:   |a - b| --|c|-- row groups --|c|-- squares --|c|-- compressors
//                         --|c|-- carry chain --|c|-- requant      (CUT_DOT bits 1, 2, 0, 4, 3)
//   reflect:              ln n_i --|c|-- shift, subtract, requant  (CUT_REFLECT)
//   log_norm:             clamp --|c|-- step 16 --|c|-- .. step 1 --|c|-- table read
//                                                                  (CUT_LOG_NORM, brdf_log2)
//   log_t:                a r --|c|-- + b, requant                 (CUT_LOG_T)
//   log_l:                t r --|c|-- + c, requant, L = l - k      (CUT_LOG_L)
//   mul_n:                n L --|c|-- slices' sum --|c|-- clamp --|c|-- requant
//                                                                  (CUT_MUL_N bits 0, 2, 1)
//   exp_t:                a r --|c|-- + b, requant (the table read and P's split before it)
//   exp_y:                t r --|c|-- + c, requant --|c|-- shift --|c|-- requant, clamp
//                                                                  (CUT_EXP_Y; bits 1, 2 in brdf_exp2)
//
// Each sub-stage but the last has a valid bit <S>_c1_valid (log_norm's, up to six, the
// vector log_norm_c_valid[k], as brdf_unit's angle_root_c_valid), clocked as the other
// valid bits; the intermediate data registers (in the blocks, and brdf_delay for the
// fields travelling along) load on every enabled edge; the stage's final register <S>_*
// loads when the last valid bit is set.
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
// block RAM: the log2 table inside brdf_log2 (u_log2.u_rom, at the normalised m), the exp2
// table here (u_exp_rom, at P's fraction f from brdf_exp2, beside the step it feeds). Their
// contents come from LOG_ROM_FILE / EXP_ROM_FILE or, when those are "", from whoever
// instantiates the unit (tb_brdf loads log_rom.hex and exp_rom.hex).
`timescale 1ns / 1ps
module brdf_explog #(
    parameter integer MODEL = 0,        // 0 blinn, 1 phong
    parameter integer N_MAX = 1000,
    parameter integer W_N = 10,
    parameter integer W_IN = 23,        // vector components sQ1.F_IN
    parameter integer F_IN = 21,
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
    parameter integer LOG_FC = 25,
    parameter integer LOG_W_A = 16,
    parameter integer LOG_W_B = 22,
    parameter integer LOG_W_C = 26,
    parameter integer LOG_ROM_W = 64,
    parameter integer W_LOG_K = 5,      // k uQ.0
    parameter integer W_LOG_T = 26,     // t sQ.F_LOG_T
    parameter integer F_LOG_T = 25,     // >= LOG_FC (seg_table::SegTable::build)
    parameter integer W_LOG_L = 25,     // l sQ1.F_L
    parameter integer W_L = 29,         // L sQ.F_L
    parameter integer F_L = 23,
    // P and the exp2 table (params.vh: W_P, EXP_*, W_EXP_*, I_MAX)
    parameter integer W_P = 20,         // P sQ.F_P
    parameter integer F_P = 15,
    parameter integer EXP_SEG_BITS = 4,
    parameter integer EXP_FR = 11,
    parameter integer EXP_FC = 17,
    parameter integer EXP_W_A = 9,
    parameter integer EXP_W_B = 15,
    parameter integer EXP_W_C = 19,
    parameter integer EXP_ROM_W = 43,
    parameter integer W_EXP_T = 18,     // t sQ.F_EXP_T
    parameter integer F_EXP_T = 17,     // >= EXP_FC
    parameter integer W_EXP_E = 17,     // e = 2^f sQ1.F_EXP_E
    parameter integer F_EXP_E = 15,
    parameter integer W_EXP_I = 4,      // I uQ.0
    parameter integer W_EXP_Y = 10,     // y sQ1.W_OUT
    parameter integer I_MAX = 9,
    parameter LOG_ROM_FILE = "log_rom.hex",  // "" leaves the tables to be loaded from outside
    parameter EXP_ROM_FILE = "exp_rom.hex",
    // Pipeline cuts (SPEC section 11, params.vh CUT_* and DEPTH_*): 0 / 1 is the uncut unit.
    // Typed [31:0] (bit masks), not integer, as in brdf_unit.
    // The blinn dot product's form (params.vh DOT_FORM, dot_form): 0 N . H, 1 the distance
    // form 1 - |N - H|^2 / 2.
    parameter integer DOT_FORM = 0,
    parameter [31:0] CUT_DOT = 0,     // bit 0: after the three products
    parameter [31:0] CUT_DOT_LN = 0,
    parameter [31:0] CUT_REFLECT = 0, // bit 0: after the products ln n_i
    parameter [31:0] CUT_DOT_VR = 0,
    parameter [31:0] CUT_LOG_NORM = 0, // bit 0: after the clamp; 1 + i: after normaliser step i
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
    parameter [31:0] DEPTH_LOG_NORM = 1,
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

    // Interval 1: the input port is always ready.
    wire take = in_valid;
    // An edge that moves tokens: not in reset, clock enabled.
    wire adv = ce && !rst;


    /* verilator lint_off UNUSEDSIGNAL */
    // The valid bits of the intermediate sub-stages (SPEC section 11); unused ones stay 0
    // (loaded in the generate branches after the last stage).
    localparam integer LN_CV = (DEPTH_LOG_NORM > 1) ? DEPTH_LOG_NORM - 1 : 1;
    reg [LN_CV:1] log_norm_c_valid = {LN_CV{1'b0}};  // bit k: c<k>, as angle_root_c_valid
    reg log_t_c1_valid = 1'b0;
    reg log_l_c1_valid = 1'b0;
    reg mul_n_c1_valid = 1'b0;
    reg mul_n_c2_valid = 1'b0;
    reg mul_n_c3_valid = 1'b0;
    reg exp_t_c1_valid = 1'b0;
    reg exp_y_c1_valid = 1'b0;
    reg exp_y_c2_valid = 1'b0;
    reg exp_y_c3_valid = 1'b0;
    /* verilator lint_on UNUSEDSIGNAL */

    // What the front end hands on: d and n with their valid bit.
    wire fe_valid;
    wire [W_D-1:0] fe_d;
    wire [W_N-1:0] fe_exp;

    // ---------------------------------------------------------------- front end
    // (brdf_front, shared with brdf_unit: its registers are dot_*, dot_ln_*, reflect_*,
    // dot_vr_* inside u_front.)
    /* verilator lint_off UNUSEDSIGNAL */
    wire fe_first_valid;  // in_ready is always 1 here
    /* verilator lint_on UNUSEDSIGNAL */
    brdf_front #(
        .ENABLE(1), .MODEL(MODEL), .W_N(W_N), .W_IN(W_IN), .F_IN(F_IN),
        .W_D(W_D), .F_D(F_D), .R_DOT(R_DOT), .R_REFLECT(R_REFLECT), .OVF(OVF),
        .DOT_FORM(DOT_FORM), .CUT_DOT(CUT_DOT), .CUT_DOT_LN(CUT_DOT_LN), .CUT_REFLECT(CUT_REFLECT),
        .CUT_DOT_VR(CUT_DOT_VR), .DEPTH_DOT(DEPTH_DOT), .DEPTH_DOT_LN(DEPTH_DOT_LN),
        .DEPTH_REFLECT(DEPTH_REFLECT), .DEPTH_DOT_VR(DEPTH_DOT_VR)
    ) u_front (
        .clk(clk), .rst(rst), .ce(ce), .take(take), .in_exp(in_exp),
        .in_n_x(in_n_x), .in_n_y(in_n_y), .in_n_z(in_n_z),
        .in_h_x(in_h_x), .in_h_y(in_h_y), .in_h_z(in_h_z),
        .in_l_x(in_l_x), .in_l_y(in_l_y), .in_l_z(in_l_z),
        .in_v_x(in_v_x), .in_v_y(in_v_y), .in_v_z(in_v_z),
        .fe_valid(fe_valid), .fe_d(fe_d), .fe_exp(fe_exp), .first_valid(fe_first_valid)
    );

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
        .W_A(LOG_W_A), .W_B(LOG_W_B), .W_C(LOG_W_C), .ROM_W(LOG_ROM_W), .ROM_FILE(LOG_ROM_FILE),
        .CUT(CUT_LOG_NORM)
    ) u_log2 (
        .clk(clk), .en(adv),
        .d(fe_d), .k(k_n), .r(lr_n), .a(la_n), .b(lb_n), .c(lc_n), .back(back_n)
    );
    // n beside log_norm's cuts (back travels inside brdf_log2).
    wire ln_v_last = (DEPTH_LOG_NORM > 1) ? log_norm_c_valid[LN_CV] : fe_valid;
    wire [W_N-1:0] ln_exp_last;
    brdf_delay #(.W(W_N), .DEPTH(DEPTH_LOG_NORM)) u_ln_d (
        .clk(clk), .en(adv), .din(fe_exp), .dout(ln_exp_last)
    );
    always @(posedge clk) begin
        if (rst) log_norm_valid <= 1'b0;
        else if (ce) log_norm_valid <= ln_v_last;
        if (adv && ln_v_last) begin
            log_norm_k <= k_n;
            log_norm_r <= lr_n;
            log_norm_a <= la_n;
            log_norm_b <= lb_n;
            log_norm_c <= lc_n;
            log_norm_back <= back_n;
            log_norm_exp <= ln_exp_last;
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
    wire mn_v_last = (DEPTH_MUL_N > 3) ? mul_n_c3_valid
                   : (DEPTH_MUL_N > 2) ? mul_n_c2_valid
                   : (DEPTH_MUL_N > 1) ? mul_n_c1_valid : log_l_valid;
    wire mn_back_last;
    brdf_delay #(.W(1), .DEPTH(DEPTH_MUL_N)) u_mn_d (
        .clk(clk), .en(adv), .din(log_l_back), .dout(mn_back_last)
    );
    always @(posedge clk) begin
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
    wire [F_P-1:0] ef_n;
    brdf_exp2 #(
        .W_P(W_P), .F_P(F_P), .W_I(W_EXP_I), .I_MAX(I_MAX), .W_E(W_EXP_E), .F_E(F_EXP_E),
        .W_Y(W_EXP_Y), .W_OUT(W_OUT), .ROUND(R_OUT), .OVF(OVF), .CUT(CUT_EXP_Y)
    ) u_exp2 (
        .clk(clk), .en(adv), .p(mul_n_p), .i(i_n), .f(ef_n), .beyond(beyond_n),
        .i_q(ey_i_last), .e(e_n), .y(y_n)
    );
    // The exp2 table at f = | idx | r |: the segment's a, b, c and the offset r in it.
    brdf_seg_rom #(
        .SEG_BITS(EXP_SEG_BITS), .FR(EXP_FR), .W_A(EXP_W_A), .W_B(EXP_W_B), .W_C(EXP_W_C),
        .ROM_W(EXP_ROM_W), .ROM_FILE(EXP_ROM_FILE)
    ) u_exp_rom (
        .f(ef_n), .r(er_n), .a(ea_n), .b(eb_n), .c(ec_n)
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
    // I beside bits 0 and 1 (the shift follows them; bit 2 stands after it), the kill
    // flag beside every cut (the clamp is last).
    wire ey_v_last = (DEPTH_EXP_Y > 3) ? exp_y_c3_valid
                   : (DEPTH_EXP_Y > 2) ? exp_y_c2_valid
                   : (DEPTH_EXP_Y > 1) ? exp_y_c1_valid : exp_t_valid;
    wire ey_kill_last;
    brdf_delay #(.W(W_EXP_I), .DEPTH(1 + CUT_EXP_Y[0] + CUT_EXP_Y[1])) u_ey_i_d (
        .clk(clk), .en(adv), .din(exp_t_i), .dout(ey_i_last)
    );
    brdf_delay #(.W(1), .DEPTH(DEPTH_EXP_Y)) u_ey_d (
        .clk(clk), .en(adv), .din(exp_t_kill | exp_t_beyond), .dout(ey_kill_last)
    );
    wire [W_OUT-1:0] out_n;
    brdf_clamp #(.W_Y(W_EXP_Y), .W_OUT(W_OUT)) u_clamp (
        .y(y_n), .kill(ey_kill_last), .out(out_n)
    );
    always @(posedge clk) begin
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
        if (rst) exp_y_valid <= 1'b0;
        else if (ce) exp_y_valid <= ey_v_last;
        if (adv && ey_v_last) exp_y_out <= out_n;
    end

    // ---------------------------------------------------------------- sub-stage valid bits
    // Each loaded only in a configuration that cuts its stage (otherwise held at 0): no
    // load that can never happen is elaborated, so line coverage counts none.
    generate
        if (DEPTH_LOG_NORM > 2) begin : g_log_norm_chain
            always @(posedge clk)
                if (rst) log_norm_c_valid <= {LN_CV{1'b0}};
                else if (ce) log_norm_c_valid <= {log_norm_c_valid[LN_CV-1:1], fe_valid};
        end else if (DEPTH_LOG_NORM == 2) begin : g_log_norm_c1
            always @(posedge clk)
                if (rst) log_norm_c_valid <= 1'b0;
                else if (ce) log_norm_c_valid <= fe_valid;
        end else begin : g_log_norm_off
            always @(posedge clk) log_norm_c_valid <= 1'b0;
        end
        if (DEPTH_LOG_T > 1) begin : g_log_t_c1
            always @(posedge clk)
                if (rst) log_t_c1_valid <= 1'b0;
                else if (ce) log_t_c1_valid <= log_norm_valid;
        end else begin : g_log_t_c1_off
            always @(posedge clk) log_t_c1_valid <= 1'b0;
        end
        if (DEPTH_LOG_L > 1) begin : g_log_l_c1
            always @(posedge clk)
                if (rst) log_l_c1_valid <= 1'b0;
                else if (ce) log_l_c1_valid <= log_t_valid;
        end else begin : g_log_l_c1_off
            always @(posedge clk) log_l_c1_valid <= 1'b0;
        end
        if (DEPTH_MUL_N > 1) begin : g_mul_n_c1
            always @(posedge clk)
                if (rst) mul_n_c1_valid <= 1'b0;
                else if (ce) mul_n_c1_valid <= log_l_valid;
        end else begin : g_mul_n_c1_off
            always @(posedge clk) mul_n_c1_valid <= 1'b0;
        end
        if (DEPTH_MUL_N > 2) begin : g_mul_n_c2
            always @(posedge clk)
                if (rst) mul_n_c2_valid <= 1'b0;
                else if (ce) mul_n_c2_valid <= mul_n_c1_valid;
        end else begin : g_mul_n_c2_off
            always @(posedge clk) mul_n_c2_valid <= 1'b0;
        end
        if (DEPTH_MUL_N > 3) begin : g_mul_n_c3
            always @(posedge clk)
                if (rst) mul_n_c3_valid <= 1'b0;
                else if (ce) mul_n_c3_valid <= mul_n_c2_valid;
        end else begin : g_mul_n_c3_off
            always @(posedge clk) mul_n_c3_valid <= 1'b0;
        end
        if (DEPTH_EXP_T > 1) begin : g_exp_t_c1
            always @(posedge clk)
                if (rst) exp_t_c1_valid <= 1'b0;
                else if (ce) exp_t_c1_valid <= mul_n_valid;
        end else begin : g_exp_t_c1_off
            always @(posedge clk) exp_t_c1_valid <= 1'b0;
        end
        if (DEPTH_EXP_Y > 1) begin : g_exp_y_c1
            always @(posedge clk)
                if (rst) exp_y_c1_valid <= 1'b0;
                else if (ce) exp_y_c1_valid <= exp_t_valid;
        end else begin : g_exp_y_c1_off
            always @(posedge clk) exp_y_c1_valid <= 1'b0;
        end
        if (DEPTH_EXP_Y > 2) begin : g_exp_y_c2
            always @(posedge clk)
                if (rst) exp_y_c2_valid <= 1'b0;
                else if (ce) exp_y_c2_valid <= exp_y_c1_valid;
        end else begin : g_exp_y_c2_off
            always @(posedge clk) exp_y_c2_valid <= 1'b0;
        end
        if (DEPTH_EXP_Y > 3) begin : g_exp_y_c3
            always @(posedge clk)
                if (rst) exp_y_c3_valid <= 1'b0;
                else if (ce) exp_y_c3_valid <= exp_y_c2_valid;
        end else begin : g_exp_y_c3_off
            always @(posedge clk) exp_y_c3_valid <= 1'b0;
        end
    endgenerate

    // ---------------------------------------------------------------- ports
    assign in_ready = 1'b1;
    assign out_valid = exp_y_valid;
    // The output port reads 0 while out_valid is low (CycleRecord::out).
    assign out = exp_y_valid ? exp_y_out : {W_OUT{1'b0}};
endmodule
