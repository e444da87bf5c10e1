//! The Dormand–Prince 8(5,3) pair with its 7th-order dense output, as in
//! Hairer, Nørsett & Wanner, *Solving ODEs I* (2nd ed., 1993), §II.5 and
//! §II.10, and their code `DOP853` (`dop853.f`, version of 25 April 1996
//! with the corrections of 4 March 2002). The numbers are the 30-digit
//! decimals of `dop853.f`'s `PARAMETER` statements, transcribed unchanged;
//! the tests check them against the order conditions of every rooted tree.
//!
//! # The step
//!
//! Twelve stages, the last at `c12 = 1`; indices here run from 0
//! (`k[0] = k1`, Hairer's `a_ij` is `A[i − 1][j − 1]`):
//!
//! ```text
//! k_i = f(t0 + C[i] h, y0 + h Σ_{j<i} A[i][j] k_j),   i = 0 … 11
//! y1  = y0 + h Σ_i B[i] k_i                             (order 8)
//! k13 = f(t0 + h, y1)                                   (FSAL: the next step's k1)
//! ```
//!
//! # The error estimate (`DP86CO`)
//!
//! Two embedded estimates, of orders 5 and 3, combined so that the estimate
//! behaves like `O(h⁸)` and stays robust when one of them vanishes by chance:
//!
//! ```text
//! sk_n   = atol_n + rtol_n max(|y0_n|, |y1_n|)                 n = 1 … N components
//! err5_n = h Σ_i ER[i] k_{i,n}                                  (5th-order estimate)
//! err3_n = h (Σ_i B[i] k_{i,n} − BHH[0] k1_n − BHH[1] k9_n − BHH[2] k12_n)
//! E5² = Σ_n (err5_n/sk_n)²,   E3² = Σ_n (err3_n/sk_n)²
//! err = E5² / sqrt(N (E5² + 0.01 E3²))      (err = 0 if E5² + 0.01 E3² = 0)
//! ```
//!
//! `h Σ ER k` is `y1 − ŷ5` with the 5th-order solution `ŷ5 = y0 + h Σ (B − ER) k`,
//! and `h (Σ B k − BHH·(k1, k9, k12))` is `y1 − ŷ3` with the 3rd-order
//! solution `ŷ3 = y0 + h (BHH[0] k1 + BHH[1] k9 + BHH[2] k12)` (the tests
//! check both orders). The step is accepted when `err ≤ 1`; the new step
//! is `h_new = h / clamp(err^(1/8) / safe, 1/6, 1/0.333)` in `DOP853`
//! (`safe = 0.9`, exponent `1/8 − 0.2 β` with Lund stabilisation `β`).
//!
//! # The dense output (after an accepted step)
//!
//! Three more stages, 14 to 16, which use `k13` (the FSAL stage) and each
//! other; with `k[12] = k13`:
//!
//! ```text
//! k_{13+m} = f(t0 + C_EXTRA[m] h, y0 + h Σ_{j<13+m} A_EXTRA[m][j] k_j),   m = 0, 1, 2
//! ```
//!
//! Then, on `t = t0 + θ h`, `θ ∈ [0, 1]`, `θ1 = 1 − θ` (`CONTD8`):
//!
//! ```text
//! y(θ) = r0 + θ (r1 + θ1 (r2 + θ (r3 + θ1 (r4 + θ (r5 + θ1 (r6 + θ r7))))))
//! r0 = y0
//! r1 = y1 − y0
//! r2 = h k1 − r1
//! r3 = r1 − h k13 − r2
//! r4 = h Σ_{j=0}^{15} D[0][j] k_j,   r5 = h Σ D[1][j] k_j,
//! r6 = h Σ D[2][j] k_j,              r7 = h Σ D[3][j] k_j
//! ```
//!
//! (Hairer's `d4j … d7j` are `D[0][j − 1] … D[3][j − 1]`.) It matches `y0`,
//! `y1`, `h k1` and `h k13` at the ends and is of order 7: written
//! `y(θ) = y0 + h Σ b_j(θ) k_j`, its weights satisfy the order conditions
//! with `1/γ(t)` replaced by `θ^ρ(t)/γ(t)` for every tree of up to 7
//! vertices.

#![allow(
    clippy::excessive_precision,
    reason = "the digits as published in dop853.f, kept in full"
)]

/// Number of stages of a step.
pub const STAGES: usize = 12;

/// Nodes `c_i` of the twelve stages.
pub const C: [f64; 12] = [
    0.0,
    0.526001519587677318785587544488e-1,
    0.789002279381515978178381316732e-1,
    0.118350341907227396726757197510,
    0.281649658092772603273242802490,
    0.333333333333333333333333333333,
    0.25,
    0.307692307692307692307692307692,
    0.651282051282051282051282051282,
    0.6,
    0.857142857142857142857142857142,
    1.0,
];

