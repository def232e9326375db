//! The instruction sets the batch path of [`super::Fast`] is compiled for, and the run-time
//! choice among them. The blocks exist once, generic over `hw::lane::Lane`; each kernel is
//! the same `Fast::codes_batch` compiled again inside a function with other target features:
//!
//! ```text
//!   Fast::codes_batch::<L, FE, ARG>   (one source)
//!     |-- Scalar   L = i64 one sample at a time, no extra features (every CPU, ARM too)
//!     |-- Avx2     L = avx2::V (two __m256i) inside #[target_feature(enable = "avx2")]
//!     |-- Avx512   L = avx512::V (one __m512i) inside
//!                  #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512bw")]
//! ```
//!
//! `auto` picks the widest the CPU has; forcing one the CPU lacks is refused (the feature
//! functions must never run there), so a `Fast` only ever holds a kernel that may run.

use std::fmt;

/// A kernel, or `Auto` (the widest this CPU has) as a request.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kernel {
    #[default]
    Auto,
    Scalar,
    Avx2,
    Avx512,
}

impl Kernel {
    /// The concrete kernels, narrowest first.
    pub const CONCRETE: [Kernel; 3] = [Kernel::Scalar, Kernel::Avx2, Kernel::Avx512];

    pub const fn name(&self) -> &'static str {
        match self {
            Kernel::Auto => "auto",
            Kernel::Scalar => "scalar",
            Kernel::Avx2 => "avx2",
            Kernel::Avx512 => "avx512",
        }
    }

    /// Whether this CPU can run the kernel (`Auto` always can).
    pub fn available(&self) -> bool {
        match self {
            Kernel::Auto | Kernel::Scalar => true,
            Kernel::Avx2 => has_avx2(),
            Kernel::Avx512 => has_avx512(),
        }
    }

    /// The widest kernel this CPU has, which is also the fastest measured: on this crate's
    /// Zen 5 machine the AVX-512 kernel once ran at half the AVX2 kernel's rate (92 against
    /// 176 M samples/s, paper unit) because each `vpgatherqq zmm` costs about 17 cycles
    /// there; with the lanes' loads and table reads made of plain loads and permutes
    /// (`hw::lane::avx512`) it runs at 1.6x (paper) and 2.1x (explog) the AVX2 kernel's
    /// on-CPU rate (docs/results.md, "Issue 26, fourth look"), so the widest is the choice
    /// again. No run-time measurement here: it would make `Fast::new` slower and its
    /// choice depend on the load; `bench` reports every kernel beside `auto`'s.
    pub fn detect() -> Kernel {
        if has_avx512() {
            Kernel::Avx512
        } else if has_avx2() {
            Kernel::Avx2
        } else {
            Kernel::Scalar
        }
    }

    /// The concrete kernel a request runs: `Auto` resolved, a forced kernel checked against
    /// the CPU (the error says which feature is missing).
    pub fn resolve(self) -> Result<Kernel, String> {
        match self {
            Kernel::Auto => Ok(Kernel::detect()),
            k if k.available() => Ok(k),
            Kernel::Avx2 => Err("--kernel avx2: this CPU has no AVX2".into()),
            _ => Err("--kernel avx512: this CPU lacks AVX-512 (F, DQ, VL and BW needed)".into()),
        }
    }
}

impl fmt::Display for Kernel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Kernel {
    type Err = String;
    fn from_str(s: &str) -> Result<Kernel, String> {
        match s {
            "auto" => Ok(Kernel::Auto),
            "scalar" => Ok(Kernel::Scalar),
            "avx2" => Ok(Kernel::Avx2),
            "avx512" => Ok(Kernel::Avx512),
            _ => Err(format!(
                "unknown kernel `{s}` (expected one of: auto, scalar, avx2, avx512)"
            )),
        }
    }
}

/// Whether this CPU has what the AVX2 kernel is compiled for.
pub(super) fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether this CPU has what the AVX-512 kernel is compiled for.
pub(super) fn has_avx512() -> bool {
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

/// Whether every multiply of `d`'s datapath has both operands in the `i32` range for every
/// input of its port formats, so that the 64-bit lanes may multiply by one signed
/// 32 x 32 -> 64 instruction (`hw::lane::avx2::V<true>`, `avx512::V<true>`). Decided once
/// per design from the formats its blocks were compiled from; the operands, block by block:
///
/// ```text
///   dot        vin x vin, vin x R (R in vin); distance: (a - b)^2   reflect   d x vin
///   angle      k2 x u, p x u (p in k), r x r (r = isqrt(u << rad_shift)), s x (1 + q)
///   horner     A x x', t x x' (x' in xs)             cosine    (no multiply)
///   log2, exp2 a x r, t x r (their tables' a and t)  mul_n     L x n (n any port code)
/// ```
///
/// tests/fast.rs runs the kernels on configurations beyond this bound too (where it answers
/// `false`), against the reference.
pub(super) fn products_fit_i32(d: &crate::device::design::Design) -> bool {
    use crate::hw::fixed_point::Format;
    let fits = |f: Format| f.width() <= if f.signed { 32 } else { 31 };
    let bits = |b: u32| b <= 31;
    // The distance form multiplies the differences of two inputs: one bit wider.
    let diff = d.cfg.dot_form == crate::device::config::DotForm::Distance;
    let front = fits(d.fmt.vin) && fits(d.fmt.d) && (!diff || bits(d.fmt.vin.width() + 1));
    match &d.back {
        crate::device::units::Back::Paper(p) => {
            let f = &p.fmt;
            let (fd, fs) = (d.fmt.d.frac_bits, f.s.frac_bits);
            // r <= sqrt(u << rad_shift) < 2^((fd + 1 + rad_shift) / 2 + 1); 1 + q <= 2^(fq + 1).
            let rad_bits = fd + 1 + (2 * fs + 1).saturating_sub(fd);
            let angle = fits(f.u)
                && fits(f.k)
                && fits(f.s)
                && bits(rad_bits / 2 + 1)
                && bits(f.q.frac_bits + 2);
            let horner = fits(f.ab) && fits(f.t) && fits(f.xs);
            front && angle && horner
        }
        crate::device::units::Back::Explog(x) => {
            let table = |l: &crate::device::blocks::seg_table::SegLayout| {
                bits(l.w_a + 1) && fits(l.t) && bits(l.fr + 1)
            };
            front && table(&x.fmt.log) && table(&x.fmt.exp) && fits(x.fmt.l) && bits(d.w_n() + 1)
        }
    }
}
