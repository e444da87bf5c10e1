//! S2S identification: the least-squares fit recovers the finite-difference
//! `A`, `B` of the SLIP map from noisy steps; its standard errors are those
//! of the normal equations (solved independently with nalgebra) and cover
//! the truth as often as they should; the invariant set is invariant; and
//! degenerate logs are refused, on the command line with exit code 2.

use nalgebra::{Matrix3, Vector3};
use slipsearch::analysis::identify::{self, IdentifyError, LoggedStep};
use slipsearch::model::map::{Apex, PoincareMap};
use slipsearch::params::Params;
use slipsearch::sim::noise::Gaussian;
use slipsearch::solve::orbit::SolverSettings;
use slipsearch::solve::s2s;

use crate::fixtures::{command_line, solve_orbit, REQUEST};
use crate::util::{slipsearch, Scratch};

/// Steps of the pogox map at random `(xd, u)` around the orbit at 1.1 m,
/// 0.5 m/s (σ 0.03 m/s and 3 mrad), the next velocity with Gaussian noise
/// `noise` (m/s); and the orbit's finite-difference `(A, B)`.
fn map_steps(n: usize, noise: f64, seed: u64) -> (Vec<LoggedStep>, (f64, f64)) {
    let mut map = PoincareMap::new(Params::pogox());
    let o = solve_orbit(&mut map, REQUEST).unwrap();
    assert!(o.converged);
    let lin = s2s::linearize(&mut map, &o, SolverSettings::default().fd).unwrap();
    let mut rng = Gaussian::new(seed);
    let steps = (0..n)
        .map(|_| {
            let xd = 0.5 + 0.03 * rng.normal();
            let u = o.u_star + 0.003 * rng.normal();
            let next = map
                .next_apex(Apex { z: o.z_star, xd }, u, REQUEST.h_d)
                .unwrap();
            LoggedStep {
                xd,
                u,
                xd_next: next.v_next + noise * rng.normal(),
            }
        })
        .collect();
    (steps, (lin.a, lin.b))
}

#[test]
fn the_fit_recovers_the_map_s_a_and_b_within_two_standard_errors() {
    let noise = 2e-3;
    let (steps, (a, b)) = map_steps(60, noise, 7);
    let fit = identify::fit(&steps).unwrap();
    assert_eq!(fit.n, 60);
    assert!(
        (fit.a - a).abs() < 2.0 * fit.se[0],
        "A {} ± {} vs {a}",
        fit.a,
        fit.se[0]
    );
    assert!(
        (fit.b - b).abs() < 2.0 * fit.se[1],
        "B {} ± {} vs {b}",
        fit.b,
        fit.se[1]
    );
    // The errors are those of the noise, not of the map's curvature.
    assert!((fit.sigma / noise - 1.0).abs() < 0.3, "σ̂ {}", fit.sigma);
    assert!(fit.delta_max >= fit.sigma && fit.delta_max < 5.0 * noise);
    // Without noise the only residual is the map's curvature: the fit is
    // the finite-difference slope to well under a percent.
    let (steps, _) = map_steps(20, 0.0, 8);
    let clean = identify::fit(&steps).unwrap();
    assert!(((clean.a - a) / a).abs() < 5e-3, "{} vs {a}", clean.a);
    assert!(((clean.b - b) / b).abs() < 5e-3, "{} vs {b}", clean.b);
    assert!(clean.delta_max < 1e-3);
}

/// `(XᵀX)⁻¹ Xᵀy` and `σ̂² (XᵀX)⁻¹` from the normal equations, in nalgebra.
fn normal_equations(steps: &[LoggedStep]) -> (Vector3<f64>, Matrix3<f64>) {
    let mut xtx = Matrix3::zeros();
    let mut xty = Vector3::zeros();
    for s in steps {
        let x = Vector3::new(s.xd, s.u, 1.0);
        xtx += x * x.transpose();
        xty += x * s.xd_next;
    }
    let inv = xtx.try_inverse().unwrap();
    let beta = inv * xty;
    let rss: f64 = steps
        .iter()
        .map(|s| (s.xd_next - beta.dot(&Vector3::new(s.xd, s.u, 1.0))).powi(2))
        .sum();
    (beta, inv * (rss / (steps.len() - 3) as f64))
}

