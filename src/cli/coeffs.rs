//! `chebrdf coeffs`: the Chebyshev coefficients A, B, C and the interval end b(n) per
//! exponent, as a table or JSON.

use anyhow::{Context, Result, bail};
use chebrdf::device::coeffs::{self, Source};
use clap::Args;

#[derive(Args)]
pub struct CoeffsArgs {
    /// A single exponent.
    #[arg(long, conflicts_with = "n_range")]
    pub n: Option<u32>,
    /// A range of exponents, LO..HI inclusive [default: 1..1000].
    #[arg(long, value_name = "LO..HI")]
    pub n_range: Option<String>,
    /// Coefficient source: cheb (exact per n), cheb-c1 (C forced to 1), law (the paper's fitted laws).
    #[arg(long, default_value = "cheb")]
    pub coef: Source,
    /// Variable of the fit: angle (x = gamma) or cosine (t = 1 - cos gamma).
    #[arg(long, default_value = "angle")]
    pub arg: chebrdf::device::coeffs::Variable,
    /// Relative tolerance that defines the interval end b(n).
    #[arg(long, default_value_t = 0.02, allow_negative_numbers = true)]
    pub tol: f64,
    /// Print a JSON array instead of a table.
    #[arg(long)]
    pub json: bool,
}

impl CoeffsArgs {
    /// The inclusive exponent range asked for.
    pub fn range(&self) -> Result<(u32, u32)> {
        if let Some(n) = self.n {
            if n == 0 {
                bail!("--n must be at least 1");
            }
            if n > chebrdf::device::config::N_MAX_LIMIT {
                bail!(
                    "--n {n} goes beyond {}",
                    chebrdf::device::config::N_MAX_LIMIT
                );
            }
            return Ok((n, n));
        }
        let Some(r) = &self.n_range else {
            return Ok((1, 1000));
        };
        let (lo, hi) = r
            .split_once("..")
            .with_context(|| format!("--n-range `{r}` is not of the form LO..HI"))?;
        let lo: u32 = lo
            .trim()
            .parse()
            .with_context(|| format!("--n-range: `{lo}` is not an integer"))?;
        let hi: u32 = hi
            .trim()
            .parse()
            .with_context(|| format!("--n-range: `{hi}` is not an integer"))?;
        if lo == 0 || hi < lo {
            bail!("--n-range {r} is empty or starts below 1");
        }
        if hi > chebrdf::device::config::N_MAX_LIMIT {
            bail!(
                "--n-range {r} goes beyond {}",
                chebrdf::device::config::N_MAX_LIMIT
            );
        }
        Ok((lo, hi))
    }
}

pub fn run(a: CoeffsArgs) -> Result<()> {
    let (lo, hi) = a.range()?;
    let table = coeffs::table(a.arg, a.coef, lo, hi, a.tol)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&table)?);
    } else {
        print!("{}", coeffs_table(&table));
    }
    Ok(())
}

/// The readable coefficient table.
fn coeffs_table(t: &[coeffs::Entry]) -> String {
    let mut s = format!(
        "{:>5} {:>14} {:>14} {:>12} {:>12} {:>12} {:>12}\n",
        "n", "A", "B", "C", "x_end", "max_rel_err", "x_cut"
    );
    for e in t {
        s += &format!(
            "{:>5} {:>14.6} {:>14.6} {:>12.8} {:>12.8} {:>12.6} {:>12.8}\n",
            e.n, e.a, e.b, e.c, e.x_end, e.max_rel_err, e.x_cut
        );
    }
    s
}
