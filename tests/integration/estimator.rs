//! The controller's flight-arc estimator (issue #15, item 5): against an
//! analytic ballistic arc with known noise, NaN samples, a finely
//! integrated arc of a lagged leg, and in closed loop (the issue's checks,
//! and `none` reproducing the direct measurement's published figures).

use slipsearch::controller::{ArcFit, Estimator, HeldThrust};
use slipsearch::params::Params;
use slipsearch::sim::{self, estimate_errors, Noise, Scenario, SimResult};

use crate::fixtures::{shipped_table, step_up, PUSH, TARGET};

/// The bound the issue's tracking figure (true apex `vx` − target, RMS) is
/// asserted at, seeds 1–3 (m/s; measured 0.011–0.016).
const TRACKING: f64 = 0.02;

/// A run of `scenario` on the pogox SLIP with the shipped table.
fn run(scenario: &Scenario) -> SimResult {
    let p = Params::pogox();
    let t = shipped_table();
    let r = sim::run(&p, p.controller(), t.gains(), scenario).unwrap();
    assert!(!r.fell, "fell: {:?}", r.failure);
    r
}

/// The issue's scenario: 60 s, 20 ms lag, 5 mm / 5 cm/s noise.
fn noisy(seed: u64, estimator: Estimator) -> Scenario {
    let mut sc = Scenario::new(60.0, TARGET);
    sc.lag = 0.02;
    sc.noise = Noise {
        position: 0.005,
        velocity: 0.05,
        seed,
    };
    sc.estimator = estimator;
    sc
}

/// A ballistic arc under a known, changing thrust: per tick `dt` the
/// acceleration `a_k` is held; the exact state after each tick.
struct Arc {
    dt: f64,
    accel: Vec<[f64; 3]>,
    p0: [f64; 3],
    v0: [f64; 3],
}

impl Arc {
    fn new(n: usize) -> Arc {
        let (m, g) = (2.5, 9.81);
        // A thrust and a leg angle that change every tick, as a swing does.
        let accel = (0..n)
            .map(|k| {
                let s = k as f64 / n as f64;
                let theta = 0.3 * (1.0 - s);
                let n = [libm::sin(theta), 0.1 * s, -libm::cos(theta)];
                ArcFit::thrust_accel(15.0 + 5.0 * s, n, m, g)
            })
            .collect();
        Arc {
            dt: 0.005,
            accel,
            p0: [1.0, -0.2, 0.6],
            v0: [0.5, 0.1, 2.3],
        }
    }

    /// The exact state at each of the `n` sample times (k dt).
    fn states(&self) -> Vec<([f64; 3], [f64; 3])> {
        let (mut p, mut v) = (self.p0, self.v0);
        let mut out = Vec::new();
        for a in &self.accel {
            out.push((p, v));
            for i in 0..3 {
                p[i] += v[i] * self.dt + 0.5 * a[i] * self.dt * self.dt;
                v[i] += a[i] * self.dt;
            }
        }
        out
    }

    /// Feeds the samples (noise `sp` m, `sv` m/s from `rng`; sample `k`
    /// replaced by NaN where `skip(k)`) to a fit of weight `w`; the last
    /// estimate.
    fn fit(
        &self,
        w: f64,
        noise: Option<(f64, f64, &mut sim::noise::Gaussian)>,
        skip: impl Fn(usize) -> bool,
    ) -> slipsearch::controller::ArcState {
        let mut fit = ArcFit::new(w);
        let mut noise = noise;
        let mut last = None;
        for (k, ((p, v), a)) in self.states().into_iter().zip(&self.accel).enumerate() {
            let (mut p, mut v) = (p, v);
            if let Some((sp, sv, rng)) = noise.as_mut() {
                for x in &mut p {
                    *x += *sp * rng.normal();
                }
                for x in &mut v {
                    *x += *sv * rng.normal();
                }
            }
            if skip(k) {
                p[0] = f64::NAN;
            }
            last = fit.add(k as f64 * self.dt, p, v).or(last);
            fit.hold(*a);
        }
        last.unwrap()
    }
}

/// Without noise the fit returns the exact state of the arc at its last
/// sample (the known motion is integrated exactly: constant acceleration
/// per tick).
#[test]
fn exact_on_a_noise_free_arc() {
    let arc = Arc::new(80);
    let (p, v) = *arc.states().last().unwrap();
    for w in [0.0, 0.01, 1.0] {
        let est = arc.fit(w, None, |_| false);
        for i in 0..3 {
            assert!((est.position[i] - p[i]).abs() < 1e-12, "{w}: {est:?}");
            assert!((est.velocity[i] - v[i]).abs() < 1e-12, "{w}: {est:?}");
        }
        assert_eq!(est.samples, 80);
    }
}

