//! Fast evaluators compiled from a [`Design`]: the same arithmetic as the reference models
//! (`Design::eval`, `clock::Pipeline<&Design>`), specialised for speed. They exist for the
//! exhaustive checks (`verify --exhaustive`) and the bench; the reference models stay the
//! specification, and `tests/fast.rs` checks these against them bit for bit.
//!
//! ```text
//!   Design --Fast::new--> precomputed requantisers (shift, rounding bias, range)
//!                         flat ROM [zero | word(1) .. word(n_max) | zero], B and C pre-shifted
//!                         one monomorphised kernel per (front end, argument mode, overflow)
//!
//!   bit-true:        Input --[dot|dot_ln,reflect,dot_vr]--> d --[angle|cosine|port]--> x
//!                          --[ROM, horner1, horner2, clamp]--> out (+ events, flags)
//!   cycle-accurate:  FastPipe: the same stage boundaries as `Design::stages`, a compact
//!                    register per stage, valid bits in one mask, `ce`, reset, `in_ready`.
//! ```
//!
//! What is specialised away, and why it is still the same model:
//!
//! * A requantisation is `((raw << l) + bias + ((raw >> s) & odd)) >> s` then a range fit:
//!   truncation is `bias = 0`, half-up `bias = 2^(s-1)`, half-even `bias = 2^(s-1) - 1` plus
//!   the kept LSB (`odd = 1`), which rounds up exactly when the dropped part exceeds a half,
//!   or equals it with an odd quotient. No branch on the mode.
//! * The square root uses the f64 square root: the radicand is below `2^52` for every
//!   accepted width (`2 fs + 1 <= 51`), where the correctly rounded `sqrt` of an integer
//!   never reaches the next integer (its distance is at least `1/(2k) > 2^-28`, half an ulp
//!   is at most `2^-28`), so truncating it is the exact integer square root.
//! * The ROM is a flat array with the all-zero word at both ends: address `min(n, n_max+1)`
//!   reads word `n` or the zero word, as `Rom::read` does.
//! * Overflow events are counted (all of one kind: the design has one overflow mode), and the
//!   flags the sim reports are kept; the code-only batch entry point (`eval_codes`) drops
//!   both.
//! * `eval_codes` runs eight samples at a time in AVX-512 registers where the CPU has
//!   AVX-512 (F, DQ, VL, BW; detected at run time, the scalar kernel otherwise): the same
//!   requantisers with the same shift counts, comparisons as lane masks, the inputs and the
//!   ROM fields gathered from memory. tests/fast.rs checks it against the scalar kernel
//!   and the reference.

use crate::clock::initiation_interval;
use crate::config::{ArgMode, FrontEnd};
use crate::datapath::{Input, flag};
use crate::design::{Design, StageKind};
use crate::fixed_point::{Events, Format, Overflow, Rounding};

/// A requantisation point, precomputed (see the module docs for the arithmetic).
#[derive(Clone, Copy, Debug, Default)]
struct Rq {
    l: u32,
    s: u32,
    bias: i64,
    odd: i64,
    min: i64,
    max: i64,
    /// `64 - width`, for the wrap (sign or zero extension of the low `width` bits).
    ws: u32,
    signed: bool,
}

impl Rq {
    fn new(from_frac: u32, to: Format, r: Rounding) -> Rq {
        let (l, s) = if from_frac >= to.frac_bits {
            (0, from_frac - to.frac_bits)
        } else {
            (to.frac_bits - from_frac, 0)
        };
        let (bias, odd) = match (s, r) {
            (0, _) | (_, Rounding::Trunc) => (0, 0),
            (_, Rounding::HalfUp) => (1i64 << (s - 1), 0),
            (_, Rounding::HalfEven) => ((1i64 << (s - 1)) - 1, 1),
        };
        Rq {
            l,
            s,
            bias,
            odd,
            min: to.min_raw(),
            max: to.max_raw(),
            ws: 64 - to.width().min(64),
            signed: to.signed,
        }
    }

    /// Round, then fit the range by the overflow mode; counts an event into `ev`.
    #[inline(always)]
    fn q<const WRAP: bool>(&self, raw: i64, ev: &mut u32) -> i64 {
        let v = ((raw << self.l) + self.bias + ((raw >> self.s) & self.odd)) >> self.s;
        let w = if WRAP {
            if self.signed {
                (v << self.ws) >> self.ws
            } else {
                (((v << self.ws) as u64) >> self.ws) as i64
            }
        } else {
            v.clamp(self.min, self.max)
        };
        *ev += (w != v) as u32;
        w
    }
}

/// A ROM word as the fast evaluator stores it: B and C already shifted to the product's
/// fraction bits (`B_m << fx`, `C_m << fx`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(C, align(32))]
struct Word {
    b_sh: i64,
    c_sh: i64,
    a: i32,
    x_cut: i32,
    e: u32,
}

/// What the fast bit-true model returns: the output code, the overflow events and the flags
/// (`datapath::flag`), as `Design::eval`'s token has them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FastOut {
    pub out: i64,
    pub events: Events,
    pub flags: u8,
}

/// Which monomorphised kernel a design runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    BlinnAngle,
    BlinnCosine,
    PhongAngle,
    PhongCosine,
    Core,
}

// Const-generic codes of the front end and argument mode.
const FE_NONE: u8 = 0;
const FE_BLINN: u8 = 1;
const FE_PHONG: u8 = 2;
const ARG_ANGLE: u8 = 0;
const ARG_COSINE: u8 = 1;
const ARG_CORE: u8 = 2;