/// Steps of a known linear model with Gaussian noise `sigma`.
fn linear_steps(
    n: usize,
    (a, b, c): (f64, f64, f64),
    sigma: f64,
    rng: &mut Gaussian,
) -> Vec<LoggedStep> {
    (0..n)
        .map(|_| {
            let xd = 0.5 + 0.1 * rng.normal();
            let u = 0.03 + 0.01 * rng.normal();
            LoggedStep {
                xd,
                u,
                xd_next: a * xd + b * u + c + sigma * rng.normal(),
            }
        })
        .collect()
}

#[test]
fn estimates_and_covariance_are_the_normal_equations() {
    let mut rng = Gaussian::new(3);
    let steps = linear_steps(25, (2.1, -12.4, 0.2), 0.01, &mut rng);
    let fit = identify::fit(&steps).unwrap();
    let (beta, cov) = normal_equations(&steps);
    for (got, want) in [fit.a, fit.b, fit.c].iter().zip(beta.iter()) {
        assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1.0),
            "{got} vs {want}"
        );
    }
    for i in 0..3 {
        for j in 0..3 {
            let want = cov[(i, j)];
            assert!(
                (fit.cov[i][j] - want).abs() <= 1e-8 * want.abs().max(1e-12),
                "cov[{i}][{j}] {} vs {want}",
                fit.cov[i][j]
            );
        }
        assert!((fit.se[i] - cov[(i, i)].sqrt()).abs() <= 1e-9 * fit.se[i]);
    }
    // Exact data: exact coefficients, no residual.
    let exact = linear_steps(10, (2.1, -12.4, 0.2), 0.0, &mut rng);
    let fit = identify::fit(&exact).unwrap();
    assert!((fit.a - 2.1).abs() < 1e-12 && (fit.b + 12.4).abs() < 1e-11);
    assert!((fit.c - 0.2).abs() < 1e-12 && fit.delta_max < 1e-13);
}

/// Over many noisy logs, ±2 standard errors cover the true A about 95% of
/// the time (t with n − 3 = 17 degrees of freedom: 93.8%).
#[test]
fn two_standard_errors_cover_the_truth_as_often_as_they_should() {
    let mut rng = Gaussian::new(11);
    let trials = 400;
    let mut covered = [0usize; 2];
    for _ in 0..trials {
        let steps = linear_steps(20, (2.1, -12.4, 0.2), 0.02, &mut rng);
        let fit = identify::fit(&steps).unwrap();
        covered[0] += ((fit.a - 2.1).abs() < 2.0 * fit.se[0]) as usize;
        covered[1] += ((fit.b + 12.4).abs() < 2.0 * fit.se[1]) as usize;
    }
    for c in covered {
        let rate = c as f64 / trials as f64;
        assert!((0.90..=0.97).contains(&rate), "coverage {rate}");
    }
}

