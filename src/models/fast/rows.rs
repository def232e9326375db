//! The batch path on rows of port codes as another language holds them (a numpy array, a
//! C buffer: `i64` codes, row-major), read straight into the lanes: no `Input` record is
//! built, and the ports' ranges are checked in the lanes beside the arithmetic.
//!
//! ```text
//!   rows (k x P i64)  --load_strided, stride P-->  Ports<L> --path--> codes --> block buffer
//!                         \--lo <= code <= hi, per port, OR-ed over the block--/
//!   a clean block: its codes copied out;  a block with a bad code: again one row at a
//!   time up to the first bad row (its index the error), nothing written past it
//! ```
//!
//! A row holds, in order: `N, H` (blinn) or `N, L, V` (phong), three components each, or
//! the argument `x` (core mode), then the exponent's code: [`Fast::row_ports`] codes, the
//! order of `interop::Model::ports`. The batch has the codes of [`Fast::eval_codes`] on the
//! same inputs (tests/fast.rs).

use super::{ARG_CORE, FE_PHONG, Fast, Kernel, Ports};
use crate::hw::lane::{Batch, LANES, Lane};

/// Rows per block: the codes of a block go to a buffer on the stack and out only once the
/// whole block is known to be in range.
const BLOCK: usize = 16 * LANES;

/// Codes a row of path `(FE, ARG)` holds.
const fn row_len(fe: u8, arg: u8) -> usize {
    if arg == ARG_CORE {
        2
    } else if fe == FE_PHONG {
        10
    } else {
        7
    }
}

/// The inclusive ranges of a row's codes: the vector (or `x`) ports, and `in_exp`.
#[derive(Clone, Copy)]
struct Ranges {
    lo: i64,
    hi: i64,
    n_max: i64,
}

impl<L: Lane> Ports<L> {
    /// The ports of a row (`L = i64`) or of [`LANES`] rows side by side from its `P`
    /// columns, and the lanes where a code lies outside its port's range. Plain loops over
    /// the columns, no closures: a closure here was not inlined into the kernel's target
    /// features and the batch ran at a third of its speed.
    #[inline(always)]
    fn of_row<const P: usize, const ARG: u8>(cols: &[L; P], r: Ranges) -> (Ports<L>, L::Mask) {
        let (lo, hi) = (L::splat(r.lo), L::splat(r.hi));
        let mut bad = L::Mask::default();
        for &v in &cols[..P - 1] {
            bad = bad | v.lt(lo) | v.gt(hi);
        }
        let n = cols[P - 1];
        bad = bad | n.lt(L::splat(0)) | n.gt(L::splat(r.n_max));
        let mut p = Ports::<L> {
            n,
            ..Ports::default()
        };
        if ARG == ARG_CORE {
            p.x = cols[0];
        } else {
            for k in 0..(P - 1) / 3 {
                p.v[k] = [cols[3 * k], cols[3 * k + 1], cols[3 * k + 2]];
            }
        }
        (p, bad)
    }
}

impl<L: Batch> Ports<L> {
    /// [`LANES`] rows of `P` codes side by side (a strided load per column).
    #[inline(always)]
    fn rows<const P: usize, const ARG: u8>(rows: &[i64], r: Ranges) -> (Ports<L>, L::Mask) {
        let rows = &rows[..LANES * P];
        let mut cols = [L::default(); P];
        for (c, col) in cols.iter_mut().enumerate() {
            // SAFETY: column `c < P` of row `j < LANES` is `rows[j * P + c]`, in the slice.
            *col = unsafe { L::load_strided(rows.as_ptr().add(c), P) };
        }
        Ports::of_row::<P, ARG>(&cols, r)
    }
}

impl Fast {
    /// Codes a row of [`Fast::eval_rows`] holds: 7 (blinn), 10 (phong), 2 (core mode).
    pub fn row_ports(&self) -> usize {
        dispatch!(self, |FE, ARG| row_len(FE, ARG))
    }

    fn ranges(&self) -> Ranges {
        let f = self.d.x_port().unwrap_or(self.d.fmt.vin);
        Ranges {
            lo: f.min_raw(),
            hi: f.max_raw(),
            n_max: (1i64 << self.d.w_n()) - 1,
        }
    }