/// One arm of [`dispatch`]: binds the kernel's const parameters, then runs the body.
macro_rules! arm {
    ($fe:ident, $arg:ident, $wrap:ident, $f:expr, $a:expr, $w:expr, $body:expr) => {{
        #[allow(dead_code)]
        const $fe: u8 = $f;
        #[allow(dead_code)]
        const $arg: u8 = $a;
        #[allow(dead_code)]
        const $wrap: bool = $w;
        $body
    }};
}

/// Runs `$body` with `$fe`, `$arg`, `$wrap` bound to the consts of the design's kernel.
macro_rules! dispatch {
    ($fast:expr, |$fe:ident, $arg:ident, $wrap:ident| $body:expr) => {
        match ($fast.kind, $fast.wrap) {
            (Kind::BlinnAngle, false) => arm!($fe, $arg, $wrap, FE_BLINN, ARG_ANGLE, false, $body),
            (Kind::BlinnAngle, true) => arm!($fe, $arg, $wrap, FE_BLINN, ARG_ANGLE, true, $body),
            (Kind::BlinnCosine, false) => {
                arm!($fe, $arg, $wrap, FE_BLINN, ARG_COSINE, false, $body)
            }
            (Kind::BlinnCosine, true) => arm!($fe, $arg, $wrap, FE_BLINN, ARG_COSINE, true, $body),
            (Kind::PhongAngle, false) => arm!($fe, $arg, $wrap, FE_PHONG, ARG_ANGLE, false, $body),
            (Kind::PhongAngle, true) => arm!($fe, $arg, $wrap, FE_PHONG, ARG_ANGLE, true, $body),
            (Kind::PhongCosine, false) => {
                arm!($fe, $arg, $wrap, FE_PHONG, ARG_COSINE, false, $body)
            }
            (Kind::PhongCosine, true) => arm!($fe, $arg, $wrap, FE_PHONG, ARG_COSINE, true, $body),
            (Kind::Core, false) => arm!($fe, $arg, $wrap, FE_NONE, ARG_CORE, false, $body),
            (Kind::Core, true) => arm!($fe, $arg, $wrap, FE_NONE, ARG_CORE, true, $body),
        }
    };
}

/// The stages of a kernel, in order, and their number: `Design::stages` as a constant.
const fn stage_list(fe: u8, arg: u8) -> ([StageKind; MAX_DEPTH], usize) {
    use StageKind::*;
    let mut s = [Fetch; MAX_DEPTH];
    let mut n = 0;
    if arg != ARG_CORE {
        if fe == FE_PHONG {
            s[0] = DotLn;
            s[1] = Reflect;
            s[2] = DotVr;
            n = 3;
        } else {
            s[0] = Dot;
            n = 1;
        }
    }
    if arg == ARG_ANGLE {
        s[n] = AngleRoot;
        s[n + 1] = AngleX;
        n += 2;
    } else if arg == ARG_COSINE {
        s[n] = CosineT;
        n += 1;
    } else {
        s[n] = Fetch;
        n += 1;
    }
    s[n] = Horner1;
    s[n + 1] = Horner2;
    (s, n + 2)
}

/// The fast bit-true model of one design.
#[derive(Clone, Debug)]
pub struct Fast {
    kind: Kind,
    wrap: bool,
    // front end
    dot: Rq,
    reflect: Rq,
    fd: u32,
    one_d: i64,
    // angle unit
    rad_shift: u32,
    sqrt_nearest: bool,
    k1_sh: i64,
    k2: i64,
    p: Rq,
    q: Rq,
    one_q: i64,
    x_angle: Rq,
    // cosine unit
    x_cos: Rq,
    // Horner and clamp
    t: Rq,
    y: Rq,
    out_max: i64,
    /// `rom[0]` and `rom[n_max + 1]` are the zero word.
    rom: Vec<Word>,
    /// The same words field by field, for the lane kernel's gathers.
    soa: RomSoa,
    n_cap: u32,
    n_max: u32,
    /// The CPU runs the AVX-512 lane kernel.
    lanes: bool,
}

/// The ROM as one array per field (`i64`, the lane kernel's element type).
#[derive(Clone, Debug, Default)]
struct RomSoa {
    a: Vec<i64>,
    b_sh: Vec<i64>,
    c_sh: Vec<i64>,
    x_cut: Vec<i64>,
    e: Vec<i64>,
}

/// Samples per step of the lane kernel (one AVX-512 register of `i64`).
const LANES: usize = 8;

/// Whether this CPU has what the lane kernel is compiled for.
fn has_avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512dq")
            && std::arch::is_x86_feature_detected!("avx512vl")
            && std::arch::is_x86_feature_detected!("avx512bw")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

