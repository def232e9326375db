//! The error figures that every run accumulates over its samples (sim, sweep, the report's
//! method table): the largest and the mean absolute error, in output LSBs. One accumulator
//! adds the values in sample order, so that runs which see the same samples print the same
//! figures to the last bit.

use serde::Serialize;

/// An error summary in output LSBs.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct ErrStats {
    pub max_abs_err_lsb: f64,
    pub mean_abs_err_lsb: f64,
}

/// Accumulates `|e|` values.
#[derive(Clone, Copy, Debug, Default)]
pub struct Acc {
    max: f64,
    sum: f64,
    n: u64,
}

impl Acc {
    /// Adds `|e|`; whether it is a new largest one (above every earlier one and above 0), so
    /// that a caller can note where the worst case is.
    pub fn add(&mut self, e: f64) -> bool {
        let e = e.abs();
        let worse = e > self.max;
        self.max = self.max.max(e);
        self.sum += e;
        self.n += 1;
        worse
    }

    /// The largest `|e|` (0 with none).
    pub fn max(&self) -> f64 {
        self.max
    }

    /// The mean `|e|` (0 with none).
    pub fn mean(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.sum / self.n as f64
        }
    }

    pub fn stats(&self) -> ErrStats {
        ErrStats {
            max_abs_err_lsb: self.max(),
            mean_abs_err_lsb: self.mean(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_and_mean_of_absolute_values() {
        let mut a = Acc::default();
        assert_eq!(a.stats(), ErrStats::default());
        assert!(a.add(-2.0));
        assert!(!a.add(1.0));
        assert!(!a.add(2.0));
        assert_eq!(a.max(), 2.0);
        assert_eq!(a.mean(), 5.0 / 3.0);
    }
}