/// The matrix `a_ij` (strictly lower triangular: row `i` uses `k_0 … k_{i−1}`).
pub const A: [[f64; 12]; 12] = [
    [0.0; 12],
    [
        5.26001519587677318785587544488e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        1.97250569845378994544595329183e-2,
        5.91751709536136983633785987549e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        2.95875854768068491816892993775e-2,
        0.0,
        8.87627564304205475450678981324e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        2.41365134159266685502369798665e-1,
        0.0,
        -8.84549479328286085344864962717e-1,
        9.24834003261792003115737966543e-1,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        3.7037037037037037037037037037e-2,
        0.0,
        0.0,
        1.70828608729473871279604482173e-1,
        1.25467687566822425016691814123e-1,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        3.7109375e-2,
        0.0,
        0.0,
        1.70252211019544039314978060272e-1,
        6.02165389804559606850219397283e-2,
        -1.7578125e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        3.70920001185047927108779319836e-2,
        0.0,
        0.0,
        1.70383925712239993810214054705e-1,
        1.07262030446373284651809199168e-1,
        -1.53194377486244017527936158236e-2,
        8.27378916381402288758473766002e-3,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        6.24110958716075717114429577812e-1,
        0.0,
        0.0,
        -3.36089262944694129406857109825,
        -8.68219346841726006818189891453e-1,
        2.75920996994467083049415600797e1,
        2.01540675504778934086186788979e1,
        -4.34898841810699588477366255144e1,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        4.77662536438264365890433908527e-1,
        0.0,
        0.0,
        -2.48811461997166764192642586468,
        -5.90290826836842996371446475743e-1,
        2.12300514481811942347288949897e1,
        1.52792336328824235832596922938e1,
        -3.32882109689848629194453265587e1,
        -2.03312017085086261358222928593e-2,
        0.0,
        0.0,
        0.0,
    ],
    [
        -9.3714243008598732571704021658e-1,
        0.0,
        0.0,
        5.18637242884406370830023853209,
        1.09143734899672957818500254654,
        -8.14978701074692612513997267357,
        -1.85200656599969598641566180701e1,
        2.27394870993505042818970056734e1,
        2.49360555267965238987089396762,
        -3.0467644718982195003823669022,
        0.0,
        0.0,
    ],
    [
        2.27331014751653820792359768449,
        0.0,
        0.0,
        -1.05344954667372501984066689879e1,
        -2.00087205822486249909675718444,
        -1.79589318631187989172765950534e1,
        2.79488845294199600508499808837e1,
        -2.85899827713502369474065508674,
        -8.87285693353062954433549289258,
        1.23605671757943030647266201528e1,
        6.43392746015763530355970484046e-1,
        0.0,
    ],
];

/// Weights `b_i` of the 8th-order solution.
pub const B: [f64; 12] = [
    5.42937341165687622380535766363e-2,
    0.0,
    0.0,
    0.0,
    0.0,
    4.45031289275240888144113950566,
    1.89151789931450038304281599044,
    -5.8012039600105847814672114227,
    3.1116436695781989440891606237e-1,
    -1.52160949662516078556178806805e-1,
    2.01365400804030348374776537501e-1,
    4.47106157277725905176885569043e-2,
];

/// Error weights of the 5th-order estimate (Hairer's `er1 … er12`):
/// `err5 = h Σ ER[i] k_i = y1 − ŷ5`.
pub const ER: [f64; 12] = [
    0.1312004499419488073250102996e-1,
    0.0,
    0.0,
    0.0,
    0.0,
    -0.1225156446376204440720569753e1,
    -0.4957589496572501915214079952,
    0.1664377182454986536961530415e1,
    -0.3503288487499736816886487290,
    0.3341791187130174790297318841,
    0.8192320648511571246570742613e-1,
    -0.2235530786388629525884427845e-1,
];

/// Weights of the 3rd-order solution (Hairer's `bhh1 … bhh3`), acting on
/// `k1`, `k9` and `k12` (`k[0]`, `k[8]`, `k[11]`).
pub const BHH: [f64; 3] = [
    0.244094488188976377952755905512,
    0.733846688281611857341361741547,
    0.220588235294117647058823529412e-1,
];

/// The stages `BHH` acts on (indices into `k`).
pub const BHH_STAGES: [usize; 3] = [0, 8, 11];

/// Nodes of the dense-output stages 14, 15, 16.
pub const C_EXTRA: [f64; 3] = [0.1, 0.2, 0.777777777777777777777777777778];