impl Fast {
    /// Compiles `d` into the fast model.
    pub fn new(d: &Design) -> Fast {
        let f = &d.fmt;
        let r = &d.cfg.rounding;
        let kind = match (d.cfg.arg, d.cfg.model) {
            (ArgMode::Core, _) => Kind::Core,
            (ArgMode::Angle, FrontEnd::Blinn) => Kind::BlinnAngle,
            (ArgMode::Cosine, FrontEnd::Blinn) => Kind::BlinnCosine,
            (ArgMode::Angle, FrontEnd::Phong) => Kind::PhongAngle,
            (ArgMode::Cosine, FrontEnd::Phong) => Kind::PhongCosine,
        };
        let fd = f.d.frac_bits;
        let a = &d.angle;
        let fs = a.s.frac_bits;
        let fk = a.k.frac_bits;
        let fq = a.q.frac_bits;
        let fx = f.x.frac_bits;
        let fc = f.ab.frac_bits;
        let mut rom = Vec::with_capacity(d.rom.words.len() + 2);
        rom.push(Word::default());
        for w in &d.rom.words {
            rom.push(Word {
                b_sh: w.b << fx,
                c_sh: w.c << fx,
                a: i32::try_from(w.a).expect("w_coef <= 26 bits"),
                x_cut: i32::try_from(w.x_cut).expect("w_x <= 26 bits"),
                e: w.e,
            });
        }
        rom.push(Word::default());
        let soa = RomSoa {
            a: rom.iter().map(|w| w.a as i64).collect(),
            b_sh: rom.iter().map(|w| w.b_sh).collect(),
            c_sh: rom.iter().map(|w| w.c_sh).collect(),
            x_cut: rom.iter().map(|w| w.x_cut as i64).collect(),
            e: rom.iter().map(|w| w.e as i64).collect(),
        };
        // The angle unit's shifts exist only in angle mode (elsewhere they may not be valid).
        let angle = d.cfg.arg == ArgMode::Angle;
        Fast {
            kind,
            wrap: d.cfg.overflow == Overflow::Wrap,
            dot: Rq::new(2 * f.vin.frac_bits, f.d, r.dot),
            reflect: Rq::new(fd + f.vin.frac_bits, f.vin, r.reflect),
            fd,
            one_d: 1i64 << fd,
            rad_shift: if angle { 2 * fs + 1 - fd } else { 0 },
            sqrt_nearest: r.sqrt != Rounding::Trunc,
            k1_sh: if angle { a.k1 << (fd - 1) } else { 0 },
            k2: a.k2,
            p: Rq::new(fk + fd.max(1) - 1, a.k, r.poly),
            q: Rq::new(fk + fd.max(1) - 1, a.q, r.poly),
            one_q: 1i64 << fq,
            x_angle: Rq::new(fs + fq, a.x, r.x),
            x_cos: Rq::new(fd, f.x, r.x),
            t: Rq::new(fc + fx, f.t, r.t),
            y: Rq::new(fc + fx, f.y, r.out),
            out_max: (1i64 << d.w.w_out) - 1,
            n_cap: d.cfg.n_max + 1,
            n_max: d.cfg.n_max,
            rom,
            soa,
            lanes: has_avx512(),
        }
    }

    /// The same model without the AVX-512 lane kernel (the scalar kernel everywhere), to
    /// compare the two.
    pub fn scalar_only(mut self) -> Fast {
        self.lanes = false;
        self
    }

    /// Whether `eval_codes` runs the AVX-512 lane kernel on this CPU.
    pub fn uses_lanes(&self) -> bool {
        self.lanes
    }

    /// Number of ROM words (`n_max`).
    pub fn n_max(&self) -> u32 {
        self.n_max
    }

    /// Whether the Horner variable is `x_cut - x` (cosine mode).
    fn reflected(&self) -> bool {
        matches!(self.kind, Kind::BlinnCosine | Kind::PhongCosine)
    }

    fn events(&self, ev: u32) -> Events {
        if self.wrap {
            Events {
                saturations: 0,
                wraps: ev,
            }
        } else {
            Events {
                saturations: ev,
                wraps: 0,
            }
        }
    }

    // ---- the blocks, in pipeline order ------------------------------------------------

    #[inline(always)]
    fn dot3<const WRAP: bool>(&self, a: &[i64; 3], b: &[i64; 3], ev: &mut u32) -> i64 {
        self.dot
            .q::<WRAP>(a[0] * b[0] + a[1] * b[1] + a[2] * b[2], ev)
    }

    #[inline(always)]
    fn mirror<const WRAP: bool>(
        &self,
        ln: i64,
        n: &[i64; 3],
        l: &[i64; 3],
        ev: &mut u32,
    ) -> [i64; 3] {
        let fd = self.fd;
        [0, 1, 2].map(|i| {
            self.reflect
                .q::<WRAP>(((ln * n[i]) << 1) - (l[i] << fd), ev)
        })
    }

    /// Angle unit stage 1: `(s, q)`.
    #[inline(always)]
    fn angle_root<const WRAP: bool>(&self, d: i64, flags: &mut u8, ev: &mut u32) -> (i64, i64) {
        let one = self.one_d;
        *flags |= if d <= 0 { flag::BACK } else { 0 } | if d > one { flag::D_CLAMPED } else { 0 };
        let u = one - d.clamp(0, one);
        let rad = (u as u64) << self.rad_shift;
        debug_assert!(rad < 1 << 52);
        let r = (rad as f64).sqrt() as u64;
        let s = (r + (self.sqrt_nearest && rad - r * r > r) as u64) as i64;
        let p = self.p.q::<WRAP>(self.k1_sh + self.k2 * u, ev);
        let q = self.q.q::<WRAP>(p * u, ev);
        (s, q)
    }

    /// Angle unit stage 2: `x = s (1 + q)`.
    #[inline(always)]
    fn angle_x<const WRAP: bool>(&self, s: i64, q: i64, ev: &mut u32) -> i64 {
        self.x_angle.q::<WRAP>(s * (self.one_q + q), ev)
    }

    /// Cosine unit: `t = 1 - d`.
    #[inline(always)]
    fn cosine_t<const WRAP: bool>(&self, d: i64, flags: &mut u8, ev: &mut u32) -> i64 {
        let one = self.one_d;
        let back = d <= 0;
        *flags |= if back { flag::BACK } else { 0 } | if d > one { flag::D_CLAMPED } else { 0 };
        let u = if back { 0 } else { one - d.min(one) };
        self.x_cos.q::<WRAP>(u, ev)
    }

