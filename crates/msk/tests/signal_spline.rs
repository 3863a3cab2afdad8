//! Natural interpolating quintic spline (GCVSPL degree 5, zero error variance).

use exo_msk::signal::{QuinticSpline, SignalError};

/// Deterministic pseudo-random numbers in [0, 1) (xorshift), so tests need no extra crates.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn random_knots(n: usize, rng: &mut Rng, spread: f64) -> Vec<f64> {
    let mut t = Vec::with_capacity(n);
    let mut x = 0.3;
    for _ in 0..n {
        t.push(x);
        x += 0.01 * (1.0 + spread * rng.next());
    }
    t
}

/// Left limit at knot `k` (1 <= k <= n-1) of derivative `order`, from piece `k`'s polynomial.
fn left_limit(s: &QuinticSpline, k: usize, order: usize) -> f64 {
    let t = s.knots();
    let c = &s.coefficients()[k];
    let h = t[k] - t[k - 1];
    let mut acc = 0.0;
    for j in (order..6).rev() {
        let f: f64 = ((j - order + 1)..=j).map(|r| r as f64).product();
        acc = acc * h + f * c[j];
    }
    acc
}

#[test]
fn errors_name_what_is_wrong() {
    assert_eq!(QuinticSpline::fit(&[1.0], &[2.0]), Err(SignalError::TooFewPoints { needed: 2, found: 1 }));
    assert_eq!(QuinticSpline::fit(&[], &[]), Err(SignalError::TooFewPoints { needed: 2, found: 0 }));
    assert_eq!(QuinticSpline::fit(&[0.0, 1.0], &[2.0]), Err(SignalError::LengthMismatch { times: 2, values: 1 }));
    match QuinticSpline::fit(&[0.0, 1.0, 1.0, 2.0], &[0.0; 4]) {
        Err(SignalError::NotIncreasing { index, prev_index, .. }) => {
            assert_eq!((index, prev_index), (2, 1))
        }
        other => panic!("expected NotIncreasing, got {other:?}"),
    }
    assert!(matches!(
        QuinticSpline::fit(&[0.0, f64::NAN, 2.0], &[0.0; 3]),
        Err(SignalError::NotIncreasing { index: 1, .. })
    ));
    assert!(matches!(
        QuinticSpline::fit(&[0.0, 1.0, 2.0], &[0.0, f64::INFINITY, 0.0]),
        Err(SignalError::NotFinite { what: "value", index: 1, .. })
    ));
    let e = QuinticSpline::fit(&[0.0, 2.0, 1.0], &[0.0; 3]).unwrap_err();
    assert!(e.to_string().contains("t[2]"), "{e}");
}

#[test]
fn small_samples_line_and_parabola() {
    let s = QuinticSpline::fit(&[1.0, 3.0], &[2.0, 6.0]).unwrap();
    for x in [0.0, 1.0, 2.5, 3.0, 4.0] {
        assert!((s.value(x) - 2.0 * x).abs() < 1e-14);
        assert!((s.derivative(x, 1) - 2.0).abs() < 1e-14);
        assert_eq!(s.derivative(x, 2), 0.0);
    }
    let p = |x: f64| 1.0 - 2.0 * x + 0.75 * x * x;
    let t = [0.0, 0.4, 1.5];
    let s = QuinticSpline::fit(&t, &t.map(p)).unwrap();
    for i in 0..=40 {
        let x = -0.5 + 0.06 * i as f64;
        assert!((s.value(x) - p(x)).abs() < 1e-13, "{x}");
        assert!((s.derivative(x, 2) - 1.5).abs() < 1e-12, "{x}");
        assert!(s.derivative(x, 3).abs() < 1e-11);
    }
    // 4 and 5 points: unique natural spline, still through the data
    for n in [4, 5] {
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.1 + (i * i) as f64 * 0.01).collect();
        let y: Vec<f64> = t.iter().map(|x| x.sin()).collect();
        let s = QuinticSpline::fit(&t, &y).unwrap();
        for i in 0..n {
            assert_eq!(s.value(t[i]), y[i]);
        }
        assert!(s.derivative(t[0], 3).abs() < 1e-9 && s.derivative(t[n - 1], 4).abs() < 1e-9);
    }
}

