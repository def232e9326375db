//! The bench's pieces that can be wrong without being slow: the median, the Verilator
//! harness it generates (ports of each mode, the parameters taken from params.vh, the
//! stimulus layout), and a short run of the whole bench in several modes, where the
//! harness must build and agree with the model on every output (the bench fails on a
//! mismatch). No timing is asserted.

use chebrdf::device::config::{ArgMode, Config, FrontEnd, Micro};
use chebrdf::device::datapath::Input;
use chebrdf::device::design::Design;
use chebrdf::rtl::bench::{
    self, Options, harness_cpp, harness_stimulus, median, parameter_overrides,
};

fn design(model: FrontEnd, arg: ArgMode, micro: Micro) -> Design {
    Design::new(&Config {
        model,
        arg,
        micro,
        n_max: 64,
        ..Config::default()
    })
    .unwrap()
}

#[test]
fn median_of_odd_and_even_lists() {
    assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
    assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
    assert!(median(&[]).is_nan());
}

#[test]
fn harness_drives_the_ports_of_each_mode() {
    let blinn = harness_cpp(&design(FrontEnd::Blinn, ArgMode::Angle, Micro::Parallel));
    for p in [
        "in_n_x", "in_n_z", "in_h_x", "in_h_z", "in_exp", "in_valid", "ce", "rst",
    ] {
        assert!(blinn.contains(&format!("top->{p} ")), "blinn: {p}");
    }
    assert!(!blinn.contains("top->in_l_x") && !blinn.contains("top->in_x "));
    let phong = harness_cpp(&design(FrontEnd::Phong, ArgMode::Cosine, Micro::Shared));
    for p in ["in_n_y", "in_l_y", "in_v_z"] {
        assert!(phong.contains(&format!("top->{p} ")), "phong: {p}");
    }
    assert!(!phong.contains("top->in_h_x"));
    let core = harness_cpp(&design(FrontEnd::Blinn, ArgMode::Core, Micro::Parallel));
    assert!(core.contains("top->in_x = s.x;") && !core.contains("top->in_n_x"));
}

#[test]
fn parameters_come_from_params_vh_for_what_the_unit_declares() {
    let d = Design::new(&Config {
        w_in: Some(14),
        n_max: 77,
        ..Config::default()
    })
    .unwrap();
    let src = "module brdf_unit #(\n parameter integer W_IN = 20,\n parameter integer N_MAX = 1000,\n parameter ROM_FILE = \"rom.hex\"\n) ();";
    let g = parameter_overrides(&d, src);
    assert!(g.contains(&"-GW_IN=14".to_string()), "{g:?}");
    assert!(g.contains(&"-GN_MAX=77".to_string()), "{g:?}");
    // Only what the unit declares: params.vh has many more localparams.
    assert_eq!(g.len(), 2, "{g:?}");
    // A pipelined design's cut masks, ranged parameters in the unit (`[31:0]`).
    let cut = Design::new(&Config {
        target_mhz: Some(40.0),
        ..Config::default()
    })
    .unwrap();
    let src = "module brdf_unit #(\n parameter integer W_IN = 20,\n parameter [31:0] CUT_SQRT = 0,\n parameter [31:0] DEPTH_ANGLE_ROOT = 1\n) ();";
    let g = parameter_overrides(&cut, src);
    let depth = cut.cuts[cut
        .stages
        .iter()
        .position(|k| k.name() == "angle_root")
        .unwrap()]
    .depth;
    assert!(g.contains(&format!("-GDEPTH_ANGLE_ROOT={depth}")), "{g:?}");
    assert!(g.iter().any(|a| a.starts_with("-GCUT_SQRT=")), "{g:?}");
    assert_eq!(g.len(), 3, "{g:?}");
}

#[test]
fn stimulus_file_layout() {
    let d = design(FrontEnd::Phong, ArgMode::Angle, Micro::Parallel);
    let ins = vec![
        Input {
            v: [[1, -1, 2], [3, 4, -5], [6, 7, 8]],
            x: 0,
            n: 9,
        };
        3
    ];
    let b = harness_stimulus(&d, &ins, &[5, 6, 7], &ins[..1]);
    assert_eq!(b.len(), 8 + 3 * 48 + 8 + 48);
    assert_eq!(u64::from_le_bytes(b[..8].try_into().unwrap()), 3);
    let word = |i: usize| u32::from_le_bytes(b[8 + 4 * i..12 + 4 * i].try_into().unwrap());
    assert_eq!(word(0), 9);
    assert_eq!(word(1), 1);
    // -1 as the port's bit pattern (w_in bits).
    assert_eq!(word(2), (1u32 << d.fmt.vin.width()) - 1);
    assert_eq!(word(11), 5);
}

/// A short bench in three modes: every model's outputs are checked inside the run (a
/// mismatch is an error), and where Verilator is installed the generated harness must build
/// and agree with the model.
#[test]
fn short_bench_runs_and_checks_every_model() {
    let have_verilator = std::process::Command::new("verilator")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    for (model, arg, micro) in [
        (FrontEnd::Blinn, ArgMode::Angle, Micro::Parallel),
        (FrontEnd::Phong, ArgMode::Cosine, Micro::Shared),
        (FrontEnd::Blinn, ArgMode::Core, Micro::Parallel),
    ] {
        let d = design(model, arg, micro);
        let o = Options {
            runs: 1,
            run_s: 0.01,
            export_samples: 2000,
            threads: 2,
            ..Options::default()
        };
        let r = bench::run(&d, &o).unwrap();
        assert!(r.cycle_accurate_cps > 0.0 && r.bit_true_sps > 0.0 && r.export_cps > 0.0);
        assert!(r.export_bytes > 0);
        assert_eq!(r.samples.bit_true_sps.len(), 1);
        if have_verilator {
            assert!(
                r.verilator_cps.is_some(),
                "{model} {arg} {micro}: {:?}",
                r.verilator_note
            );
            assert!(r.cycle_accurate_vs_verilator.is_some());
        } else {
            assert!(r.verilator_note.is_some());
        }
        let t = bench::table(&r);
        assert!(t.contains("cycle-accurate, fast") && t.contains("export throughput"));
        let j = serde_json::to_value(&r).unwrap();
        for k in [
            "cycle_accurate_cps",
            "bit_true_sps",
            "bit_true_sps_all_cores",
            "export_cps",
            "verilator_cps",
            "cycle_accurate_vs_verilator",
            "cycle_accurate_stage_cps",
            "bit_true_sps_scalar",
            "bit_true_sps_avx2",
            "bit_true_sps_avx512",
        ] {
            assert!(j.get(k).is_some(), "--json lacks {k}");
        }
        // Every kernel the CPU has is measured, the port-level model and the stage model.
        assert!(r.bit_true_sps_scalar.is_some_and(|v| v > 0.0));
        use chebrdf::models::fast::Kernel;
        assert_eq!(r.bit_true_sps_avx2.is_some(), Kernel::Avx2.available());
        assert_eq!(r.bit_true_sps_avx512.is_some(), Kernel::Avx512.available());
        assert!(r.cycle_accurate_stage_cps > 0.0);
    }
}
