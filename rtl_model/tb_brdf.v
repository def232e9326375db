// tb_brdf: the self-checking testbench of brdf_unit, driven by a chebrdf vector set
// (docs/vectors.md). The configuration comes from the set's params.vh (compiled in: pass
// -I DIR); the vectors are read at run time from the plusarg +vectors=DIR. An explog set's
// params.vh defines CHEBRDF_EXPLOG: the unit under test is then brdf_explog (same ports),
// and its two segment tables are loaded instead of the ROM.
//
//   DIR/stim.hex --[one word per cycle]--> rst, ce, in_valid, in_exp, in_* --> brdf_unit
//   DIR/rom.hex  --[$readmemh]--> dut.u_rom.mem                                   |
//   (explog: DIR/log_rom.hex, exp_rom.hex --> dut.u_log2.u_rom.mem, dut.u_exp_rom.mem)
//   DIR/expect.hex --[one word per cycle]--> compare in_ready, out_valid, out <----+
//                                              every cycle --> RESULT: PASS | FAIL
//
// With CHEBRDF_TOP defined (a `chebrdf design` package's Makefile), the unit under test is
// the package's chebrdf_top, whose tables come from its own files.
//
// A set with pipeline cuts (SPEC section 11) has params.vh define CHEBRDF_CUTS and the
// CUT_* / DEPTH_* localparams, passed on to the unit; sets without them compile as before.
//
// Timing: cycle k lasts from 10k to 10k + 10 ns. Its inputs are on the ports from 10k
// (the stim word is selected by a counter that the rising edge at 10k advances, after the
// unit has sampled the previous cycle's), its outputs are compared at 10k + 7, and the
// rising edge at 10k + 10 ends it. clk is high from 10k to 10k + 5 for k >= 1, as in
// `chebrdf export --vcd` (which also draws clk high in cycle 0, where this clock is still
// low before its first edge). Optional +vcd=FILE dumps a VCD of the unit (Verilator: build
// with --trace).
//
// The stimulus is driven from a counter and continuous assignments rather than from the
// initial block: Verilator 5.006 runs a non-blocking assignment in an initial block as a
// blocking one, which would race the unit's sampling edge.
`timescale 1ns / 1ps
module tb_brdf;
    /* verilator lint_off UNUSEDPARAM */
    // params.vh describes the whole configuration; the testbench needs only part of it.
`include "params.vh"
    /* verilator lint_on UNUSEDPARAM */
`ifndef CHEBRDF_NSET
    // A full-range set: one word per n in 1..N_MAX (an exponent set's params.vh defines
    // CHEBRDF_NSET and gives N_WORDS = k, N_BASE = 0).
    /* verilator lint_off UNUSEDPARAM */
    localparam integer N_WORDS = N_MAX;
    localparam integer N_BASE = 1;
    /* verilator lint_on UNUSEDPARAM */
`endif

    // The vector memories are wider than the words: absent fields are read at position 0
    // and stay in range, and the top bit (never set by a file) marks a missing line.
    localparam integer SW = 4 * STIM_DIGITS + 32;
    localparam integer EW = 4 * EXPECT_DIGITS + 1;
    localparam integer MAX_REPORT = 10;
    localparam integer PATH_CHARS = 1024;

    reg [SW-1:0] stim_mem [0:CYCLES-1];
    reg [EW-1:0] expect_mem [0:CYCLES-1];
    reg [8*PATH_CHARS-1:0] dir;
    reg [8*PATH_CHARS-1:0] vcd_file;

    reg clk = 1'b0;
    // The cycle whose inputs are on the ports: the rising edge that ends a cycle samples
    // them, then (non-blocking, so after the sampling) moves on to the next cycle's word.
    integer k_in = 0;
    always @(posedge clk) k_in <= k_in + 1;
    wire [SW-1:0] sw = stim_mem[k_in];
    wire rst = sw[POS_RST];
    wire ce = sw[POS_CE];
    wire in_valid = sw[POS_IN_VALID];
    wire [W_N-1:0] in_exp = sw[POS_IN_EXP +: W_N];
    // Fields a mode does not have drive 0.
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
    wire in_ready, out_valid;
    wire [W_OUT-1:0] out;