/// The velocity estimate's spread over 4000 noisy arcs is the weighted
/// least-squares theory: `var v̂ = σ_p² / (S2 − S1²/n + w n)`, `w = (σ_p/σ_v)²`,
/// which for positions alone (w = 0) is `12 σ_p² / (N T²)` up to
/// `(N² − 1)/N²`; and the estimate is unbiased.
#[test]
fn velocity_variance_is_the_least_squares_theory() {
    let n = 80;
    let arc = Arc::new(n);
    let (_, v_true) = *arc.states().last().unwrap();
    let trials = 4000;
    let mut rng = sim::noise::Gaussian::new(11);
    for (sp, sv) in [(0.005, 1e9), (0.005, 0.05)] {
        let w = if sv > 1e8 { 0.0 } else { (sp / sv) * (sp / sv) };
        let errs: Vec<f64> = (0..trials)
            .map(|_| arc.fit(w, Some((sp, sv, &mut rng)), |_| false).velocity[0] - v_true[0])
            .collect();
        let mean = errs.iter().sum::<f64>() / trials as f64;
        let var = errs.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (trials - 1) as f64;
        // Sample times s_k = k dt.
        let s: Vec<f64> = (0..n).map(|k| k as f64 * arc.dt).collect();
        let s1: f64 = s.iter().sum();
        let s2: f64 = s.iter().map(|x| x * x).sum();
        let theory = sp * sp / (s2 - s1 * s1 / n as f64 + w * n as f64);
        if w == 0.0 {
            // The textbook form with T = N dt: S2 − S1²/n = dt² N (N² − 1)/12.
            let t_span = n as f64 * arc.dt;
            let textbook = 12.0 * sp * sp / (n as f64 * t_span * t_span);
            let exact_ratio = (n * n) as f64 / (n * n - 1) as f64;
            assert!((theory / textbook - exact_ratio).abs() < 1e-9);
        }
        // The sample variance of 4000 draws has a relative SE of sqrt(2/4000)
        // = 2.2 %: 5 SE.
        assert!(
            (var / theory - 1.0).abs() < 0.11,
            "σ_v {sv}: var {var:e}, theory {theory:e}"
        );
        assert!(
            mean.abs() < 5.0 * (theory / trials as f64).sqrt(),
            "bias {mean}"
        );
    }
}

