//! Pseudo-arclength continuation of harmonic-balance solutions in frequency (Keller's method as
//! in Krack & Gross 2019, ch. 4, and NLvib): tangent predictor, Newton corrector on the
//! hyperplane orthogonal to the tangent, step control from the corrector's iteration count,
//! fold detection by a sign change of the tangent's frequency component with secant refinement.
//!
//! Scaled unknowns: z = (u, lambda) with u = Y / (s_i sqrt(n)) per state i (s_i the state's
//! amplitude on the current solution, floored at its typical size, so a 100 % change of every
//! state's amplitude counts about 1) and lambda = ln w, so that steps are relative in
//! frequency over the decades of a sweep. Residual rows are scaled by 1 / (w s_i sqrt(n)).

use super::aft::{self, Grid};
use super::Periodic;
use faer::linalg::solvers::Solve;
use faer::Mat;

/// A Newton update that stops shrinking (less than 10 % from one iteration to the next) while
/// below this many tolerances counts as converged: the residual's floor where a contact
/// switches between residual samples (A36), far below what the outputs resolve.
pub const STALL_FACTOR: f64 = 100.0;

/// Settings of a branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Newton tolerance on the scaled update and residual (dimensionless).
    pub tol: f64,
    /// Newton iterations at most per corrector.
    pub max_iter: usize,
    /// First arclength step.
    pub ds_init: f64,
    /// Smallest arclength step before the branch is given up.
    pub ds_min: f64,
    /// Largest arclength step.
    pub ds_max: f64,
    /// Largest step in ln f (the maximum frequency step that keeps resonances resolved).
    pub max_dlog_f: f64,
    /// Corrector iterations aimed at; fewer grow the step, more shrink it.
    pub target_iter: usize,
    /// Points at most on a branch.
    pub max_points: usize,
    /// Whether the corrector keeps its Jacobian while the updates contract by at least
    /// [`CHORD_RATE`] per iteration (chord iterations: one residual each), instead of a fresh
    /// Jacobian every iteration (Newton). Pays where the Jacobian costs more than a residual
    /// and Newton is linear anyway (the PRS, A36).
    pub chord: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            tol: 1e-9,
            max_iter: 12,
            ds_init: 0.02,
            ds_min: 1e-6,
            ds_max: 0.2,
            max_dlog_f: 0.08,
            target_iter: 4,
            max_points: 2000,
            chord: false,
        }
    }
}

/// One solution on a branch.
#[derive(Debug, Clone)]
pub struct Solution {
    /// Forcing frequency w (rad/s).
    pub omega: f64,
    /// Fourier coefficients (harmonic-major, see [`aft`]).
    pub y: Vec<f64>,
    /// d(ln w)/ds of the unit tangent at the point (sign change = fold); NaN when not computed.
    pub dlog_w: f64,
    /// Corrector iterations used.
    pub iterations: usize,
}

/// A traced branch.
#[derive(Debug, Clone)]
pub struct Branch {
    /// Solutions in arclength order.
    pub points: Vec<Solution>,
    /// Refined folds (turning points in frequency).
    pub folds: Vec<Solution>,
    /// Whether the branch reached the end of its range.
    pub converged: bool,
    /// Why it stopped early, when it did.
    pub reason: Option<String>,
}

/// Per-state scale s_i sqrt(n): the state's largest coefficient, floored at its typical size.
pub fn state_scales<S: Periodic + ?Sized>(sys: &S, y: &[f64]) -> Vec<f64> {
    let n = sys.dim();
    let rows = y.len() / n;
    let root = (n as f64).sqrt();
    (0..n)
        .map(|i| {
            let a = (0..rows).map(|h| y[h * n + i].abs()).fold(0.0, f64::max);
            a.max(sys.scale(i)) * root
        })
        .collect()
}