`ifdef CHEBRDF_NETLIST
    // A netlist already elaborated for this set's configuration (chebrdf mutate writes one
    // per mutant; the define names its top module): it has no parameters left to pass.
    `CHEBRDF_NETLIST dut (
`elsif CHEBRDF_TOP
    // A `chebrdf design` package: its wrapper (the unit with the set's parameters fixed),
    // which loads its own tables from the working directory.
    chebrdf_top dut (
`elsif CHEBRDF_EXPLOG
    // An explog set (its params.vh defines CHEBRDF_EXPLOG): the second unit, same ports.
    brdf_explog #(
        .MODEL(MODEL), .N_MAX(N_MAX), .W_N(W_N), .W_IN(W_IN), .F_IN(F_IN), .W_D(W_D),
        .F_D(F_D), .W_X(W_X), .W_OUT(W_OUT), .R_DOT(R_DOT), .R_REFLECT(R_REFLECT),
        .R_OUT(R_OUT), .R_LOG(R_LOG), .R_P(R_P), .R_EXP(R_EXP), .OVF(OVF),
        .LOG_SEG_BITS(LOG_SEG_BITS), .LOG_FR(LOG_FR), .LOG_FC(LOG_FC), .LOG_W_A(LOG_W_A),
        .LOG_W_B(LOG_W_B), .LOG_W_C(LOG_W_C), .LOG_ROM_W(LOG_ROM_W), .W_LOG_K(W_LOG_K),
        .W_LOG_T(W_LOG_T), .F_LOG_T(F_LOG_T), .W_LOG_L(W_LOG_L), .W_L(W_L), .F_L(F_L), .W_P(W_P), .F_P(F_P),
        .EXP_SEG_BITS(EXP_SEG_BITS), .EXP_FR(EXP_FR), .EXP_FC(EXP_FC), .EXP_W_A(EXP_W_A),
        .EXP_W_B(EXP_W_B), .EXP_W_C(EXP_W_C), .EXP_ROM_W(EXP_ROM_W), .W_EXP_T(W_EXP_T), .F_EXP_T(F_EXP_T),
        .W_EXP_E(W_EXP_E), .F_EXP_E(F_EXP_E), .W_EXP_I(W_EXP_I), .W_EXP_Y(W_EXP_Y),
        .I_MAX(I_MAX), .LOG_ROM_FILE(""), .EXP_ROM_FILE("")
`ifdef CHEBRDF_CUTS
        // The pipeline cuts (SPEC section 11) of a set whose params.vh defines them.
        , .CUT_DOT(CUT_DOT), .CUT_DOT_LN(CUT_DOT_LN), .CUT_REFLECT(CUT_REFLECT),
        .CUT_DOT_VR(CUT_DOT_VR), .CUT_LOG_T(CUT_LOG_T), .CUT_LOG_L(CUT_LOG_L),
        .CUT_MUL_N(CUT_MUL_N), .CUT_EXP_T(CUT_EXP_T), .CUT_EXP_Y(CUT_EXP_Y),
        .DEPTH_DOT(DEPTH_DOT), .DEPTH_DOT_LN(DEPTH_DOT_LN), .DEPTH_REFLECT(DEPTH_REFLECT),
        .DEPTH_DOT_VR(DEPTH_DOT_VR), .DEPTH_LOG_T(DEPTH_LOG_T), .DEPTH_LOG_L(DEPTH_LOG_L),
        .DEPTH_MUL_N(DEPTH_MUL_N), .DEPTH_EXP_T(DEPTH_EXP_T), .DEPTH_EXP_Y(DEPTH_EXP_Y)
`endif
`ifdef CHEBRDF_CUT_LOG_NORM
        // log_norm's cuts, which params.vh names only when set (docs/vectors.md).
        , .CUT_LOG_NORM(CUT_LOG_NORM), .DEPTH_LOG_NORM(DEPTH_LOG_NORM)
`endif
`ifdef CHEBRDF_DOT_FORM
        // The dot product's distance form (dot_form = distance) of a set that defines it.
        , .DOT_FORM(DOT_FORM)
`endif
    ) dut (
`else
    brdf_unit #(
        .ARG(ARG), .MODEL(MODEL), .MICRO(MICRO), .N_MAX(N_MAX), .W_N(W_N),
        .W_IN(W_IN), .F_IN(F_IN), .W_D(W_D), .F_D(F_D), .W_S(W_S), .F_S(F_S),
        .W_K(W_K), .F_K(F_K), .W_Q(W_Q), .F_Q(F_Q), .W_X(W_X), .F_X(F_X), .W_XS(W_XS),
        .W_AB(W_AB), .F_AB(F_AB), .W_C(W_C), .C_SIGNED(C_SIGNED), .W_E(W_E), .W_T(W_T),
        .W_Y(W_Y), .W_OUT(W_OUT), .REFLECTED(REFLECTED),
        .R_DOT(R_DOT), .R_REFLECT(R_REFLECT), .R_SQRT(R_SQRT), .R_POLY(R_POLY),
        .R_X(R_X), .R_T(R_T), .R_OUT(R_OUT), .OVF(OVF), .K1(K1), .K2(K2),
        .ROM_W(ROM_W), .ROM_FILE(""), .N_WORDS(N_WORDS), .N_BASE(N_BASE)
`ifdef CHEBRDF_CUTS
        // The pipeline cuts (SPEC section 11) of a set whose params.vh defines them; the
        // stages without a cut (cosine_t, fetch) keep their depth 1.
        , .CUT_DOT(CUT_DOT), .CUT_DOT_LN(CUT_DOT_LN), .CUT_REFLECT(CUT_REFLECT),
        .CUT_DOT_VR(CUT_DOT_VR), .CUT_SQRT(CUT_SQRT), .CUT_POLY(CUT_POLY),
        .CUT_ANGLE_X(CUT_ANGLE_X), .CUT_HORNER1(CUT_HORNER1), .CUT_HORNER2(CUT_HORNER2),
        .DEPTH_DOT(DEPTH_DOT), .DEPTH_DOT_LN(DEPTH_DOT_LN), .DEPTH_REFLECT(DEPTH_REFLECT),
        .DEPTH_DOT_VR(DEPTH_DOT_VR), .DEPTH_ANGLE_ROOT(DEPTH_ANGLE_ROOT),
        .DEPTH_ANGLE_X(DEPTH_ANGLE_X), .DEPTH_HORNER1(DEPTH_HORNER1),
        .DEPTH_HORNER2(DEPTH_HORNER2)
`endif
    ) dut (
`endif
        .clk(clk), .rst(rst), .ce(ce), .in_valid(in_valid), .in_ready(in_ready),
        .in_exp(in_exp),
        .in_n_x(in_n_x), .in_n_y(in_n_y), .in_n_z(in_n_z),
        .in_h_x(in_h_x), .in_h_y(in_h_y), .in_h_z(in_h_z),
        .in_l_x(in_l_x), .in_l_y(in_l_y), .in_l_z(in_l_z),
        .in_v_x(in_v_x), .in_v_y(in_v_y), .in_v_z(in_v_z),
        .in_x(in_x),
        .out_valid(out_valid), .out(out)
    );

    integer cycle;
    integer mismatches = 0;
    integer first_mismatch = -1;
    reg stop_early = 1'b0;
    reg [EW-1:0] ew;
    reg exp_ready, exp_valid;
    reg [W_OUT-1:0] exp_out;

    // Compares the outputs of cycle k with its expect word (!== also catches X and Z).
    task check(input integer k);
        begin
            ew = expect_mem[k];
            exp_ready = ew[POS_IN_READY];
            exp_valid = ew[POS_OUT_VALID];
            exp_out = ew[POS_OUT +: W_OUT];
            if (in_ready !== exp_ready || out_valid !== exp_valid || out !== exp_out) begin
                mismatches = mismatches + 1;
                if (first_mismatch < 0) first_mismatch = k;
                if (mismatches <= MAX_REPORT)
                    $display("MISMATCH cycle=%0d expected in_ready=%0d out_valid=%0d out=%0d actual in_ready=%0d out_valid=%0d out=%0d",
                             k, exp_ready, exp_valid, exp_out, in_ready, out_valid, out);
            end
        end
    endtask

    task finish;
        begin
            if (mismatches == 0)
                $display("RESULT: PASS cycles=%0d mismatches=0", CYCLES);
            else
                $display("RESULT: FAIL cycles=%0d mismatches=%0d first_mismatch_cycle=%0d",
                         CYCLES, mismatches, first_mismatch);
            $finish;
        end
    endtask

    initial begin
        if (!$value$plusargs("vectors=%s", dir)) begin
            $display("ERROR no vector directory: run with +vectors=DIR");
            mismatches = 1;
            first_mismatch = 0;
            finish;
        end
        // The top bit marks a line the file did not reach.
        stim_mem[CYCLES-1] = {SW{1'b1}};
        expect_mem[CYCLES-1] = {EW{1'b1}};
        $readmemh({dir, "/stim.hex"}, stim_mem);
        $readmemh({dir, "/expect.hex"}, expect_mem);
`ifdef CHEBRDF_NETLIST
        // The netlist holds its tables already (a mutant may have changed a bit of them).
`elsif CHEBRDF_TOP
        // The wrapper's tables load themselves.
`elsif CHEBRDF_EXPLOG
        $readmemh({dir, "/log_rom.hex"}, dut.u_log2.u_rom.mem);
        $readmemh({dir, "/exp_rom.hex"}, dut.u_exp_rom.mem);
`else
        $readmemh({dir, "/rom.hex"}, dut.u_rom.mem);
`endif
        if (stim_mem[CYCLES-1][SW-1] !== 1'b0 || expect_mem[CYCLES-1][EW-1] !== 1'b0) begin
            $display("ERROR stim.hex or expect.hex has fewer than CYCLES = %0d lines (params.vh of another set?)", CYCLES);
            mismatches = mismatches + 1;
            first_mismatch = CYCLES - 1;
        end
        if ($value$plusargs("vcd=%s", vcd_file)) begin
            $dumpfile(vcd_file);
            $dumpvars(0, dut);
        end
        // +stop_on_mismatch ends the run at the first mismatch (chebrdf mutate only needs
        // to know that a mutant fails).
        stop_early = $test$plusargs("stop_on_mismatch");
        for (cycle = 0; cycle < CYCLES && !(stop_early && mismatches != 0); cycle = cycle + 1) begin
            #5 clk = 1'b0;
            #2 check(cycle);
            if (cycle + 1 < CYCLES) #3 clk = 1'b1;
        end
        finish;
    end
endmodule
