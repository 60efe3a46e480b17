//! A sum of f64 kept exactly, so that a Monte Carlo's statistics do not depend on how its runs were
//! grouped: over threads, shards of a batch job, or Dask workers, the merged sums are the same exact
//! numbers, rounded once at the end.
//!
//! The representation is Shewchuk's list of non-overlapping partials (*Adaptive Precision
//! Floating-Point Arithmetic and Fast Robust Geometric Predicates*, 1997), as in Python's `math.fsum`:
//! every addition is error-free (two-sum), so the partials always add up to the exact sum of what was
//! added, and [`ExactSum::value`] rounds that exact sum correctly. Because the rounding is that of the
//! exact value, the result is the same bits whatever the order and grouping of the additions.

/// An exactly kept sum; see the module documentation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExactSum {
    /// Non-overlapping partials in increasing magnitude; their exact sum is the sum.
    partials: Vec<f64>,
    /// What was added of infinities and NaNs (which have no exact partials), added plainly.
    special: f64,
}

impl ExactSum {
    /// Adds `x` exactly.
    pub fn add(&mut self, x: f64) {
        if !x.is_finite() {
            self.special += x;
            return;
        }
        let mut x = x;
        let mut i = 0;
        for j in 0..self.partials.len() {
            let mut y = self.partials[j];
            if x.abs() < y.abs() {
                std::mem::swap(&mut x, &mut y);
            }
            let hi = x + y;
            let lo = y - (hi - x);
            if lo != 0.0 {
                self.partials[i] = lo;
                i += 1;
            }
            x = hi;
        }
        self.partials.truncate(i);
        self.partials.push(x);
    }

    /// Adds everything `other` holds, exactly.
    pub fn merge(&mut self, other: &ExactSum) {
        for p in &other.partials {
            self.add(*p);
        }
        self.special += other.special;
    }

    /// The exact sum, rounded to the nearest f64 (ties to even), as `math.fsum` rounds it.
    pub fn value(&self) -> f64 {
        if self.special != 0.0 || self.special.is_nan() {
            return self.special;
        }
        let p = &self.partials;
        let mut n = p.len();
        if n == 0 {
            return 0.0;
        }
        n -= 1;
        let mut hi = p[n];
        let mut lo = 0.0;
        while n > 0 {
            let x = hi;
            n -= 1;
            let y = p[n];
            hi = x + y;
            let yr = hi - x;
            lo = y - yr;
            if lo != 0.0 {
                break;
            }
        }
        // Half-way cases: the partials below decide the direction of the rounding.
        if n > 0 && ((lo < 0.0 && p[n - 1] < 0.0) || (lo > 0.0 && p[n - 1] > 0.0)) {
            let y = lo * 2.0;
            let x = hi + y;
            if y == x - hi {
                hi = x;
            }
        }
        hi
    }

    /// The partials (for storing a sum; [`ExactSum::from_partials`] rebuilds it).
    pub fn partials(&self) -> &[f64] {
        &self.partials
    }

    /// A sum from stored partials (any finite values: they are added exactly).
    pub fn from_partials(partials: &[f64]) -> Self {
        let mut s = Self::default();
        for p in partials {
            s.add(*p);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Classic cancellation: plain summation loses everything, the exact sum does not.
    #[test]
    fn cancellation_is_exact() {
        let mut s = ExactSum::default();
        for x in [1e100, 1.0, -1e100, 1e-100, 3.0] {
            s.add(x);
        }
        assert_eq!(s.value(), 4.0 + 1e-100);
        let mut t = ExactSum::default();
        for x in [0.1, 0.2, 0.3] {
            t.add(x);
        }
        // The three doubles add up exactly to 0.6000000000000000055511151231257827…, whose nearest double
        // is 0.6 (Python's math.fsum and its exact fractions.Fraction sum agree); adding them in order in
        // f64 gives 0.6000000000000001.
        assert_eq!(t.value(), 0.6);
        assert_eq!(0.1 + 0.2 + 0.3, 0.600_000_000_000_000_1);
    }

    proptest! {
        /// Any split into two groups, summed and merged, gives the same bits as summing in order.
        #[test]
        fn grouping_does_not_change_the_sum(
            xs in proptest::collection::vec(-1e6f64..1e6, 1..60),
            split in 0usize..60,
            scale in -30i32..30,
        ) {
            let xs: Vec<f64> = xs.iter().map(|x| x * 10f64.powi(scale)).collect();
            let split = split.min(xs.len());
            let mut all = ExactSum::default();
            xs.iter().for_each(|x| all.add(*x));
            let (mut a, mut b) = (ExactSum::default(), ExactSum::default());
            xs[..split].iter().rev().for_each(|x| a.add(*x));
            xs[split..].iter().for_each(|x| b.add(*x));
            b.merge(&a);
            prop_assert_eq!(all.value().to_bits(), b.value().to_bits());
            prop_assert_eq!(
                ExactSum::from_partials(all.partials()).value().to_bits(),
                all.value().to_bits()
            );
        }
    }
}
