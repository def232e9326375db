//! The batch entry points of [`Fast`]: [`LANES`] samples per step on the vector kernel
//! (AVX-512 or AVX2 lanes, chosen once in `Fast::new` or by `--kernel`), the tail of a batch
//! one sample at a time. Each is the same `Fast::path` (or `Fast::explog`: the explog unit's
//! stages of it) as the one-sample entry points, compiled again inside a function with the
//! kernel's target features so that the lane operations inline into its registers; what is here is only that scheduling: the
//! loads of the inputs into lanes, the loop over chunks, the stores of the codes. The
//! explog unit's path runs on two batches per step (`hw::lane::two::Two`, two chains
//! interleaved): it is one long dependency chain, and two side by side ran 1.13-1.28x
//! (AVX-512) and 1.18x (AVX2) as fast as one (`codes_pairs`).

use super::{Fast, Kernel, Ports, unit};
use crate::device::config::Unit;
use crate::device::datapath::Input;
use crate::hw::fixed_point::Events;
use crate::hw::lane::two::Two;
use crate::hw::lane::{Batch, LANES, Lane};

impl<L: Batch> Ports<L> {
    /// [`LANES`] inputs side by side: each `i64` field loaded from the records at a stride
    /// of one `Input` (scalar loads into the lanes, no gather instruction), the vector
    /// components two neighbouring fields at a time (`Batch::load_pair_strided`: on AVX2,
    /// 6.0 instructions a sample fewer on the explog unit, callgrind). Written out field by field:
    /// built with `std::array::from_fn`, the loads were not inlined and the batch path ran at
    /// half its speed; a scalar transpose through arrays cost a tenth.
    #[inline(always)]
    pub(super) fn batch(chunk: &[Input]) -> Ports<L> {
        const STRIDE: usize = std::mem::size_of::<Input>() / 8;
        const _: () = assert!(std::mem::size_of::<Input>().is_multiple_of(8));
        let chunk = &chunk[..LANES];
        let base = chunk.as_ptr().cast::<u8>();
        // SAFETY: `off` is the byte offset of an `i64` field of `Input` (8-aligned), and for
        // a pair the next field is one too (`v` is nine consecutive `i64`s); the same field
        // of record j lies `j * STRIDE` `i64`s further, inside `chunk` (whose pointer covers
        // all LANES records) for every j < LANES.
        let at = |off: usize| unsafe { base.add(off).cast::<i64>() };
        let f = |off: usize| unsafe { L::load_strided(at(off), STRIDE) };
        // The nine components in pairs (the fields are consecutive `i64`s), the last alone.
        let v0 = std::mem::offset_of!(Input, v);
        let pair = |k: usize| unsafe { L::load_pair_strided(at(v0 + 16 * k), STRIDE) };
        let ((a, b), (c, d), (e, g), (h, i)) = (pair(0), pair(1), pair(2), pair(3));
        // `n` is a u32 beside padding, not an i64 field: read one record at a time. The reads
        // are volatile so that LLVM keeps them eight loads: in AVX-512 code it fused them
        // into a `vpgatherdd` (about 17 cycles of throughput on this crate's Zen 5 machine,
        // see `hw::lane::avx512`'s `load_strided`).
        let mut n = [0i64; LANES];
        for (n, inp) in n.iter_mut().zip(chunk) {
            // SAFETY: a reference's field, aligned and initialised.
            *n = unsafe { std::ptr::read_volatile(&inp.n) } as i64;
        }
        Ports {
            v: [[a, b, c], [d, e, g], [h, i, f(v0 + 64)]],
            x: f(std::mem::offset_of!(Input, x)),
            n: L::from_array(n),
        }
    }
}

impl<L: Lane> Ports<Two<L>> {
    /// Two batches' ports as the halves of one [`Two`].
    #[inline(always)]
    fn pair(a: &Ports<L>, b: &Ports<L>) -> Ports<Two<L>> {
        let two = |x: &[L; 3], y: &[L; 3]| [Two(x[0], y[0]), Two(x[1], y[1]), Two(x[2], y[2])];
        Ports {
            v: [
                two(&a.v[0], &b.v[0]),
                two(&a.v[1], &b.v[1]),
                two(&a.v[2], &b.v[2]),
            ],
            x: Two(a.x, b.x),
            n: Two(a.n, b.n),
        }
    }
}

