//! Shared test helpers: a deterministic PRNG, random static-optimisation problems and the clarabel oracle.
#![allow(dead_code, missing_docs)]

pub mod clarabel_oracle;

/// SplitMix64: small, deterministic, good enough for test data.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    pub fn int(&mut self, lo: usize, hi_inclusive: usize) -> usize {
        lo + (self.next_u64() % (hi_inclusive - lo + 1) as u64) as usize
    }
}

/// Owned problem data.
#[derive(Clone, Debug)]
pub struct Data {
    pub n_eq: usize,
    pub n_var: usize,
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    pub weights: Vec<f64>,
}

impl Data {
    pub fn problem(&self, p: f64) -> exo_command::SoProblem<'_> {
        exo_command::SoProblem::new(self.n_eq, self.n_var, &self.a, &self.b, &self.lower, &self.upper)
            .unwrap()
            .with_weights(&self.weights)
            .unwrap()
            .with_exponent(p)
            .unwrap()
    }
}

/// Muscle-like random problem: `n_mus` muscles with bounds [0.01, 1] and moment-arm x force columns of
/// both signs, optional unbounded reserves (one per equality, weight `reserve_weight`), and b = A x_true
/// with x_true drawn in [-0.3, 1.3] clipped to the box (some targets then need active bounds).
pub fn random_feasible(rng: &mut Rng, n_eq: usize, n_mus: usize, reserves: bool, weighted: bool) -> Data {
    let n_var = n_mus + if reserves { n_eq } else { 0 };
    let mut a = vec![0.0; n_eq * n_var];
    for k in 0..n_eq {
        for i in 0..n_mus {
            // moment arm (m) times optimal force (N): ~ +-0.05 * 1000
            a[k * n_var + i] = rng.range(-0.05, 0.05) * rng.range(200.0, 1500.0);
        }
        if reserves {
            a[k * n_var + n_mus + k] = 1.0;
        }
    }
    let mut lower = vec![0.01; n_var];
    let mut upper = vec![1.0; n_var];
    let mut weights = vec![1.0; n_var];
    for i in 0..n_var {
        if weighted {
            weights[i] = rng.range(0.5, 2.0);
        }
        if i >= n_mus {
            lower[i] = f64::NEG_INFINITY;
            upper[i] = f64::INFINITY;
            weights[i] *= 0.01;
        }
    }
    let mut x_true = vec![0.0; n_var];
    for i in 0..n_mus {
        x_true[i] = rng.range(-0.3, 1.3).clamp(0.01, 1.0);
    }
    for i in n_mus..n_var {
        x_true[i] = rng.range(-5.0, 5.0);
    }
    let mut b = vec![0.0; n_eq];
    for k in 0..n_eq {
        b[k] = (0..n_var).map(|i| a[k * n_var + i] * x_true[i]).sum();
    }
    Data { n_eq, n_var, a, b, lower, upper, weights }
}

/// Same muscles, no reserves, target pushed far outside the reachable set.
pub fn random_infeasible(rng: &mut Rng, n_eq: usize, n_mus: usize, weighted: bool) -> Data {
    let mut d = random_feasible(rng, n_eq, n_mus, false, weighted);
    for k in 0..n_eq {
        let reach: f64 = (0..d.n_var).map(|i| d.a[k * d.n_var + i].abs()).sum();
        d.b[k] += rng.range(-1.0, 1.0).signum() * rng.range(1.05, 3.0) * reach;
    }
    d
}

pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Independent reference for feasible problems: maximise the concave dual by nested bisection on its
/// partial derivatives (b_k - (A x(λ))_k is monotone in λ_k after maximising out the later coordinates).
pub fn reference_dual(d: &Data, p: f64) -> (Vec<f64>, Vec<f64>) {
    let mut lam = vec![0.0; d.n_eq];
    let mut x = vec![0.0; d.n_var];
    nested(d, p, 0, &mut lam, &mut x);
    primal(d, p, &lam, &mut x);
    (x, lam)
}

pub fn primal(d: &Data, p: f64, lam: &[f64], x: &mut [f64]) {
    for i in 0..d.n_var {
        let s: f64 = (0..d.n_eq).map(|k| d.a[k * d.n_var + i] * lam[k]).sum();
        let w = d.weights[i];
        let xf = (s.abs() / (p * w)).powf(1.0 / (p - 1.0)).copysign(s);
        x[i] = xf.clamp(d.lower[i], d.upper[i]);
    }
}

fn partial(d: &Data, p: f64, k: usize, lam: &mut [f64], x: &mut [f64]) -> f64 {
    if k + 1 < d.n_eq {
        nested(d, p, k + 1, lam, x);
    }
    primal(d, p, lam, x);
    d.b[k] - (0..d.n_var).map(|i| d.a[k * d.n_var + i] * x[i]).sum::<f64>()
}

fn nested(d: &Data, p: f64, k: usize, lam: &mut [f64], x: &mut [f64]) {
    // bracket: the partial derivative decreases in lam_k
    let (mut lo, mut hi) = (-1e-3, 1e-3);
    lam[k] = lo;
    while partial(d, p, k, lam, x) < 0.0 {
        lo *= 2.0;
        lam[k] = lo;
        assert!(lo > -1e12, "reference: no bracket");
    }
    lam[k] = hi;
    while partial(d, p, k, lam, x) > 0.0 {
        hi *= 2.0;
        lam[k] = hi;
        assert!(hi < 1e12, "reference: no bracket");
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        lam[k] = mid;
        if partial(d, p, k, lam, x) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lam[k] = 0.5 * (lo + hi);
    if k + 1 < d.n_eq {
        nested(d, p, k + 1, lam, x);
    }
}