/// The leg lagging its command (`θ' = (θc − θ)/τ`, τ = 20 ms), the
/// command and the thrust changing every tick: the truth integrated as one
/// ODE by RK4 with 2000 steps a tick (independent of [`HeldThrust`]'s
/// closed form and quadrature). A fit told the held thrusts
/// ([`ArcFit::hold_thrust`]) returns the exact state at its latest sample
/// and at a marked one (to 1e-10); told only the commanded legs
/// ([`ArcFit::hold`], the lag ignored) it is off by millimetres per second.
#[test]
fn exact_on_a_lagged_arc() {
    let (m, g, lag, dt, n) = (2.5, 9.81, 0.02, 0.005, 90);
    let command = |k: usize| {
        let s = k as f64 / n as f64;
        ([0.25 * (1.0 - 2.0 * s), 0.05 * s], 14.0 + 6.0 * s)
    };
    let ode = |y: &[f64; 8], cmd: [f64; 2], thrust: f64| -> [f64; 8] {
        let n = slipsearch::controller::foot_direction([y[0], y[1]]);
        let a = thrust / m;
        [
            (cmd[0] - y[0]) / lag,
            (cmd[1] - y[1]) / lag,
            y[5],
            y[6],
            y[7],
            -a * n[0],
            -a * n[1],
            -a * n[2] - g,
        ]
    };
    // θx, θy, p, v.
    let mut y = [0.1, 0.0, 0.0, 0.0, 0.5, 0.6, 0.0, 2.0];
    let mut exact = Vec::new();
    let mut fit = ArcFit::new(0.01);
    let mut unlagged = ArcFit::new(0.01);
    let mut marked = None;
    for k in 0..n {
        let (p, v) = ([y[2], y[3], y[4]], [y[5], y[6], y[7]]);
        exact.push((p, v));
        fit.add(k as f64 * dt, p, v);
        unlagged.add(k as f64 * dt, p, v);
        if k == 40 {
            fit.mark();
            marked = Some((p, v));
        }
        let (cmd, thrust) = command(k);
        fit.hold_thrust(HeldThrust {
            specific: thrust / m,
            g,
            from: [y[0], y[1]],
            to: cmd,
            lag,
        });
        unlagged.hold(ArcFit::thrust_accel(
            thrust,
            slipsearch::controller::foot_direction(cmd),
            m,
            g,
        ));
        let steps = 2000;
        let h = dt / steps as f64;
        for _ in 0..steps {
            let add = |y: &[f64; 8], k: &[f64; 8], c: f64| {
                let mut o = *y;
                for (o, k) in o.iter_mut().zip(k) {
                    *o += c * k;
                }
                o
            };
            let k1 = ode(&y, cmd, thrust);
            let k2 = ode(&add(&y, &k1, 0.5 * h), cmd, thrust);
            let k3 = ode(&add(&y, &k2, 0.5 * h), cmd, thrust);
            let k4 = ode(&add(&y, &k3, h), cmd, thrust);
            for i in 0..8 {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    }
    let (p, v) = *exact.last().unwrap();
    let (_, est) = fit.latest().unwrap();
    let (mp, mv) = marked.unwrap();
    let at = fit.at_mark().unwrap();
    for i in 0..3 {
        assert!((est.position[i] - p[i]).abs() < 1e-10, "{est:?} {p:?}");
        assert!((est.velocity[i] - v[i]).abs() < 1e-10, "{est:?} {v:?}");
        assert!((at.position[i] - mp[i]).abs() < 1e-10, "{at:?} {mp:?}");
        assert!((at.velocity[i] - mv[i]).abs() < 1e-10, "{at:?} {mv:?}");
    }
    let (_, off) = unlagged.latest().unwrap();
    assert!((off.velocity[0] - v[0]).abs() > 1e-3, "{off:?} {v:?}");
}

/// A NaN sample is skipped: the estimate is the fit of the other samples
/// (the known motion still advanced over the skipped ticks), and the fit
/// goes on.
#[test]
fn nan_samples_are_skipped() {
    let arc = Arc::new(60);
    let (p, v) = *arc.states().last().unwrap();
    let skip = |k: usize| k % 7 == 3 || k == 59;
    let est = arc.fit(0.01, None, skip);
    for i in 0..3 {
        assert!((est.position[i] - p[i]).abs() < 1e-12, "{est:?}");
        assert!((est.velocity[i] - v[i]).abs() < 1e-12, "{est:?}");
    }
    assert_eq!(est.samples as usize, (0..60).filter(|&k| !skip(k)).count());
    // With noise: the batch weighted least squares of the finite samples
    // alone, solved here from the exact known motion (independent of the
    // fit's running sums), forward velocity.
    let (sp, sv, w) = (0.005, 0.05, 0.01);
    let with_nan = arc.fit(w, Some((sp, sv, &mut sim::noise::Gaussian::new(3))), skip);
    let mut rng = sim::noise::Gaussian::new(3);
    let states = arc.states();
    let (mut n, mut s1, mut s2, mut sy, mut ssy, mut su) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (k, (p, v)) in states.iter().enumerate() {
        // The same draws, in the same order, as `Arc::fit`.
        let noise_p: Vec<f64> = (0..3).map(|_| sp * rng.normal()).collect();
        let noise_v: Vec<f64> = (0..3).map(|_| sv * rng.normal()).collect();
        if skip(k) {
            continue;
        }
        let s = k as f64 * arc.dt;
        // Known motion since the first sample: the state less the free line.
        let known_p = p[0] - arc.p0[0] - arc.v0[0] * s;
        let known_v = v[0] - arc.v0[0];
        let y = p[0] + noise_p[0] - known_p;
        let u = v[0] + noise_v[0] - known_v;
        n += 1.0;
        s1 += s;
        s2 += s * s;
        sy += y;
        ssy += s * y;
        su += u;
    }
    let det = n * (s2 + w * n) - s1 * s1;
    let v0 = (n * (ssy + w * su) - s1 * sy) / det;
    let v_last = v0 + (v[0] - arc.v0[0]);
    assert!(
        (with_nan.velocity[0] - v_last).abs() < 1e-12,
        "{} vs {v_last}",
        with_nan.velocity[0]
    );
}

/// With 5 mm / 5 cm/s noise and a 20 ms lag (modelled by the controller,
/// the default), the apex velocity the controller decides on is within
/// 0.005 m/s RMS (and 0.01 max) of the true apex's over 60 s (seeds 1–3),
/// and — the issue's figure — the true apexes are within TRACKING m/s RMS
/// of the target (measured: README, "The apex-state estimator"); the
/// direct measurement's errors are over ten (decided) and five (tracking)
/// times larger.
#[test]
fn the_true_apex_velocity_tracks_the_target_within_the_issue_bound() {
    for seed in 1..=3 {
        let arc = run(&noisy(seed, Estimator::arc_for_noise(0.005, 0.05)));
        let none = run(&noisy(seed, Estimator::None));
        let (ea, en) = (
            estimate_errors(&arc, &noisy(seed, Estimator::None)),
            estimate_errors(&none, &noisy(seed, Estimator::None)),
        );
        assert!(ea.count > 30, "{ea:?}");
        assert!(
            ea.vx.rms <= 0.005 && ea.vx.max < 0.01,
            "seed {seed}: {ea:?}"
        );
        assert!(ea.tracking_vx.rms <= TRACKING, "seed {seed}: {ea:?}");
        assert!(ea.vx.rms * 10.0 < en.vx.rms, "seed {seed}: {ea:?} {en:?}");
        assert!(ea.z.rms * 4.0 < en.z.rms, "seed {seed}: {ea:?} {en:?}");
        assert!(
            ea.tracking_vx.rms * 5.0 < en.tracking_vx.rms,
            "seed {seed}: {ea:?} {en:?}"
        );
    }
}

/// `none` is the paper's direct measurement as it was before the
/// estimator: it reproduces the figures the README published for it (the
/// six seeds' mean apex `vx`, printed to three digits: 0.456, 0.492,
/// 0.462, 0.488, 0.448, 0.465) and the issue's measured RMS apex error
/// against the target, 0.09–0.15 m/s (max 0.29) for seeds 1–3.
#[test]
fn none_reproduces_the_direct_measurement() {
    let published = [0.456, 0.492, 0.462, 0.488, 0.448, 0.465];
    for (seed, want) in (1..=6).zip(published) {
        let sc = noisy(seed, Estimator::None);
        let r = run(&sc);
        let mean = r.apexes.iter().map(|a| a.vx).sum::<f64>() / r.apexes.len() as f64;
        assert!((mean - want).abs() <= 0.0005, "seed {seed}: {mean}");
        if seed <= 3 {
            let e = estimate_errors(&r, &sc).tracking_vx;
            assert!(e.rms >= 0.085 && e.rms <= 0.155, "seed {seed}: {e:?}");
            assert!(e.max <= 0.295, "seed {seed}: {e:?}");
        }
    }
}

/// Without noise the estimator changes no apex (true or decided) by more
/// than 1e-6 m/s or 1e-6 m — steady, with a push, on a step — against
/// `none` with the same lag model: without a lag, and with a 20 ms lag
/// that both model (measured up to 4.9e-7 m/s steady and with the push).
/// On the step with the lag the bound is 1e-4 m/s (measured 3.2e-5): the
/// modelled leg starts each flight at the liftoff angle to the estimated
/// foothold, which after the step's touchdown (placed half a tick back)
/// is off by millimetres, and the fit subtracts that leg's motion.
/// Without the lag model (the paper's controller, the commanded leg taken
/// for the applied one) the apexes move by up to 1.9e-2 m/s.
#[test]
fn without_noise_the_estimator_changes_nothing() {
    let steady = Scenario::new(20.0, TARGET);
    let mut push = steady.clone();
    push.pushes.push(PUSH);
    let mut step = steady.clone();
    step.ground = step_up();
    for lag in [0.0, 0.02] {
        for (name, sc) in [("steady", &steady), ("push", &push), ("step", &step)] {
            let mut sc = sc.clone();
            sc.lag = lag;
            sc.lag_model = Some(lag);
            let bound = if lag > 0.0 && name == "step" {
                1e-4
            } else {
                1e-6
            };
            let mut none = sc.clone();
            none.estimator = Estimator::None;
            let (a, b) = (run(&sc), run(&none));
            assert_eq!(a.apexes.len(), b.apexes.len(), "{name} {lag}");
            for (x, y) in a.apexes.iter().zip(&b.apexes) {
                assert!(
                    (x.vx - y.vx).abs() < bound && (x.z - y.z).abs() < 1e-6,
                    "{name} {lag}: {x:?} {y:?}"
                );
            }
            for (x, y) in a.decisions.iter().zip(&b.decisions) {
                assert!(
                    (x.velocity[0] - y.velocity[0]).abs() < bound && (x.z - y.z).abs() < 1e-6,
                    "{name} {lag}: {x:?} {y:?}"
                );
            }
        }
    }
    // Without the lag model the fit takes the commanded leg for the
    // applied one.
    let mut unmodelled = steady.clone();
    unmodelled.lag = 0.02;
    unmodelled.lag_model = Some(0.0);
    let mut none = unmodelled.clone();
    none.estimator = Estimator::None;
    let (a, b) = (run(&unmodelled), run(&none));
    let worst = a
        .apexes
        .iter()
        .zip(&b.apexes)
        .map(|(x, y)| (x.vx - y.vx).abs())
        .fold(0.0, f64::max);
    assert!(worst > 1e-3, "{worst}");
}

/// The lag model's default (docs/model.md §8): the plant's lag with the
/// flight-arc estimator, none with `none` (the paper's controller), an
/// explicit `lag_model` either way; and without noise the modelled lag's
/// feed-forward takes out the lag's steady offset (+0.021 m/s unmodelled):
/// 60 s at 20 ms, the true apexes within 1e-3 m/s RMS of the target.
#[test]
fn the_lag_model_defaults_to_the_plants_lag() {
    let mut sc = Scenario::new(60.0, TARGET);
    sc.lag = 0.02;
    assert_eq!(sc.modelled_lag(), 0.02);
    let mut none = sc.clone();
    none.estimator = Estimator::None;
    assert_eq!(none.modelled_lag(), 0.0);
    none.lag_model = Some(0.01);
    assert_eq!(none.modelled_lag(), 0.01);
    let modelled = estimate_errors(&run(&sc), &sc).tracking_vx;
    let mut off = sc.clone();
    off.lag_model = Some(0.0);
    let unmodelled = estimate_errors(&run(&off), &off).tracking_vx;
    assert!(modelled.rms < 1e-3, "{modelled:?}");
    assert!(unmodelled.rms > 0.015, "{unmodelled:?}");
}

/// In the controller, NaN measurements in flight are skipped without
/// poisoning the fit: driven along the exact flight its own commands give
/// (thrust along the commanded leg, held per tick), from rising flight to
/// the apex, the controller decides on the exact apex-tick velocity and
/// ballistic height with every fifth measurement NaN as without any.
#[test]
fn nan_measurements_do_not_poison_the_controller() {
    use slipsearch::controller::{foot_direction, Controller, Measurement};
    let p = Params::pogox();
    let table = shipped_table();
    let decide = |nan_every: usize| {
        let mut ctl = Controller::new(p.controller(), table.gains(), 0.0).unwrap();
        let dt = ctl.config().dt();
        let (mut pos, mut vel) = ([0.0, 0.0, 0.8], [0.45, 0.0, 1.5]);
        for k in 0..400 {
            let mut m = Measurement {
                position: pos,
                velocity: vel,
                contact: false,
                target: TARGET,
            };
            if nan_every > 0 && k % nan_every == 2 {
                m.position[0] = f64::NAN;
            }
            let cmd = ctl.tick(&m);
            if let Some(d) = ctl.apex() {
                // The decision's height: the ballistic apex from the tick's
                // state (under the CLF's varying thrust the fit has to
                // subtract), and its velocity.
                let g_e = ctl.config().g_e();
                let z = pos[2] + vel[2] * vel[2] / (2.0 * g_e);
                assert!((d.z - z).abs() < 1e-9, "{} vs {z}", d.z);
                return (d.velocity[0], vel[0], k);
            }
            let a = ArcFit::thrust_accel(cmd.thrust, foot_direction(cmd.leg), p.m, p.g);
            for i in 0..3 {
                pos[i] += vel[i] * dt + 0.5 * a[i] * dt * dt;
                vel[i] += a[i] * dt;
            }
        }
        panic!("no apex decided");
    };
    let (clean, truth, k) = decide(0);
    let (with_nan, truth_nan, k_nan) = decide(5);
    assert!(k > 50 && k == k_nan, "{k} {k_nan}");
    assert!((clean - truth).abs() < 1e-9, "{clean} vs {truth}");
    assert!(
        (with_nan - truth_nan).abs() < 1e-9,
        "{with_nan} vs {truth_nan}"
    );
}
