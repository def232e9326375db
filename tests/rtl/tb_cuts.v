// tb_cuts: the self-check of the pipeline cuts (SPEC section 11) that needs no Rust model
// of them (tests/rtl_cuts.rs runs it in Icarus and Verilator). It instantiates the unit of
// a vector set (brdf_unit, or brdf_explog when params.vh defines CHEBRDF_EXPLOG) once
// uncut (every CUT_* 0) and NSETS times with cut masks, all on the same stimulus, and
// checks every cycle:
//
//   stim.hex data, random rst/ce/in_valid --+--> ref (uncut) --> out_valid, out --|D_i|--+
//                                           |                                       (==)--> RESULT
//                                           +--> cut[i] (masks of set i) ------------+
//                                           in_ready of every cut[i] == ref's
//
// |D_i| is a delay line of D_i = sum(DEPTH_S) - (number of stages) enabled edges with the
// valid bits' clocking (rst clears its valid bits, ce low holds it). Since every stage of
// the unit moves on every enabled edge (no back-pressure inside), a unit cut into D_i more
// sub-stages behaves exactly as the uncut one followed by such a line: the same outputs in
// the same order, D_i enabled edges later, and a reset flushes the same tokens (those taken
// within the last latency + D_i enabled edges). The check is thus cycle by cycle, through
// stalls and resets; on the opening ce = 1 run the distance of the first outputs is checked
// to be D_i cycles as well. -DTB_CUTS_BREAK makes set 0 expect one edge too few (a
// negative control: the bench must then fail).
//
// Run it with the vector directory as the working directory (the units load rom.hex,
// log_rom.hex, exp_rom.hex and this bench stim.hex from there by their default names) and
// -I DIR for params.vh. Plusargs: +cycles=N (default 20000), +seed=S (default 1).
//
// Mask sets, paper unit (H = W_S isqrt steps; Horner cuts only in MICRO parallel):
//   0 all:          every 1-bit cut, CUT_SQRT all H + 1 bits, CUT_POLY 7, CUT_HORNER1 3, _HORNER2 1
//   1 sparse sqrt:  DOT_LN, DOT_VR, SQRT bits 0, H/2, H (poly padded by 2), POLY 2, HORNER1 2
//   2 poly longer:  DOT, REFLECT, ANGLE_X, SQRT bit H (padded by 1), POLY 5, HORNER1 1, HORNER2 1
//   3 radicand:     SQRT bit 0 only (POLY 0: the poly path is all padding), HORNER2 1
// explog:
//   0 all:          every cut (LOG_NORM: all its 1 + steps bits)
//   1               DOT_LN, LOG_NORM after the clamp and before the table read, LOG_L,
//                   MUL_N after its clamp, EXP_Y after its product
//   2               DOT, REFLECT, DOT_VR, LOG_NORM after the second step, LOG_T, MUL_N after
//                   its product and before its clamp (bits 0, 2), EXP_T, EXP_Y before and
//                   after its shift (bits 1, 2)
// explog, distance form (CHEBRDF_DOT_FORM; CUT_DOT has five bits): 0 CUT_DOT 31,
//   1 CUT_DOT 6 (magnitudes, row groups), 2 CUT_DOT 25 (squares, the sum's compressors,
//   the sum), the rest as above
`timescale 1ns / 1ps
module tb_cuts;
    /* verilator lint_off UNUSEDPARAM */
`include "params.vh"
    /* verilator lint_on UNUSEDPARAM */

    localparam integer SW = 4 * STIM_DIGITS + 32;
    localparam integer MAX_REPORT = 10;
    localparam integer OPEN_RUN = 200;   // cycles of ce = 1, in_valid = 1 after the reset
    localparam integer FLUSH = 200;      // closing cycles: ce = 1, no input, no reset

    function integer popcount(input [31:0] m);
        integer b;
        begin
            popcount = 0;
            for (b = 0; b < 32; b = b + 1) popcount = popcount + (m[b] ? 1 : 0);
        end
    endfunction
    function integer max2(input integer a, input integer b);
        max2 = (a > b) ? a : b;
    endfunction

    reg [SW-1:0] stim_mem [0:CYCLES-1];
    integer ncycles = 20000;
    integer seed = 1;

    reg clk = 1'b0;
    // The cycle whose inputs are on the ports, and the random state of its control bits:
    // both move on the rising edge that samples them (non-blocking), as in tb_brdf.
    integer k_in = 0;
    reg [31:0] rng;  // set from +seed before the first edge
    always @(posedge clk) begin
        k_in <= k_in + 1;
        rng <= xorshift(rng);
    end
    function [31:0] xorshift(input [31:0] x);
        reg [31:0] y;
        begin
            y = x ^ (x << 13);
            y = y ^ (y >> 17);
            xorshift = y ^ (y << 5);
        end
    endfunction

    wire [SW-1:0] sw = stim_mem[k_in % CYCLES];
    wire opening = k_in < 2 + OPEN_RUN;
    wire closing = k_in >= ncycles - FLUSH;
    // Two reset cycles, the ce = 1 run, random traffic (reset 1/256, ce 7/8, in_valid 3/4;
    // a stall or bubble run now and then from the low bits), the flush.
    wire rst = (k_in < 2) || (!opening && !closing && rng[31:24] == 8'd0);
    wire ce = opening || closing || rng[2:0] != 3'd0;
    wire in_valid = !closing && (opening || rng[5:4] != 2'd0);
    wire [W_N-1:0] in_exp = sw[POS_IN_EXP +: W_N];
    wire [W_IN-1:0] in_n_x = (HAS_IN_N_X != 0) ? sw[POS_IN_N_X +: W_IN] : {W_IN{1'b0}};
    wire [W_IN-1:0] in_n_y = (HAS_IN_N_Y != 0) ? sw[POS_IN_N_Y +: W_IN] : {W_IN{1'b0}};
    wire [W_IN-1:0] in_n_z = (HAS_IN_N_Z != 0) ? sw[POS_IN_N_Z +: W_IN] : {W_IN{1'b0}};
    wire [W_IN-1:0] in_h_x = (HAS_IN_H_X != 0) ? sw[POS_IN_H_X +: W_IN] : {W_IN{1'b0}};
    wire [W_IN-1:0] in_h_y = (HAS_IN_H_Y != 0) ? sw[POS_IN_H_Y +: W_IN] : {W_IN{1'b0}};
    wire [W_IN-1:0] in_h_z = (HAS_IN_H_Z != 0) ? sw[POS_IN_H_Z +: W_IN] : {W_IN{1'b0}};
    wire [W_IN-1:0] in_l_x = (HAS_IN_L_X != 0) ? sw[POS_IN_L_X +: W_IN] : {W_IN{1'b0}};
    wire [W_IN-1:0] in_l_y = (HAS_IN_L_Y != 0) ? sw[POS_IN_L_Y +: W_IN] : {W_IN{1'b0}};
    wire [W_IN-1:0] in_l_z = (HAS_IN_L_Z != 0) ? sw[POS_IN_L_Z +: W_IN] : {W_IN{1'b0}};
    wire [W_IN-1:0] in_v_x = (HAS_IN_V_X != 0) ? sw[POS_IN_V_X +: W_IN] : {W_IN{1'b0}};
    wire [W_IN-1:0] in_v_y = (HAS_IN_V_Y != 0) ? sw[POS_IN_V_Y +: W_IN] : {W_IN{1'b0}};
    wire [W_IN-1:0] in_v_z = (HAS_IN_V_Z != 0) ? sw[POS_IN_V_Z +: W_IN] : {W_IN{1'b0}};
    wire [W_X-1:0] in_x = (HAS_IN_X != 0) ? sw[POS_IN_X +: W_X] : {W_X{1'b0}};

`define TB_CUTS_PORTS \
        .clk(clk), .rst(rst), .ce(ce), .in_valid(in_valid), .in_exp(in_exp), \
        .in_n_x(in_n_x), .in_n_y(in_n_y), .in_n_z(in_n_z), \
        .in_h_x(in_h_x), .in_h_y(in_h_y), .in_h_z(in_h_z), \
        .in_l_x(in_l_x), .in_l_y(in_l_y), .in_l_z(in_l_z), \
        .in_v_x(in_v_x), .in_v_y(in_v_y), .in_v_z(in_v_z), \
        .in_x(in_x)

`ifdef CHEBRDF_EXPLOG
    localparam integer NSETS = 3;
`ifdef CHEBRDF_DOT_FORM
    localparam integer DFORM = DOT_FORM;
`else
    localparam integer DFORM = 0;
`endif
`define TB_CUTS_UNIT brdf_explog
`define TB_CUTS_PARAMS \
        .MODEL(MODEL), .N_MAX(N_MAX), .W_N(W_N), .W_IN(W_IN), .F_IN(F_IN), .W_D(W_D), \
        .F_D(F_D), .W_X(W_X), .W_OUT(W_OUT), .R_DOT(R_DOT), .R_REFLECT(R_REFLECT), \
        .R_OUT(R_OUT), .R_LOG(R_LOG), .R_P(R_P), .R_EXP(R_EXP), .OVF(OVF), \
        .LOG_SEG_BITS(LOG_SEG_BITS), .LOG_FR(LOG_FR), .LOG_FC(LOG_FC), .LOG_W_A(LOG_W_A), \
        .LOG_W_B(LOG_W_B), .LOG_W_C(LOG_W_C), .LOG_ROM_W(LOG_ROM_W), .W_LOG_K(W_LOG_K), \
        .W_LOG_T(W_LOG_T), .F_LOG_T(F_LOG_T), .W_LOG_L(W_LOG_L), .W_L(W_L), .F_L(F_L), \
        .W_P(W_P), .F_P(F_P), \
        .EXP_SEG_BITS(EXP_SEG_BITS), .EXP_FR(EXP_FR), .EXP_FC(EXP_FC), .EXP_W_A(EXP_W_A), \
        .EXP_W_B(EXP_W_B), .EXP_W_C(EXP_W_C), .EXP_ROM_W(EXP_ROM_W), .W_EXP_T(W_EXP_T), \
        .F_EXP_T(F_EXP_T), .W_EXP_E(W_EXP_E), .F_EXP_E(F_EXP_E), .W_EXP_I(W_EXP_I), \
        .W_EXP_Y(W_EXP_Y), .I_MAX(I_MAX), .DOT_FORM(DFORM)
`else
    localparam integer NSETS = 4;
`define TB_CUTS_UNIT brdf_unit
`define TB_CUTS_PARAMS \
        .ARG(ARG), .MODEL(MODEL), .MICRO(MICRO), .N_MAX(N_MAX), .W_N(W_N), \
        .W_IN(W_IN), .F_IN(F_IN), .W_D(W_D), .F_D(F_D), .W_S(W_S), .F_S(F_S), \
        .W_K(W_K), .F_K(F_K), .W_Q(W_Q), .F_Q(F_Q), .W_X(W_X), .F_X(F_X), .W_XS(W_XS), \
        .W_AB(W_AB), .F_AB(F_AB), .W_C(W_C), .C_SIGNED(C_SIGNED), .W_E(W_E), .W_T(W_T), \
        .W_Y(W_Y), .W_OUT(W_OUT), .REFLECTED(REFLECTED), \
        .R_DOT(R_DOT), .R_REFLECT(R_REFLECT), .R_SQRT(R_SQRT), .R_POLY(R_POLY), \
        .R_X(R_X), .R_T(R_T), .R_OUT(R_OUT), .OVF(OVF), .K1(K1), .K2(K2), .ROM_W(ROM_W)
`endif

    // ---------------------------------------------------------------- the uncut unit
    wire ref_ready, ref_valid;
    wire [W_OUT-1:0] ref_out;
    `TB_CUTS_UNIT #(
        `TB_CUTS_PARAMS
    ) u_ref (
        `TB_CUTS_PORTS,
        .in_ready(ref_ready), .out_valid(ref_valid), .out(ref_out)
    );

    // Per set: mismatches, outputs compared, nonzero outputs, first output cycle, D_i.
    wire [32*NSETS-1:0] bad_all, outs_all, nonzero_all, first_all, extra_all;
    integer ref_first = -1;

    genvar i;
    generate
        for (i = 0; i < NSETS; i = i + 1) begin : g_set
`ifdef CHEBRDF_EXPLOG
            // The distance form's dot has five cut bits (brdf_dot_product.v): all, bits
            // 1 and 2 (magnitudes, row groups), bits 0, 4 and 3 (squares, the sum's
            // compressors, the sum).
            localparam [31:0] C_DOT = (DFORM == 1) ? ((i == 0) ? 31 : (i == 1) ? 6 : 25)
                : (i == 0 || i == 2) ? 1 : 0;
            localparam [31:0] C_DOT_LN = (i == 0 || i == 1) ? 1 : 0;
            localparam [31:0] C_REFLECT = (i == 0 || i == 2) ? 1 : 0;
            localparam [31:0] C_DOT_VR = (i == 0 || i == 2) ? 1 : 0;
            // log_norm: 1 + (its normaliser's steps) bits; set 1 the clamp's and the
            // last (before the table read), set 2 one after a middle step.
            localparam integer LN_BITS = (F_D >= 16) ? 6 : (F_D >= 8) ? 5 : (F_D >= 4) ? 4 : 3;
            localparam [31:0] C_LOG_NORM = (i == 0) ? (32'd1 << LN_BITS) - 32'd1
                : (i == 1) ? (32'd1 | (32'd1 << (LN_BITS - 1))) : 32'd4;
            localparam [31:0] C_LOG_T = (i == 0 || i == 2) ? 1 : 0;
            localparam [31:0] C_LOG_L = (i == 0 || i == 1) ? 1 : 0;
            // mul_n: every bit (product, before the clamp, after it), the clamp's, the
            // product's and bit 2 (before the clamp).
            localparam [31:0] C_MUL_N = (i == 0) ? 7 : (i == 1) ? 2 : 5;
            localparam [31:0] C_EXP_T = (i == 0 || i == 2) ? 1 : 0;
            // exp_y: every bit (after the product, e, the shift), bit 0, bits 1 and 2.
            localparam [31:0] C_EXP_Y = (i == 0) ? 7 : (i == 1) ? 1 : 6;
            localparam integer FRONT = (MODEL == MODEL_PHONG)
                ? popcount(C_DOT_LN) + popcount(C_REFLECT) + popcount(C_DOT_VR)
                : popcount(C_DOT);
            localparam integer EXTRA = FRONT + popcount(C_LOG_NORM) + popcount(C_LOG_T)
                + popcount(C_LOG_L)
                + popcount(C_MUL_N) + popcount(C_EXP_T) + popcount(C_EXP_Y);
            wire cut_ready, cut_valid;
            wire [W_OUT-1:0] cut_out;
            `TB_CUTS_UNIT #(
                `TB_CUTS_PARAMS,
                .CUT_DOT(C_DOT), .CUT_DOT_LN(C_DOT_LN), .CUT_REFLECT(C_REFLECT),
                .CUT_DOT_VR(C_DOT_VR), .CUT_LOG_NORM(C_LOG_NORM), .CUT_LOG_T(C_LOG_T),
                .CUT_LOG_L(C_LOG_L), .CUT_MUL_N(C_MUL_N), .CUT_EXP_T(C_EXP_T),
                .CUT_EXP_Y(C_EXP_Y),
                .DEPTH_DOT(1 + popcount(C_DOT)), .DEPTH_DOT_LN(1 + popcount(C_DOT_LN)),
                .DEPTH_REFLECT(1 + popcount(C_REFLECT)), .DEPTH_DOT_VR(1 + popcount(C_DOT_VR)),
                .DEPTH_LOG_NORM(1 + popcount(C_LOG_NORM)),
                .DEPTH_LOG_T(1 + popcount(C_LOG_T)), .DEPTH_LOG_L(1 + popcount(C_LOG_L)),
                .DEPTH_MUL_N(1 + popcount(C_MUL_N)), .DEPTH_EXP_T(1 + popcount(C_EXP_T)),
                .DEPTH_EXP_Y(1 + popcount(C_EXP_Y))
            ) dut (
                `TB_CUTS_PORTS,
                .in_ready(cut_ready), .out_valid(cut_valid), .out(cut_out)
            );
`else
            localparam integer H = W_S;  // isqrt steps: the radicand's width / 2
            localparam [31:0] ALL_SQRT = (32'd1 << (H + 1)) - 32'd1;
            localparam [31:0] C_DOT = (i == 0 || i == 2) ? 1 : 0;
            localparam [31:0] C_DOT_LN = (i == 0 || i == 1) ? 1 : 0;
            localparam [31:0] C_REFLECT = (i == 0 || i == 2) ? 1 : 0;
            localparam [31:0] C_DOT_VR = (i == 0 || i == 1) ? 1 : 0;
            localparam [31:0] C_SQRT = (i == 0) ? ALL_SQRT
                : (i == 1) ? (32'd1 | (32'd1 << (H / 2)) | (32'd1 << H))
                : (i == 2) ? (32'd1 << H) : 32'd1;
            localparam [31:0] C_POLY = (i == 0) ? 7 : (i == 1) ? 2 : (i == 2) ? 5 : 0;
            localparam [31:0] C_ANGLE_X = (i == 0 || i == 2) ? 1 : 0;
            // The shared multiplier allows no Horner cut.
            localparam [31:0] C_H1 = (MICRO != 0) ? 0 : (i == 0) ? 3 : (i == 1) ? 2 : (i == 2) ? 1 : 0;
            localparam [31:0] C_H2 = (MICRO != 0) ? 0 : (i == 0 || i >= 2) ? 1 : 0;
            localparam integer D_AR = 1 + max2(popcount(C_SQRT), popcount(C_POLY));
            localparam integer FRONT = (ARG == ARG_CORE) ? 0 : (MODEL == MODEL_PHONG)
                ? popcount(C_DOT_LN) + popcount(C_REFLECT) + popcount(C_DOT_VR)
                : popcount(C_DOT);
            localparam integer ARGC = (ARG == ARG_ANGLE) ? (D_AR - 1) + popcount(C_ANGLE_X) : 0;
            localparam integer EXTRA = FRONT + ARGC + popcount(C_H1) + popcount(C_H2);
            wire cut_ready, cut_valid;
            wire [W_OUT-1:0] cut_out;
            `TB_CUTS_UNIT #(
                `TB_CUTS_PARAMS,
                .CUT_DOT(C_DOT), .CUT_DOT_LN(C_DOT_LN), .CUT_REFLECT(C_REFLECT),
                .CUT_DOT_VR(C_DOT_VR), .CUT_SQRT(C_SQRT), .CUT_POLY(C_POLY),
                .CUT_ANGLE_X(C_ANGLE_X), .CUT_HORNER1(C_H1), .CUT_HORNER2(C_H2),
                .DEPTH_DOT(1 + popcount(C_DOT)), .DEPTH_DOT_LN(1 + popcount(C_DOT_LN)),
                .DEPTH_REFLECT(1 + popcount(C_REFLECT)), .DEPTH_DOT_VR(1 + popcount(C_DOT_VR)),
                .DEPTH_ANGLE_ROOT(D_AR), .DEPTH_ANGLE_X(1 + popcount(C_ANGLE_X)),
                .DEPTH_HORNER1(1 + popcount(C_H1)), .DEPTH_HORNER2(1 + popcount(C_H2))
            ) dut (
                `TB_CUTS_PORTS,
                .in_ready(cut_ready), .out_valid(cut_valid), .out(cut_out)
            );
`endif
            // The uncut unit's output through EXTRA enabled edges (valid bits: rst clears,
            // ce moves; data: every enabled edge).
            // TB_CUTS_BREAK (the negative control of tests/rtl_cuts.rs): set 0 expects one
            // edge too few, so the bench must fail.
`ifdef TB_CUTS_BREAK
            localparam integer LINE = (i == 0) ? EXTRA - 1 : EXTRA;
`else
            localparam integer LINE = EXTRA;
`endif
            wire exp_valid;
            wire [W_OUT-1:0] exp_out;
            if (LINE == 0) begin : g_direct
                assign exp_valid = ref_valid;
                assign exp_out = ref_out;
            end else begin : g_line
                reg [LINE-1:0] lv = {LINE{1'b0}};
                reg [W_OUT*LINE-1:0] ld = {(W_OUT * LINE){1'b0}};
                if (LINE == 1) begin : g_one
                    always @(posedge clk) begin
                        if (rst) lv <= 1'b0;
                        else if (ce) lv <= ref_valid;
                        if (ce && !rst) ld <= ref_out;
                    end
                end else begin : g_many
                    always @(posedge clk) begin
                        if (rst) lv <= {LINE{1'b0}};
                        else if (ce) lv <= {lv[LINE-2:0], ref_valid};
                        if (ce && !rst) ld <= {ld[W_OUT*(LINE-1)-1:0], ref_out};
                    end
                end
                assign exp_valid = lv[LINE-1];
                assign exp_out = exp_valid ? ld[W_OUT*LINE-1 -: W_OUT] : {W_OUT{1'b0}};
            end

            integer bad = 0, outs = 0, nonzero = 0, first = -1;
            // Compared at the same point of the cycle as the bench's main loop (see below).
            always @(negedge clk) begin
                if (cut_ready !== ref_ready || cut_valid !== exp_valid || cut_out !== exp_out) begin
                    bad = bad + 1;
                    if (bad <= MAX_REPORT)
                        $display("MISMATCH set=%0d cycle=%0d expected in_ready=%0d out_valid=%0d out=%0d actual in_ready=%0d out_valid=%0d out=%0d",
                                 i, k_in, ref_ready, exp_valid, exp_out, cut_ready, cut_valid, cut_out);
                end
                if (cut_valid === 1'b1) begin
                    outs = outs + 1;
                    if (cut_out != 0) nonzero = nonzero + 1;
                    if (first < 0) first = k_in;
                end
            end
            assign bad_all[32*i +: 32] = bad;
            assign outs_all[32*i +: 32] = outs;
            assign nonzero_all[32*i +: 32] = nonzero;
            assign first_all[32*i +: 32] = first;
            assign extra_all[32*i +: 32] = EXTRA;
        end
    endgenerate

    always @(negedge clk) if (ref_valid === 1'b1 && ref_first < 0) ref_first = k_in;

    integer s, failed, bad_s, outs_s, nz_s, first_s, extra_s;
    initial begin
        if ($value$plusargs("cycles=%d", ncycles)) begin end
        if ($value$plusargs("seed=%d", seed)) begin end
        rng = (seed != 0) ? seed : 1;
        $readmemh("stim.hex", stim_mem);
        // clk falls at 10k + 5 (the checks above), rises at 10k + 10.
        repeat (ncycles) begin
            #5 clk = 1'b0;
            #5 clk = 1'b1;
        end
        #5 clk = 1'b0;
        #1;
        failed = 0;
        for (s = 0; s < NSETS; s = s + 1) begin
            bad_s = bad_all[32*s +: 32];
            outs_s = outs_all[32*s +: 32];
            nz_s = nonzero_all[32*s +: 32];
            first_s = first_all[32*s +: 32];
            extra_s = extra_all[32*s +: 32];
            $display("SET %0d extra=%0d outputs=%0d nonzero=%0d mismatches=%0d first_output_cycle=%0d (uncut %0d)",
                     s, extra_s, outs_s, nz_s, bad_s, first_s, ref_first);
            // Not vacuous: outputs, some nonzero, and the ce = 1 run's distance.
            if (bad_s != 0 || outs_s < ncycles / 8 || nz_s == 0 || ref_first < 0
                || first_s - ref_first != extra_s)
                failed = failed + 1;
        end
        if (failed == 0)
            $display("RESULT: PASS sets=%0d cycles=%0d", NSETS, ncycles);
        else
            $display("RESULT: FAIL sets=%0d cycles=%0d failed_sets=%0d", NSETS, ncycles, failed);
        $finish;
    end
endmodule