/// Rows of the dense-output stages 14, 15, 16 over `k1 … k16` (`k[12]` is
/// the FSAL stage `k13 = f(t0 + h, y1)`); row `m` uses `k_j` for `j < 13 + m`.
pub const A_EXTRA: [[f64; 16]; 3] = [
    [
        5.61675022830479523392909219681e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        2.53500210216624811088794765333e-1,
        -2.46239037470802489917441475441e-1,
        -1.24191423263816360469010140626e-1,
        1.5329179827876569731206322685e-1,
        8.20105229563468988491666602057e-3,
        7.56789766054569976138603589584e-3,
        -8.298e-3,
        0.0,
        0.0,
        0.0,
    ],
    [
        3.18346481635021405060768473261e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        2.83009096723667755288322961402e-2,
        5.35419883074385676223797384372e-2,
        -5.49237485713909884646569340306e-2,
        0.0,
        0.0,
        -1.08347328697249322858509316994e-4,
        3.82571090835658412954920192323e-4,
        -3.40465008687404560802977114492e-4,
        1.41312443674632500278074618366e-1,
        0.0,
        0.0,
    ],
    [
        -4.28896301583791923408573538692e-1,
        0.0,
        0.0,
        0.0,
        0.0,
        -4.69762141536116384314449447206,
        7.68342119606259904184240953878,
        4.06898981839711007970213554331,
        3.56727187455281109270669543021e-1,
        0.0,
        0.0,
        0.0,
        -1.39902416515901462129418009734e-3,
        2.9475147891527723389556272149,
        -9.15095847217987001081870187138,
        0.0,
    ],
];

/// Coefficients of `r4 … r7` of the dense output over `k1 … k16` (Hairer's
/// `d4j`, `d5j`, `d6j`, `d7j`).
pub const D: [[f64; 16]; 4] = [
    [
        -0.84289382761090128651353491142e1,
        0.0,
        0.0,
        0.0,
        0.0,
        0.56671495351937776962531783590,
        -0.30689499459498916912797304727e1,
        0.23846676565120698287728149680e1,
        0.21170345824450282767155149946e1,
        -0.87139158377797299206789907490,
        0.22404374302607882758541771650e1,
        0.63157877876946881815570249290,
        -0.88990336451333310820698117400e-1,
        0.18148505520854727256656404962e2,
        -0.91946323924783554000451984436e1,
        -0.44360363875948939664310572000e1,
    ],
    [
        0.10427508642579134603413151009e2,
        0.0,
        0.0,
        0.0,
        0.0,
        0.24228349177525818288430175319e3,
        0.16520045171727028198505394887e3,
        -0.37454675472269020279518312152e3,
        -0.22113666853125306036270938578e2,
        0.77334326684722638389603898808e1,
        -0.30674084731089398182061213626e2,
        -0.93321305264302278729567221706e1,
        0.15697238121770843886131091075e2,
        -0.31139403219565177677282850411e2,
        -0.93529243588444783865713862664e1,
        0.35816841486394083752465898540e2,
    ],
    [
        0.19985053242002433820987653617e2,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.38703730874935176555105901742e3,
        -0.18917813819516756882830838328e3,
        0.52780815920542364900561016686e3,
        -0.11573902539959630126141871134e2,
        0.68812326946963000169666922661e1,
        -0.10006050966910838403183860980e1,
        0.77771377980534432092869265740,
        -0.27782057523535084065932004339e1,
        -0.60196695231264120758267380846e2,
        0.84320405506677161018159903784e2,
        0.11992291136182789328035130030e2,
    ],
    [
        -0.25693933462703749003312586129e2,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.15418974869023643374053993627e3,
        -0.23152937917604549567536039109e3,
        0.35763911791061412378285349910e3,
        0.93405324183624310003907691704e2,
        -0.37458323136451633156875139351e2,
        0.10409964950896230045147246184e3,
        0.29840293426660503123344363579e2,
        -0.43533456590011143754432175058e2,
        0.96324553959188282948394950600e2,
        -0.39177261675615439165231486172e2,
        -0.14972683625798562581422125276e3,
    ],
];

#[cfg(test)]
mod tests {
    use super::super::order::{
        nested_weights, row_sum_defect, show, unit, Conditions, Expect, Matrix,
    };
    use super::*;

    /// Tolerance of the order conditions: seen ≤ 5e-15 (30-digit decimals
    /// rounded to f64, entries up to 44 in `A` and 5e2 in `D`); a relative
    /// error of 1e-13 in one coefficient fails it (`a_wrong_digit_is_caught`).
    const TOL: f64 = 1e-14;