/// Newton at fixed frequency `omega` (rad/s) from `y0`; returns the solution and the iterations,
/// or why it failed.
pub fn solve_fixed<S: Periodic + ?Sized>(
    sys: &S,
    grid: &Grid,
    y0: &[f64],
    omega: f64,
    set: &Settings,
) -> Result<(Vec<f64>, usize), String> {
    let n = sys.dim();
    let mut y = y0.to_vec();
    let sc = state_scales(sys, y0);
    let mut prev_step = f64::INFINITY;
    for it in 1..=set.max_iter {
        if crate::cancel::requested() {
            return Err("interrupted".into());
        }
        let lin = aft::linearise(sys, grid, &y, omega);
        let m = y.len();
        let rn = (0..m)
            .map(|r| (lin.r[r] / (omega * sc[r % n])).abs())
            .fold(0.0, f64::max);
        let rhs = Mat::<f64>::from_fn(m, 1, |r, _| -lin.r[r]);
        let dy = lin.j.partial_piv_lu().solve(&rhs);
        let mut step = 0.0f64;
        for r in 0..m {
            y[r] += dy[(r, 0)];
            step = step.max((dy[(r, 0)] / sc[r % n]).abs());
        }
        if !step.is_finite() {
            return Err(format!(
                "Newton diverged at f = {:.4} Hz",
                omega / std::f64::consts::TAU
            ));
        }
        let stalled = step < STALL_FACTOR * set.tol && step > 0.9 * prev_step;
        prev_step = step;
        if (step < set.tol || stalled) && rn < 1e3 * set.tol {
            return Ok((y, it));
        }
    }
    Err(format!(
        "Newton did not converge in {} iterations at f = {:.4} Hz",
        set.max_iter,
        omega / std::f64::consts::TAU
    ))
}

/// The scaled augmented system at one point: rows [R~; constraint], columns [u; lambda].
struct Scaled<'a> {
    sc: &'a [f64],
    n: usize,
}

impl Scaled<'_> {
    /// The scale 1 / (w_ref s_i) of residual row `r`.
    #[inline]
    fn row_scale(&self, r: usize, w_ref: f64) -> f64 {
        1.0 / (w_ref * self.sc[r % self.n])
    }

    /// dR~/dz (m x (m + 1)) and R~ at physical (y, w), with rows scaled by 1 / (w_ref s_i).
    fn eval<S: Periodic + ?Sized>(
        &self,
        sys: &S,
        grid: &Grid,
        y: &[f64],
        omega: f64,
        w_ref: f64,
    ) -> (Vec<f64>, Mat<f64>) {
        let lin = aft::linearise(sys, grid, y, omega);
        let m = y.len();
        let n = self.n;
        let r: Vec<f64> = (0..m)
            .map(|r| lin.r[r] * self.row_scale(r, w_ref))
            .collect();
        let a = Mat::<f64>::from_fn(m, m + 1, |r, c| {
            let rs = self.row_scale(r, w_ref);
            if c < m {
                lin.j[(r, c)] * self.sc[c % n] * rs
            } else {
                lin.dw[r] * omega * rs
            }
        });
        (r, a)
    }

    /// R~ only (the chord iterations of the corrector).
    fn residual<S: Periodic + ?Sized>(
        &self,
        sys: &S,
        grid: &Grid,
        y: &[f64],
        omega: f64,
        w_ref: f64,
    ) -> Vec<f64> {
        aft::residual(sys, grid, y, omega)
            .iter()
            .enumerate()
            .map(|(r, v)| v * self.row_scale(r, w_ref))
            .collect()
    }
}

/// A corrector keeps its Jacobian (chord iterations) while each update is at most this
/// fraction of the previous one; a slower one takes a fresh Jacobian.
pub const CHORD_RATE: f64 = 0.5;

/// Unit tangent of the augmented Jacobian `a` (m x (m + 1)) oriented along `prev` (scaled).
fn tangent(a: &Mat<f64>, prev: &[f64]) -> Option<Vec<f64>> {
    let m = a.nrows();
    let full = Mat::<f64>::from_fn(m + 1, m + 1, |r, c| if r < m { a[(r, c)] } else { prev[c] });
    let rhs = Mat::<f64>::from_fn(m + 1, 1, |r, _| if r == m { 1.0 } else { 0.0 });
    let t = full.partial_piv_lu().solve(&rhs);
    let norm = (0..=m).map(|i| t[(i, 0)].powi(2)).sum::<f64>().sqrt();
    if !norm.is_finite() || norm == 0.0 {
        return None;
    }
    let mut v: Vec<f64> = (0..=m).map(|i| t[(i, 0)] / norm).collect();
    if v.iter().zip(prev).map(|(a, b)| a * b).sum::<f64>() < 0.0 {
        v.iter_mut().for_each(|x| *x = -*x);
    }
    Some(v)
}

