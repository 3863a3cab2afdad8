//! Banded LU factorisation with partial pivoting (LAPACK `dgbtf2`/`dgbtrs` layout), used by the
//! quintic spline fit.

/// A square band matrix with `kl` sub- and `ku` super-diagonals, stored column by column with
/// `kl` extra rows for the fill-in of row interchanges: `a(i, j)` lives at
/// `data[j * ld + kl + ku + i - j]`, `ld = 2 kl + ku + 1`.
pub(crate) struct BandMatrix {
    n: usize,
    kl: usize,
    ku: usize,
    ld: usize,
    data: Vec<f64>,
    pivots: Vec<usize>,
}

impl BandMatrix {
    /// A zero `n × n` band matrix.
    pub(crate) fn zeros(n: usize, kl: usize, ku: usize) -> Self {
        let ld = 2 * kl + ku + 1;
        Self { n, kl, ku, ld, data: vec![0.0; n * ld], pivots: vec![0; n] }
    }

    #[inline]
    fn idx(&self, i: usize, j: usize) -> usize {
        debug_assert!(i + self.ku + self.kl >= j && i <= j + self.kl);
        j * self.ld + self.kl + self.ku + i - j
    }

    /// Sets `a(i, j)`; `(i, j)` must lie inside the band (`j - ku <= i <= j + kl`).
    pub(crate) fn set(&mut self, i: usize, j: usize, v: f64) {
        let k = self.idx(i, j);
        self.data[k] = v;
    }

    /// Factorises in place, `P A = L U`; on a zero pivot returns its column.
    pub(crate) fn factorize(&mut self) -> Result<(), usize> {
        let n = self.n;
        for j in 0..n {
            let km = self.kl.min(n - 1 - j);
            // partial pivoting: largest magnitude in column j at or below the diagonal
            let mut p = j;
            let mut best = self.data[self.idx(j, j)].abs();
            for i in j + 1..=j + km {
                let v = self.data[self.idx(i, j)].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            self.pivots[j] = p;
            if best == 0.0 || !best.is_finite() {
                return Err(j);
            }
            let ju = (j + self.kl + self.ku).min(n - 1);
            if p != j {
                for c in j..=ju {
                    let a = self.idx(j, c);
                    let b = self.idx(p, c);
                    self.data.swap(a, b);
                }
            }
            let d = self.data[self.idx(j, j)];
            for i in j + 1..=j + km {
                let k = self.idx(i, j);
                self.data[k] /= d;
            }
            for c in j + 1..=ju {
                let u = self.data[self.idx(j, c)];
                if u == 0.0 {
                    continue;
                }
                for i in j + 1..=j + km {
                    let l = self.data[self.idx(i, j)];
                    let k = self.idx(i, c);
                    self.data[k] -= l * u;
                }
            }
        }
        Ok(())
    }

    /// Solves `A x = b` in place after [`factorize`](Self::factorize).
    pub(crate) fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        for j in 0..n {
            let p = self.pivots[j];
            if p != j {
                b.swap(j, p);
            }
            let km = self.kl.min(n - 1 - j);
            let bj = b[j];
            for i in j + 1..=j + km {
                b[i] -= self.data[self.idx(i, j)] * bj;
            }
        }
        for j in (0..n).rev() {
            b[j] /= self.data[self.idx(j, j)];
            let bj = b[j];
            let lo = j.saturating_sub(self.kl + self.ku);
            for i in lo..j {
                b[i] -= self.data[self.idx(i, j)] * bj;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_pivoting_band_system() {
        // tridiagonal-plus matrix with a zero leading diagonal entry (needs a row swap)
        let n = 7;
        let (kl, ku) = (2, 1);
        let mut dense = vec![vec![0.0; n]; n];
        for i in 0..n {
            for j in 0..n {
                if j + kl >= i && i + ku >= j {
                    dense[i][j] = ((i * 7 + j * 3) % 5) as f64 - 1.5 + if i == j { 0.0 } else { 0.3 };
                }
            }
        }
        dense[0][0] = 0.0;
        let mut m = BandMatrix::zeros(n, kl, ku);
        for i in 0..n {
            for j in 0..n {
                if j + kl >= i && i + ku >= j {
                    m.set(i, j, dense[i][j]);
                }
            }
        }
        let x: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let mut b: Vec<f64> = (0..n).map(|i| (0..n).map(|j| dense[i][j] * x[j]).sum()).collect();
        m.factorize().expect("nonsingular");
        m.solve(&mut b);
        for i in 0..n {
            assert!((b[i] - x[i]).abs() < 1e-12, "{i}: {} vs {}", b[i], x[i]);
        }
    }
}