    /// ROM address of exponent `n` (the zero word outside `1..=n_max`).
    #[inline(always)]
    fn rom_addr(&self, n: u32, flags: &mut u8) -> usize {
        if n == 0 || n > self.n_max {
            *flags |= flag::N_BAD;
        }
        n.min(self.n_cap) as usize
    }

    /// Horner stage 1: `(x', t)`.
    #[inline(always)]
    fn horner1<const WRAP: bool>(
        &self,
        refl: bool,
        x: i64,
        w: &Word,
        flags: &mut u8,
        ev: &mut u32,
    ) -> (i64, i64) {
        let x_cut = w.x_cut as i64;
        let beyond = x >= x_cut;
        if beyond {
            *flags |= flag::BEYOND;
        }
        let u = if refl { x_cut - x } else { x };
        let xs = if beyond { 0 } else { u << w.e };
        let t = self.t.q::<WRAP>(w.a as i64 * xs + w.b_sh, ev);
        (xs, t)
    }

    /// Horner stage 2 and the clamp: the output code.
    #[inline(always)]
    fn horner2<const WRAP: bool>(&self, xs: i64, t: i64, w: &Word, flags: u8, ev: &mut u32) -> i64 {
        let y = self.y.q::<WRAP>(t * xs + w.c_sh, ev);
        if flags & (flag::BACK | flag::BEYOND) != 0 {
            0
        } else {
            y.clamp(0, self.out_max)
        }
    }

    /// The whole path, monomorphised.
    #[inline(always)]
    fn kernel<const FE: u8, const ARG: u8, const WRAP: bool>(&self, inp: &Input) -> (i64, u32, u8) {
        let mut ev = 0u32;
        let mut flags = 0u8;
        let x = if ARG == ARG_CORE {
            inp.x
        } else {
            let d = if FE == FE_PHONG {
                let ln = self.dot3::<WRAP>(&inp.v[1], &inp.v[0], &mut ev);
                let r = self.mirror::<WRAP>(ln, &inp.v[0], &inp.v[1], &mut ev);
                self.dot3::<WRAP>(&inp.v[2], &r, &mut ev)
            } else {
                self.dot3::<WRAP>(&inp.v[0], &inp.v[1], &mut ev)
            };
            if ARG == ARG_ANGLE {
                let (s, q) = self.angle_root::<WRAP>(d, &mut flags, &mut ev);
                self.angle_x::<WRAP>(s, q, &mut ev)
            } else {
                self.cosine_t::<WRAP>(d, &mut flags, &mut ev)
            }
        };
        let w = &self.rom[self.rom_addr(inp.n, &mut flags)];
        let (xs, t) = self.horner1::<WRAP>(ARG == ARG_COSINE, x, w, &mut flags, &mut ev);
        let out = self.horner2::<WRAP>(xs, t, w, flags, &mut ev);
        (out, ev, flags)
    }

    /// The Horner stages alone, monomorphised (argument code `x` straight in).
    #[inline(always)]
    fn horner_kernel<const WRAP: bool>(&self, refl: bool, x: i64, n: u32) -> (i64, u32, u8) {
        let mut ev = 0u32;
        let mut flags = 0u8;
        let w = &self.rom[self.rom_addr(n, &mut flags)];
        let (xs, t) = self.horner1::<WRAP>(refl, x, w, &mut flags, &mut ev);
        let out = self.horner2::<WRAP>(xs, t, w, flags, &mut ev);
        (out, ev, flags)
    }

    // ---- entry points ---------------------------------------------------------------

    /// One input through the whole datapath: `Design::eval(input)`'s `out`, `events`, `flags`.
    pub fn eval(&self, inp: &Input) -> FastOut {
        let (out, ev, flags) = dispatch!(self, |FE, ARG, WRAP| self.kernel::<FE, ARG, WRAP>(inp));
        FastOut {
            out,
            events: self.events(ev),
            flags,
        }
    }

    /// Output codes of a batch (the kernel is chosen once per batch).
    pub fn eval_codes(&self, inputs: &[Input], out: &mut [u16]) {
        assert_eq!(inputs.len(), out.len());
        dispatch!(self, |FE, ARG, WRAP| {
            let mut done = 0;
            #[cfg(target_arch = "x86_64")]
            if self.lanes {
                done = inputs.len() / LANES * LANES;
                // SAFETY: `lanes` is set only when the CPU has the features the function is
                // compiled for (`has_avx512`).
                unsafe {
                    self.codes_avx512::<FE, ARG, WRAP>(&inputs[..done], &mut out[..done]);
                }
            }
            for (i, o) in inputs[done..].iter().zip(out[done..].iter_mut()) {
                *o = self.kernel::<FE, ARG, WRAP>(i).0 as u16;
            }
        })
    }

    /// The lane kernel: [`LANES`] samples per step in AVX-512 registers (`inputs.len()` a
    /// multiple of [`LANES`]); see [`avx512`].
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512bw")]
    fn codes_avx512<const FE: u8, const ARG: u8, const WRAP: bool>(
        &self,
        inputs: &[Input],
        out: &mut [u16],
    ) {
        avx512::codes::<FE, ARG, WRAP>(self, inputs, out)
    }

    /// Codes, events and flags of a batch.
    pub fn eval_batch(&self, inputs: &[Input], out: &mut [FastOut]) {
        assert_eq!(inputs.len(), out.len());
        let wrap = self.wrap;
        dispatch!(self, |FE, ARG, WRAP| {
            for (i, o) in inputs.iter().zip(out.iter_mut()) {
                let (code, ev, flags) = self.kernel::<FE, ARG, WRAP>(i);
                *o = FastOut {
                    out: code,
                    events: if wrap {
                        Events {
                            saturations: 0,
                            wraps: ev,
                        }
                    } else {
                        Events {
                            saturations: ev,
                            wraps: 0,
                        }
                    },
                    flags,
                };
            }
        })
    }