/// The unit tangent from the LU of the bordered matrix [dR~/dz; prev] (the corrector's, whose
/// border row is the predictor's tangent `prev`), oriented along `prev`: the same vector as
/// [`tangent`] without a second factorisation.
fn tangent_from_lu(
    lu: &faer::linalg::solvers::PartialPivLu<f64>,
    prev: &[f64],
) -> Option<Vec<f64>> {
    let m1 = prev.len();
    let rhs = Mat::<f64>::from_fn(m1, 1, |r, _| if r + 1 == m1 { 1.0 } else { 0.0 });
    let t = lu.solve(&rhs);
    let norm = (0..m1).map(|i| t[(i, 0)].powi(2)).sum::<f64>().sqrt();
    if !norm.is_finite() || norm == 0.0 {
        return None;
    }
    let mut v: Vec<f64> = (0..m1).map(|i| t[(i, 0)] / norm).collect();
    if v.iter().zip(prev).map(|(a, b)| a * b).sum::<f64>() < 0.0 {
        v.iter_mut().for_each(|x| *x = -*x);
    }
    Some(v)
}

/// Result of one corrector run.
struct Corrected {
    y: Vec<f64>,
    omega: f64,
    tangent: Vec<f64>,
    iterations: usize,
}

/// Pseudo-arclength corrector from the predictor (scaled z_p) on the hyperplane t . (z - z_p) =
/// 0, followed by the tangent at the solution.
#[allow(clippy::too_many_arguments)]
fn correct<S: Periodic + ?Sized>(
    sys: &S,
    grid: &Grid,
    sc: &[f64],
    y_pred: &[f64],
    lw_pred: f64,
    t: &[f64],
    w_ref: f64,
    set: &Settings,
) -> Option<Corrected> {
    let n = sys.dim();
    let m = y_pred.len();
    let s = Scaled { sc, n };
    let mut y = y_pred.to_vec();
    let mut lw = lw_pred;
    let mut prev_step = f64::INFINITY;
    // With `set.chord` the bordered matrix [dR~/dz; t] and its LU are kept while the updates
    // shrink at least by CHORD_RATE per iteration (then only the residual is evaluated), and a
    // slower iteration refreshes them at the current iterate; without, every iteration is fresh.
    let mut fresh: Option<faer::linalg::solvers::PartialPivLu<f64>> = None;
    let mut refresh = true;
    for it in 1..=set.max_iter {
        let r = if refresh || fresh.is_none() {
            let (r, a) = s.eval(sys, grid, &y, lw.exp(), w_ref);
            let full =
                Mat::<f64>::from_fn(m + 1, m + 1, |rr, c| if rr < m { a[(rr, c)] } else { t[c] });
            fresh = Some(full.partial_piv_lu());
            r
        } else {
            s.residual(sys, grid, &y, lw.exp(), w_ref)
        };
        let jac_fresh = refresh;
        let lu = fresh.as_ref().expect("set above");
        // Constraint t . (z - z_p) in scaled units.
        let mut g = (lw - lw_pred) * t[m];
        for i in 0..m {
            g += (y[i] - y_pred[i]) / sc[i % n] * t[i];
        }
        let rhs = Mat::<f64>::from_fn(m + 1, 1, |rr, _| if rr < m { -r[rr] } else { -g });
        let dz = lu.solve(&rhs);
        let mut step = 0.0f64;
        for i in 0..m {
            y[i] += dz[(i, 0)] * sc[i % n];
            step = step.max(dz[(i, 0)].abs());
        }
        lw += dz[(m, 0)];
        step = step.max(dz[(m, 0)].abs());
        if !step.is_finite() || step > 10.0 {
            return None;
        }
        let rn = r.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        // A stall counts only with a fresh Jacobian (a slow chord iteration refreshes first).
        let stalled = jac_fresh && step < STALL_FACTOR * set.tol && step > 0.9 * prev_step;
        refresh = !set.chord || step > CHORD_RATE * prev_step;
        prev_step = step;
        if (step < set.tol || stalled) && rn < 1e3 * set.tol {
            // The tangent from the last Jacobian (at most a few updates away from the
            // solution), by the corrector's own factorisation: it only predicts; folds come
            // from the secants.
            let tan = tangent_from_lu(lu, t)?;
            return Some(Corrected {
                y,
                omega: lw.exp(),
                tangent: tan,
                iterations: it,
            });
        }
    }
    None
}

