//! The canonical conservative SLIP of Seyfarth, Geyer & Herr (J Exp Biol
//! 206:2547, 2003, Fig. 6): m = 80 kg, l0 = 1 m, k = 20 kN/m, energy of
//! 5 m/s at 1 m apex. The paper's return map for α0 = 68° (from the
//! ground) has a stable fixed point; Seyfarth et al. (J Biomech 35:649,
//! 2002) find self-stable running in a narrow band of angles around it.

use slipsearch::analysis::canonical::{
    BandOptions, CanonicalSlip, EdgeKind, FixedPoint, ScanOptions, SlipConstants,
};
use slipsearch::model::map::{Apex, PoincareMap};

/// The angle of attack of the paper's Fig. 6 [deg from the ground].
const ALPHA_DEG: f64 = 68.0;

/// Energy conservation of the step: the map integrates at rtol = 1e-10, so
/// the speed at the next apex matches the energy to ~1e-10 m/s; 1e-8 leaves
/// two digits of margin.
const ENERGY_SPEED_TOL: f64 = 1e-8;

/// A fixed point is refined to 1e-12 m on a map accurate to ~1e-10 m, so one
/// more step lands on it to well within 1e-8 m.
const FIXED_POINT_TOL: f64 = 1e-8;

/// Cross-check values at α0 = 68°, from an independent pure-Python RK4
/// integration of the same conservative SLIP (stance in Cartesian
/// coordinates about the foot, fixed step 2e-5 s, liftoff by bisection on
/// the last step, flight in closed form; slope by the same Richardson-
/// extrapolated central difference, h = 4.6e-4 m, which agrees with a
/// plain central difference at h = 5e-5 m to 2e-6). Tolerances cover its
/// truncation error.
const CROSS_CHECK_Y: f64 = 0.940_267_1;
const CROSS_CHECK_Y_TOL: f64 = 1e-6;
const CROSS_CHECK_SLOPE: f64 = -0.161_307_6;
const CROSS_CHECK_SLOPE_TOL: f64 = 1e-6;

fn slip() -> CanonicalSlip {
    CanonicalSlip::seyfarth_2003().expect("the Seyfarth preset is valid")
}

/// The stable fixed point at 68°.
fn stable_at_68(slip: &mut CanonicalSlip, options: &ScanOptions) -> FixedPoint {
    let scan = slip
        .fixed_points(ALPHA_DEG.to_radians(), options)
        .expect("valid options");
    *scan.stable().expect("a stable fixed point at 68°")
}

#[test]
fn energy_is_five_metres_per_second_at_one_metre() {
    let slip = slip();
    // ½ · 80 · 25 + 80 · 9.81 · 1
    assert!((slip.energy() - 1784.8).abs() < 1e-9);
    assert!((slip.max_height() - 1784.8 / (80.0 * 9.81)).abs() < 1e-12);
    let p = slip.params();
    assert!(p.is_conservative());
    assert_eq!((p.m, p.l0, p.k, p.g), (80.0, 1.0, 20_000.0, 9.81));
    assert_eq!((p.rtol, p.atol), (1e-10, 1e-12));
}

#[test]
fn stable_fixed_point_at_68_degrees() {
    let mut slip = slip();
    let p = stable_at_68(&mut slip, &ScanOptions::default());
    assert!(p.slope.abs() < 1.0, "slope {}", p.slope);
    let y_td = ALPHA_DEG.to_radians().sin(); // l0 = 1 m
    assert!(
        p.y > y_td && p.y < slip.max_height(),
        "y* = {} m outside ({y_td}, {})",
        p.y,
        slip.max_height()
    );
    assert!(
        (p.y - CROSS_CHECK_Y).abs() < CROSS_CHECK_Y_TOL,
        "y* = {}",
        p.y
    );
    assert!(
        (p.slope - CROSS_CHECK_SLOPE).abs() < CROSS_CHECK_SLOPE_TOL,
        "slope {}",
        p.slope
    );
    // It is a fixed point: one more step returns to it.
    let y_next = slip.return_map(p.y, ALPHA_DEG.to_radians()).expect("step");
    assert!(
        (y_next - p.y).abs() < FIXED_POINT_TOL,
        "P(y*) − y* = {}",
        y_next - p.y
    );
}