    /// The Horner stages and the clamp alone, for argument code `x` (what `core` mode's port
    /// feeds them; in the vector modes, what the argument unit feeds them):
    /// `verify::horner_out(design, x, n)`.
    pub fn horner(&self, x: i64, n: u32) -> FastOut {
        let (out, ev, flags) = match (self.reflected(), self.wrap) {
            (false, false) => self.horner_kernel::<false>(false, x, n),
            (false, true) => self.horner_kernel::<true>(false, x, n),
            (true, false) => self.horner_kernel::<false>(true, x, n),
            (true, true) => self.horner_kernel::<true>(true, x, n),
        };
        FastOut {
            out,
            events: self.events(ev),
            flags,
        }
    }

    /// Output codes for the argument codes `x0, x0 + 1, ...` (one per slot of `out`) at
    /// exponent `n`; returns the overflow events met.
    pub fn horner_codes(&self, n: u32, x0: i64, out: &mut [u16]) -> Events {
        fn run<const R: bool, const W: bool>(f: &Fast, n: u32, x0: i64, out: &mut [u16]) -> u32 {
            let mut ev = 0;
            for (i, o) in out.iter_mut().enumerate() {
                let (code, e, _) = f.horner_kernel::<W>(R, x0 + i as i64, n);
                *o = code as u16;
                ev += e;
            }
            ev
        }
        let ev = match (self.reflected(), self.wrap) {
            (false, false) => run::<false, false>(self, n, x0, out),
            (false, true) => run::<false, true>(self, n, x0, out),
            (true, false) => run::<true, false>(self, n, x0, out),
            (true, true) => run::<true, true>(self, n, x0, out),
        };
        self.events(ev)
    }

    /// The argument unit alone (angle or cosine mode): `d` code in, `(x code, flags)` out.
    /// In core mode the argument is the port itself and `d` is returned unchanged.
    pub fn argument(&self, d: i64) -> (i64, u8) {
        let mut ev = 0;
        let mut flags = 0;
        let x = match (self.kind, self.wrap) {
            (Kind::Core, _) => d,
            (Kind::BlinnAngle | Kind::PhongAngle, false) => {
                let (s, q) = self.angle_root::<false>(d, &mut flags, &mut ev);
                self.angle_x::<false>(s, q, &mut ev)
            }
            (Kind::BlinnAngle | Kind::PhongAngle, true) => {
                let (s, q) = self.angle_root::<true>(d, &mut flags, &mut ev);
                self.angle_x::<true>(s, q, &mut ev)
            }
            (_, false) => self.cosine_t::<false>(d, &mut flags, &mut ev),
            (_, true) => self.cosine_t::<true>(d, &mut flags, &mut ev),
        };
        (x, flags)
    }
}

// ---------------------------------------------------------------------------------------
// The fast cycle-accurate model.

/// A pipeline register of [`FastPipe`]: what the stages after it need, in a few slots.
///
/// | after stage | `v` | `p0` | `p1` | `p2` |
/// |---|---|---|---|---|
/// | dot | inputs | d | | |
/// | dot_ln | inputs | ln | | |
/// | reflect | `v[1]` = R | | | |
/// | dot_vr | | d | | |
/// | angle_root | | s | q | |
/// | angle_x, cosine_t, fetch | | x | ROM address | |
/// | horner1 | | x' | ROM address | t |
/// | horner2 | | out | | |
///
/// Holding the ROM address instead of the word read at it is the same register contents
/// (the word is a function of the address), in fewer bytes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Reg {
    pub v: [[i64; 3]; 3],
    pub n: u32,
    pub flags: u8,
    pub p0: i64,
    pub p1: i64,
    pub p2: i64,
}

impl Reg {
    /// The input port values as the register before stage 0 sees them.
    pub fn from_input(i: &Input) -> Reg {
        Reg {
            v: i.v,
            n: i.n,
            flags: 0,
            p0: i.x,
            p1: 0,
            p2: 0,
        }
    }
}

/// The output ports of a [`FastPipe`] cycle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PipeOut {
    pub in_ready: bool,
    pub out_valid: bool,
    /// The last register's output code (stale unless `out_valid`, as the RTL's register is).
    pub out: i64,
}

/// Largest pipeline depth of any configuration (phong, angle).
const MAX_DEPTH: usize = 7;

/// The cycle-accurate model with the fast stage functions: the stage boundaries of
/// `Design::stages`, one [`Reg`] per stage, the valid bits in a mask. One [`FastPipe::step`]
/// is one clock, with the semantics of `clock::Pipeline::step` (outputs from the registers,
/// then the edge: synchronous reset clears the valid bits, `ce = 0` holds everything, a
/// register loads only when its incoming valid bit is set, `in_ready` is low while an
/// accepted token is younger than the initiation interval). Resource conflicts are not
/// counted: the reference pipeline checks those.
#[derive(Clone, Debug)]
pub struct FastPipe {
    fast: Fast,
    depth: usize,
    regs: [Reg; MAX_DEPTH],
    valid: u32,
    /// Valid bits that hold `in_ready` low: the first `ii - 1` registers.
    busy_mask: u32,
    pub cycle: u64,
}

/// Traffic of [`FastPipe::drive`]: `cycle::Traffic`'s shape (stalls, bubbles, resets).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveTraffic {
    pub p_ce: f64,
    pub p_valid: f64,
    pub reset_cycles: u64,
    pub mid_reset_at: Option<u64>,
    pub seed: u64,
}

