//! Harmonic balance (HB) for periodically forced first-order systems y' = g(y, w t), with
//! alternating frequency-time evaluation (AFT, [`aft`]), pseudo-arclength continuation in
//! frequency with fold detection ([`continuation`]), Floquet stability from the monodromy
//! matrix ([`floquet`]) and the planetary roller screw with its screw held ([`prs`], the `frf`
//! command). Method, references and limits: docs/hb.md; assumptions A34 to A37 of
//! docs/model.md.
//!
//! The core is generic: anything that implements [`Periodic`] can be balanced, which is how the
//! tests check it against a hand-derived describing-function solution of a one-degree-of-freedom
//! oscillator with a dead zone.

pub mod aft;
pub mod band;
pub mod continuation;
pub mod floquet;
pub mod prs;
pub mod shooting;
pub mod vibro;

/// A first-order system whose forcing depends on time only through the forcing phase
/// tau = w t (rad): y'(t) = g(y, tau). The period in tau is 2 pi whatever the frequency w.
pub trait Periodic: Sync {
    /// Number of states n.
    fn dim(&self) -> usize;
    /// Writes g(y, tau) (state units per second) into `dy` for state `y` at forcing phase
    /// `tau` (rad).
    fn rhs(&self, y: &[f64], tau: f64, dy: &mut [f64]);
    /// Typical magnitude of state `i` (state units): it sets the difference steps of the sample
    /// Jacobians and the floor of the unknowns' scaling.
    fn scale(&self, i: usize) -> f64;
    /// [`Periodic::rhs`] into `dy` and [`Periodic::jacobian`] into `jac` at the same (`y`,
    /// `tau`), the values of the two calls: what the variational equations evaluate at every
    /// stage. A system whose laws give their values with their partials overrides it to
    /// evaluate them once.
    fn rhs_and_jacobian(&self, y: &[f64], tau: f64, dy: &mut [f64], jac: &mut [f64]) {
        self.rhs(y, tau, dy);
        self.jacobian(y, tau, jac);
    }
    /// The structurally non-zero entries (row, column) of [`Periodic::jacobian`] when it is
    /// exact (analytic), each once; `None` (the default) when it is a difference approximation.
    /// With a pattern, the variational equations of shooting and of the Floquet multipliers
    /// integrate J w over it ([`shooting::period_map`], [`floquet::integrated_monodromy`]);
    /// without one they fall back to differences of perturbed copies.
    fn exact_jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        None
    }
    /// Means (harmonic 0) pinned to a value instead of balanced: the zero modes that make the
    /// mean block singular or nearly so (docs/model.md A35).
    fn pinned(&self) -> Vec<Pin> {
        Vec::new()
    }
    /// Number of Floquet multipliers that belong to zero modes and are listed apart as neutral
    /// (docs/model.md A37); by default one per pinned state.
    fn neutral(&self) -> usize {
        self.pinned().len()
    }
    /// Writes the sample Jacobian dg/dy at (`y`, `tau`) into `jac` (row-major n x n) by central
    /// differences with steps eps^(1/3) max(|y_i|, scale_i). The AFT residual does not depend
    /// on it; only Newton's rate does (docs/hb.md).
    fn jacobian(&self, y: &[f64], tau: f64, jac: &mut [f64]) {
        let n = self.dim();
        let mut yp = y.to_vec();
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        let eps = f64::EPSILON.cbrt();
        for c in 0..n {
            let h = eps * y[c].abs().max(self.scale(c));
            yp[c] = y[c] + h;
            self.rhs(&yp, tau, &mut fp);
            yp[c] = y[c] - h;
            self.rhs(&yp, tau, &mut fm);
            yp[c] = y[c];
            for r in 0..n {
                jac[r * n + c] = (fp[r] - fm[r]) / (2.0 * h);
            }
        }
    }
}

/// A pinned mean: the mean balance of state `row` is replaced by c0 of `state` = `value`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pin {
    /// State whose mean equation (harmonic 0 row) is replaced.
    pub row: usize,
    /// State whose mean is fixed.
    pub state: usize,
    /// The fixed mean (state units).
    pub value: f64,
}