/// Traces the branch from the converged solution `y0` at `omega0` (rad/s) up to `omega_hi`,
/// leaving it when it turns below `omega_lo` (rad/s).
pub fn trace<S: Periodic + ?Sized>(
    sys: &S,
    grid: &Grid,
    y0: &[f64],
    omega0: f64,
    omega_lo: f64,
    omega_hi: f64,
    set: &Settings,
) -> Branch {
    let n = sys.dim();
    let m = y0.len();
    let (lw_lo, lw_hi) = (omega_lo.ln(), omega_hi.ln());
    let mut sc = state_scales(sys, y0);
    let mut prev_t = vec![0.0; m + 1];
    prev_t[m] = 1.0;
    let s = Scaled { sc: &sc, n };
    let (_, a) = s.eval(sys, grid, y0, omega0, omega0);
    let mut branch = Branch {
        points: Vec::new(),
        folds: Vec::new(),
        converged: false,
        reason: None,
    };
    let Some(mut t) = tangent(&a, &prev_t) else {
        branch.reason = Some("singular Jacobian at the start".into());
        return branch;
    };
    branch.points.push(Solution {
        omega: omega0,
        y: y0.to_vec(),
        dlog_w: t[m],
        iterations: 0,
    });
    let mut ds = set.ds_init;
    loop {
        if crate::cancel::requested() {
            branch.reason = Some("interrupted".into());
            return branch;
        }
        if branch.points.len() >= set.max_points {
            branch.reason = Some(format!(
                "{} points without reaching the end",
                set.max_points
            ));
            return branch;
        }
        let last = branch.points.last().expect("a point").clone();
        let lw0 = last.omega.ln();
        // Bound the frequency step (resonances stay resolved).
        let mut h = ds.min(set.ds_max);
        if t[m].abs() * h > set.max_dlog_f {
            h = set.max_dlog_f / t[m].abs();
        }
        // Land on the end of the range.
        let mut landing = false;
        if t[m] > 0.0 && lw0 + h * t[m] > lw_hi {
            h = (lw_hi - lw0) / t[m];
            landing = true;
        }
        let y_pred: Vec<f64> = (0..m).map(|i| last.y[i] + h * t[i] * sc[i % n]).collect();
        let lw_pred = lw0 + h * t[m];
        let res = correct(sys, grid, &sc, &y_pred, lw_pred, &t, last.omega, set);
        let Some(c) = res else {
            ds = h * 0.5;
            if ds < set.ds_min {
                branch.reason = Some(format!(
                    "the corrector failed with the smallest step at f = {:.4} Hz",
                    last.omega / std::f64::consts::TAU
                ));
                return branch;
            }
            continue;
        };
        // Orient the new tangent along the secant from the last point (robust where the
        // tangent turns fast, at a fold).
        let mut tn = c.tangent.clone();
        let mut secant = (c.omega.ln() - lw0) * tn[m];
        for i in 0..m {
            secant += (c.y[i] - last.y[i]) / sc[i % n] * tn[i];
        }
        if secant < 0.0 {
            tn.iter_mut().for_each(|x| *x = -*x);
        }
        t = tn;
        let sol = Solution {
            omega: c.omega,
            y: c.y,
            dlog_w: t[m],
            iterations: c.iterations,
        };
        ds = if c.iterations <= set.target_iter.saturating_sub(2).max(1) {
            h * 1.5
        } else if c.iterations > set.target_iter + 2 {
            h * 0.6
        } else {
            h
        };
        ds = ds.clamp(set.ds_min, set.ds_max);
        let lw = sol.omega.ln();
        branch.points.push(sol);
        if let Some(f) = fold_at_end(&branch.points, &sc, n) {
            branch.folds.push(f);
        }
        if (landing && (lw - lw_hi).abs() < 1e-9) || lw >= lw_hi {
            branch.converged = true;
            return branch;
        }
        if lw < lw_lo {
            branch.reason = Some("the branch turned back below the start of the range".into());
            return branch;
        }
        // Rescale to the new solution's amplitudes, carrying the tangent over.
        let p = branch.points.last().expect("pushed");
        let new_sc = state_scales(sys, &p.y);
        for i in 0..m {
            t[i] *= sc[i % n] / new_sc[i % n];
        }
        let norm = t.iter().map(|x| x * x).sum::<f64>().sqrt();
        t.iter_mut().for_each(|x| *x /= norm);
        sc = new_sc;
    }
}

