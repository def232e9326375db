// brdf_unit: the reference RTL of the chebrdf specular unit, bit-exact and cycle-exact
// with the Rust cycle-accurate model (src/datapath.rs, src/clock.rs) in every mode, front
// end and micro-architecture. The parameters are those of a vector set's params.vh (the
// defaults are chebrdf's default configuration: blinn, angle, parallel, n_max 1000).
//
//  blinn:  N,H,n --[dot]--|r|--+
//  phong:  N,L,V,n --[dot_ln]--|r|--[reflect]--|r|--[dot_vr]--|r|--+
//                                                                  |  d, n
//  angle:   +--[angle_root]--|r|--[angle_x + ROM read]--|r|--+
//  cosine:  +--[cosine_t + ROM read]--|r|-------------------+
//  core:    x,n --[fetch + ROM read]--|r|-------------------+  x, word(n), back
//                                                            |
//           +--[horner1: cut, x' = u 2^e, t = A x' + B]--|r|--[horner2: y = t x' + C, clamp]--|r|--> out
//
// Latency (cycles) = number of stages: blinn/angle 5, phong/angle 7, blinn/cosine 4,
// phong/cosine 6, core 3. Interval 1 (MICRO parallel) or 2 (MICRO shared: one Horner
// multiplier, in_ready = !first stage valid).
//
// Cuts (SPEC section 11): stage S may take DEPTH_S >= 1 sub-stages; the latency is then the
// sum of DEPTH_S. The cut registers sit inside the blocks (CUT_* masks; bit meanings in
// the parameter list and in each block's header), one |c| per set bit:
//
//   dot, dot_ln, dot_vr:  products --|c|-- sum, requant            (CUT_DOT, _DOT_LN, _DOT_VR)
//   reflect:              ln n_i --|c|-- shift, subtract, requant  (CUT_REFLECT)
//   angle_root:           u --|c|-- isqrt step 1 --|c|-- .. step H --|c|-- round   (CUT_SQRT)
//                         u -- p_full --|c|-- p --|c|-- q_full --|c|-- q           (CUT_POLY)
//                         the shorter path padded at its end to DEPTH_ANGLE_ROOT
//   angle_x:              s (1 + q) --|c|-- requant; the ROM is read in the last sub-stage
//   horner1:              xs, beyond --|c|-- a xs --|c|-- + b, requant   (CUT_HORNER1)
//   horner2:              t xs --|c|-- + c, requant, clamp                (CUT_HORNER2)
//
// Each sub-stage but the last has a valid bit <S>_c<k>_valid (k = 1 .. DEPTH_S - 1 from the
// stage's input; angle_root's, up to W_S + 1 of them, are the vector angle_root_c_valid[k]),
// clocked as the other valid bits; the intermediate data registers (in the blocks, and
// brdf_delay for the fields travelling along: exp, back, n, l, v) load on every enabled
// edge, and the stage's final register <S>_* loads when the last of its valid bits is set.
// In MICRO shared the Horner cuts must be 0, and in_ready = !(the first sub-stage's valid
// bit). cosine_t, fetch have no cuts.
//
// Clocking (clock.rs): rst is synchronous and wins over ce; it clears the valid bits only.
// With ce low every register holds. A data register loads only on an enabled edge with its
// incoming valid bit set (the first stage: in_valid && in_ready), so bubbles leave it as it
// was. The registers are named <stage>_valid and <stage>_<field> as cycle::signals lists
// them, so this unit's VCD and `chebrdf export --vcd` compare signal for signal; fields the
// model's waveform does not show (the exponent, the flags and C travelling along) are
// <stage>_exp, <stage>_back, <stage>_c. The registers of stages absent from the configured
// mode are tied to 0. All registers power up at 0, as the model's do.
`timescale 1ns / 1ps
module brdf_unit #(
    parameter integer ARG = 0,        // 0 angle, 1 cosine, 2 core
    parameter integer MODEL = 0,      // 0 blinn, 1 phong
    parameter integer MICRO = 0,      // 0 parallel, 1 shared
    parameter integer N_MAX = 1000,
    parameter integer W_N = 10,
    parameter integer W_IN = 20,      // vector components sQ1.F_IN
    parameter integer F_IN = 18,
    parameter integer W_D = 24,       // dot products sQ1.F_D
    parameter integer F_D = 22,
    parameter integer W_S = 16,       // chord uQ1.F_S
    parameter integer F_S = 15,
    parameter integer W_K = 18,       // k1, k2, p uQ0.F_K
    parameter integer F_K = 18,
    parameter integer W_Q = 16,       // q uQ0.F_Q
    parameter integer F_Q = 16,
    parameter integer W_X = 16,       // argument: uQ1.F_X (angle, core), uQ0.F_X (cosine)
    parameter integer F_X = 15,
    parameter integer W_XS = 17,      // scaled argument uQ2.F_X
    parameter integer W_AB = 16,      // ROM A, B sQi.F_AB
    parameter integer F_AB = 15,
    parameter integer W_C = 16,       // ROM C uQ1.F_AB (sQ1.F_AB when C_SIGNED)
    parameter integer C_SIGNED = 0,
    parameter integer W_E = 3,        // ROM e (per-n exponent)
    parameter integer W_T = 16,       // Horner t sQi.F_AB
    parameter integer W_Y = 10,       // Horner y sQi.W_OUT
    parameter integer W_OUT = 8,      // output code uQ0.W_OUT
    parameter integer REFLECTED = 0,  // Horner variable u = x_cut - x (cosine mode)
    parameter integer R_DOT = 1,      // rounding per point: 0 trunc, 1 half-up, 2 half-even
    parameter integer R_REFLECT = 1,
    parameter integer R_SQRT = 1,
    parameter integer R_POLY = 1,
    parameter integer R_X = 1,
    parameter integer R_T = 1,
    parameter integer R_OUT = 1,
    parameter integer OVF = 0,        // 0 saturate, 1 wrap
    parameter integer K1 = 10158,     // angle unit constants, raw codes of uQ0.F_K
    parameter integer K2 = 2154,
    parameter integer ROM_W = 67,
    parameter ROM_FILE = "rom.hex",   // "" leaves the ROM to be loaded from outside
    // Pipeline cuts (SPEC section 11, params.vh CUT_* and DEPTH_*): 0 / 1 is the uncut unit.
    // Typed [31:0] (bit masks), not integer: the cut-less vector sets' params.vh do not
    // define them, and tests/cosim.rs sets every `parameter integer` from params.vh.
    parameter [31:0] CUT_DOT = 0,     // bit 0: after the three products
    parameter [31:0] CUT_DOT_LN = 0,
    parameter [31:0] CUT_REFLECT = 0, // bit 0: after the products ln n_i
    parameter [31:0] CUT_DOT_VR = 0,
    parameter [31:0] CUT_SQRT = 0,    // W_S + 1 bits: after u's radicand, after each isqrt step
    parameter [31:0] CUT_POLY = 0,    // 3 bits: after p_full, p, q_full
    parameter [31:0] CUT_ANGLE_X = 0, // bit 0: after s (1 + q)
    parameter [31:0] CUT_HORNER1 = 0, // bit 0: after xs, beyond; bit 1: after a xs (parallel only)
    parameter [31:0] CUT_HORNER2 = 0, // bit 0: after t xs (parallel only)
    // Sub-stages per stage: 1 + popcount of its mask (angle_root: 1 + the longer path's);
    // the unit assumes them consistent with the masks.
    parameter [31:0] DEPTH_DOT = 1,
    parameter [31:0] DEPTH_DOT_LN = 1,
    parameter [31:0] DEPTH_REFLECT = 1,
    parameter [31:0] DEPTH_DOT_VR = 1,
    parameter [31:0] DEPTH_ANGLE_ROOT = 1,
    parameter [31:0] DEPTH_ANGLE_X = 1,
    /* verilator lint_off UNUSEDPARAM */
    // Stages without a cut: always 1, accepted so that params.vh can pass every stage's.
    parameter [31:0] DEPTH_COSINE_T = 1,
    parameter [31:0] DEPTH_FETCH = 1,
    /* verilator lint_on UNUSEDPARAM */
    parameter [31:0] DEPTH_HORNER1 = 1,
    parameter [31:0] DEPTH_HORNER2 = 1,
    parameter integer N_WORDS = N_MAX, // ROM words; an exponent set (--n-set): k
    parameter integer N_BASE = 1      // in_exp code of word 0: 1 (n), 0 (a material index)
) (
    input  wire             clk,
    input  wire             rst,
    input  wire             ce,
    input  wire             in_valid,
    output wire             in_ready,
    input  wire [W_N-1:0]   in_exp,
    /* verilator lint_off UNUSEDSIGNAL */
    // Every mode keeps every port; the ones a mode does not use are ignored.
    input  wire [W_IN-1:0]  in_n_x, in_n_y, in_n_z,
    input  wire [W_IN-1:0]  in_h_x, in_h_y, in_h_z,
    input  wire [W_IN-1:0]  in_l_x, in_l_y, in_l_z,
    input  wire [W_IN-1:0]  in_v_x, in_v_y, in_v_z,
    input  wire [W_X-1:0]   in_x,
    /* verilator lint_on UNUSEDSIGNAL */
    output wire             out_valid,
    output wire [W_OUT-1:0] out
);
    localparam integer ARG_ANGLE = 0, ARG_COSINE = 1, ARG_CORE = 2;

    // The input port is taken on an enabled edge when it is valid and ready.
    wire take = in_valid && in_ready;
    // An edge that moves tokens: not in reset, clock enabled.
    wire adv = ce && !rst;

    /* verilator lint_off UNUSEDSIGNAL */
    // Stage registers (the front end's are brdf_front's). Those of stages absent from the
    // configured mode are tied to 0 and not read: every configuration keeps the same names.
    // All power up at 0.
    reg angle_root_valid;
    reg [W_S-1:0] angle_root_s;
    reg [W_Q-1:0] angle_root_q;
    reg angle_root_back;
    reg [W_N-1:0] angle_root_exp;

    reg angle_x_valid;
    reg [W_X-1:0] angle_x_x;
    reg angle_x_back;

    reg cosine_t_valid;
    reg [W_X-1:0] cosine_t_x;
    reg cosine_t_back;

    reg fetch_valid;
    reg [W_X-1:0] fetch_x;
    /* verilator lint_on UNUSEDSIGNAL */
    // Power-up state: every valid bit and data register 0, as in the model.
    initial begin
        angle_root_valid = 0; angle_root_s = 0; angle_root_q = 0; angle_root_back = 0;
        angle_root_exp = 0;
        angle_x_valid = 0; angle_x_x = 0; angle_x_back = 0;
        cosine_t_valid = 0; cosine_t_x = 0; cosine_t_back = 0;
        fetch_valid = 0; fetch_x = 0;
    end

    reg horner1_valid = 1'b0;
    reg [W_XS-1:0] horner1_xs = {W_XS{1'b0}};
    reg [W_T-1:0] horner1_t = {W_T{1'b0}};
    reg horner1_beyond = 1'b0;
    reg horner1_back = 1'b0;
    reg [W_C-1:0] horner1_c = {W_C{1'b0}};

    reg horner2_valid = 1'b0;
    reg [W_OUT-1:0] horner2_out = {W_OUT{1'b0}};

    /* verilator lint_off UNUSEDSIGNAL */
    // The valid bits of the intermediate sub-stages (SPEC section 11): <S>_c<k>_valid, k from
    // the stage's input. Those a configuration does not use stay 0 (a constant register,
    // held by a generate branch of its own: the load branch is elaborated only when the
    // stage is cut, so line coverage counts no load that can never happen).
    localparam integer AR_CV = (DEPTH_ANGLE_ROOT > 1) ? DEPTH_ANGLE_ROOT - 1 : 1;
    reg [AR_CV:1] angle_root_c_valid = {AR_CV{1'b0}};
    reg angle_x_c1_valid = 1'b0;
    reg horner1_c1_valid = 1'b0;
    reg horner1_c2_valid = 1'b0;
    reg horner2_c1_valid = 1'b0;
    /* verilator lint_on UNUSEDSIGNAL */

    // What the front end hands to the argument unit: d and n with their valid bit (core
    // mode has no front end: tied to 0, not read).
    /* verilator lint_off UNUSEDSIGNAL */
    wire fe_valid;
    wire [W_D-1:0] fe_d;
    wire [W_N-1:0] fe_exp;
    /* verilator lint_on UNUSEDSIGNAL */
    // What the argument stage hands to horner1 (the ROM word is the ROM's own register).
    wire ag_valid;
    wire [W_X-1:0] ag_x;
    wire ag_back;
    // The ROM read: address and load enable of the stage that reads it.
    wire rom_en;
    wire [W_N-1:0] rom_n;
    // The first stage's valid bit (in_ready of the shared micro-architecture).
    wire first_valid;

    // ---------------------------------------------------------------- front end
    // (brdf_front, shared with brdf_explog: its registers are dot_*, dot_ln_*, reflect_*,
    // dot_vr_* inside u_front.)
    /* verilator lint_off UNUSEDSIGNAL */
    wire fe_first_valid;  // core mode's first register is fetch's
    /* verilator lint_on UNUSEDSIGNAL */
    brdf_front #(
        .ENABLE((ARG != ARG_CORE) ? 1 : 0), .MODEL(MODEL), .W_N(W_N), .W_IN(W_IN), .F_IN(F_IN),
        .W_D(W_D), .F_D(F_D), .R_DOT(R_DOT), .R_REFLECT(R_REFLECT), .OVF(OVF),
        .CUT_DOT(CUT_DOT), .CUT_DOT_LN(CUT_DOT_LN), .CUT_REFLECT(CUT_REFLECT),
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

    // ---------------------------------------------------------------- argument unit
    generate
        if (ARG == ARG_ANGLE) begin : g_angle
            wire [W_S-1:0] s_n;
            wire [W_Q-1:0] q_n;
            wire back_n;
            brdf_angle_root #(
                .W_D(W_D), .F_D(F_D), .W_S(W_S), .F_S(F_S), .W_K(W_K), .F_K(F_K),
                .W_Q(W_Q), .F_Q(F_Q), .K1(K1), .K2(K2),
                .R_SQRT(R_SQRT), .R_POLY(R_POLY), .OVF(OVF),
                .CUT_SQRT(CUT_SQRT), .CUT_POLY(CUT_POLY), .DEPTH(DEPTH_ANGLE_ROOT)
            ) u_angle_root (
                .clk(clk), .en(adv),
                .d(fe_d), .s(s_n), .q(q_n), .back(back_n)
            );
            // back travels inside brdf_angle_root; n beside it here.
            wire ar_v_last = (DEPTH_ANGLE_ROOT > 1) ? angle_root_c_valid[AR_CV] : fe_valid;
            wire [W_N-1:0] ar_exp_last;
            brdf_delay #(.W(W_N), .DEPTH(DEPTH_ANGLE_ROOT)) u_ar_d (
                .clk(clk), .en(adv), .din(fe_exp), .dout(ar_exp_last)
            );
            if (DEPTH_ANGLE_ROOT > 2) begin : g_ar_chain
                always @(posedge clk)
                    if (rst) angle_root_c_valid <= {AR_CV{1'b0}};
                    else if (ce) angle_root_c_valid <= {angle_root_c_valid[AR_CV-1:1], fe_valid};
            end else if (DEPTH_ANGLE_ROOT == 2) begin : g_ar_one
                always @(posedge clk)
                    if (rst) angle_root_c_valid <= 1'b0;
                    else if (ce) angle_root_c_valid <= fe_valid;
            end else begin : g_ar_off
                always @(posedge clk) angle_root_c_valid <= 1'b0;
            end
            always @(posedge clk) begin
                if (rst) angle_root_valid <= 1'b0;
                else if (ce) angle_root_valid <= ar_v_last;
                if (adv && ar_v_last) begin
                    angle_root_s <= s_n;
                    angle_root_q <= q_n;
                    angle_root_back <= back_n;
                    angle_root_exp <= ar_exp_last;
                end
            end

            wire [W_X-1:0] x_n;
            brdf_angle_x #(
                .W_S(W_S), .F_S(F_S), .W_Q(W_Q), .F_Q(F_Q), .W_X(W_X), .F_X(F_X),
                .R_X(R_X), .OVF(OVF), .CUT(CUT_ANGLE_X)
            ) u_angle_x (
                .clk(clk), .en(adv),
                .s(angle_root_s), .q(angle_root_q), .x(x_n)
            );
            // back and n beside angle_x's cut: the ROM is read in its last sub-stage.
            wire ax_v_last = (DEPTH_ANGLE_X > 1) ? angle_x_c1_valid : angle_root_valid;
            wire ax_back_last;
            wire [W_N-1:0] ax_exp_last;
            brdf_delay #(.W(1 + W_N), .DEPTH(DEPTH_ANGLE_X)) u_ax_d (
                .clk(clk), .en(adv), .din({angle_root_back, angle_root_exp}),
                .dout({ax_back_last, ax_exp_last})
            );
            if (DEPTH_ANGLE_X > 1) begin : g_ax_c1
                always @(posedge clk)
                    if (rst) angle_x_c1_valid <= 1'b0;
                    else if (ce) angle_x_c1_valid <= angle_root_valid;
            end else begin : g_ax_c1_off
                always @(posedge clk) angle_x_c1_valid <= 1'b0;
            end
            always @(posedge clk) begin
                if (rst) angle_x_valid <= 1'b0;
                else if (ce) angle_x_valid <= ax_v_last;
                if (adv && ax_v_last) begin
                    angle_x_x <= x_n;
                    angle_x_back <= ax_back_last;
                end
            end
            assign rom_en = adv && ax_v_last;
            assign rom_n = ax_exp_last;
            assign ag_valid = angle_x_valid;
            assign ag_x = angle_x_x;
            assign ag_back = angle_x_back;
        end else begin : g_no_angle
            always @(posedge clk) begin
                angle_root_c_valid <= {AR_CV{1'b0}};
                angle_x_c1_valid <= 1'b0;
                angle_root_valid <= 1'b0;
                angle_root_s <= {W_S{1'b0}};
                angle_root_q <= {W_Q{1'b0}};
                angle_root_back <= 1'b0;
                angle_root_exp <= {W_N{1'b0}};
                angle_x_valid <= 1'b0;
                angle_x_x <= {W_X{1'b0}};
                angle_x_back <= 1'b0;
            end
        end

        if (ARG == ARG_COSINE) begin : g_cosine
            wire [W_X-1:0] t_n;
            wire back_n;
            brdf_cosine_unit #(
                .W_D(W_D), .F_D(F_D), .W_X(W_X), .F_X(F_X), .R_X(R_X), .OVF(OVF)
            ) u_cosine (
                .d(fe_d), .t(t_n), .back(back_n)
            );
            always @(posedge clk) begin
                if (rst) cosine_t_valid <= 1'b0;
                else if (ce) cosine_t_valid <= fe_valid;
                if (adv && fe_valid) begin
                    cosine_t_x <= t_n;
                    cosine_t_back <= back_n;
                end
            end
            assign rom_en = adv && fe_valid;
            assign rom_n = fe_exp;
            assign ag_valid = cosine_t_valid;
            assign ag_x = cosine_t_x;
            assign ag_back = cosine_t_back;
        end else begin : g_no_cosine
            always @(posedge clk) begin
                cosine_t_valid <= 1'b0;
                cosine_t_x <= {W_X{1'b0}};
                cosine_t_back <= 1'b0;
            end
        end

        if (ARG == ARG_CORE) begin : g_core
            always @(posedge clk) begin
                if (rst) fetch_valid <= 1'b0;
                else if (ce) fetch_valid <= take;
                if (adv && take) fetch_x <= in_x;
            end
            assign rom_en = adv && take;
            assign rom_n = in_exp;
            assign ag_valid = fetch_valid;
            assign ag_x = fetch_x;
            assign ag_back = 1'b0;
            assign first_valid = fetch_valid;
        end else begin : g_no_core
            always @(posedge clk) begin
                fetch_valid <= 1'b0;
                fetch_x <= {W_X{1'b0}};
            end
            // The first sub-stage's valid bit: a token was taken on the last enabled edge.
            assign first_valid = fe_first_valid;
        end
    endgenerate

    // ---------------------------------------------------------------- coefficient ROM
    wire [ROM_W-1:0] rom_word;
    brdf_coeff_rom #(
        .N_MAX(N_MAX), .W_N(W_N), .ROM_W(ROM_W), .ROM_FILE(ROM_FILE),
        .N_WORDS(N_WORDS), .N_BASE(N_BASE)
    ) u_rom (
        .clk(clk), .en(rom_en), .n(rom_n), .word(rom_word)
    );
    wire [W_X-1:0] rom_x_cut = rom_word[0 +: W_X];
    wire [W_E-1:0] rom_e = rom_word[W_X +: W_E];
    wire [W_C-1:0] rom_c = rom_word[W_X + W_E +: W_C];
    wire [W_AB-1:0] rom_b = rom_word[W_X + W_E + W_C +: W_AB];
    wire [W_AB-1:0] rom_a = rom_word[W_X + W_E + W_C + W_AB +: W_AB];

    // ---------------------------------------------------------------- Horner and clamp
    wire [W_XS-1:0] xs_n;
    wire beyond_n;
    wire [W_C-1:0] c_n;
    wire [W_T-1:0] t_n;
    wire [W_Y-1:0] y_n;
    // In MICRO shared the cuts must be 0 (the shared multiplier's timing); they are
    // forced so there.
    localparam [31:0] CUT_H1 = (MICRO == 0) ? CUT_HORNER1 : 0;
    localparam [31:0] CUT_H2 = (MICRO == 0) ? CUT_HORNER2 : 0;
    brdf_horner #(
        .MICRO(MICRO), .REFLECTED(REFLECTED), .W_X(W_X), .F_X(F_X), .W_XS(W_XS),
        .W_AB(W_AB), .F_AB(F_AB), .W_C(W_C), .C_SIGNED(C_SIGNED), .W_E(W_E), .W_T(W_T),
        .W_Y(W_Y), .W_OUT(W_OUT), .R_T(R_T), .R_OUT(R_OUT), .OVF(OVF),
        .CUT1(CUT_H1), .CUT2(CUT_H2)
    ) u_horner (
        .clk(clk), .en(adv), .sel(ag_valid),
        .x(ag_x), .a(rom_a), .b(rom_b), .c(rom_c), .e(rom_e), .x_cut(rom_x_cut),
        .xs(xs_n), .beyond(beyond_n), .c_o(c_n), .t(t_n),
        .t_q(horner1_t), .xs_q(horner1_xs), .c_q(horner1_c), .y(y_n)
    );
    // back beside horner1's cuts (xs, beyond, c travel inside brdf_horner), the kill flag
    // beside horner2's.
    wire h1_back_last;
    brdf_delay #(.W(1), .DEPTH(DEPTH_HORNER1)) u_h1_d (
        .clk(clk), .en(adv), .din(ag_back), .dout(h1_back_last)
    );
    wire h2_kill_last;
    brdf_delay #(.W(1), .DEPTH(DEPTH_HORNER2)) u_h2_d (
        .clk(clk), .en(adv), .din(horner1_back | horner1_beyond), .dout(h2_kill_last)
    );
    wire [W_OUT-1:0] out_n;
    brdf_clamp #(.W_Y(W_Y), .W_OUT(W_OUT)) u_clamp (
        .y(y_n), .kill(h2_kill_last), .out(out_n)
    );
    wire h1_v_last = (DEPTH_HORNER1 > 2) ? horner1_c2_valid
                   : (DEPTH_HORNER1 > 1) ? horner1_c1_valid : ag_valid;
    wire h2_v_last = (DEPTH_HORNER2 > 1) ? horner2_c1_valid : horner1_valid;

    // The sub-stage valid bits, each loaded only in a configuration that cuts its stage
    // there (otherwise held at 0: no load that can never happen is elaborated).
    generate
        if (DEPTH_HORNER1 > 1) begin : g_h1_c1
            always @(posedge clk)
                if (rst) horner1_c1_valid <= 1'b0;
                else if (ce) horner1_c1_valid <= ag_valid;
        end else begin : g_h1_c1_off
            always @(posedge clk) horner1_c1_valid <= 1'b0;
        end
        if (DEPTH_HORNER1 > 2) begin : g_h1_c2
            always @(posedge clk)
                if (rst) horner1_c2_valid <= 1'b0;
                else if (ce) horner1_c2_valid <= horner1_c1_valid;
        end else begin : g_h1_c2_off
            always @(posedge clk) horner1_c2_valid <= 1'b0;
        end
        if (DEPTH_HORNER2 > 1) begin : g_h2_c1
            always @(posedge clk)
                if (rst) horner2_c1_valid <= 1'b0;
                else if (ce) horner2_c1_valid <= horner1_valid;
        end else begin : g_h2_c1_off
            always @(posedge clk) horner2_c1_valid <= 1'b0;
        end
    endgenerate
    always @(posedge clk) begin
        if (rst) horner1_valid <= 1'b0;
        else if (ce) horner1_valid <= h1_v_last;
        if (adv && h1_v_last) begin
            horner1_xs <= xs_n;
            horner1_t <= t_n;
            horner1_beyond <= beyond_n;
            horner1_back <= h1_back_last;
            horner1_c <= c_n;
        end
        if (rst) horner2_valid <= 1'b0;
        else if (ce) horner2_valid <= h2_v_last;
        if (adv && h2_v_last) horner2_out <= out_n;
    end

    // ---------------------------------------------------------------- ports
    assign in_ready = (MICRO == 0) ? 1'b1 : !first_valid;
    assign out_valid = horner2_valid;
    // The output port reads 0 while out_valid is low (CycleRecord::out).
    assign out = horner2_valid ? horner2_out : {W_OUT{1'b0}};
endmodule