/// Largest harmonic count accepted (docs/hb.md): above it the dense Jacobian of
/// (2H + 1) n unknowns of the 21-state model passes 1300 rows and a point costs seconds.
pub const MAX_HARMONICS: usize = 32;

/// `out[c * n + r] += sum over the pattern's (r, l) of jac[r * n + l] * w[c * n + l] * scale`
/// for every column c of `w` (columns of length n, `w.len() / n` of them): the sparse product
/// J W of the variational equations.
pub fn sparse_product(
    pattern: &[(usize, usize)],
    jac: &[f64],
    n: usize,
    w: &[f64],
    scale: f64,
    out: &mut [f64],
) {
    let cols = w.len() / n;
    for &(r, l) in pattern {
        let a = jac[r * n + l] * scale;
        if a == 0.0 {
            continue;
        }
        for c in 0..cols {
            out[c * n + r] += a * w[c * n + l];
        }
    }
}

/// `out[r * cols + c] += sum over the pattern's (r, l) of jac[r * n + l] * w[l * cols + c] *
/// scale` for every column c < `cols` of the row-major n x cols matrix `w`: the sparse product
/// J W of the variational equations with W stored by rows. Each entry adds the same terms in
/// the same order as [`sparse_product`] does on W stored by columns, so the two agree bit for
/// bit; here the inner loop runs over contiguous columns, which the compiler vectorises.
pub fn sparse_product_rows(
    pattern: &[(usize, usize)],
    jac: &[f64],
    n: usize,
    cols: usize,
    w: &[f64],
    scale: f64,
    out: &mut [f64],
) {
    for &(r, l) in pattern {
        let a = jac[r * n + l] * scale;
        if a == 0.0 {
            continue;
        }
        let (o, x) = (
            &mut out[r * cols..(r + 1) * cols],
            &w[l * cols..(l + 1) * cols],
        );
        for (oc, xc) in o.iter_mut().zip(x) {
            *oc += a * xc;
        }
    }
}

/// A time-domain view of a [`Periodic`] system at frequency `omega` (rad/s), for the
/// integrators: y' = g(y, omega t).
#[derive(Debug, Clone, Copy)]
pub struct AtFrequency<'a, S: ?Sized> {
    /// The system.
    pub sys: &'a S,
    /// Forcing frequency w (rad/s).
    pub omega: f64,
}

impl<S: Periodic + ?Sized> crate::solver::OdeSystem for AtFrequency<'_, S> {
    fn dim(&self) -> usize {
        self.sys.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        self.sys.rhs(y, self.omega * t, dy);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// The product with W stored by rows gives the column layout's entries bit for bit, on a
    /// random pattern (with zeros in it) and random W, 21 states and 22 columns as in shooting.
    #[test]
    fn the_row_product_repeats_the_column_product() {
        let (n, cols) = (21, 22);
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(3);
        let pattern: Vec<(usize, usize)> = (0..n * n)
            .filter(|_| rng.random_range(0.0..1.0) < 0.3)
            .map(|i| (i / n, i % n))
            .collect();
        let jac: Vec<f64> = (0..n * n)
            .map(|_| {
                if rng.random_range(0.0..1.0) < 0.2 {
                    0.0
                } else {
                    rng.random_range(-1e6..1e6)
                }
            })
            .collect();
        // W by columns: w_col[c * n + r]; by rows: w_row[r * cols + c].
        let w_col: Vec<f64> = (0..n * cols).map(|_| rng.random_range(-1.0..1.0)).collect();
        let w_row: Vec<f64> = (0..n * cols)
            .map(|i| w_col[(i % cols) * n + i / cols])
            .collect();
        let (mut out_col, mut out_row) = (vec![0.0; n * cols], vec![0.0; n * cols]);
        sparse_product(&pattern, &jac, n, &w_col, 0.37, &mut out_col);
        sparse_product_rows(&pattern, &jac, n, cols, &w_row, 0.37, &mut out_row);
        for r in 0..n {
            for c in 0..cols {
                assert_eq!(
                    out_row[r * cols + c].to_bits(),
                    out_col[c * n + r].to_bits(),
                    "entry ({r}, {c})"
                );
            }
        }
    }
}
