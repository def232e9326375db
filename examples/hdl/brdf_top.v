// brdf_top: the unit of a chebrdf vector set as one module without parameters, for test
// benches that drive the ports themselves (examples/cocotb, examples/dpi; docs/interop.md).
// Its configuration is the set's params.vh (compiled in: -I DIR), its tables are loaded at
// time 0 from the plusarg +vectors=DIR (rom.hex, or an explog set's log_rom.hex and
// exp_rom.hex); the instantiation is tb_brdf's.
//
//   +vectors=DIR --[$readmemh]--> u_unit's ROM(s)
//   rst, ce, in_valid, in_exp, in_* --> brdf_unit | brdf_explog --> in_ready, out_valid, out
//                                                                       |
//   +flip_out_at=K --> out bit 0 inverted while the K-th output (0-based) is on the port
//
// +flip_out_at is fault injection, for the examples' own tests: a scoreboard must catch a
// single wrong bit. Without it the port is the unit's. An output counts as taken on a cycle
// with ce and out_valid high (the convention of docs/design.md, "Handshake").
`timescale 1ns / 1ps
module brdf_top (
    clk, rst, ce, in_valid, in_ready, in_exp,
    in_n_x, in_n_y, in_n_z, in_h_x, in_h_y, in_h_z,
    in_l_x, in_l_y, in_l_z, in_v_x, in_v_y, in_v_z,
    in_x, out_valid, out
);
    /* verilator lint_off UNUSEDPARAM */
`include "params.vh"
`ifndef CHEBRDF_NSET
    localparam integer N_WORDS = N_MAX;
    localparam integer N_BASE = 1;
`endif
    /* verilator lint_on UNUSEDPARAM */
    input wire clk, rst, ce, in_valid;
    output wire in_ready, out_valid;
    input wire [W_N-1:0] in_exp;
    input wire [W_IN-1:0] in_n_x, in_n_y, in_n_z, in_h_x, in_h_y, in_h_z;
    input wire [W_IN-1:0] in_l_x, in_l_y, in_l_z, in_v_x, in_v_y, in_v_z;
    input wire [W_X-1:0] in_x;
    output wire [W_OUT-1:0] out;

    wire [W_OUT-1:0] u_out;

`ifdef CHEBRDF_EXPLOG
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
    ) u_unit (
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
    ) u_unit (
`endif
        .clk(clk), .rst(rst), .ce(ce), .in_valid(in_valid), .in_ready(in_ready),
        .in_exp(in_exp),
        .in_n_x(in_n_x), .in_n_y(in_n_y), .in_n_z(in_n_z),
        .in_h_x(in_h_x), .in_h_y(in_h_y), .in_h_z(in_h_z),
        .in_l_x(in_l_x), .in_l_y(in_l_y), .in_l_z(in_l_z),
        .in_v_x(in_v_x), .in_v_y(in_v_y), .in_v_z(in_v_z),
        .in_x(in_x),
        .out_valid(out_valid), .out(u_out)
    );

    localparam integer PATH_CHARS = 1024;
    reg [8*PATH_CHARS-1:0] dir;
    integer flip_at;
    integer taken = 0;
    initial begin
        if (!$value$plusargs("flip_out_at=%d", flip_at)) flip_at = -1;
        if (!$value$plusargs("vectors=%s", dir)) begin
            $display("ERROR brdf_top: no vector directory: run with +vectors=DIR");
            $finish;
        end
`ifdef CHEBRDF_EXPLOG
        $readmemh({dir, "/log_rom.hex"}, u_unit.u_log2.u_rom.mem);
        $readmemh({dir, "/exp_rom.hex"}, u_unit.u_exp_rom.mem);
`else
        $readmemh({dir, "/rom.hex"}, u_unit.u_rom.mem);
`endif
    end
    always @(posedge clk) if (ce && out_valid) taken <= taken + 1;
    assign out = u_out ^ {{(W_OUT - 1){1'b0}}, out_valid && taken == flip_at};
endmodule