#[test]
fn the_error_set_is_invariant() {
    let mut rng = Gaussian::new(5);
    let steps = linear_steps(30, (2.1, -12.4, 0.2), 0.01, &mut rng);
    let fit = identify::fit(&steps).unwrap();
    let dead = fit.closed_loop(fit.deadbeat_gain());
    assert!(dead.a_cl.abs() < 1e-12);
    assert!((dead.bound.unwrap() - fit.delta_max).abs() < 1e-12 * fit.delta_max);
    // A gain giving A + B K = 0.5 doubles it; one giving |A + B K| ≥ 1 has none.
    let half = fit.closed_loop((0.5 - fit.a) / fit.b);
    assert!((half.bound.unwrap() - 2.0 * fit.delta_max).abs() < 1e-9 * fit.delta_max);
    assert_eq!(fit.closed_loop(0.0).bound, None);
    assert_eq!(identify::invariant_bound(-0.5, 1.0), Some(2.0));
    // e ∈ E and |δ| ≤ δ_max ⇒ the next e ∈ E, for the worst δ too.
    for a_cl in [-0.8, -0.5, 0.0, 0.3, 0.9] {
        let d = 0.01;
        let bound = identify::invariant_bound(a_cl, d).unwrap();
        let mut e: f64 = bound;
        for _ in 0..200 {
            let delta = d * (2.0 * (rng.next_u64() as f64 / u64::MAX as f64) - 1.0);
            e = a_cl * e + delta;
            assert!(
                e.abs() <= bound * (1.0 + 1e-12),
                "a_cl {a_cl}: {e} > {bound}"
            );
        }
        // The worst δ (sign of a_cl e) reaches the bound: it is the smallest.
        let worst = a_cl.abs() * bound + d;
        assert!((worst - bound).abs() < 1e-12);
    }
}

#[test]
fn degenerate_logs_are_refused() {
    let step = |xd, u, xd_next| LoggedStep { xd, u, xd_next };
    let few = vec![
        step(0.5, 0.03, 0.5),
        step(0.6, 0.04, 0.6),
        step(0.4, 0.02, 0.45),
    ];
    assert!(matches!(
        identify::fit(&few),
        Err(IdentifyError::TooFewSteps { n: 3 })
    ));
    let constant_u: Vec<LoggedStep> = (0..10)
        .map(|i| step(0.5 + 0.01 * i as f64, 0.03, 0.5))
        .collect();
    assert!(matches!(
        identify::fit(&constant_u),
        Err(IdentifyError::ConstantInput { n: 10, .. })
    ));
    let constant_xd: Vec<LoggedStep> = (0..10)
        .map(|i| step(0.5, 0.03 + 0.001 * i as f64, 0.5))
        .collect();
    assert!(matches!(
        identify::fit(&constant_xd),
        Err(IdentifyError::ConstantVelocity { .. })
    ));
    // A closed loop with one target: u = u* + K (xd − v_d) exactly.
    let closed: Vec<LoggedStep> = (0..10)
        .map(|i| {
            let xd = 0.5 + 0.013 * (i as f64).sin();
            step(xd, 0.036 + 0.144 * (xd - 0.5), 0.5)
        })
        .collect();
    assert!(matches!(
        identify::fit(&closed),
        Err(IdentifyError::Collinear { .. })
    ));
    let mut bad = constant_u.clone();
    bad[4].u = f64::NAN;
    let e = identify::fit(&bad).unwrap_err();
    assert!(matches!(
        e,
        IdentifyError::NonFinite {
            step: 4,
            column: "u_k",
            ..
        }
    ));
    assert!(e.to_string().contains("CSV line 6"), "{e}");
}

#[test]
fn csv_logs_are_read_by_column_name() {
    let text = "u_k,extra,xd_next,xd_k\n0.03,x,0.52,0.5\n0.04, y ,0.41,0.55\n";
    let steps = identify::parse_csv(text, None).unwrap();
    assert_eq!(
        steps[1],
        LoggedStep {
            xd: 0.55,
            u: 0.04,
            xd_next: 0.41
        }
    );
    let e = identify::parse_csv("xd_k,u_k\n0.5,0.03\n", None).unwrap_err();
    assert!(
        matches!(
            e,
            IdentifyError::MissingColumn {
                column: "xd_next",
                ..
            }
        ),
        "{e}"
    );
    let e = identify::parse_csv("xd_k,u_k,xd_next\n0.5,abc,0.5\n", None).unwrap_err();
    assert!(
        e.to_string().contains("line 2") && e.to_string().contains("abc"),
        "{e}"
    );
    // Written rows read back to the same bits.
    let (steps, _) = map_steps(5, 1e-3, 2);
    let text: String = std::iter::once(identify::CSV_HEADER.to_owned())
        .chain(steps.iter().map(identify::csv_row))
        .map(|l| l + "\n")
        .collect();
    assert_eq!(identify::parse_csv(&text, None).unwrap(), steps);
}