    /// Output codes of `rows` (row-major, [`Fast::row_ports`] codes a row, in the order of
    /// the module's layout), one per slot of `out`, on the kernel. `Err(i)`: row `i` holds a
    /// code its port cannot carry (outside the input format, or `in_exp` past `w_n` bits);
    /// the rows before it are written, nothing after.
    pub fn eval_rows(&self, rows: &[i64], out: &mut [u16]) -> Result<(), usize> {
        assert_eq!(rows.len(), out.len() * self.row_ports());
        let r = self.ranges();
        dispatch!(self, |FE, ARG| {
            const P: usize = row_len(FE, ARG);
            let mut done = 0;
            #[cfg(target_arch = "x86_64")]
            if self.kernel != Kernel::Scalar {
                let whole = out.len() / BLOCK * BLOCK;
                let (ins, outs) = (&rows[..whole * P], &mut out[..whole]);
                // SAFETY: `kernel` holds a vector kernel only where the CPU has its
                // features (`Kernel::resolve`, `Kernel::detect`).
                done = unsafe {
                    match (self.kernel, self.narrow) {
                        (Kernel::Avx512, false) => {
                            self.rows_avx512::<P, FE, ARG, false>(ins, outs, r)
                        }
                        (Kernel::Avx512, true) => {
                            self.rows_avx512::<P, FE, ARG, true>(ins, outs, r)
                        }
                        (_, false) => self.rows_avx2::<P, FE, ARG, false>(ins, outs, r),
                        (_, true) => self.rows_avx2::<P, FE, ARG, true>(ins, outs, r),
                    }
                };
            }
            // The tail, and a block with a bad code: one row at a time.
            for (i, (row, o)) in rows[done * P..]
                .chunks_exact(P)
                .zip(&mut out[done..])
                .enumerate()
            {
                let row: &[i64; P] = row.try_into().expect("chunks of P");
                let (one, bad) = Ports::<i64>::of_row::<P, ARG>(row, r);
                if bad {
                    return Err(done + i);
                }
                *o = self.path::<i64, FE, ARG>(&one).0 as u16;
            }
            Ok(())
        })
    }

    /// [`Fast::rows_lanes`] compiled for AVX-512, in its registers.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx512bw")]
    fn rows_avx512<const P: usize, const FE: u8, const ARG: u8, const NARROW: bool>(
        &self,
        rows: &[i64],
        out: &mut [u16],
        r: Ranges,
    ) -> usize {
        self.rows_lanes::<crate::hw::lane::avx512::V<NARROW>, P, FE, ARG>(rows, out, r)
    }

    /// [`Fast::rows_lanes`] compiled for AVX2, in its registers.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn rows_avx2<const P: usize, const FE: u8, const ARG: u8, const NARROW: bool>(
        &self,
        rows: &[i64],
        out: &mut [u16],
        r: Ranges,
    ) -> usize {
        self.rows_lanes::<crate::hw::lane::avx2::V<NARROW>, P, FE, ARG>(rows, out, r)
    }

    /// Whole blocks of rows through [`Fast::path`] in lanes of type `L` (`out.len()` a
    /// multiple of [`BLOCK`]); returns the rows written: all, or those before the first
    /// block holding a bad code.
    #[inline(always)]
    fn rows_lanes<L: Batch, const P: usize, const FE: u8, const ARG: u8>(
        &self,
        rows: &[i64],
        out: &mut [u16],
        r: Ranges,
    ) -> usize {
        let mut buf = [0u16; BLOCK];
        for (b, (block, o)) in rows
            .chunks_exact(BLOCK * P)
            .zip(out.chunks_exact_mut(BLOCK))
            .enumerate()
        {
            let mut bad = L::Mask::default();
            for (rs, bo) in block
                .chunks_exact(LANES * P)
                .zip(buf.chunks_exact_mut(LANES))
            {
                let (p, m) = Ports::<L>::rows::<P, ARG>(rs, r);
                bad = bad | m;
                let (code, _, _) = self.path::<L, FE, ARG>(&p);
                for (o, c) in bo.iter_mut().zip(code.to_array()) {
                    *o = c as u16;
                }
            }
            if L::ones(bad).to_array() != [0; LANES] {
                return b * BLOCK;
            }
            o.copy_from_slice(&buf);
        }
        out.len()
    }
}
