//! Alternating frequency-time (AFT) evaluation of the harmonic-balance residual and its
//! Jacobian.
//!
//! Unknowns: the real Fourier coefficients of every state, y_i(tau) = c0_i + sum_k (a_ki cos k
//! tau + b_ki sin k tau), k = 1..H, stored harmonic-major: index `h * n + i` with h = 0 for c0,
//! 2k - 1 for a_k and 2k for b_k. The residual is the Galerkin balance of y' = g(y, tau) with
//! y' = w dy/dtau:
//! - mean: -G0_i (or c0_i - value for a pinned state),
//! - cos k: w k b_ki - Ga_ki, sin k: -w k a_ki - Gb_ki,
//!
//! with G the coefficients of g sampled at N equidistant phases tau_j = 2 pi j / N (inverse
//! transform, evaluation, forward transform). The Jacobian dG/dY follows from the sample
//! Jacobians J(tau_j) = dg/dy: for each entry v(tau) = J_il(tau), the products of the trig
//! basis reduce to its cosine and sine means C(p) = mean(v cos p tau), S(p) = mean(v sin p tau)
//! for p = 0..2H (product-to-sum formulas), so one transform of length N per non-zero entry
//! builds its whole (2H + 1) x (2H + 1) block. The transforms are direct sums over tables of
//! cos and sin planned once per (H, N): at N <= 512 and 2H + 1 <= 65 rows they cost less than
//! the model's evaluations (docs/hb.md).

use super::Periodic;
use faer::Mat;
use std::f64::consts::PI;

/// Equidistant samples of one period with their trig tables.
#[derive(Debug, Clone)]
pub struct Table {
    /// Samples per period.
    pub samples: usize,
    /// cos(p tau_j) for p = 0..=2H, `[p * N + j]`.
    cos: Vec<f64>,
    /// sin(p tau_j) for p = 0..=2H, `[p * N + j]`.
    sin: Vec<f64>,
}

impl Table {
    fn new(harmonics: usize, samples: usize) -> Table {
        assert!(samples > 4 * harmonics, "AFT needs N > 4H samples");
        let np = 2 * harmonics + 1;
        let mut cos = vec![0.0; np * samples];
        let mut sin = vec![0.0; np * samples];
        for p in 0..np {
            for j in 0..samples {
                let a = 2.0 * PI * ((p * j) % samples) as f64 / samples as f64;
                cos[p * samples + j] = a.cos();
                sin[p * samples + j] = a.sin();
            }
        }
        Table { samples, cos, sin }
    }

    fn tau(&self, j: usize) -> f64 {
        2.0 * PI * j as f64 / self.samples as f64
    }

    fn synthesise(&self, harmonics: usize, y: &[f64], n: usize) -> Vec<f64> {
        let ns = self.samples;
        let mut out = vec![0.0; ns * n];
        for j in 0..ns {
            let row = &mut out[j * n..(j + 1) * n];
            row.copy_from_slice(&y[..n]);
            for k in 1..=harmonics {
                let (c, s) = (self.cos[k * ns + j], self.sin[k * ns + j]);
                let (a, b) = (
                    &y[(2 * k - 1) * n..2 * k * n],
                    &y[2 * k * n..(2 * k + 1) * n],
                );
                for i in 0..n {
                    row[i] += a[i] * c + b[i] * s;
                }
            }
        }
        out
    }

    fn analyse(&self, harmonics: usize, v: &[f64], n: usize) -> Vec<f64> {
        let ns = self.samples;
        let mut out = vec![0.0; (2 * harmonics + 1) * n];
        let inv = 1.0 / ns as f64;
        for j in 0..ns {
            let row = &v[j * n..(j + 1) * n];
            for i in 0..n {
                out[i] += row[i] * inv;
            }
            for k in 1..=harmonics {
                let (c, s) = (
                    2.0 * inv * self.cos[k * ns + j],
                    2.0 * inv * self.sin[k * ns + j],
                );
                for i in 0..n {
                    out[(2 * k - 1) * n + i] += row[i] * c;
                    out[2 * k * n + i] += row[i] * s;
                }
            }
        }
        out
    }
}

/// The Fourier grid of one harmonic count H: N samples for the Jacobian and the synthesis,
/// and N_r >= N samples for the residual (oversampling the cheap evaluations of g where a
/// contact switches far inside one sample interval, A36).
#[derive(Debug, Clone)]
pub struct Grid {
    /// Harmonics H.
    pub harmonics: usize,
    /// Samples per period N of the Jacobian.
    pub samples: usize,
    /// Samples per period N_r of the residual.
    pub residual_samples: usize,
    jac: Table,
    res: Table,
}