// ---------------------------------------------------------------------
// Command line
// ---------------------------------------------------------------------

/// `sim --steps` logs a closed loop excited by target changes; the fit of
/// that log is the map's linearisation at the orbit to 1% (the 200 Hz loop
/// converges to the map at first order; target steps of ±0.05 m/s).
#[test]
fn sim_steps_log_identifies_the_orbit_s_dynamics() {
    let dir = Scratch::new("identify-sim-steps");
    let log = dir.join("steps.csv");
    let out = slipsearch(&command_line(
        "sim",
        &[
            "--duration",
            "20",
            "--retarget",
            "0.45@3s",
            "--retarget",
            "0.55@6s",
            "--retarget",
            "0.48@9s",
            "--retarget",
            "0.52@12s",
            "--retarget",
            "0.5@15s",
            "--steps",
            log.to_str().unwrap(),
            "--json",
        ],
    ));
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let sim: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let decisions = sim["steps"].as_array().unwrap();
    let steps = identify::read_csv(&log).unwrap();
    assert_eq!(steps.len(), decisions.len() - 1);
    for (k, s) in steps.iter().enumerate() {
        assert_eq!(s.xd, decisions[k]["velocity"][0].as_f64().unwrap());
        assert_eq!(s.u, decisions[k]["u"][0].as_f64().unwrap());
        assert_eq!(s.xd_next, decisions[k + 1]["velocity"][0].as_f64().unwrap());
    }
    let out = slipsearch(&["identify", "--log", log.to_str().unwrap(), "--json"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let fit: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let (_, (a, b)) = map_steps(1, 0.0, 1);
    let (fa, fb) = (fit["a"].as_f64().unwrap(), fit["b"].as_f64().unwrap());
    assert!(((fa - a) / a).abs() < 0.01, "A {fa} vs {a}");
    assert!(((fb - b) / b).abs() < 0.01, "B {fb} vs {b}");
    let dm = fit["delta_max"].as_f64().unwrap();
    // Deadbeat: A + B K = 0 to rounding, so the set is |e| ≤ δ_max.
    let bound = fit["deadbeat"]["bound"].as_f64().unwrap();
    assert!((bound - dm).abs() <= 1e-12 * dm, "{bound} vs {dm}");
    // Without target changes the loop logs u affine in xd: refused.
    let flat = dir.join("flat.csv");
    let out = slipsearch(&command_line("sim", &["--steps", flat.to_str().unwrap()]));
    assert_eq!(out.status.code(), Some(0));
    let out = slipsearch(&["identify", "--log", flat.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--retarget"));
}

#[test]
fn cli_degenerate_logs_exit_2() {
    let cases = [
        (
            "few.csv",
            "xd_k,u_k,xd_next\n0.5,0.03,0.5\n0.6,0.04,0.6\n",
            "too few",
        ),
        (
            "constant.csv",
            "xd_k,u_k,xd_next\n0.5,0.03,0.5\n0.6,0.03,0.6\n0.4,0.03,0.45\n0.55,0.03,0.5\n",
            "constant",
        ),
        (
            "nan.csv",
            "xd_k,u_k,xd_next\n0.5,0.03,0.5\n0.6,0.04,NaN\n0.4,0.02,0.45\n0.55,0.05,0.5\n",
            "not finite",
        ),
        (
            "columns.csv",
            "xd,u,next\n0.5,0.03,0.5\n",
            "no column `xd_k`",
        ),
    ];
    let dir = Scratch::new("identify-cli-logs");
    for (name, text, needle) in cases {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let out = slipsearch(&["identify", "--log", path.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {stderr}");
        assert!(stderr.contains(needle), "{name}: {stderr}");
        assert!(out.stdout.is_empty() && !stderr.contains("panicked"));
    }
    let out = slipsearch(&["identify", "--log", "/nonexistent/steps.csv"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/steps.csv"));
}