#[test]
fn energy_is_conserved_over_the_step() {
    let mut slip = slip();
    let fp = stable_at_68(&mut slip, &ScanOptions::default());
    let c = SlipConstants::SEYFARTH_2003;
    let e = slip.energy();
    let speed = |y: f64| (2.0 * (e - c.m * c.g * y) / c.m).sqrt();
    // The one-step map of the crate, independently of the canonical module.
    let mut map = PoincareMap::new(*slip.params());
    let u = (90.0 - ALPHA_DEG).to_radians();
    let r = map
        .step(
            Apex {
                z: fp.y,
                xd: speed(fp.y),
            },
            u,
            fp.y,
        )
        .expect("the step succeeds");
    assert!(
        (r.v_next - speed(r.z_next)).abs() < ENERGY_SPEED_TOL,
        "v_next = {}, energy says {}",
        r.v_next,
        speed(r.z_next)
    );
    // Nothing is added or lost: no thrust, no damper, the leg leaves at rest length.
    assert_eq!(r.thrust_impulse, 0.0);
    assert_eq!(r.damper_work, 0.0);
    assert!(r.s_lo.abs() < 1e-9, "s_lo = {}", r.s_lo);
}

#[test]
fn mirror_image_runs_backwards_to_the_same_height() {
    let mut slip = slip();
    let fp = stable_at_68(&mut slip, &ScanOptions::default());
    let mut map = PoincareMap::new(*slip.params());
    let u = (90.0 - ALPHA_DEG).to_radians();
    let y = fp.y + 0.01;
    let v = slip.speed_at(y).expect("feasible height");
    let ahead = map.next_apex(Apex { z: y, xd: v }, u, y).expect("forward");
    let behind = map
        .next_apex(Apex { z: y, xd: -v }, -u, y)
        .expect("backward");
    assert!((ahead.z_next - behind.z_next).abs() < 1e-9);
    assert!((ahead.v_next + behind.v_next).abs() < 1e-9);
}

#[test]
fn halving_the_slope_step_keeps_four_decimals() {
    let mut slip = slip();
    let h = slip.params().rtol.cbrt() * slip.constants().l0;
    let full = stable_at_68(&mut slip, &ScanOptions::default());
    let half = stable_at_68(
        &mut slip,
        &ScanOptions {
            slope_step: Some(0.5 * h),
            ..ScanOptions::default()
        },
    );
    assert!(
        (full.slope - half.slope).abs() < 5e-5,
        "{} vs {}",
        full.slope,
        half.slope
    );
}

#[test]
fn sixty_eight_degrees_lies_inside_the_stable_band() {
    let mut slip = slip();
    let options = BandOptions {
        tol_deg: 1e-3,
        ..BandOptions::default()
    };
    let band = slip.stable_band(&options).expect("the band is found");
    let (lo, hi) = band.degrees();
    assert!(lo < ALPHA_DEG && ALPHA_DEG < hi, "band [{lo}, {hi}]°");
    // Flatter legs lose the fixed points in a saddle-node, steeper ones
    // lose stability through slope −1.
    assert_eq!(band.lo.kind, EdgeKind::SaddleNode);
    assert_eq!(band.hi.kind, EdgeKind::PeriodDoubling);
    for edge in [band.lo, band.hi] {
        assert!((edge.inside_deg - edge.outside_deg).abs() <= options.tol_deg);
        assert!(edge.point.slope.abs() > 0.95, "slope {}", edge.point.slope);
    }
    // The independent RK4 integration (see CROSS_CHECK_Y) puts the
    // saddle-node between 66.30° and 66.31° (min of P − y changes sign)
    // and has slope −1.0000 at 68.8536°; the edges here are bisected to
    // 1e-3°, so each lies within 5e-4° of the true one.
    assert!((66.30..66.31).contains(&lo), "lower edge {lo}°");
    assert!((68.852..68.855).contains(&hi), "upper edge {hi}°");
}
