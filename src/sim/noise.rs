//! Seeded Gaussian sensor noise, reproducible on every platform and with
//! every version of this crate: xoshiro256++ (Blackman & Vigna, 2019)
//! seeded through SplitMix64, and the Box–Muller transform.

/// A deterministic source of standard normal numbers.
#[derive(Clone, Debug)]
pub struct Gaussian {
    s: [u64; 4],
    /// The second number of the last Box–Muller pair.
    spare: Option<f64>,
}

impl Gaussian {
    /// A generator from a seed (any value, 0 included).
    pub fn new(seed: u64) -> Gaussian {
        let mut x = seed;
        let mut next = || {
            // SplitMix64.
            x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        };
        Gaussian {
            s: [next(), next(), next(), next()],
            spare: None,
        }
    }

    /// The next 64 random bits (xoshiro256++).
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let out = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        out
    }

    /// A uniform number in `(0, 1]` (53 random bits).
    fn uniform_open0(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal number.
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // libm's functions (pure Rust), so the numbers are the same on
        // every platform.
        let r = libm::sqrt(-2.0 * libm::log(self.uniform_open0()));
        let phi = core::f64::consts::TAU * self.uniform_open0();
        let (s, c) = (libm::sin(phi), libm::cos(phi));
        self.spare = Some(r * s);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sample mean and variance of 200 000 draws are those of N(0, 1)
    /// within five standard errors.
    #[test]
    fn moments_are_standard_normal() {
        let mut g = Gaussian::new(7);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| g.normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        // SE of the mean 1/sqrt(n), of the variance sqrt(2/n).
        assert!(mean.abs() < 5.0 / (n as f64).sqrt(), "{mean}");
        assert!((var - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(), "{var}");
        // P(|z| > 2) = 0.0455.
        let tail = xs.iter().filter(|x| x.abs() > 2.0).count() as f64 / n as f64;
        assert!((tail - 0.0455).abs() < 0.003, "{tail}");
    }

    /// xoshiro256++'s first outputs from the state [1, 2, 3, 4], as an
    /// independent Python transcription of the published algorithm
    /// (Blackman & Vigna, "Scrambled linear pseudorandom number
    /// generators", 2021) prints them.
    #[test]
    fn xoshiro_reference_values() {
        let mut g = Gaussian {
            s: [1, 2, 3, 4],
            spare: None,
        };
        let first: Vec<u64> = (0..3).map(|_| g.next_u64()).collect();
        assert_eq!(first, [41943041, 58720359, 3588806011781223]);
    }
}