impl Fast {
    /// Output codes of the explog unit for the `d` codes `d0, d0 + 1, ...` at exponent `n`
    /// (one per slot of `out`, in AVX-512 lanes where the CPU has them); returns the events
    /// met.
    pub fn explog_codes(&self, n: u32, d0: i64, out: &mut [u16]) -> Events {
        let mut done = 0;
        let mut lane_events = 0;
        #[cfg(target_arch = "x86_64")]
        if self.kernel != Kernel::Scalar {
            done = out.len() / LANES * LANES;
            let lanes = &mut out[..done];
            // SAFETY: `kernel` holds a vector kernel only where the CPU has its features
            // (`Kernel::resolve`, `Kernel::detect`).
            lane_events = unsafe {
                match (self.kernel, self.narrow) {
                    (Kernel::Avx512, false) => self.explog_codes_avx512::<false>(n, d0, lanes),
                    (Kernel::Avx512, true) => self.explog_codes_avx512::<true>(n, d0, lanes),
                    (_, false) => self.explog_codes_avx2::<false>(n, d0, lanes),
                    (_, true) => self.explog_codes_avx2::<true>(n, d0, lanes),
                }
            };
        }
        self.only(Unit::Explog);
        let mut ev = self.run_codes(&mut out[done..], |i, ev| {
            self.explog(d0 + done as i64 + i, n as i64, ev).0
        });
        ev.add(self.events(lane_events));
        ev
    }

    /// [`Fast::explog_codes_lanes`] compiled for AVX-512, in its registers.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512bw")]
    fn explog_codes_avx512<const NARROW: bool>(&self, n: u32, d0: i64, out: &mut [u16]) -> i64 {
        self.explog_codes_lanes::<crate::hw::lane::avx512::V<NARROW>>(n, d0, out)
    }