/// What [`FastPipe::drive`] saw.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DriveStats {
    pub cycles: u64,
    pub accepted: u64,
    pub compared: u64,
    pub mismatches: u64,
    pub flushed: u64,
    /// Expected outputs still in flight at the end.
    pub in_flight: u64,
}

impl FastPipe {
    pub fn new(d: &Design) -> FastPipe {
        let depth = d.stages.len();
        let fast = Fast::new(d);
        let (list, n) = dispatch!(fast, |FE, ARG, WRAP| stage_list(FE, ARG));
        assert_eq!(&list[..n], &d.stages[..], "stage list of the fast kernel");
        let ii = initiation_interval(&d);
        FastPipe {
            fast,
            depth,
            regs: [Reg::default(); MAX_DEPTH],
            valid: 0,
            busy_mask: (1u32 << (ii - 1)) - 1,
            cycle: 0,
        }
    }

    pub fn latency(&self) -> usize {
        self.depth
    }

    /// `in_ready` during the current cycle.
    #[inline]
    pub fn in_ready(&self) -> bool {
        self.valid & self.busy_mask == 0
    }

    /// The outputs during the current cycle.
    #[inline]
    pub fn outputs(&self) -> PipeOut {
        let last = self.depth - 1;
        PipeOut {
            in_ready: self.in_ready(),
            out_valid: self.valid >> last & 1 == 1,
            out: self.regs[last].p0,
        }
    }

    /// Register `i` and its valid bit.
    pub fn register(&self, i: usize) -> (&Reg, bool) {
        (&self.regs[i], self.valid >> i & 1 == 1)
    }

    /// One clock cycle; returns the outputs seen during it.
    pub fn step(&mut self, reset: bool, ce: bool, in_valid: bool, input: &Input) -> PipeOut {
        dispatch!(self.fast, |FE, ARG, WRAP| self
            .step_mono::<FE, ARG, WRAP>(reset, ce, in_valid, input))
    }

    /// Drives the pipeline for `cycles` cycles as `cycle::Driver` does, from memory: the
    /// source offers `samples` in order (round and round) with bubbles and holds each until
    /// it is taken, the data ports carry `garbage` codes while `in_valid` is low, and every
    /// output taken (`out_valid` and `ce`) is compared with `expected` (the bit-true codes
    /// of `samples`) through a FIFO that a reset flushes.
    pub fn drive(
        &mut self,
        samples: &[Input],
        expected: &[u16],
        garbage: &[Input],
        traffic: &DriveTraffic,
        cycles: u64,
    ) -> DriveStats {
        assert!(!samples.is_empty() && samples.len() == expected.len() && !garbage.is_empty());
        dispatch!(self.fast, |FE, ARG, WRAP| self.drive_mono::<FE, ARG, WRAP>(
            samples, expected, garbage, traffic, cycles
        ))
    }

    #[inline(always)]
    fn drive_mono<const FE: u8, const ARG: u8, const WRAP: bool>(
        &mut self,
        samples: &[Input],
        expected: &[u16],
        garbage: &[Input],
        t: &DriveTraffic,
        cycles: u64,
    ) -> DriveStats {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(t.seed ^ 0x7261_6666_6963);
        let thr = |p: f64| (p.clamp(0.0, 1.0) * 4_294_967_296.0) as u64;
        let (ce_thr, valid_thr) = (thr(t.p_ce), thr(t.p_valid));
        let (mid, mid_end) = match t.mid_reset_at {
            Some(m) => (m, m + 2),
            None => (u64::MAX, u64::MAX),
        };
        // In flight: at most one per register plus the one taken this cycle.
        const FIFO: usize = 16;
        let mut fifo = [0u16; FIFO];
        let (mut head, mut len) = (0usize, 0usize);
        let mut st = DriveStats::default();
        let mut pending: Option<usize> = None;
        let mut next = 0usize;
        for _ in 0..cycles {
            let r = rng.next_u64();
            if pending.is_none() && (r >> 32) < valid_thr {
                pending = Some(next);
                next += 1;
                if next == samples.len() {
                    next = 0;
                }
            }
            let c = self.cycle;
            let reset = c < t.reset_cycles || (c >= mid && c < mid_end);
            let ce = (r & 0xffff_ffff) < ce_thr;
            let input = match pending {
                Some(i) => &samples[i],
                None => &garbage[c as usize % garbage.len()],
            };
            let accepted = !reset && ce && pending.is_some() && self.in_ready();
            let o = self.step_mono::<FE, ARG, WRAP>(reset, ce, pending.is_some(), input);
            if o.out_valid && ce {
                st.compared += 1;
                if len == 0 || fifo[head] as i64 != o.out {
                    st.mismatches += 1;
                }
                if len > 0 {
                    head = (head + 1) % FIFO;
                    len -= 1;
                }
            }
            if reset {
                st.flushed += len as u64;
                len = 0;
            }
            if accepted {
                let i = pending.take().expect("in_valid");
                fifo[(head + len) % FIFO] = expected[i];
                len += 1;
                st.accepted += 1;
            }
        }
        st.cycles = cycles;
        st.in_flight = len as u64;
        st
    }

    #[inline(always)]
    fn step_mono<const FE: u8, const ARG: u8, const WRAP: bool>(
        &mut self,
        reset: bool,
        ce: bool,
        in_valid: bool,
        input: &Input,
    ) -> PipeOut {
        let (stages, depth) = const { stage_list(FE, ARG) };
        let out = self.outputs();
        self.cycle += 1;
        if reset {
            self.valid = 0;
            return out;
        }
        if !ce {
            return out;
        }
        // From the last stage back, so each reads its predecessor's old value.
        for i in (1..depth).rev() {
            if self.valid >> (i - 1) & 1 == 1 {
                let prev = self.regs[i - 1];
                self.regs[i] = self.stage::<ARG, WRAP>(stages[i], &prev);
            }
        }
        let take = in_valid && out.in_ready;
        if take {
            self.regs[0] = self.stage::<ARG, WRAP>(stages[0], &Reg::from_input(input));
        }
        self.valid = ((self.valid << 1) | take as u32) & ((1u32 << depth) - 1);
        out
    }

