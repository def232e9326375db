//! The fast evaluators (`chebrdf::models::fast`) against the reference models, bit for bit: the
//! bit-true path against `Design::eval` (code, overflow events, flags), the Horner stages
//! against `verify::horner_out`, the argument unit against the datapath's own stages, and
//! the fast cycle-accurate pipeline against `clock::Pipeline<&Design>` port by port on
//! every cycle. Random configurations across the accepted width range, every mode; and
//! exhaustive over every argument code and every port value of `n` in core mode at small
//! widths.

use chebrdf::device::config::{ArgMode, Config, RoundingPoints};
use chebrdf::device::datapath::{Input, Token, flag};
use chebrdf::device::design::{Design, StageKind};
use chebrdf::hw::clock::{Inputs, Pipeline};
use chebrdf::hw::fixed_point::{Overflow, Rounding};
use chebrdf::models::cycle::Traffic;
use chebrdf::models::fast::{Fast, FastOut, FastPipe};
use chebrdf::runs::verify::horner_out;
mod common;

use common::{config, inputs};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn reference(d: &Design, inp: &Input) -> FastOut {
    let t = d.eval(inp);
    FastOut {
        out: t.out,
        events: t.events,
        flags: t.flags,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn fast_bit_true_equals_reference(cfg in config(), seed in any::<u64>()) {
        let Ok(d) = Design::new(&cfg) else { return Ok(()) };
        let fast = Fast::new(&d);
        let ins = inputs(&d, seed, 2000);
        let mut batch = vec![FastOut::default(); ins.len()];
        let mut codes = vec![0u16; ins.len()];
        let mut scalar = vec![0u16; ins.len()];
        fast.eval_batch(&ins, &mut batch);
        fast.eval_codes(&ins, &mut codes);
        fast.clone().scalar_only().eval_codes(&ins, &mut scalar);
        prop_assert_eq!(&codes, &scalar);
        for (i, inp) in ins.iter().enumerate() {
            let want = reference(&d, inp);
            prop_assert_eq!(fast.eval(inp), want, "input {:?}", inp);
            prop_assert_eq!(batch[i], want);
            prop_assert_eq!(codes[i] as i64, want.out);
        }
    }

    #[test]
    fn fast_horner_equals_reference_stages(cfg in config(), seed in any::<u64>()) {
        let Ok(d) = Design::new(&cfg) else { return Ok(()) };
        // The paper unit's stages (the explog unit's are held by `explog_from_d` below).
        if d.explog.is_some() { return Ok(()) }
        let fast = Fast::new(&d);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let x_max = d.fmt.x.max_raw();
        for _ in 0..2000 {
            let n = (rng.next_u64() % (d.cfg.n_max as u64 + 2)) as u32;
            let x = (rng.next_u64() % (x_max as u64 + 1)) as i64;
            let t = horner_out(&d, x, n);
            let got = fast.horner(x, n);
            prop_assert_eq!(got.out, t.out, "x {} n {}", x, n);
            prop_assert_eq!(got.events, t.events);
            prop_assert_eq!(got.flags & flag::BEYOND, t.flags & flag::BEYOND);
        }
        // The batch form over a run of codes.
        let n = 1 + (seed % d.cfg.n_max as u64) as u32;
        let len = (x_max + 1).min(4096) as usize;
        let mut codes = vec![0u16; len];
        let ev = fast.horner_codes(n, 0, &mut codes);
        let mut want_ev = chebrdf::hw::fixed_point::Events::default();
        for (x, c) in codes.iter().enumerate() {
            let t = horner_out(&d, x as i64, n);
            prop_assert_eq!(*c as i64, t.out);
            want_ev.add(t.events);
        }
        prop_assert_eq!(ev, want_ev);
    }

    #[test]
    fn fast_argument_unit_equals_reference_stages(cfg in config(), seed in any::<u64>()) {
        let Ok(d) = Design::new(&cfg) else { return Ok(()) };
        // The paper unit's stages (the explog unit's are held by `explog_from_d` below).
        if d.explog.is_some() { return Ok(()) }
        if d.cfg.arg == ArgMode::Core {
            return Ok(());
        }
        let fast = Fast::new(&d);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        for _ in 0..2000 {
            let dc = d.fmt.d.from_bits(rng.next_u64());
            let mut t = Token { d: dc, ..Token::default() };
            for &k in &d.stages {
                if matches!(k, StageKind::AngleRoot | StageKind::AngleX | StageKind::CosineT) {
                    t = d.eval_stage(k, &t);
                }
            }
            let (x, flags) = fast.argument(dc);
            prop_assert_eq!(x, t.x, "d {}", dc);
            prop_assert_eq!(flags, t.flags & (flag::BACK | flag::D_CLAMPED));
        }
    }

    /// The explog unit from `d` on, every `d` code of a random configuration's format at
    /// one n, against the reference stages after the dot product.
    #[test]
    fn fast_explog_equals_reference_stages(cfg in config(), seed in any::<u64>()) {
        let Ok(d) = Design::new(&cfg) else { return Ok(()) };
        if d.explog.is_none() { return Ok(()) }
        let fast = Fast::new(&d);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let (lo, hi) = (d.fmt.d.min_raw(), d.fmt.d.max_raw());
        for _ in 0..2000 {
            let n = (rng.next_u64() % (d.cfg.n_max as u64 + 2)) as u32;
            let dd = lo + (rng.next_u64() % (hi - lo + 1) as u64) as i64;
            let mut t = Token { d: dd, ..Token::default() };
            t.input.n = n;
            for &k in d.stages.iter().skip_while(|k| **k != StageKind::LogNorm) {
                t = d.eval_stage(k, &t);
            }
            let got = fast.explog_from_d(dd, n);
            prop_assert_eq!(got.out, t.out, "d {} n {}", dd, n);
            prop_assert_eq!(got.events, t.events);
            prop_assert_eq!(got.flags, t.flags);
        }
        // The batch form (AVX-512 lanes where the CPU has them) over a run of codes.
        let n = 1 + (seed % d.cfg.n_max as u64) as u32;
        let d0 = lo + (seed % (hi - lo + 1) as u64) as i64;
        let len = ((hi - d0 + 1) as usize).min(1001);
        let mut codes = vec![0u16; len];
        let ev = fast.explog_codes(n, d0, &mut codes);
        let mut want_ev = chebrdf::hw::fixed_point::Events::default();
        for (i, c) in codes.iter().enumerate() {
            let one = fast.clone().scalar_only().explog_from_d(d0 + i as i64, n);
            prop_assert_eq!(*c as i64, one.out, "d {}", d0 + i as i64);
            want_ev.add(one.events);
        }
        prop_assert_eq!(ev, want_ev);
    }

    #[test]
    fn fast_pipeline_equals_reference_pipeline_every_cycle(
        cfg in config(),
        seed in any::<u64>(),
        p_ce in 0.3f64..=1.0,
        p_valid in 0.2f64..=1.0,
        p_reset in 0.0f64..0.05,
    ) {
        let Ok(d) = Design::new(&cfg) else { return Ok(()) };
        let ins = inputs(&d, seed, 800);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 1);
        let mut reference = Pipeline::new(&d);
        let mut fast = FastPipe::new(&d);
        prop_assert_eq!(fast.latency(), reference.latency());
        for (c, inp) in ins.iter().enumerate() {
            let reset = c < 2 || rng.random_bool(p_reset);
            let ce = rng.random_bool(p_ce);
            let in_valid = rng.random_bool(p_valid);
            let want = reference.step(&Inputs {
                reset,
                ce,
                in_valid,
                data: Token { input: *inp, ..Token::default() },
            });
            let got = fast.step(reset, ce, in_valid, inp);
            prop_assert_eq!(got.in_ready, want.in_ready, "cycle {}", c);
            prop_assert_eq!(got.out_valid, want.out_valid, "cycle {}", c);
            prop_assert_eq!(got.out, want.data.out, "cycle {}", c);
            for i in 0..d.latency() {
                prop_assert_eq!(fast.register(i).1, reference.register(i).1);
            }
        }
        prop_assert_eq!(reference.conflicts, 0);
    }

    #[test]
    fn fast_driver_finds_no_mismatch_and_counts_every_sample(
        cfg in config(),
        seed in any::<u64>(),
        p_ce in 0.3f64..=1.0,
        p_valid in 0.2f64..=1.0,
        mid_reset in proptest::option::of(10u64..400),
    ) {
        let Ok(d) = Design::new(&cfg) else { return Ok(()) };
        let fast = Fast::new(&d);
        let ins = inputs(&d, seed, 500);
        let mut exp = vec![0u16; ins.len()];
        fast.eval_codes(&ins, &mut exp);
        let garbage = inputs(&d, seed ^ 2, 64);
        let mut pipe = FastPipe::new(&d);
        let t = Traffic { p_ce, p_valid, reset_cycles: 2, mid_reset_at: mid_reset, seed };
        let st = pipe.drive(&ins, &exp, &garbage, &t, 3000);
        prop_assert_eq!(st.mismatches, 0);
        prop_assert!(st.compared > 0);
        prop_assert_eq!(st.compared + st.flushed + st.in_flight, st.accepted);
        // A wrong expectation is caught: the check can fail.
        let mut bad = exp.clone();
        for b in bad.iter_mut() {
            *b ^= 1;
        }
        let mut pipe = FastPipe::new(&d);
        let st = pipe.drive(&ins, &bad, &garbage, &t, 3000);
        prop_assert_eq!(st.mismatches, st.compared);
    }
}

