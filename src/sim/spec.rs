//! The command line's spellings of a scenario's disturbances:
//!
//! ```text
//! --push 10N@3s+0.1s     force (N) @ start (s) + duration (s)
//! --step 0.12m@2m        rise (m) @ position (m); negative rise: a step down
//! --retarget 1@5s        new forward velocity (m/s) @ time (s); 0.4,0.3@5s in 3-D
//! --noise 0.005          position σ (m); velocity σ = 10 × that (per s) …
//! --noise 0.005,0.05     … or given: position σ (m), velocity σ (m/s)
//! ```
//!
//! Units are optional; when given they must be the ones shown.

use super::{GroundStep, Noise, Push, Retarget};

/// A number with an optional unit suffix.
fn quantity(text: &str, unit: &str) -> Option<f64> {
    let t = text.trim();
    let t = t.strip_suffix(unit).unwrap_or(t).trim();
    let v: f64 = t.parse().ok()?;
    v.is_finite().then_some(v)
}

/// `F[N]@T[s]+D[s]`, the force along `axis` (0: x, 1: y).
pub fn push(text: &str, axis: usize) -> Result<Push, String> {
    let err =
        || format!("`{text}` is not FORCE@START+DURATION, e.g. 10N@3s+0.1s (N, s; duration > 0)");
    let (f, rest) = text.split_once('@').ok_or_else(err)?;
    let (start, duration) = rest.split_once('+').ok_or_else(err)?;
    let (f, start, duration) = (
        quantity(f, "N").ok_or_else(err)?,
        quantity(start, "s").ok_or_else(err)?,
        quantity(duration, "s").ok_or_else(err)?,
    );
    if start < 0.0 || duration <= 0.0 {
        return Err(err());
    }
    let mut force = [0.0; 2];
    force[axis.min(1)] = f;
    Ok(Push {
        force,
        start,
        duration,
    })
}

/// `RISE[m]@X[m]`.
pub fn step(text: &str) -> Result<GroundStep, String> {
    let err =
        || format!("`{text}` is not RISE@POSITION, e.g. 0.12m@2m (negative rise: a step down)");
    let (rise, x) = text.split_once('@').ok_or_else(err)?;
    Ok(GroundStep {
        x: quantity(x, "m").ok_or_else(err)?,
        rise: quantity(rise, "m").ok_or_else(err)?,
    })
}

/// `VX[,VY]@T[s]`.
pub fn retarget(text: &str) -> Result<Retarget, String> {
    let err = || format!("`{text}` is not VX@TIME or VX,VY@TIME, e.g. 1@5s or 0.4,0.3@5s (m/s, s)");
    let (v, t) = text.split_once('@').ok_or_else(err)?;
    let (vx, vy) = match v.split_once(',') {
        Some((a, b)) => (a, Some(b)),
        None => (v, None),
    };
    let t = quantity(t, "s").ok_or_else(err)?;
    if t < 0.0 {
        return Err(err());
    }
    Ok(Retarget {
        t,
        v_x: quantity(vx, "m/s").ok_or_else(err)?,
        v_y: match vy {
            Some(b) => quantity(b, "m/s").ok_or_else(err)?,
            None => 0.0,
        },
    })
}

/// `POS[,VEL]` with the seed.
pub fn noise(text: &str, seed: u64) -> Result<Noise, String> {
    let err = || {
        format!(
            "`{text}` is not POSITION_SIGMA or POSITION_SIGMA,VELOCITY_SIGMA, e.g. 0.005 or \
             0.005,0.05 (m, m/s; ≥ 0)"
        )
    };
    let (pos, vel) = match text.split_once(',') {
        Some((a, b)) => (
            quantity(a, "m").ok_or_else(err)?,
            Some(quantity(b, "m/s").ok_or_else(err)?),
        ),
        None => (quantity(text, "m").ok_or_else(err)?, None),
    };
    let vel = vel.unwrap_or(10.0 * pos);
    if pos < 0.0 || vel < 0.0 {
        return Err(err());
    }
    Ok(Noise {
        position: pos,
        velocity: vel,
        seed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spellings() {
        let p = push("10N@3s+0.1s", 0).unwrap();
        assert_eq!((p.force, p.start, p.duration), ([10.0, 0.0], 3.0, 0.1));
        let p = push("-5@1+0.2", 1).unwrap();
        assert_eq!(p.force, [0.0, -5.0]);
        for bad in [
            "10N@3s",
            "10N@-1s+0.1s",
            "10N@3s+0s",
            "xN@3s+1s",
            "10kN@3s+0.1s",
            "inf@1+1",
        ] {
            assert!(push(bad, 0).is_err(), "{bad}");
        }
        let s = step("0.12m@2m").unwrap();
        assert_eq!((s.rise, s.x), (0.12, 2.0));
        assert_eq!(step("-0.05@4").unwrap().rise, -0.05);
        assert!(step("0.12m").is_err());
        let r = retarget("0.4,0.3@2s").unwrap();
        assert_eq!((r.v_x, r.v_y, r.t), (0.4, 0.3, 2.0));
        assert_eq!(retarget("1@5").unwrap().v_y, 0.0);
        assert!(retarget("1@-5").is_err());
        let n = noise("0.005", 3).unwrap();
        assert_eq!((n.position, n.velocity, n.seed), (0.005, 0.05, 3));
        assert_eq!(noise("0.005,0.02", 0).unwrap().velocity, 0.02);
        assert!(noise("-1", 0).is_err());
    }
}