/// The default sample count for H harmonics: the power of two at least 8 (2H + 1) and at least
/// 128 (docs/hb.md).
pub fn default_samples(harmonics: usize) -> usize {
    (8 * (2 * harmonics + 1)).max(128).next_power_of_two()
}

impl Grid {
    /// The grid for `harmonics` H with `samples` N for both the Jacobian and the residual
    /// (N > 4H so that the Jacobian's 2H-th harmonic products are not aliased).
    pub fn new(harmonics: usize, samples: usize) -> Grid {
        Grid::oversampled(harmonics, samples, samples)
    }

    /// The grid with `samples` N for the Jacobian and `residual_samples` for the residual.
    pub fn oversampled(harmonics: usize, samples: usize, residual_samples: usize) -> Grid {
        let jac = Table::new(harmonics, samples);
        let res = if residual_samples == samples {
            jac.clone()
        } else {
            Table::new(harmonics, residual_samples)
        };
        Grid {
            harmonics,
            samples,
            residual_samples,
            jac,
            res,
        }
    }

    /// Rows of the coefficient vector per state: 2H + 1.
    pub fn rows(&self) -> usize {
        2 * self.harmonics + 1
    }

    /// Phase tau_j (rad) of sample `j` of the N (Jacobian) samples.
    pub fn tau(&self, j: usize) -> f64 {
        self.jac.tau(j)
    }

    /// Values of every state at the N samples, `[j * n + i]`, from the coefficients `y`.
    pub fn synthesise(&self, y: &[f64], n: usize) -> Vec<f64> {
        self.jac.synthesise(self.harmonics, y, n)
    }

    /// Fourier coefficients (c0, a_k, b_k) of N samples `v` (`[j * n + i]`), harmonic-major.
    pub fn analyse(&self, v: &[f64], n: usize) -> Vec<f64> {
        self.jac.analyse(self.harmonics, v, n)
    }

    /// The coefficients of `y` (any H) padded or cut to this grid's H.
    pub fn resize(&self, y: &[f64], n: usize) -> Vec<f64> {
        let mut out = vec![0.0; self.rows() * n];
        let m = out.len().min(y.len());
        out[..m].copy_from_slice(&y[..m]);
        out
    }

    /// The coefficients of g(y(tau), tau) over the N_r residual samples.
    fn rhs_coefficients<S: Periodic + ?Sized>(&self, sys: &S, y: &[f64]) -> Vec<f64> {
        let n = sys.dim();
        let t = &self.res;
        let ys = t.synthesise(self.harmonics, y, n);
        let mut g = vec![0.0; ys.len()];
        for j in 0..t.samples {
            sys.rhs(
                &ys[j * n..(j + 1) * n],
                t.tau(j),
                &mut g[j * n..(j + 1) * n],
            );
        }
        t.analyse(self.harmonics, &g, n)
    }

    /// The sample Jacobians dg/dy at the N samples of coefficients `y`,
    /// `[j * n * n + r * n + c]`.
    ///
    /// Sequential on purpose: one residual or Jacobian takes a few milliseconds, and a
    /// fork-join that fine loses more than it gains where the cores are shared with other
    /// work (measured: the bench's branch 3.97 s on one thread, 5.67 s on two with these
    /// loops in parallel, docs/performance.md); the parallelism is over whole points instead.
    pub fn sample_jacobians<S: Periodic + ?Sized>(&self, sys: &S, y: &[f64]) -> Vec<f64> {
        let n = sys.dim();
        let ys = self.synthesise(y, n);
        let mut jac = vec![0.0; self.samples * n * n];
        for (j, jj) in jac.chunks_mut(n * n).enumerate() {
            sys.jacobian(&ys[j * n..(j + 1) * n], self.tau(j), jj);
        }
        jac
    }
}

/// Residual, Jacobian and frequency derivative at one point.
#[derive(Debug, Clone)]
pub struct Linearised {
    /// Residual R (state units per second), length (2H + 1) n.
    pub r: Vec<f64>,
    /// dR/dY, square (2H + 1) n.
    pub j: Mat<f64>,
    /// dR/dw (state units), length (2H + 1) n.
    pub dw: Vec<f64>,
    /// The sample Jacobians at the point, `[j * n * n + r * n + c]` (reused by the Floquet
    /// product, [`super::floquet::product`]).
    pub samples: Vec<f64>,
}

/// The HB residual of coefficients `y` at frequency `omega` (rad/s).
pub fn residual<S: Periodic + ?Sized>(sys: &S, grid: &Grid, y: &[f64], omega: f64) -> Vec<f64> {
    balance(sys, grid, y, omega, &grid.rhs_coefficients(sys, y))
}