#[test]
fn interpolates_exactly_and_is_c4_up_to_10000_points() {
    let mut rng = Rng(0x9e3779b97f4a7c15);
    for &(n, spread) in &[(100usize, 0.0), (100, 9.0), (1000, 3.0), (10_000, 9.0)] {
        let t = random_knots(n, &mut rng, spread);
        let y: Vec<f64> = t.iter().map(|&x| (7.0 * x).sin() + 0.3 * (rng.next() - 0.5)).collect();
        let s = QuinticSpline::fit(&t, &y).unwrap();
        for i in 0..n {
            assert_eq!(s.value(t[i]), y[i], "n {n} knot {i}");
        }
        // jumps of derivatives 0..4 at interior knots, relative to the data's natural scale
        let hmin = t.windows(2).map(|w| w[1] - w[0]).fold(f64::MAX, f64::min);
        let mut worst = [0.0f64; 5];
        for k in 1..n - 1 {
            for order in 0..5 {
                let scale = 1.0 / hmin.powi(order as i32);
                let jump = (left_limit(&s, k, order) - s.derivative(t[k], order)).abs() / scale;
                worst[order] = worst[order].max(jump);
            }
        }
        eprintln!("n {n} spread {spread}: relative derivative jumps {worst:?}");
        for (order, w) in worst.iter().enumerate() {
            assert!(*w < 1e-11, "n {n}: derivative {order} jumps by {w:e}");
        }
        // natural end conditions
        let e = (s.derivative(t[0], 3) * hmin.powi(3)).abs()
            + (s.derivative(t[0], 4) * hmin.powi(4)).abs()
            + (left_limit(&s, n - 1, 3) * hmin.powi(3)).abs()
            + (left_limit(&s, n - 1, 4) * hmin.powi(4)).abs();
        assert!(e < 1e-11, "end conditions {e:e}");
    }
}

#[test]
fn reproduces_quadratics_exactly() {
    let mut rng = Rng(42);
    let p = |x: f64| 0.5 - 1.25 * x + 3.5 * x * x;
    for n in [6usize, 37, 500, 10_000] {
        let t = random_knots(n, &mut rng, 4.0);
        let y: Vec<f64> = t.iter().map(|&x| p(x)).collect();
        let s = QuinticSpline::fit(&t, &y).unwrap();
        let (a, b) = (t[0] - 0.05, t[n - 1] + 0.05);
        // round-off scale: the data's magnitude and its derivatives over the span
        let ymax = y.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let hmin = t.windows(2).map(|w| w[1] - w[0]).fold(f64::MAX, f64::min);
        let mut worst = [0.0f64; 4];
        for i in 0..=997 {
            let x = a + (b - a) * i as f64 / 997.0;
            let exact = [p(x), -1.25 + 7.0 * x, 7.0, 0.0];
            for k in 0..4 {
                let e = (s.derivative(x, k) - exact[k]).abs() * hmin.powi(k as i32) / ymax;
                worst[k] = worst[k].max(e);
            }
            assert_eq!(s.derivative(x, 6), 0.0);
        }
        eprintln!("n {n}: relative errors {worst:?}");
        for (k, w) in worst.iter().enumerate() {
            assert!(*w < 1e-13, "n {n}: derivative {k} error {w:e}");
        }
    }
}

#[test]
fn converges_on_sin_in_the_interior() {
    // error at the interval midpoints of the middle half, for derivatives 0..4;
    // expected orders 6 - k (quintic splines), the natural end conditions only act in a
    // boundary layer that decays geometrically away from the ends
    let mut errs = Vec::new();
    let ns = [41usize, 81, 161];
    for &n in &ns {
        let h = 2.0 * std::f64::consts::PI / (n - 1) as f64;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * h).collect();
        let y: Vec<f64> = t.iter().map(|x| x.sin()).collect();
        let s = QuinticSpline::fit(&t, &y).unwrap();
        let mut e = [0.0f64; 5];
        for i in n / 4..3 * n / 4 {
            // a generic point (not the midpoint, where odd-order errors can vanish)
            let x = t[i] + 0.3 * h;
            let exact = [x.sin(), x.cos(), -x.sin(), -x.cos(), x.sin()];
            for k in 0..5 {
                e[k] = e[k].max((s.derivative(x, k) - exact[k]).abs());
            }
        }
        errs.push(e);
    }
    for k in 0..5 {
        let r1 = (errs[0][k] / errs[1][k]).log2();
        let r2 = (errs[1][k] / errs[2][k]).log2();
        eprintln!(
            "derivative {k}: errors {:.2e} {:.2e} {:.2e}, orders {r1:.2} {r2:.2}",
            errs[0][k], errs[1][k], errs[2][k]
        );
        let expected = 6.0 - k as f64;
        assert!(r2 > expected - 0.3, "derivative {k}: order {r2} < {expected}");
    }
}

#[test]
fn extrapolates_with_the_natural_quadratic() {
    let t: Vec<f64> = (0..20).map(|i| i as f64 * 0.05).collect();
    let y: Vec<f64> = t.iter().map(|x| (3.0 * x).cos()).collect();
    let s = QuinticSpline::fit(&t, &y).unwrap();
    let (t0, tn) = (t[0], t[19]);
    for d in [0.01, 0.3] {
        let q0 = s.value(t0) - s.derivative(t0, 1) * d + 0.5 * s.derivative(t0, 2) * d * d;
        assert!((s.value(t0 - d) - q0).abs() < 1e-14);
        let qn = s.value(tn) + s.derivative(tn, 1) * d + 0.5 * s.derivative(tn, 2) * d * d;
        assert!((s.value(tn + d) - qn).abs() < 1e-14);
        assert_eq!(s.derivative(tn + d, 3), 0.0);
    }
    // continuity into the extension: left limits at the last knot
    for order in 0..5 {
        let l = left_limit(&s, 19, order);
        let r = s.derivative(tn, order);
        assert!((l - r).abs() < 1e-8 * (1.0 + r.abs()) * 20f64.powi(order as i32), "{order}");
    }
}