/// A fold at the middle of the last three points: the frequency steps change sign there (the
/// secants, not the tangents, whose frequency component carries the Jacobian's error at the
/// contact kinks). Refined by the vertex of the parabola through the three points in ln w over
/// the arclength (distances scaled by `sc`), the coefficients by the same Lagrange weights.
fn fold_at_end(pts: &[Solution], sc: &[f64], n: usize) -> Option<Solution> {
    let k = pts.len();
    if k < 3 {
        return None;
    }
    let (p0, p1, p2) = (&pts[k - 3], &pts[k - 2], &pts[k - 1]);
    let (l0, l1, l2) = (p0.omega.ln(), p1.omega.ln(), p2.omega.ln());
    if (l1 - l0) * (l2 - l1) >= 0.0 {
        return None;
    }
    let dist = |a: &Solution, b: &Solution| -> f64 {
        let mut d = (a.omega.ln() - b.omega.ln()).powi(2);
        for i in 0..a.y.len() {
            d += ((a.y[i] - b.y[i]) / sc[i % n]).powi(2);
        }
        d.sqrt()
    };
    let (d1, d2) = (dist(p0, p1), dist(p1, p2));
    let a = ((l2 - l1) / d2 + (l0 - l1) / d1) / (d1 + d2);
    let b = (l2 - l1) / d2 - a * d2;
    let s = if a != 0.0 {
        (-b / (2.0 * a)).clamp(-d1, d2)
    } else {
        0.0
    };
    let w0 = s * (s - d2) / (d1 * (d1 + d2));
    let w1 = (s + d1) * (s - d2) / (-d1 * d2);
    let w2 = s * (s + d1) / (d2 * (d1 + d2));
    Some(Solution {
        omega: (w0 * l0 + w1 * l1 + w2 * l2).exp(),
        y: (0..p1.y.len())
            .map(|i| w0 * p0.y[i] + w1 * p1.y[i] + w2 * p2.y[i])
            .collect(),
        dlog_w: 0.0,
        iterations: 0,
    })
}

/// Every solution on `branch` at frequency `omega` (rad/s): Newton at that frequency from the
/// interpolation of each pair of consecutive points that brackets it; duplicates (relative
/// distance below 1e-6) dropped.
pub fn solutions_at<S: Periodic + ?Sized>(
    sys: &S,
    grid: &Grid,
    branch: &Branch,
    omega: f64,
    set: &Settings,
) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = Vec::new();
    let lw = omega.ln();
    for pair in branch.points.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let (la, lb) = (a.omega.ln(), b.omega.ln());
        if (lw - la) * (lw - lb) > 0.0 {
            continue;
        }
        let s = if lb == la { 0.0 } else { (lw - la) / (lb - la) };
        let y0: Vec<f64> = a.y.iter().zip(&b.y).map(|(p, q)| p + s * (q - p)).collect();
        let Ok((y, _)) = solve_fixed(sys, grid, &y0, omega, set) else {
            continue;
        };
        let norm = y
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt()
            .max(f64::MIN_POSITIVE);
        let dup = out.iter().any(|z| {
            z.iter()
                .zip(&y)
                .map(|(p, q)| (p - q).powi(2))
                .sum::<f64>()
                .sqrt()
                < 1e-6 * norm
        });
        if !dup {
            out.push(y);
        }
    }
    out
}