/// The balance w D Y - G (mean rows -G0, or the pinning rows) from the coefficients `gc` of g.
fn balance<S: Periodic + ?Sized>(
    sys: &S,
    grid: &Grid,
    y: &[f64],
    omega: f64,
    gc: &[f64],
) -> Vec<f64> {
    let n = sys.dim();
    let mut r: Vec<f64> = gc.iter().map(|g| -g).collect();
    for k in 1..=grid.harmonics {
        let wk = omega * k as f64;
        for i in 0..n {
            r[(2 * k - 1) * n + i] += wk * y[2 * k * n + i];
            r[2 * k * n + i] -= wk * y[(2 * k - 1) * n + i];
        }
    }
    for p in sys.pinned() {
        r[p.row] = y[p.state] - p.value;
    }
    r
}

/// Residual, Jacobian dR/dY and dR/dw of coefficients `y` at `omega` (rad/s).
pub fn linearise<S: Periodic + ?Sized>(sys: &S, grid: &Grid, y: &[f64], omega: f64) -> Linearised {
    let n = sys.dim();
    let ns = grid.samples;
    let hh = grid.harmonics;
    let rows = grid.rows();
    let m = rows * n;
    let jac = grid.sample_jacobians(sys, y);
    let r = balance(sys, grid, y, omega, &grid.rhs_coefficients(sys, y));
    let mut jm = Mat::<f64>::zeros(m, m);
    let np = 2 * hh + 1;
    let (mut cp, mut sp) = (vec![0.0; np], vec![0.0; np]);
    let inv = 1.0 / ns as f64;
    for il in 0..n {
        for ll in 0..n {
            let v = |j: usize| jac[j * n * n + il * n + ll];
            if (0..ns).all(|j| v(j) == 0.0) {
                continue;
            }
            for p in 0..np {
                let (cr, sr) = (
                    &grid.jac.cos[p * ns..(p + 1) * ns],
                    &grid.jac.sin[p * ns..(p + 1) * ns],
                );
                let (mut c, mut s) = (0.0, 0.0);
                for j in 0..ns {
                    let x = v(j);
                    c += x * cr[j];
                    s += x * sr[j];
                }
                cp[p] = c * inv;
                sp[p] = s * inv;
            }
            let cc = |p: isize| cp[p.unsigned_abs()];
            let ss = |p: isize| {
                if p < 0 {
                    -sp[(-p) as usize]
                } else {
                    sp[p as usize]
                }
            };
            // dG_(row harmonic, state il) / dY_(column harmonic, state ll).
            let put = |jm: &mut Mat<f64>, hr: usize, hc: usize, val: f64| {
                jm[(hr * n + il, hc * n + ll)] -= val;
            };
            put(&mut jm, 0, 0, cc(0));
            for mm in 1..=hh {
                let mi = mm as isize;
                put(&mut jm, 0, 2 * mm - 1, cc(mi));
                put(&mut jm, 0, 2 * mm, ss(mi));
            }
            for k in 1..=hh {
                let ki = k as isize;
                put(&mut jm, 2 * k - 1, 0, 2.0 * cc(ki));
                put(&mut jm, 2 * k, 0, 2.0 * ss(ki));
                for mm in 1..=hh {
                    let mi = mm as isize;
                    put(&mut jm, 2 * k - 1, 2 * mm - 1, cc(ki - mi) + cc(ki + mi));
                    put(&mut jm, 2 * k - 1, 2 * mm, ss(mi + ki) + ss(mi - ki));
                    put(&mut jm, 2 * k, 2 * mm - 1, ss(ki + mi) + ss(ki - mi));
                    put(&mut jm, 2 * k, 2 * mm, cc(ki - mi) - cc(ki + mi));
                }
            }
        }
    }
    let mut dw = vec![0.0; m];
    for k in 1..=hh {
        let kf = k as f64;
        for i in 0..n {
            jm[((2 * k - 1) * n + i, 2 * k * n + i)] += omega * kf;
            jm[(2 * k * n + i, (2 * k - 1) * n + i)] -= omega * kf;
            dw[(2 * k - 1) * n + i] = kf * y[2 * k * n + i];
            dw[2 * k * n + i] = -kf * y[(2 * k - 1) * n + i];
        }
    }
    for p in sys.pinned() {
        for c in 0..m {
            jm[(p.row, c)] = 0.0;
        }
        jm[(p.row, p.state)] = 1.0;
        dw[p.row] = 0.0;
    }
    Linearised {
        r,
        j: jm,
        dw,
        samples: jac,
    }
}

/// The first-harmonic phasor a_1 - i b_1 of state `i` (state units): the projection
/// (2/N) sum y_j exp(-i tau_j) of `experiments::stiffness::first_harmonic`.
pub fn phasor(y: &[f64], n: usize, i: usize) -> num_complex::Complex64 {
    num_complex::Complex64::new(y[n + i], -y[2 * n + i])
}