/// Every argument code and every value the `n` port can take (0, 1..n_max and past it), at
/// small widths, every rounding mode and both overflow modes, through the whole core-mode
/// datapath: fast = reference on code, events and flags.
#[test]
fn core_mode_exhaustive_at_small_widths() {
    let mut configs = 0;
    for w_x in [4u32, 5, 7, 10] {
        for w_coef in [6u32, 10, 16] {
            for r in Rounding::ALL {
                for overflow in [Overflow::Saturate, Overflow::Wrap] {
                    let cfg = Config {
                        arg: ArgMode::Core,
                        n_max: 40,
                        w_x: Some(w_x),
                        w_coef: Some(w_coef),
                        w_out: 6,
                        rounding: RoundingPoints::all(r),
                        overflow,
                        ..Config::default()
                    };
                    let Ok(d) = Design::new(&cfg) else { continue };
                    configs += 1;
                    let fast = Fast::new(&d);
                    let mut all = Vec::new();
                    for n in 0..(1u32 << d.w_n()) {
                        for x in 0..=d.fmt.x.max_raw() {
                            let inp = Input {
                                x,
                                n,
                                ..Input::default()
                            };
                            assert_eq!(
                                fast.eval(&inp),
                                reference(&d, &inp),
                                "w_x {w_x} w_coef {w_coef} {r} {overflow} x {x} n {n}"
                            );
                            all.push(inp);
                        }
                    }
                    // The batch path (the lane kernel where the CPU has it) on the same codes.
                    let mut codes = vec![0u16; all.len()];
                    fast.eval_codes(&all, &mut codes);
                    for (inp, c) in all.iter().zip(&codes) {
                        assert_eq!(*c as i64, d.eval(inp).out, "batch: {inp:?}");
                    }
                }
            }
        }
    }
    assert!(configs >= 40, "only {configs} configurations accepted");
}

/// A deliberately different design must disagree somewhere: the comparison above is not
/// vacuous (the fast model really depends on the rounding it was compiled with).
#[test]
fn fast_model_of_another_rounding_disagrees() {
    let mk = |r| {
        Design::new(&Config {
            arg: ArgMode::Core,
            n_max: 64,
            rounding: RoundingPoints::all(r),
            ..Config::default()
        })
        .unwrap()
    };
    let (a, b) = (mk(Rounding::Trunc), mk(Rounding::HalfUp));
    let fast_a = Fast::new(&a);
    let differ = (1..=64u32)
        .flat_map(|n| (0..2000i64).map(move |x| (x, n)))
        .filter(|&(x, n)| fast_a.horner(x, n).out != horner_out(&b, x, n).out)
        .count();
    assert!(differ > 0);
}
