// tb_dpi: a SystemVerilog test bench whose scoreboard calls the chebrdf C model through
// DPI-C (docs/interop.md). An example and a test: tests/interop.rs builds it with Verilator
// against target/release/libchebrdf_capi.so, and runs it on a correct unit, a corrupted ROM
// word and a flipped output bit.
//
//   initial: random traffic (bubbles, stalls, resets) --> brdf_top (the vector set's unit)
//   always @(negedge clk): output taken -> compare with the FIFO's head
//                          reset        -> FIFO flushed
//                          input taken  -> chebrdf_eval_rtl(unit, ports) -> FIFO
//
// Build (Verilator 5): verilator --binary --timing -I$VEC --top-module tb_dpi
//   examples/dpi/tb_dpi.sv examples/hdl/brdf_top.v rtl_model/brdf_[a-u]*.v
//   target/release/libchebrdf_capi.so -LDFLAGS -Wl,-rpath,$PWD/target/release
// Run: obj_dir/Vtb_dpi +vectors=$VEC [+transactions=N] [+seed=S] [+flip_out_at=K]
// (the model reads $VEC/manifest.json). Ends with RESULT: PASS or RESULT: FAIL.
`timescale 1ns / 1ps
module tb_dpi;
    /* verilator lint_off UNUSEDPARAM */
`include "params.vh"
    /* verilator lint_on UNUSEDPARAM */

    import "DPI-C" function int chebrdf_unit_from_file(input string path, output chandle unit);
    import "DPI-C" function int chebrdf_eval_rtl(
        input chandle unit,
        input longint n_x, input longint n_y, input longint n_z,
        input longint h_x, input longint h_y, input longint h_z,
        input longint l_x, input longint l_y, input longint l_z,
        input longint v_x, input longint v_y, input longint v_z,
        input longint x, input longint exp, output int unsigned out);
    import "DPI-C" function int chebrdf_latency(input chandle unit);
    import "DPI-C" function string chebrdf_last_error();
    import "DPI-C" function void chebrdf_unit_free(input chandle unit);

    reg clk = 1'b0;
    always #5 clk = ~clk;
    reg rst = 1'b1, ce = 1'b1, in_valid = 1'b0;
    reg [W_N-1:0] in_exp = 0;
    reg [W_IN-1:0] in_v [0:11];  // n x y z, h x y z, l x y z, v x y z
    reg [W_X-1:0] in_x = 0;
    wire in_ready, out_valid;
    wire [W_OUT-1:0] out;

    brdf_top dut (
        .clk(clk), .rst(rst), .ce(ce), .in_valid(in_valid), .in_ready(in_ready), .in_exp(in_exp),
        .in_n_x(in_v[0]), .in_n_y(in_v[1]), .in_n_z(in_v[2]),
        .in_h_x(in_v[3]), .in_h_y(in_v[4]), .in_h_z(in_v[5]),
        .in_l_x(in_v[6]), .in_l_y(in_v[7]), .in_l_z(in_v[8]),
        .in_v_x(in_v[9]), .in_v_y(in_v[10]), .in_v_z(in_v[11]),
        .in_x(in_x), .out_valid(out_valid), .out(out)
    );

    chandle unit;
    int unsigned expected[$];
    int unsigned code;
    integer taken = 0, compared = 0, flushed = 0, mismatches = 0, failures = 0;
    string dir;

    // The scoreboard, at mid-period when the ports have settled (docs/design.md,
    // "Handshake": a transfer happens on a cycle with ce high; a reset flushes the tokens).
    always @(negedge clk) begin
        if (ce && out_valid) begin
            compared = compared + 1;
            if (expected.size() == 0) begin
                mismatches = mismatches + 1;
                $display("MISMATCH t=%0t out=%0d with no transaction in flight", $time, out);
            end else begin
                code = expected.pop_front();
                if (out !== code[W_OUT-1:0]) begin
                    mismatches = mismatches + 1;
                    if (mismatches <= 10)
                        $display("MISMATCH t=%0t out=%0d model=%0d", $time, out, code);
                end
            end
        end
        if (rst) begin
            flushed = flushed + expected.size();
            expected.delete();
        end else if (ce && in_valid && in_ready) begin
            if (chebrdf_eval_rtl(unit,
                    $signed(in_v[0]), $signed(in_v[1]), $signed(in_v[2]),
                    $signed(in_v[3]), $signed(in_v[4]), $signed(in_v[5]),
                    $signed(in_v[6]), $signed(in_v[7]), $signed(in_v[8]),
                    $signed(in_v[9]), $signed(in_v[10]), $signed(in_v[11]),
                    longint'(in_x), longint'(in_exp), code) != 0) begin
                failures = failures + 1;
                $display("ERROR chebrdf_eval_rtl: %s", chebrdf_last_error());
            end
            expected.push_back(code);
            taken = taken + 1;
        end
    end

    localparam longint ONE = 64'sd1 <<< F_IN;
    localparam int FOCUS[6] = '{1, 8, 32, 100, 512, 1000};

    // A signed code in [-m, m].
    function automatic longint spread(longint m);
        return longint'($urandom_range(32'(2 * m))) - m;
    endfunction

    // The next transaction's ports: half near the highlight (N and the other vectors within
    // a few degrees of +z, so that every exponent gives visible outputs), the rest random
    // codes over the ports' whole range; exponents 30 % from FOCUS (the corrupted-ROM test
    // corrupts the word of n = 32), the rest over the port. Non-blocking, as every write of
    // the driver: Verilator 5.006 does not re-evaluate the unit's combinational logic after
    // a blocking write from a delayed initial block.
    task automatic next_input();
        longint m = ONE >>> (3 + $urandom_range(5));
        for (int k = 0; k < 12; k++) begin
            if ($urandom_range(1) == 0)
                in_v[k] <= W_IN'((k % 3 == 2) ? ONE - 64'($urandom_range(32'(m))) : spread(m));
            else
                in_v[k] <= W_IN'($urandom);
        end
        in_x <= W_X'($urandom);
        if ($urandom_range(9) < 3 && N_MAX >= 1000)
            in_exp <= W_N'(FOCUS[$urandom_range(5)]);
        else
            in_exp <= W_N'($urandom_range(N_MAX + 1));
    endtask

    int transactions = 2000, seed = 1, sent = 0, cycles = 0, reset_left = 2;
    bit pending = 0, started = 0, done = 0;

    // The driver, on the rising edge that ends each cycle (it reads the ports as they were
    // during the cycle, and sets the next cycle's).
    always @(posedge clk) if (started && !done) begin
        automatic bit now_pending = pending;
        automatic bit now_rst;
        if (pending && !rst && ce && in_ready) begin
            now_pending = 0;
            sent = sent + 1;
        end
        if (reset_left == 0 && $urandom_range(499) == 0) reset_left = 2;
        now_rst = reset_left > 0;
        if (reset_left > 0) reset_left = reset_left - 1;
        rst <= now_rst;
        ce <= $urandom_range(9) != 0;
        if (!now_pending && sent < transactions && $urandom_range(4) != 0) begin
            now_pending = 1;
            next_input();
        end else if (!now_pending) begin
            // No valid input: random codes on the data ports, which must not leak through.
            for (int k = 0; k < 12; k++) in_v[k] <= W_IN'($urandom);
            in_exp <= W_N'($urandom);
        end
        pending = now_pending;
        in_valid <= now_pending;
        cycles = cycles + 1;
        if (sent >= transactions && !now_pending) begin
            done = 1;
            in_valid <= 0;
            ce <= 1;
            rst <= 0;
        end
    end

    initial begin
        void'($value$plusargs("transactions=%d", transactions));
        void'($value$plusargs("seed=%d", seed));
        void'($urandom(seed));
        if (!$value$plusargs("vectors=%s", dir)) $fatal(1, "run with +vectors=DIR");
        if (chebrdf_unit_from_file({dir, "/manifest.json"}, unit) != 0)
            $fatal(1, "chebrdf_unit_from_file: %s", chebrdf_last_error());
        if (chebrdf_latency(unit) != LATENCY)
            $fatal(1, "model latency %0d, params.vh %0d", chebrdf_latency(unit), LATENCY);
        for (int k = 0; k < 12; k++) in_v[k] = 0;
        started = 1;
        wait (done);
        repeat (LATENCY + 4) @(posedge clk);
        chebrdf_unit_free(unit);
        $display("cycles=%0d taken=%0d compared=%0d flushed=%0d mismatches=%0d", cycles, taken,
                 compared, flushed, mismatches);
        if (mismatches == 0 && failures == 0 && expected.size() == 0
            && compared + flushed == taken && compared > transactions / 2)
            $display("RESULT: PASS");
        else
            $display("RESULT: FAIL mismatches=%0d model_errors=%0d left=%0d", mismatches,
                     failures, expected.size());
        $finish;
    end
endmodule
