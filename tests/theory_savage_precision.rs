//! Eq. 8 against an independent double-double (qd) evaluation: A^2 = g r1^3 F(k-2)/F(k+1)
//! with F(p) = (1 - x^p)/p summed as the entire series -L sum (pL)^n/(n+1)!, L = ln x, which
//! has no 0/0 at k = 2 and no cancellation of 1 - x^p. Required: 1e-12 relative over
//! k in [1, 3], including k = 1 and k = 2 exactly.

use hopper_fit::scene::system;
use hopper_fit::theory::SavageModel;
use hopper_fit::theory::savage::power_factor;
use qd::Quad;

fn q(x: f64) -> Quad {
    Quad::from_f64(x)
}

/// (1 - x^p)/p in double-double, x = r/r_ref.
fn power_factor_dd(p: f64, r: f64, r_ref: f64) -> Quad {
    let l = (q(r) / q(r_ref)).ln();
    let pl = q(p) * l;
    let mut term = q(1.0); // (pL)^n / (n+1)!
    let mut sum = q(0.0);
    for n in 0..200 {
        sum += term;
        term = term * pl / q((n + 2) as f64);
        if term.0.abs() < 1e-40 * sum.0.abs() {
            break;
        }
    }
    -(l * sum)
}

fn a_dd(k: f64, r1: f64, r2: f64, g: f64) -> f64 {
    let r13 = q(r1) * q(r1) * q(r1);
    let a2 = q(g) * r13 * power_factor_dd(k - 2.0, r1, r2) / power_factor_dd(k + 1.0, r1, r2);
    a2.sqrt().0
}

#[test]
fn double_double_log_is_accurate() {
    // The reference itself: exp(ln x) must return x to double-double accuracy.
    let x = q(1.595_481) / q(11.545_481);
    let back = x.ln().exp();
    assert!(((back - x) / x).0.abs() < 1e-28);
}

#[test]
fn eq8_agrees_with_double_double_for_k_in_1_to_3() {
    let s2 = system("S2").unwrap();
    let (r1, r2) = (s2.savage_exit_radius(), s2.geometry.r2);
    let mut worst = 0.0f64;
    let ks = (0..=2000).map(|i| 1.0 + i as f64 / 1000.0).chain([
        2.0 - 1e-9,
        2.0 + 1e-9,
        2.0 - 1e-14,
        2.0 + 1e-14,
        1.0 + 1e-12,
    ]);
    for k in ks {
        let a = SavageModel::new(k, r1, r2, 1.43, 981.0)
            .unwrap()
            .velocity_constant();
        let reference = a_dd(k, r1, r2, 981.0);
        let rel = (a - reference).abs() / reference;
        worst = worst.max(rel);
        assert!(rel < 1e-12, "k = {k}: {a} vs {reference} ({rel:e})");
    }
    println!("max relative deviation of Eq. 8 from double-double: {worst:e}");
}

#[test]
fn power_factor_agrees_with_double_double_near_the_free_surface() {
    // (r2 - r) down to 1e-12 cm: the factor tends to (r2 - r)/r2 and must keep its digits.
    let r2 = 11.545_481;
    for d in [1e-12, 1e-8, 1e-4, 1.0, 9.9] {
        let r = r2 - d;
        for p in [-1.0, 0.0, 1e-10, 0.28, 3.28, 4.0] {
            let f = power_factor(p, r, r2);
            let reference = power_factor_dd(p, r, r2).0;
            let rel = (f - reference).abs() / reference.abs();
            assert!(rel < 1e-13, "p = {p}, r2 - r = {d}: {f} vs {reference}");
        }
    }
}