    /// One stage's logic on the compact register (see [`Reg`] for the slots). Overflow
    /// events are not kept: the ports do not show them.
    #[inline(always)]
    fn stage<const ARG: u8, const WRAP: bool>(&self, kind: StageKind, r: &Reg) -> Reg {
        let f = &self.fast;
        let mut o = *r;
        let mut ev = 0u32;
        match kind {
            StageKind::Dot => o.p0 = f.dot3::<WRAP>(&r.v[0], &r.v[1], &mut ev),
            StageKind::DotLn => o.p0 = f.dot3::<WRAP>(&r.v[1], &r.v[0], &mut ev),
            StageKind::Reflect => o.v[1] = f.mirror::<WRAP>(r.p0, &r.v[0], &r.v[1], &mut ev),
            StageKind::DotVr => o.p0 = f.dot3::<WRAP>(&r.v[2], &r.v[1], &mut ev),
            StageKind::AngleRoot => {
                let (s, q) = f.angle_root::<WRAP>(r.p0, &mut o.flags, &mut ev);
                o.p0 = s;
                o.p1 = q;
            }
            StageKind::AngleX => {
                o.p0 = f.angle_x::<WRAP>(r.p0, r.p1, &mut ev);
                o.p1 = f.rom_addr(r.n, &mut o.flags) as i64;
            }
            StageKind::CosineT => {
                o.p0 = f.cosine_t::<WRAP>(r.p0, &mut o.flags, &mut ev);
                o.p1 = f.rom_addr(r.n, &mut o.flags) as i64;
            }
            StageKind::Fetch => o.p1 = f.rom_addr(r.n, &mut o.flags) as i64,
            StageKind::Horner1 => {
                let w = &f.rom[r.p1 as usize];
                let (xs, t) = f.horner1::<WRAP>(ARG == ARG_COSINE, r.p0, w, &mut o.flags, &mut ev);
                o.p0 = xs;
                o.p2 = t;
            }
            StageKind::Horner2 => {
                let w = &f.rom[r.p1 as usize];
                o.p0 = f.horner2::<WRAP>(r.p0, r.p2, w, r.flags, &mut ev);
            }
        }
        o
    }
}

