//! The fast evaluators (`chebrdf::models::fast`) against the reference models, bit for bit: the
//! bit-true path against `Design::eval` (code, overflow events, flags), the Horner stages
//! against `verify::horner_out`, the argument unit against the datapath's own stages, and
//! the fast cycle-accurate pipeline against `clock::Pipeline<&Design>` port by port on
//! every cycle, and the port-level `TimingPipe` against both. Every batch kernel the CPU has
//! (scalar, AVX2, AVX-512) is held bit-exact on its own. Random configurations across the accepted width range, every mode; and
//! exhaustive over every argument code and every port value of `n` in core mode at small
//! widths.

use chebrdf::device::config::{ArgMode, Config, FrontEnd, Micro, RoundingPoints, Unit};
use chebrdf::device::datapath::StageKind;
use chebrdf::device::datapath::{Input, Token, flag};
use chebrdf::device::design::Design;
use chebrdf::hw::clock::{Inputs, Pipeline};
use chebrdf::hw::fixed_point::{Overflow, Rounding};
use chebrdf::models::cycle::Driver;
use chebrdf::models::cycle::Traffic;
use chebrdf::models::fast::{Fast, FastOut, FastPipe, Kernel, TimingPipe};
use chebrdf::models::traffic::{Feed, Order};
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
        for k in kernels() {
            let mut kc = vec![0u16; ins.len()];
            fast.clone().with_kernel(k).unwrap().eval_codes(&ins, &mut kc);
            prop_assert_eq!(&kc, &scalar, "kernel {}", k);
        }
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
        if d.back.explog().is_some() { return Ok(()) }
        let fast = Fast::new(&d);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let x_max = d.back.paper().unwrap().fmt.x.max_raw();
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
        if d.back.explog().is_some() { return Ok(()) }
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
        if d.back.paper().is_some() { return Ok(()) }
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
        for k in kernels() {
            let mut kc = vec![0u16; len];
            let kev = fast.clone().with_kernel(k).unwrap().explog_codes(n, d0, &mut kc);
            prop_assert_eq!(&kc, &codes, "kernel {}", k);
            prop_assert_eq!(kev, want_ev, "kernel {}", k);
        }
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

    /// The port-level model against the reference pipeline and `FastPipe`, port by port on
    /// every cycle, with its codes from the batch kernel (`step_code`) and from the
    /// one-sample path (`step`).
    #[test]
    fn timing_pipe_equals_reference_pipeline_every_cycle(
        cfg in config(),
        seed in any::<u64>(),
        p_ce in 0.3f64..=1.0,
        p_valid in 0.2f64..=1.0,
        p_reset in 0.0f64..0.05,
    ) {
        let Ok(d) = Design::new(&cfg) else { return Ok(()) };
        if let Err(e) = timing_every_cycle(&d, seed, p_ce, p_valid, p_reset, 800) {
            prop_assert!(false, "{}", e);
        }
    }

    /// `TimingPipe::drive` sees exactly what `FastPipe::drive` sees, on every kernel.
    #[test]
    fn timing_driver_equals_fast_driver(
        cfg in config(),
        seed in any::<u64>(),
        p_ce in 0.3f64..=1.0,
        p_valid in 0.2f64..=1.0,
        mid_reset in proptest::option::of(10u64..400),
        packed in any::<bool>(),
    ) {
        let Ok(d) = Design::new(&cfg) else { return Ok(()) };
        let ins = inputs(&d, seed, 500);
        let mut exp = vec![0u16; ins.len()];
        Fast::new(&d).scalar_only().eval_codes(&ins, &mut exp);
        let garbage = inputs(&d, seed ^ 2, 64);
        let order = if packed { Order::Packed } else { Order::Vectors };
        let t = Traffic { p_ce, p_valid, reset_cycles: 2, mid_reset_at: mid_reset, seed, order };
        let want = FastPipe::new(&d).drive(&Feed::new(&ins, &exp, &garbage), &t, 3000);
        let mut bad = exp.clone();
        for b in bad.iter_mut() {
            *b ^= 1;
        }
        let want_bad = FastPipe::new(&d).drive(&Feed::new(&ins, &bad, &garbage), &t, 3000);
        prop_assert_eq!(want.mismatches, 0);
        for k in kernels() {
            let fast = Fast::new(&d).with_kernel(k).unwrap();
            let got = TimingPipe::new(&d, fast.clone()).drive(&Feed::new(&ins, &exp, &garbage), &t, 3000);
            prop_assert_eq!(got, want, "kernel {}", k);
            let got = TimingPipe::new(&d, fast).drive(&Feed::new(&ins, &bad, &garbage), &t, 3000);
            prop_assert_eq!(got, want_bad, "kernel {}", k);
        }
    }

    #[test]
    fn fast_driver_finds_no_mismatch_and_counts_every_sample(
        cfg in config(),
        seed in any::<u64>(),
        p_ce in 0.3f64..=1.0,
        p_valid in 0.2f64..=1.0,
        mid_reset in proptest::option::of(10u64..400),
        packed in any::<bool>(),
    ) {
        let Ok(d) = Design::new(&cfg) else { return Ok(()) };
        let fast = Fast::new(&d);
        let ins = inputs(&d, seed, 500);
        let mut exp = vec![0u16; ins.len()];
        fast.eval_codes(&ins, &mut exp);
        let garbage = inputs(&d, seed ^ 2, 64);
        let mut pipe = FastPipe::new(&d);
        let order = if packed { Order::Packed } else { Order::Vectors };
        let t = Traffic { p_ce, p_valid, reset_cycles: 2, mid_reset_at: mid_reset, seed, order };
        let st = pipe.drive(&Feed::new(&ins, &exp, &garbage), &t, 3000);
        prop_assert_eq!(st.mismatches, 0);
        prop_assert!(st.compared > 0);
        prop_assert_eq!(st.compared + st.flushed + st.in_flight, st.accepted);
        // A wrong expectation is caught: the check can fail.
        let mut bad = exp.clone();
        for b in bad.iter_mut() {
            *b ^= 1;
        }
        let mut pipe = FastPipe::new(&d);
        let st = pipe.drive(&Feed::new(&ins, &bad, &garbage), &t, 3000);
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
                        for x in 0..=d.back.paper().unwrap().fmt.x.max_raw() {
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

/// The concrete kernels this CPU has (scalar everywhere; AVX2 and AVX-512 where present).
fn kernels() -> Vec<Kernel> {
    Kernel::CONCRETE
        .into_iter()
        .filter(|k| k.available())
        .collect()
}

/// Runs `TimingPipe` (codes from the batch kernel, and from `step`'s one-sample path),
/// `FastPipe` and the reference pipeline side by side on random traffic (`ce`, bubbles,
/// resets mid-run) and compares every port on every cycle, and the valid bits.
fn timing_every_cycle(
    d: &Design,
    seed: u64,
    p_ce: f64,
    p_valid: f64,
    p_reset: f64,
    cycles: usize,
) -> Result<(), String> {
    let ins = inputs(d, seed, cycles);
    let fast = Fast::new(d);
    let mut codes = vec![0u16; ins.len()];
    fast.eval_codes(&ins, &mut codes);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 3);
    let mut reference = Pipeline::new(d);
    let mut stage = FastPipe::new(d);
    let mut timing = TimingPipe::new(d, fast.clone());
    let mut one = TimingPipe::new(d, fast.scalar_only());
    if timing.latency() != reference.latency() {
        return Err("latency".into());
    }
    let mut outs = 0;
    for (c, inp) in ins.iter().enumerate() {
        let reset = c < 2 || rng.random_bool(p_reset);
        let ce = rng.random_bool(p_ce);
        let in_valid = rng.random_bool(p_valid);
        let want = reference.step(&Inputs {
            reset,
            ce,
            in_valid,
            data: Token {
                input: *inp,
                ..Token::default()
            },
        });
        let s = stage.step(reset, ce, in_valid, inp);
        let t = timing.step_code(reset, ce, in_valid, codes[c]);
        let o = one.step(reset, ce, in_valid, inp);
        let w = (want.in_ready, want.out_valid, want.data.out);
        for (name, got) in [("FastPipe", s), ("TimingPipe", t), ("TimingPipe::step", o)] {
            if (got.in_ready, got.out_valid, got.out) != w {
                return Err(format!("{name} cycle {c}: {got:?}, reference {w:?}"));
            }
        }
        outs += (want.out_valid && ce) as usize;
        for i in 0..d.latency() {
            if timing.valid(i) != reference.register(i).1 {
                return Err(format!("cycle {c}: valid bit {i}"));
            }
        }
    }
    if reference.conflicts != 0 || (p_valid > 0.5 && p_ce > 0.5 && outs == 0) {
        return Err(format!("conflicts {} outputs {outs}", reference.conflicts));
    }
    Ok(())
}

/// The reference driver (`cycle::Driver`, random traffic of `seed`) on 400 samples and the
/// batch kernel's codes for them: its mismatches.
fn reference_driver_mismatches(d: &Design, seed: u64) -> u64 {
    let ins = inputs(d, seed, 400);
    let mut codes = vec![0u16; ins.len()];
    Fast::new(d).eval_codes(&ins, &mut codes);
    let feed = ins.iter().zip(&codes).map(|(i, c)| (*i, *c as i64));
    let mut drv = Driver::new(d, feed, Traffic::random(seed));
    while drv.next().is_some() {}
    drv.check().mismatches
}

/// Named configurations of both units, parallel and shared micro-architecture (shared:
/// interval 2, `in_ready` low after a take): `TimingPipe` = `FastPipe` = the reference
/// pipeline every cycle, under heavy `ce` gaps, bubbles and frequent resets; and the
/// reference driver (`cycle::Driver`) takes the same codes without a mismatch.
#[test]
fn timing_pipe_both_units_both_micro_architectures() {
    let mut shared = 0;
    for unit in [Unit::Paper, Unit::Explog] {
        for micro in [Micro::Parallel, Micro::Shared] {
            for (model, arg) in [
                (FrontEnd::Blinn, ArgMode::Angle),
                (FrontEnd::Phong, ArgMode::Angle),
                (FrontEnd::Blinn, ArgMode::Cosine),
                (FrontEnd::Blinn, ArgMode::Core),
            ] {
                let cfg = Config {
                    unit,
                    micro,
                    model,
                    arg,
                    ..Config::default()
                };
                let Ok(d) = Design::new(&cfg) else { continue };
                if micro == Micro::Shared {
                    shared += 1;
                    assert_eq!(chebrdf::hw::clock::initiation_interval(&&d), 2);
                }
                for (seed, p_ce, p_valid, p_reset) in [
                    (1, 1.0, 1.0, 0.0),
                    (2, 0.7, 0.8, 0.01),
                    (3, 0.4, 0.3, 0.05),
                    (4, 0.9, 1.0, 0.002),
                ] {
                    timing_every_cycle(&d, seed, p_ce, p_valid, p_reset, 3000)
                        .unwrap_or_else(|e| panic!("{cfg:?} seed {seed}: {e}"));
                }
                assert_eq!(reference_driver_mismatches(&d, 9), 0, "{cfg:?}");
            }
        }
    }
    assert!(shared >= 4, "only {shared} shared configurations");
}

/// Every kernel the CPU has, on boundary inputs (the extreme port codes, `n` at 0, 1,
/// `n_max`, past it and the largest port value, batch lengths off the lane count) of
/// several configurations of both units: codes equal `Design::eval`.
#[test]
fn every_kernel_bit_exact_on_boundary_inputs() {
    for unit in [Unit::Paper, Unit::Explog] {
        for (model, arg, overflow, w_in) in [
            (FrontEnd::Blinn, ArgMode::Angle, Overflow::Saturate, None),
            (FrontEnd::Phong, ArgMode::Angle, Overflow::Wrap, Some(12)),
            (FrontEnd::Blinn, ArgMode::Cosine, Overflow::Wrap, Some(26)),
            (
                FrontEnd::Phong,
                ArgMode::Cosine,
                Overflow::Saturate,
                Some(6),
            ),
            (FrontEnd::Blinn, ArgMode::Core, Overflow::Wrap, None),
        ] {
            let cfg = Config {
                unit,
                model,
                arg,
                overflow,
                w_in,
                ..Config::default()
            };
            let Ok(d) = Design::new(&cfg) else { continue };
            let (vin, x) = (d.fmt.vin, d.back.paper().map_or(d.fmt.vin, |p| p.fmt.x));
            let vs = [
                vin.min_raw(),
                vin.min_raw() + 1,
                -1,
                0,
                1,
                vin.max_raw() - 1,
                vin.max_raw(),
            ];
            let xs = [
                0,
                1,
                x.max_raw() / 2,
                x.max_raw() - 1,
                x.max_raw(),
                x.min_raw(),
            ];
            let n_top = (1u32 << d.w_n()) - 1;
            let ns = [0, 1, 2, d.cfg.n_max, d.cfg.n_max + 1, n_top];
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
            let mut pick = |a: &[i64]| a[(rng.next_u64() % a.len() as u64) as usize];
            let mut ins = Vec::new();
            for k in 0..4099 {
                let mut v = [[0i64; 3]; 3];
                for row in v.iter_mut() {
                    for c in row.iter_mut() {
                        *c = pick(&vs);
                    }
                }
                // Some rows all one extreme (the largest dot products, both signs).
                if k % 7 == 0 {
                    let e = pick(&[vin.min_raw(), vin.max_raw()]);
                    v = [[e; 3]; 3];
                }
                let n = ns[k % ns.len()];
                ins.push(Input { v, x: pick(&xs), n });
            }
            let want: Vec<i64> = ins.iter().map(|i| d.eval(i).out).collect();
            for k in kernels() {
                let fast = Fast::new(&d).with_kernel(k).unwrap();
                for len in [ins.len(), 8, 7, 1, 17] {
                    let mut codes = vec![0u16; len];
                    fast.eval_codes(&ins[..len], &mut codes);
                    for (j, c) in codes.iter().enumerate() {
                        assert_eq!(*c as i64, want[j], "{k} {cfg:?} {:?}", ins[j]);
                    }
                }
                if d.back.explog().is_some() {
                    // The unit from d on over both ends of the d format.
                    let (lo, hi) = (d.fmt.d.min_raw(), d.fmt.d.max_raw());
                    for (d0, n) in [(lo, 1), (hi - 1000, d.cfg.n_max), (hi - 1000, 0)] {
                        let mut codes = vec![0u16; 1001];
                        fast.explog_codes(n, d0, &mut codes);
                        for (j, c) in codes.iter().enumerate() {
                            let one = Fast::new(&d).scalar_only().explog_from_d(d0 + j as i64, n);
                            assert_eq!(*c as i64, one.out, "{k} d {}", d0 + j as i64);
                        }
                    }
                }
            }
        }
    }
}

/// A forced kernel resolves to itself where the CPU has it and is refused with a message
/// where it does not; `auto` is the widest the CPU has.
#[test]
fn kernel_choice_resolves_or_refuses() {
    assert_eq!(Kernel::Auto.resolve().unwrap(), Kernel::detect());
    for k in Kernel::CONCRETE {
        match k.resolve() {
            Ok(r) => assert!(r == k && k.available()),
            Err(e) => assert!(!k.available() && e.contains(k.name()), "{e}"),
        }
        assert_eq!(k.name().parse::<Kernel>().unwrap(), k);
    }
    assert!("avx3".parse::<Kernel>().is_err());
}

/// Pipelined configurations (`target_mhz`, both units, parallel and shared): the port-level
/// models equal the reference pipeline every cycle, the reference driver finds no mismatch,
/// and against the same design uncut (an independent reading of "cuts add registers and
/// change nothing else") the ports show the same `in_ready` every cycle and the same
/// outputs exactly `latency - stages` enabled edges later.
#[test]
fn pipelined_configurations_are_the_uncut_unit_delayed() {
    let mut cut_designs = 0;
    for (unit, micro, model, arg, mhz) in [
        (
            Unit::Paper,
            Micro::Parallel,
            FrontEnd::Blinn,
            ArgMode::Angle,
            40.0,
        ),
        (
            Unit::Paper,
            Micro::Parallel,
            FrontEnd::Phong,
            ArgMode::Angle,
            50.0,
        ),
        (
            Unit::Paper,
            Micro::Parallel,
            FrontEnd::Blinn,
            ArgMode::Cosine,
            45.0,
        ),
        (
            Unit::Paper,
            Micro::Shared,
            FrontEnd::Blinn,
            ArgMode::Angle,
            30.0,
        ),
        (
            Unit::Paper,
            Micro::Parallel,
            FrontEnd::Blinn,
            ArgMode::Core,
            50.0,
        ),
        (
            Unit::Explog,
            Micro::Parallel,
            FrontEnd::Blinn,
            ArgMode::Angle,
            40.0,
        ),
        (
            Unit::Explog,
            Micro::Parallel,
            FrontEnd::Phong,
            ArgMode::Angle,
            50.0,
        ),
    ] {
        let base = Config {
            unit,
            micro,
            model,
            arg,
            ..Config::default()
        };
        let cfg = Config {
            target_mhz: Some(mhz),
            ..base.clone()
        };
        let d = Design::new(&cfg).unwrap_or_else(|e| panic!("{cfg:?}: {e}"));
        let u = Design::new(&base).unwrap();
        assert_eq!(d.latency(), d.cuts.iter().map(|c| c.depth).sum::<usize>());
        let extra = d.latency() - u.latency();
        if extra > 0 {
            cut_designs += 1;
        }
        for (seed, p_ce, p_valid, p_reset) in [(1, 1.0, 1.0, 0.0), (2, 0.7, 0.8, 0.01)] {
            timing_every_cycle(&d, seed, p_ce, p_valid, p_reset, 2000)
                .unwrap_or_else(|e| panic!("{cfg:?} seed {seed}: {e}"));
        }
        assert_eq!(reference_driver_mismatches(&d, 9), 0, "{cfg:?}");
        let ins = inputs(&d, 9, 400);
        // Cut against uncut: outputs of the uncut pipeline `extra` enabled edges later.
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
        let (mut pc, mut pu) = (Pipeline::new(&d), Pipeline::new(&u));
        let (mut seen_c, mut seen_u) = (Vec::new(), Vec::new());
        let mut edge = 0u64;
        for (c, inp) in ins.iter().enumerate() {
            let ce = rng.random_bool(0.8);
            let in_valid = rng.random_bool(0.7);
            let i = Inputs {
                reset: c < 2,
                ce,
                in_valid,
                data: Token {
                    input: *inp,
                    ..Token::default()
                },
            };
            let (a, b) = (pc.step(&i), pu.step(&i));
            assert_eq!(a.in_ready, b.in_ready, "{cfg:?} cycle {c}");
            if ce && c >= 2 {
                edge += 1;
            }
            if a.out_valid && ce {
                seen_c.push((edge, a.data.out));
            }
            if b.out_valid && ce {
                seen_u.push((edge + extra as u64, b.data.out));
            }
        }
        let n = seen_c.len();
        assert!(n > 100, "{cfg:?}: {n} outputs");
        assert_eq!(seen_c[..], seen_u[..n], "{cfg:?}");
    }
    assert!(cut_designs >= 6, "{cut_designs}");
}

/// `TimingPipe::drive` against `FastPipe::drive` where its word path (a fully pipelined
/// unit from empty registers, whole blocks of 64 clocks) meets its edges: every clock
/// enabled and offered (full blocks, the carry out of the top bit), one of the two always
/// high, rare `ce`, a reset pulse mid-run, sample sets shorter than a block (the tokens
/// wrap round them within one), cut designs (deeper registers), the shared unit (the
/// per-clock loop), and a second drive from where the first stopped (the per-clock loop
/// when tokens are in flight, the word path when the registers are empty): the stats,
/// with right and with wrong expectations, then the ports and the valid bits.
#[test]
fn timing_driver_equals_fast_driver_at_the_word_path_edges() {
    let mut runs = 0;
    for (unit, micro, mhz) in [
        (Unit::Paper, Micro::Parallel, None),
        (Unit::Explog, Micro::Parallel, None),
        (Unit::Paper, Micro::Parallel, Some(40.0)),
        (Unit::Explog, Micro::Parallel, Some(50.0)),
        (Unit::Paper, Micro::Shared, None),
    ] {
        let d = design(unit, micro, mhz);
        for (seed, p_ce, p_valid, mid, n) in [
            (1, 1.0, 1.0, None, 500),
            (2, 1.0, 1.0, Some(130), 3),
            (3, 1.0, 0.6, Some(64), 1),
            (4, 0.6, 1.0, None, 77),
            (5, 0.1, 0.9, Some(1000), 64),
            (6, 0.9, 0.8, Some(2), 65),
        ] {
            let ins = inputs(&d, seed, n);
            let mut exp = vec![0u16; n];
            Fast::new(&d).scalar_only().eval_codes(&ins, &mut exp);
            let bad: Vec<u16> = exp.iter().map(|e| e ^ 1).collect();
            let garbage = inputs(&d, seed ^ 2, 16);
            let t = Traffic {
                p_ce,
                p_valid,
                reset_cycles: 2,
                mid_reset_at: mid,
                seed,
                // The order whose block loops `TimingPipe::drive` has.
                order: Order::Packed,
            };
            for expected in [&exp, &bad] {
                let mut want = FastPipe::new(&d);
                let mut got = TimingPipe::new(&d, Fast::new(&d));
                // Lengths off the block size, the second from where the first stopped.
                for cycles in [3001, 200, 2, 1999] {
                    let w = want.drive(&Feed::new(&ins, expected, &garbage), &t, cycles);
                    let g = got.drive(&Feed::new(&ins, expected, &garbage), &t, cycles);
                    let at = format!("{unit:?} {micro:?} {mhz:?} seed {seed} cycles {cycles}");
                    assert_eq!(g, w, "{at}");
                    assert!(w.compared > 0 || p_ce < 0.5 || cycles < 1000, "{at}");
                    // A later drive's checker starts empty beside tokens still in flight.
                    if expected == &exp && cycles == 3001 {
                        assert_eq!(w.mismatches, 0, "{at}");
                    }
                    let (wo, go) = (want.outputs(), got.outputs());
                    assert_eq!(go, wo, "{at}");
                    // FastPipe keeps a cut design's further registers apart (its tail).
                    for i in 0..d.stages.len().min(d.latency()) {
                        assert_eq!(got.valid(i), want.register(i).1, "{at}: valid bit {i}");
                    }
                    runs += 1;
                }
            }
        }
    }
    assert_eq!(runs, 5 * 6 * 2 * 4);
}

/// One driver runs any port model in either order: `cycle::Driver` (an iterator of samples,
/// bubble codes drawn for the design's ports) on the reference pipeline, on `FastPipe` and
/// on `TimingPipe` sees the same checker counts cycle for cycle in both orders; in the
/// packed order, whose bubble codes do not come from the traffic's stream, those are also
/// `FastPipe::drive`'s and `TimingPipe::drive`'s (a list of samples round and round, its
/// block loops), with right and with wrong expectations.
#[test]
fn one_driver_runs_every_port_model_in_either_order() {
    for (unit, micro, mhz) in [
        (Unit::Paper, Micro::Parallel, None),
        (Unit::Explog, Micro::Parallel, Some(40.0)),
        (Unit::Paper, Micro::Shared, None),
    ] {
        let d = design(unit, micro, mhz);
        let ins = inputs(&d, 7, 300);
        let mut exp = vec![0u16; ins.len()];
        Fast::new(&d).eval_codes(&ins, &mut exp);
        let bad: Vec<u16> = exp.iter().map(|e| e ^ 1).collect();
        let garbage = inputs(&d, 9, 16);
        for order in [Order::Vectors, Order::Packed] {
            let t = Traffic {
                mid_reset_at: Some(500),
                ..Traffic::random(3).in_order(order)
            };
            for expected in [&exp, &bad] {
                let cycles = 2000;
                let pairs = || {
                    ins.iter()
                        .zip(expected.iter())
                        .map(|(i, &c)| (*i, c as i64))
                        .cycle()
                };
                let mut reference = Driver::new(&d, pairs(), t);
                let mut fast = Driver::with_pipe(&d, FastPipe::new(&d), pairs(), t);
                let timing = TimingPipe::new(&d, Fast::new(&d));
                let mut timed = Driver::with_pipe(&d, timing, pairs(), t);
                for c in 0..cycles {
                    let r = reference.next().unwrap();
                    let f = fast.next().unwrap();
                    let g = timed.next().unwrap();
                    let at = format!("{unit} {micro} {order:?} cycle {c}");
                    assert_eq!(
                        (f.in_ready, f.out_valid, f.out),
                        (r.in_ready, r.out_valid, r.out),
                        "{at}"
                    );
                    assert_eq!(
                        (g.in_ready, g.out_valid, g.out),
                        (r.in_ready, r.out_valid, r.out),
                        "{at}"
                    );
                }
                let want = reference.check().stats(cycles);
                assert_eq!(fast.check().stats(cycles), want);
                assert_eq!(timed.check().stats(cycles), want);
                // About 0.9 x 0.8 of the clocks, half that in the shared unit.
                assert!(want.compared > cycles / 4, "{unit} {micro}: {want:?}");
                assert_eq!(want.mismatches == 0, expected == &exp, "{unit} {order:?}");
                if order == Order::Packed {
                    let feed = Feed::new(&ins, expected, &garbage);
                    assert_eq!(FastPipe::new(&d).drive(&feed, &t, cycles), want, "{unit}");
                    let timing = TimingPipe::new(&d, Fast::new(&d));
                    assert_eq!(timing.clone().drive(&feed, &t, cycles), want, "{unit}");
                }
            }
        }
    }
}

/// The default design of `unit` and `micro`, pipelined to `mhz` where given.
fn design(unit: Unit, micro: Micro, mhz: Option<f64>) -> Design {
    let cfg = Config {
        unit,
        micro,
        target_mhz: mhz,
        ..Config::default()
    };
    Design::new(&cfg).unwrap()
}