    /// [`Fast::explog_codes_lanes`] compiled for AVX2, in its registers.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn explog_codes_avx2<const NARROW: bool>(&self, n: u32, d0: i64, out: &mut [u16]) -> i64 {
        self.explog_codes_lanes::<crate::hw::lane::avx2::V<NARROW>>(n, d0, out)
    }

    /// [`Fast::explog_codes`] on [`LANES`] consecutive `d` codes per step in lanes of type
    /// `L` (`out.len()` a multiple of [`LANES`]); returns the count of events.
    #[inline(always)]
    fn explog_codes_lanes<L: Batch>(&self, n: u32, d0: i64, out: &mut [u16]) -> i64 {
        let mut ev = L::splat(0);
        let step = L::from_array(std::array::from_fn(|j| j as i64));
        let nv = L::splat(n as i64);
        for (k, o) in out.chunks_exact_mut(LANES).enumerate() {
            let d = L::splat(d0 + (k * LANES) as i64) + step;
            let (code, _) = self.explog::<L>(d, nv, &mut ev);
            for (o, c) in o.iter_mut().zip(code.to_array()) {
                *o = c as u16;
            }
        }
        ev.to_array().iter().sum()
    }

    /// Output codes of a batch (the path is chosen once per batch).
    pub fn eval_codes(&self, inputs: &[Input], out: &mut [u16]) {
        self.codes_on_kernel::<false>(inputs, out);
    }

    /// [`Fast::eval_codes`], and the overflow events of the whole batch (what the export
    /// counts; the per-sample events and flags are [`Fast::eval_batch`]'s).
    pub fn eval_codes_events(&self, inputs: &[Input], out: &mut [u16]) -> Events {
        self.events(self.codes_on_kernel::<true>(inputs, out))
    }

    /// The batch on the kernel, the tail one sample at a time; `EV`: the count of events
    /// (else 0, and the events are not computed).
    fn codes_on_kernel<const EV: bool>(&self, inputs: &[Input], out: &mut [u16]) -> i64 {
        assert_eq!(inputs.len(), out.len());
        dispatch!(self, |FE, ARG| {
            let mut done = 0;
            let mut ev = 0;
            #[cfg(target_arch = "x86_64")]
            if self.kernel != Kernel::Scalar {
                done = inputs.len() / LANES * LANES;
                let (ins, outs) = (&inputs[..done], &mut out[..done]);
                // SAFETY: `kernel` holds a vector kernel only where the CPU has its
                // features (`Kernel::resolve`, `Kernel::detect`).
                ev = unsafe {
                    match (self.kernel, self.narrow) {
                        (Kernel::Avx512, false) => {
                            self.codes_avx512::<FE, ARG, false, EV>(ins, outs)
                        }
                        (Kernel::Avx512, true) => self.codes_avx512::<FE, ARG, true, EV>(ins, outs),
                        (_, false) => self.codes_avx2::<FE, ARG, false, EV>(ins, outs),
                        (_, true) => self.codes_avx2::<FE, ARG, true, EV>(ins, outs),
                    }
                };
            }
            for (i, o) in inputs[done..].iter().zip(out[done..].iter_mut()) {
                let (code, e, _) = self.path::<i64, FE, ARG>(&Ports::one(i));
                *o = code as u16;
                ev += if EV { e } else { 0 };
            }
            ev
        })
    }

    /// The lane path compiled for AVX-512, in its registers (`inputs.len()` a multiple of
    /// [`LANES`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512bw")]
    fn codes_avx512<const FE: u8, const ARG: u8, const NARROW: bool, const EV: bool>(
        &self,
        inputs: &[Input],
        out: &mut [u16],
    ) -> i64 {
        self.codes_batch::<crate::hw::lane::avx512::V<NARROW>, FE, ARG, EV>(inputs, out)
    }

    /// The lane path compiled for AVX2, in its registers (`hw::lane::avx2`: two per lane
    /// value).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn codes_avx2<const FE: u8, const ARG: u8, const NARROW: bool, const EV: bool>(
        &self,
        inputs: &[Input],
        out: &mut [u16],
    ) -> i64 {
        self.codes_batch::<crate::hw::lane::avx2::V<NARROW>, FE, ARG, EV>(inputs, out)
    }

    /// [`LANES`] samples per step through [`Fast::path`] in lanes of type `L`; the count of
    /// events where `EV` (else 0: unused, the compiler drops their arithmetic).
    #[inline(always)]
    fn codes_batch<L: Batch, const FE: u8, const ARG: u8, const EV: bool>(
        &self,
        inputs: &[Input],
        out: &mut [u16],
    ) -> i64 {
        debug_assert_eq!(inputs.len() % LANES, 0);
        let mut ev = 0;
        let mut inputs = inputs;
        let mut out = out;
        // Two chains at once where the path is one long chain (the explog unit's).
        let pairs = match const { unit(ARG) } {
            Unit::Paper => false,
            Unit::Explog => true,
        };
        if pairs {
            let done = inputs.len() / (2 * LANES) * (2 * LANES);
            ev = self.codes_pairs::<L, FE, ARG, EV>(&inputs[..done], &mut out[..done]);
            (inputs, out) = (&inputs[done..], &mut out[done..]);
        }
        let mut events = L::splat(0);
        for (chunk, o) in inputs.chunks_exact(LANES).zip(out.chunks_exact_mut(LANES)) {
            let (code, ev, _) = self.path::<L, FE, ARG>(&Ports::batch(chunk));
            if EV {
                events = events + ev;
            }
            for (o, c) in o.iter_mut().zip(code.to_array()) {
                *o = c as u16;
            }
        }
        ev + events.to_array().iter().sum::<i64>()
    }

    /// [`Fast::codes_batch`] on `2 LANES` samples per step, two batches as the halves of a
    /// [`Two`] (`inputs.len()` a multiple of `2 LANES`): two chains of the path interleaved,
    /// for a path that is one long chain (the explog unit's).
    #[inline(always)]
    fn codes_pairs<L: Batch, const FE: u8, const ARG: u8, const EV: bool>(
        &self,
        inputs: &[Input],
        out: &mut [u16],
    ) -> i64 {
        let mut events = Two::<L>::splat(0);
        for (chunk, o) in inputs
            .chunks_exact(2 * LANES)
            .zip(out.chunks_exact_mut(2 * LANES))
        {
            let (a, b) = chunk.split_at(LANES);
            let p = Ports::pair(&Ports::<L>::batch(a), &Ports::<L>::batch(b));
            let (code, ev, _) = self.path::<Two<L>, FE, ARG>(&p);
            if EV {
                events = events + ev;
            }
            let (lo, hi) = o.split_at_mut(LANES);
            for (o, c) in lo.iter_mut().zip(code.0.to_array()) {
                *o = c as u16;
            }
            for (o, c) in hi.iter_mut().zip(code.1.to_array()) {
                *o = c as u16;
            }
        }
        (events.0 + events.1).to_array().iter().sum()
    }
}