/// The lane kernel in AVX-512 intrinsics: the arithmetic of [`Fast::kernel`] on eight
/// samples at once, codes only (no events, no flags). Inputs and ROM words are gathered
/// from memory; every requantisation is the same shift-bias-shift and range fit as
/// [`Rq::q`], with the same (uniform) shift counts; comparisons become lane masks.
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::{ARG_ANGLE, ARG_CORE, ARG_COSINE, FE_PHONG, Fast, Input, LANES, Rq};
    use std::arch::x86_64::*;

    type V = __m512i;

    /// An `Rq` with its constants in registers.
    #[derive(Clone, Copy)]
    struct Q {
        l: __m128i,
        s: __m128i,
        ws: __m128i,
        bias: V,
        odd: V,
        min: V,
        max: V,
        signed: bool,
    }

    #[inline(always)]
    unsafe fn splat(v: i64) -> V {
        unsafe { _mm512_set1_epi64(v) }
    }

    #[inline(always)]
    unsafe fn q(r: &Rq) -> Q {
        unsafe {
            Q {
                l: _mm_set_epi64x(0, r.l as i64),
                s: _mm_set_epi64x(0, r.s as i64),
                ws: _mm_set_epi64x(0, r.ws as i64),
                bias: splat(r.bias),
                odd: splat(r.odd),
                min: splat(r.min),
                max: splat(r.max),
                signed: r.signed,
            }
        }
    }

    impl Q {
        #[inline(always)]
        unsafe fn apply<const WRAP: bool>(&self, raw: V) -> V {
            unsafe {
                let kept = _mm512_and_si512(_mm512_sra_epi64(raw, self.s), self.odd);
                let v = _mm512_add_epi64(_mm512_sll_epi64(raw, self.l), self.bias);
                let v = _mm512_sra_epi64(_mm512_add_epi64(v, kept), self.s);
                if WRAP {
                    let up = _mm512_sll_epi64(v, self.ws);
                    if self.signed {
                        _mm512_sra_epi64(up, self.ws)
                    } else {
                        _mm512_srl_epi64(up, self.ws)
                    }
                } else {
                    _mm512_min_epi64(_mm512_max_epi64(v, self.min), self.max)
                }
            }
        }
    }

    /// Lane offsets of consecutive `Input`s, in `i64` units.
    #[inline(always)]
    unsafe fn strides() -> V {
        const STRIDE: i64 = (std::mem::size_of::<Input>() / 8) as i64;
        unsafe {
            _mm512_setr_epi64(
                0,
                STRIDE,
                2 * STRIDE,
                3 * STRIDE,
                4 * STRIDE,
                5 * STRIDE,
                6 * STRIDE,
                7 * STRIDE,
            )
        }
    }

    /// The `i64` field at `field` of eight consecutive inputs.
    #[inline(always)]
    unsafe fn gather(field: *const i64, lanes: V) -> V {
        unsafe { _mm512_i64gather_epi64::<8>(lanes, field) }
    }

    #[inline(always)]
    unsafe fn mul(a: V, b: V) -> V {
        unsafe { _mm512_mullo_epi64(a, b) }
    }

    #[inline(always)]
    unsafe fn add(a: V, b: V) -> V {
        unsafe { _mm512_add_epi64(a, b) }
    }

    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512bw")]
    pub(super) fn codes<const FE: u8, const ARG: u8, const WRAP: bool>(
        f: &Fast,
        inputs: &[Input],
        out: &mut [u16],
    ) {
        debug_assert_eq!(inputs.len() % LANES, 0);
        const _: () = assert!(std::mem::size_of::<Input>().is_multiple_of(8));
        // SAFETY: every gather reads a field of one of the eight `Input`s of the chunk (lane
        // offsets are whole `Input`s from the chunk's first) or a ROM word at an index
        // clamped to n_cap, the last word; the target features are the function's own.
        unsafe {
            let lanes = strides();
            let (qdot, qref, qp, qq, qxa, qxc, qt, qy) = (
                q(&f.dot),
                q(&f.reflect),
                q(&f.p),
                q(&f.q),
                q(&f.x_angle),
                q(&f.x_cos),
                q(&f.t),
                q(&f.y),
            );
            let zero = _mm512_setzero_si512();
            let one = splat(f.one_d);
            let n_cap = _mm512_set1_epi64(f.n_cap as i64);
            let fd = _mm_set_epi64x(0, f.fd as i64);
            let rad_shift = _mm_set_epi64x(0, f.rad_shift as i64);
            let one_shl = _mm_set_epi64x(0, 1);
            let (k1, k2, one_q) = (splat(f.k1_sh), splat(f.k2), splat(f.one_q));
            let nearest = f.sqrt_nearest;
            let out_max = splat(f.out_max);
            let rom = &f.soa;
            for (chunk, o) in inputs.chunks_exact(LANES).zip(out.chunks_exact_mut(LANES)) {
                let base = chunk.as_ptr();
                let comp = |k: usize, c: usize| gather(&(*base).v[k][c], lanes);
                let mut back = 0u8;
                let x = if ARG == ARG_CORE {
                    gather(&(*base).x, lanes)
                } else {
                    let dot = |a: [V; 3], b: [V; 3]| {
                        let full = add(add(mul(a[0], b[0]), mul(a[1], b[1])), mul(a[2], b[2]));
                        qdot.apply::<WRAP>(full)
                    };
                    let n = [comp(0, 0), comp(0, 1), comp(0, 2)];
                    let l = [comp(1, 0), comp(1, 1), comp(1, 2)];
                    let d = if FE == FE_PHONG {
                        let ln = dot(l, n);
                        let r = [0, 1, 2].map(|i| {
                            let two_ln_n = _mm512_sll_epi64(mul(ln, n[i]), one_shl);
                            qref.apply::<WRAP>(_mm512_sub_epi64(
                                two_ln_n,
                                _mm512_sll_epi64(l[i], fd),
                            ))
                        });
                        dot([comp(2, 0), comp(2, 1), comp(2, 2)], r)
                    } else {
                        dot(n, l)
                    };
                    back = _mm512_cmple_epi64_mask(d, zero);
                    if ARG == ARG_ANGLE {
                        let u =
                            _mm512_sub_epi64(one, _mm512_min_epi64(_mm512_max_epi64(d, zero), one));
                        let rad = _mm512_sll_epi64(u, rad_shift);
                        let r = _mm512_cvttpd_epi64(_mm512_sqrt_pd(_mm512_cvtepi64_pd(rad)));
                        let s = if nearest {
                            let rem = _mm512_sub_epi64(rad, mul(r, r));
                            let up = _mm512_cmpgt_epi64_mask(rem, r);
                            _mm512_mask_add_epi64(r, up, r, splat(1))
                        } else {
                            r
                        };
                        let p = qp.apply::<WRAP>(add(k1, mul(k2, u)));
                        let qv = qq.apply::<WRAP>(mul(p, u));
                        qxa.apply::<WRAP>(mul(s, add(one_q, qv)))
                    } else {
                        debug_assert_eq!(ARG, ARG_COSINE);
                        let u = _mm512_maskz_sub_epi64(!back, one, _mm512_min_epi64(d, one));
                        qxc.apply::<WRAP>(u)
                    }
                };
                // 32-bit gathers (lane offsets in u32 units): n and nothing beside it.
                let n = _mm512_cvtepu32_epi64(_mm512_i64gather_epi32::<4>(
                    _mm512_slli_epi64::<1>(lanes),
                    &(*base).n as *const u32 as *const i32,
                ));
                let idx = _mm512_min_epi64(n, n_cap);
                let word = |field: &[i64]| _mm512_i64gather_epi64::<8>(idx, field.as_ptr());
                let x_cut = word(&rom.x_cut);
                let beyond = _mm512_cmpge_epi64_mask(x, x_cut);
                let u = if ARG == ARG_COSINE {
                    _mm512_sub_epi64(x_cut, x)
                } else {
                    x
                };
                let xs = _mm512_maskz_sllv_epi64(!beyond, u, word(&rom.e));
                let t = qt.apply::<WRAP>(add(mul(word(&rom.a), xs), word(&rom.b_sh)));
                let y = qy.apply::<WRAP>(add(mul(t, xs), word(&rom.c_sh)));
                let code = _mm512_maskz_mov_epi64(
                    !(back | beyond),
                    _mm512_min_epi64(_mm512_max_epi64(y, zero), out_max),
                );
                _mm_storeu_si128(o.as_mut_ptr() as *mut __m128i, _mm512_cvtepi64_epi16(code));
            }
        }
    }
}