    /// The step and dense-output stages as one 16-stage tableau: stages
    /// 1–12, the FSAL stage 13 (`c = 1`, row `B`), stages 14–16.
    fn extended() -> (Vec<f64>, Matrix) {
        let mut c = C.to_vec();
        c.push(1.0);
        c.extend_from_slice(&C_EXTRA);
        let mut a: Matrix = A
            .iter()
            .map(|row| [&row[..], &[0.0; 16 - STAGES]].concat())
            .collect();
        a.push([&B[..], &[0.0; 16 - STAGES]].concat());
        a.extend(A_EXTRA.iter().map(|row| row.to_vec()));
        (c, a)
    }

    fn pad(w: &[f64]) -> Vec<f64> {
        [w, &vec![0.0; 16 - w.len()][..]].concat()
    }

    /// The dense output's `r1 … r7` as weights on `k1 … k16` (module docs).
    fn dense_rows() -> Vec<Vec<f64>> {
        let b = pad(&B);
        let (e1, e13) = (unit(16, 0), unit(16, 12));
        let r2: Vec<f64> = (0..16).map(|i| e1[i] - b[i]).collect();
        let r3: Vec<f64> = (0..16).map(|i| b[i] - e13[i] - r2[i]).collect();
        let mut r = vec![b, r2, r3];
        r.extend(D.iter().map(|row| row.to_vec()));
        r
    }

    #[test]
    fn rows_sum_to_nodes() {
        let (c, a) = extended();
        let defect = row_sum_defect(&a, &c);
        eprintln!("dop853 row-sum defect: {defect:.1e}");
        // Rows of up to 1e2 in magnitude, 30-digit decimals rounded to f64.
        assert!(defect < 1e-13, "{defect:e}");
    }

    #[test]
    fn the_step_is_of_order_8() {
        let (_, a) = extended();
        let cond = Conditions::new(9, &a);
        let b = pad(&B);
        let expect = Expect {
            order: 8,
            tol: TOL,
            miss: 1e-8,
        };
        let r = cond.assert_order("dop853 b", &b, 1.0, expect);
        eprintln!("dop853 b: {}", show(&r));
    }

    /// `B − ER` is the 5th-order solution `err5` compares with.
    #[test]
    fn the_error_weights_are_those_of_a_5th_order_solution() {
        let (_, a) = extended();
        let cond = Conditions::new(6, &a);
        let b5: Vec<f64> = B.iter().zip(ER).map(|(b, e)| b - e).collect();
        let b5 = pad(&b5);
        let expect = Expect {
            order: 5,
            tol: TOL,
            miss: 1e-8,
        };
        let r = cond.assert_order("dop853 b − er", &b5, 1.0, expect);
        eprintln!("dop853 b − er: {}", show(&r));
    }

    /// `BHH` on `k1, k9, k12` is the 3rd-order solution `err3` compares
    /// with.
    #[test]
    fn bhh_is_a_3rd_order_solution() {
        let (_, a) = extended();
        let cond = Conditions::new(4, &a);
        let mut b3 = vec![0.0; 16];
        for (w, &j) in BHH.iter().zip(&BHH_STAGES) {
            b3[j] = *w;
        }
        let expect = Expect {
            order: 3,
            tol: TOL,
            miss: 1e-8,
        };
        let r = cond.assert_order("dop853 bhh", &b3, 1.0, expect);
        eprintln!("dop853 bhh: {}", show(&r));
    }

    /// The continuous extension built from the nested form is of order 7 at
    /// every θ tried, and is the step itself at θ = 1.
    #[test]
    fn the_dense_output_is_of_order_7() {
        let (_, a) = extended();
        let cond = Conditions::new(8, &a);
        let r = dense_rows();
        let mut worst = vec![0.0_f64; 8];
        for theta in [0.1, 0.25, 0.5, 0.75, 0.9] {
            let w = nested_weights(&r, theta);
            let expect = Expect {
                order: 7,
                tol: TOL,
                miss: 1e-8,
            };
            let res = cond.assert_order("dop853 dense", &w, theta, expect);
            for (x, y) in worst.iter_mut().zip(res) {
                *x = x.max(y);
            }
        }
        eprintln!("dop853 dense: {}", show(&worst));
        let w = nested_weights(&r, 1.0);
        for (x, y) in w.iter().zip(pad(&B)) {
            assert!((x - y).abs() < 1e-13, "{x} vs {y}");
        }
    }

    /// One coefficient (`a98`, −43.5) off by 1e-13 relative: the order-8
    /// conditions fail the tolerance.
    #[test]
    fn a_wrong_digit_is_caught() {
        let (_, mut a) = extended();
        a[8][7] *= 1.0 + 1e-13;
        let r = Conditions::new(8, &a).residuals(&pad(&B), 1.0);
        assert!(r.iter().any(|&x| x > TOL), "{}", show(&r));
    }
}
