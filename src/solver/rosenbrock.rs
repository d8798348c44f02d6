//! Linearly implicit Rosenbrock integrators with embedded error estimates: the implicit
//! candidate measured against [`super::dopri5`] (docs/solver.md).
//!
//! Two tableaus share one engine:
//!
//! - [`Method::Rodas4`]: the 6-stage, order 4(3), stiffly accurate and L-stable RODAS of
//!   E. Hairer and G. Wanner, *Solving Ordinary Differential Equations II* (2nd ed., Springer
//!   1996), section IV.7, coefficients as in their code `rodas.f` (METH = 1) in the transformed
//!   form (a_ij, c_ij, gamma_i) of their equation (7.4'). A Rosenbrock method proper: it needs
//!   the exact Jacobian, so the Jacobian is recomputed at the start of every step (a rejected
//!   step re-uses it, only the matrix is refactorised for the new step size).
//! - [`Method::Ros34pw2`]: the 4-stage, order 3(2), stiffly accurate and L-stable
//!   Rosenbrock-W method ROS34PW2 of J. Rang and L. Angermann, "New Rosenbrock W-methods of
//!   order 3 for partial differential algebraic equations of index 1", BIT 45 (2005) 761-787
//!   (the table is also PETSc's `TSROSWRA34PW2`). A W-method keeps its order with any
//!   approximation of the Jacobian, so the Jacobian (and the time derivative f_t) is re-used
//!   over up to [`W_MAX_JACOBIAN_AGE`] accepted steps and refreshed after a rejected step that
//!   was taken with an old one. Its (alpha, Gamma, b, b_hat) table is transformed to the form
//!   (7.4') at start-up.
//!
//! One step of the transformed form solves, for the stages i = 1..s,
//! (I / (h gamma) - J) u_i = f(t + alpha_i h, y + sum_j a_ij u_j) + sum_j (c_ij / h) u_j
//! + gamma_i h f_t, then y1 = y + sum_j m_j u_j with the error estimate sum_j e_j u_j.
//!
//! The Jacobian J = df/dy is a column-wise forward difference with per-state increments
//! sqrt(eps) max(|y_j|, atol_j / rtol), which follows each state's unit through the absolute
//! tolerances; f_t is a forward difference in t. The iteration matrix is factorised with faer's
//! LU with partial pivoting (`faer::linalg::lu::partial_pivoting`, the algorithm behind
//! `Mat::partial_piv_lu`) in place, into a matrix and a scratch stack allocated once, so the
//! step loop does not allocate at all. The step size follows Gustafsson's predictive controller
//! as in `rodas.f`. Dense output for observers is the cubic Hermite of [`StepView`] from the
//! values and slopes at both ends; the slope at the end is the first stage of the next step.

use super::{error_norm, initial_step, Control, OdeSystem, Options, SolverError, Stats, StepView};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::{Conj, Mat, MatMut, Par};

/// Most stages of any tableau here.
const MAX_S: usize = 6;
/// Accepted steps a W-method may take with one Jacobian.
pub const W_MAX_JACOBIAN_AGE: usize = 20;

const SAFETY: f64 = 0.9;
/// Smallest step ratio h_new / h.
const FAC_MIN: f64 = 0.2;
/// Largest step ratio h_new / h.
const FAC_MAX: f64 = 6.0;

/// Which Rosenbrock tableau to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Hairer-Wanner RODAS, order 4(3), L-stable, Jacobian every step.
    Rodas4,
    /// Rang-Angermann ROS34PW2, order 3(2), L-stable W-method, Jacobian re-used.
    Ros34pw2,
}

impl Method {
    /// Classical order of the method (the embedded one is one lower).
    pub fn order(self) -> u32 {
        match self {
            Method::Rodas4 => 4,
            Method::Ros34pw2 => 3,
        }
    }

    /// Short name for tables.
    pub fn name(self) -> &'static str {
        match self {
            Method::Rodas4 => "Rodas4",
            Method::Ros34pw2 => "ROS34PW2",
        }
    }

    fn tableau(self) -> Tableau {
        match self {
            Method::Rodas4 => Tableau::rodas4(),
            Method::Ros34pw2 => Tableau::ros34pw2(),
        }
    }
}

/// A tableau in the transformed form (7.4') of Hairer & Wanner.
#[derive(Debug, Clone)]
struct Tableau {
    s: usize,
    gamma: f64,
    /// Stage arguments y + sum_j a_ij u_j.
    a: [[f64; MAX_S]; MAX_S],
    /// Couplings sum_j (c_ij / h) u_j.
    c: [[f64; MAX_S]; MAX_S],
    /// Stage times t + alpha_i h.
    alpha: [f64; MAX_S],
    /// Coefficients gamma_i of h f_t.
    gamma_sum: [f64; MAX_S],
    /// Solution weights.
    m: [f64; MAX_S],
    /// Error weights m - m_hat.
    e: [f64; MAX_S],
    /// Order of the main method; the error estimate is O(h^order).
    order: u32,
    /// A W-method: order holds with any Jacobian approximation.
    w_method: bool,
}

impl Tableau {
    /// RODAS (Hairer & Wanner, rodas.f, METH = 1).
    fn rodas4() -> Tableau {
        let (a21, a31, a32) = (1.544, 0.946_678_528_081_582_6, 0.255_701_169_898_328_4);
        let (a41, a42, a43) = (
            3.314_825_187_068_521,
            2.896_124_015_972_201,
            0.998_641_913_997_781_7,
        );
        let (a51, a52, a53, a54) = (
            1.221_224_509_226_641,
            6.019_134_481_288_629,
            12.537_083_329_320_87,
            -0.687_886_036_105_895,
        );
        let c21 = -5.6688;
        let (c31, c32) = (-2.430_093_356_833_875, -0.206_359_915_709_191_5);
        let (c41, c42, c43) = (
            -0.107_352_905_815_137_5,
            -9.594_562_251_023_355,
            -20.470_286_148_096_16,
        );
        let (c51, c52, c53, c54) = (
            7.496_443_313_967_647,
            -10.246_804_314_643_52,
            -33.999_903_528_199_05,
            11.708_908_932_061_6,
        );
        let (c61, c62, c63, c64, c65) = (
            8.083_246_795_921_522,
            -7.981_132_988_064_893,
            -31.521_594_328_743_71,
            16.319_305_431_231_36,
            -6.058_818_238_834_054,
        );
        let z = [0.0; MAX_S];
        let a = [
            z,
            [a21, 0.0, 0.0, 0.0, 0.0, 0.0],
            [a31, a32, 0.0, 0.0, 0.0, 0.0],
            [a41, a42, a43, 0.0, 0.0, 0.0],
            [a51, a52, a53, a54, 0.0, 0.0],
            [a51, a52, a53, a54, 1.0, 0.0],
        ];
        let c = [
            z,
            [c21, 0.0, 0.0, 0.0, 0.0, 0.0],
            [c31, c32, 0.0, 0.0, 0.0, 0.0],
            [c41, c42, c43, 0.0, 0.0, 0.0],
            [c51, c52, c53, c54, 0.0, 0.0],
            [c61, c62, c63, c64, c65, 0.0],
        ];
        Tableau {
            s: 6,
            gamma: 0.25,
            a,
            c,
            alpha: [0.0, 0.386, 0.21, 0.63, 1.0, 1.0],
            gamma_sum: [0.25, -0.1043, 0.1035, -0.036_200_000_000_000_23, 0.0, 0.0],
            m: [a51, a52, a53, a54, 1.0, 1.0],
            e: [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            order: 4,
            w_method: false,
        }
    }

    /// ROS34PW2 (Rang & Angermann 2005), given as (alpha, Gamma, b, b_hat) with the published
    /// digits.
    #[allow(clippy::excessive_precision)]
    fn ros34pw2() -> Tableau {
        let g = 4.358_665_215_084_590_0e-1;
        let alpha = [
            [0.0, 0.0, 0.0, 0.0],
            [8.717_330_430_169_180_1e-1, 0.0, 0.0, 0.0],
            [
                8.445_706_001_536_942_3e-1,
                -1.129_906_423_648_418_5e-1,
                0.0,
                0.0,
            ],
            [0.0, 0.0, 1.0, 0.0],
        ];
        let gam = [
            [g, 0.0, 0.0, 0.0],
            [-8.717_330_430_169_180_1e-1, g, 0.0, 0.0],
            [
                -9.033_805_701_304_408_2e-1,
                5.418_067_238_809_532_6e-2,
                g,
                0.0,
            ],
            [
                2.421_238_070_609_534_6e-1,
                -1.223_250_583_904_514_7,
                5.452_602_553_351_021_4e-1,
                g,
            ],
        ];
        let b = [
            2.421_238_070_609_534_6e-1,
            -1.223_250_583_904_514_7,
            1.545_260_255_335_102,
            4.358_665_215_084_590_0e-1,
        ];
        let b_hat = [
            3.781_090_314_581_936_9e-1,
            -9.604_229_221_242_317_8e-2,
            0.5,
            2.179_332_607_542_295e-1,
        ];
        Tableau::from_standard(&alpha, &gam, &b, &b_hat, 3, true)
    }

    /// Transforms a tableau k_i-form (alpha_ij, gamma_ij, b, b_hat) to the u_i-form (7.4'):
    /// A = alpha Gamma^-1, C = diag(1/gamma) - Gamma^-1, m = b Gamma^-1, m_hat = b_hat Gamma^-1.
    #[allow(clippy::needless_range_loop)]
    fn from_standard<const S: usize>(
        alpha: &[[f64; S]; S],
        gam: &[[f64; S]; S],
        b: &[f64; S],
        b_hat: &[f64; S],
        order: u32,
        w_method: bool,
    ) -> Tableau {
        let g = gam[0][0];
        // Inverse of the lower-triangular Gamma by forward substitution, column by column.
        let mut inv = [[0.0; S]; S];
        for col in 0..S {
            for i in col..S {
                let mut acc = if i == col { 1.0 } else { 0.0 };
                for (k, row) in inv.iter().enumerate().take(i).skip(col) {
                    acc -= gam[i][k] * row[col];
                }
                inv[i][col] = acc / gam[i][i];
            }
        }
        let mut t = Tableau {
            s: S,
            gamma: g,
            a: [[0.0; MAX_S]; MAX_S],
            c: [[0.0; MAX_S]; MAX_S],
            alpha: [0.0; MAX_S],
            gamma_sum: [0.0; MAX_S],
            m: [0.0; MAX_S],
            e: [0.0; MAX_S],
            order,
            w_method,
        };
        for i in 0..S {
            t.alpha[i] = alpha[i].iter().sum();
            t.gamma_sum[i] = gam[i].iter().sum();
            for j in 0..i {
                t.a[i][j] = (j..i).map(|k| alpha[i][k] * inv[k][j]).sum();
                t.c[i][j] = -inv[i][j];
            }
        }
        for j in 0..S {
            let m: f64 = (j..S).map(|k| b[k] * inv[k][j]).sum();
            let mh: f64 = (j..S).map(|k| b_hat[k] * inv[k][j]).sum();
            t.m[j] = m;
            t.e[j] = m - mh;
        }
        t
    }
}

/// Integrates `sys` from `t0` to `t_end` with [`Method::Rodas4`], updating `y` in place;
/// `observe` sees every accepted step and may stop the run early.
pub fn integrate<S: OdeSystem + ?Sized>(
    sys: &S,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    opts: &Options,
    observe: impl FnMut(&StepView) -> Control,
) -> Result<Stats, SolverError> {
    integrate_with(Method::Rodas4, sys, t0, y, t_end, opts, observe)
}

/// As [`integrate`], with the tableau chosen by `method`.
pub fn integrate_with<S: OdeSystem + ?Sized>(
    method: Method,
    sys: &S,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    opts: &Options,
    observe: impl FnMut(&StepView) -> Control,
) -> Result<Stats, SolverError> {
    let tab = method.tableau();
    let max_age = if tab.w_method { W_MAX_JACOBIAN_AGE } else { 1 };
    run(&tab, max_age, sys, t0, y, t_end, opts, observe)
}

/// Finite-difference Jacobian df/dy at (t, y), column-major into `jac`, given f0 = f(t, y);
/// `ytmp` and `fcol` are scratch. Returns the number of RHS evaluations.
#[allow(clippy::too_many_arguments)]
fn jacobian<S: OdeSystem + ?Sized>(
    sys: &S,
    t: f64,
    y: &[f64],
    f0: &[f64],
    opts: &Options,
    jac: &mut [f64],
    ytmp: &mut [f64],
    fcol: &mut [f64],
) -> usize {
    let n = y.len();
    let sqrt_eps = f64::EPSILON.sqrt();
    ytmp.copy_from_slice(y);
    for j in 0..n {
        let yj = y[j];
        let typical = if opts.rtol < 1.0 {
            opts.atol[j] / opts.rtol
        } else {
            opts.atol[j]
        };
        let mut d = sqrt_eps * yj.abs().max(typical);
        if d.is_nan() || d <= 0.0 || d.is_infinite() {
            d = sqrt_eps;
        }
        ytmp[j] = yj + d;
        let d = ytmp[j] - yj; // exactly representable increment
        sys.rhs(t, ytmp, fcol);
        let inv = 1.0 / d;
        let col = &mut jac[j * n..(j + 1) * n];
        for i in 0..n {
            col[i] = (fcol[i] - f0[i]) * inv;
        }
        ytmp[j] = yj;
    }
    n
}

/// The engine: `tab` with a Jacobian refreshed at least every `max_age` accepted steps.
#[allow(clippy::too_many_arguments)]
fn run<S: OdeSystem + ?Sized>(
    tab: &Tableau,
    max_age: usize,
    sys: &S,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    opts: &Options,
    mut observe: impl FnMut(&StepView) -> Control,
) -> Result<Stats, SolverError> {
    let n = y.len();
    let s = tab.s;
    let q = tab.order as f64;
    let mut f0 = vec![0.0; n];
    let mut f1 = vec![0.0; n];
    let mut fst = vec![0.0; n];
    let mut ft = vec![0.0; n];
    let mut ytmp = vec![0.0; n];
    let mut ynew = vec![0.0; n];
    let mut err = vec![0.0; n];
    let mut u = vec![0.0; s * n];
    let mut jac = vec![0.0; n * n];
    let mut mat = Mat::<f64>::zeros(n, n);
    let mut perm = vec![0usize; n];
    let mut perm_inv = vec![0usize; n];
    let par = Par::Seq;
    let req = factor::lu_in_place_scratch::<usize, f64>(n, n, par, Default::default())
        .or(solve::solve_in_place_scratch::<usize, f64>(n, 1, par));
    let mut buf = MemBuffer::new(req);
    let stack = MemStack::new(&mut buf);

    let mut stats = Stats::default();
    let mut t = t0;
    sys.rhs(t, y, &mut f0);
    stats.rhs_evals += 1;
    let mut h = opts
        .h_init
        .unwrap_or_else(|| initial_step(y, &f0, opts, t_end - t0));
    let mut need_jac = true;
    let mut jac_age = 0usize;
    let mut factored_h = f64::NAN;
    let mut rejected_last = false;
    let mut first = true;
    let mut h_acc = h;
    let mut err_acc = 1e-2;
    let mut worst = 0usize;
    while t < t_end {
        if stats.steps + stats.rejected >= opts.max_steps {
            return Err(SolverError::MaxSteps {
                t,
                t_end,
                steps: stats.steps,
            });
        }
        h = h.min(opts.h_max).min(t_end - t);
        if h < opts.h_min && t_end - t > opts.h_min {
            return Err(SolverError::StepTooSmall {
                t,
                h,
                state: sys.state_name(worst),
            });
        }
        if need_jac {
            stats.rhs_evals += jacobian(sys, t, y, &f0, opts, &mut jac, &mut ytmp, &mut fst);
            let dt = f64::EPSILON.sqrt() * t.abs().max(h);
            let dt = (t + dt) - t;
            sys.rhs(t + dt, y, &mut fst);
            stats.rhs_evals += 1;
            for i in 0..n {
                ft[i] = (fst[i] - f0[i]) / dt;
            }
            stats.jacobians += 1;
            need_jac = false;
            jac_age = 0;
            factored_h = f64::NAN;
        }
        let mut ok = true;
        if h != factored_h {
            let diag = 1.0 / (h * tab.gamma);
            for j in 0..n {
                let col = mat.col_as_slice_mut(j);
                for i in 0..n {
                    col[i] = -jac[j * n + i];
                }
                col[j] += diag;
            }
            factor::lu_in_place(
                mat.as_mut(),
                &mut perm,
                &mut perm_inv,
                par,
                stack,
                Default::default(),
            );
            ok = (0..n).all(|i| {
                let d = mat[(i, i)];
                d.is_finite() && d != 0.0
            });
            factored_h = if ok { h } else { f64::NAN };
        }
        if ok {
            let p = PermRef::new_checked(&perm, &perm_inv, n);
            let inv_h = 1.0 / h;
            for i in 0..s {
                let (done, rest) = u.split_at_mut(i * n);
                let ui = &mut rest[..n];
                let src: &[f64] = if i == 0 {
                    &f0
                } else {
                    ytmp.copy_from_slice(y);
                    for j in 0..i {
                        let a = tab.a[i][j];
                        if a != 0.0 {
                            let uj = &done[j * n..(j + 1) * n];
                            for k in 0..n {
                                ytmp[k] += a * uj[k];
                            }
                        }
                    }
                    sys.rhs(t + tab.alpha[i] * h, &ytmp, &mut fst);
                    stats.rhs_evals += 1;
                    &fst
                };
                let gh = tab.gamma_sum[i] * h;
                for k in 0..n {
                    ui[k] = src[k] + gh * ft[k];
                }
                for j in 0..i {
                    let c = tab.c[i][j] * inv_h;
                    if c != 0.0 {
                        let uj = &done[j * n..(j + 1) * n];
                        for k in 0..n {
                            ui[k] += c * uj[k];
                        }
                    }
                }
                let lu = mat.as_ref();
                solve::solve_in_place_with_conj(
                    lu,
                    lu,
                    p,
                    Conj::No,
                    MatMut::from_column_major_slice_mut(ui, n, 1),
                    par,
                    stack,
                );
            }
            ynew.copy_from_slice(y);
            err.iter_mut().for_each(|e| *e = 0.0);
            for j in 0..s {
                let uj = &u[j * n..(j + 1) * n];
                let (m, e) = (tab.m[j], tab.e[j]);
                for k in 0..n {
                    ynew[k] += m * uj[k];
                    err[k] += e * uj[k];
                }
            }
        }
        let (en, w) = if ok {
            error_norm(&err, y, &ynew, opts.rtol, &opts.atol)
        } else {
            (f64::NAN, worst)
        };
        worst = w;
        if !en.is_finite() {
            if h <= opts.h_min {
                let bad = ynew.iter().position(|v| !v.is_finite()).unwrap_or(0);
                return Err(SolverError::NonFinite {
                    t,
                    state: sys.state_name(bad),
                });
            }
            h *= FAC_MIN;
            stats.rejected += 1;
            rejected_last = true;
            if tab.w_method && jac_age > 0 {
                need_jac = true;
            }
            continue;
        }
        // Gustafsson's predictive controller (rodas.f): h_new = h / fac.
        let en_c = en.max(1e-10);
        let mut fac = (en_c.powf(1.0 / q) / SAFETY).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
        if en <= 1.0 {
            if !first {
                let gus = (h_acc / h) * (en_c * en_c / err_acc).powf(1.0 / q) / SAFETY;
                fac = fac.max(gus.clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN));
            }
            h_acc = h;
            err_acc = en.max(1e-2);
            let t_new = t + h;
            sys.rhs(t_new, &ynew, &mut f1);
            stats.rhs_evals += 1;
            stats.steps += 1;
            let ctl = observe(&StepView {
                t0: t,
                t1: t_new,
                y0: y,
                y1: &ynew,
                f0: &f0,
                f1: &f1,
            });
            y.copy_from_slice(&ynew);
            std::mem::swap(&mut f0, &mut f1);
            t = t_new;
            let mut h_new = h / fac;
            if rejected_last {
                h_new = h_new.min(h);
            }
            h = h_new;
            rejected_last = false;
            first = false;
            jac_age += 1;
            if jac_age >= max_age {
                need_jac = true;
            }
            if ctl == Control::Stop {
                break;
            }
        } else {
            h = if first && rejected_last {
                h * 0.1
            } else {
                h / fac
            };
            stats.rejected += 1;
            rejected_last = true;
            if tab.w_method && jac_age > 0 {
                need_jac = true;
            }
        }
    }
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::dopri5;
    use crate::solver::testing::{check_order, smooth_problems, Integrator, Osc, Problem};

    /// y' = -2 t y^2, y(0) = 1; y = 1 / (1 + t^2). Nonlinear and non-autonomous.
    struct Riccati;
    impl OdeSystem for Riccati {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = -2.0 * t * y[0] * y[0];
        }
    }

    /// y' = A y with eigenvalues -1e6 and -1 (A = V diag(-1e6, -1) V^-1, V = [[1, 1], [0, 1]]).
    struct StiffLinear;
    const LAM_FAST: f64 = -1e6;
    impl OdeSystem for StiffLinear {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64]) {
            // A = [[l1, l2 - l1], [0, l2]] with l2 = -1.
            dy[0] = LAM_FAST * y[0] + (-1.0 - LAM_FAST) * y[1];
            dy[1] = -y[1];
        }
    }

    fn ros(method: Method) -> Box<Integrator> {
        Box::new(move |sys, y, t_end, o, obs| {
            integrate_with(method, sys, 0.0, y, t_end, o, obs).unwrap()
        })
    }

    fn problems() -> Vec<Problem> {
        let mut p = smooth_problems();
        p.push((
            "riccati",
            Box::new(Riccati),
            |t| vec![1.0 / (1.0 + t * t)],
            2.0,
        ));
        p
    }

    #[test]
    fn rodas4_convergence_order_is_4() {
        let hs = [1.0 / 16.0, 1.0 / 32.0, 1.0 / 64.0, 1.0 / 128.0];
        check_order(&*ros(Method::Rodas4), "Rodas4", 4.0, &hs, problems());
    }

    #[test]
    fn ros34pw2_convergence_order_is_3() {
        // The Riccati error ratios reach 8 only below h = 1/100 (14.7, 22, 13 above).
        let hs = [1.0 / 128.0, 1.0 / 256.0, 1.0 / 512.0, 1.0 / 1024.0];
        check_order(&*ros(Method::Ros34pw2), "ROS34PW2", 3.0, &hs, problems());
    }

    /// ROS34PW2 is a W-method: with the Jacobian and f_t frozen at t = 0 (J = 0 and a wrong
    /// f_t on the Riccati problem) it keeps order 3.
    #[test]
    fn ros34pw2_keeps_order_with_a_frozen_jacobian() {
        let frozen: Box<Integrator> = Box::new(|sys, y, t_end, o, obs| {
            run(&Tableau::ros34pw2(), usize::MAX, sys, 0.0, y, t_end, o, obs).unwrap()
        });
        let hs = [1.0 / 16.0, 1.0 / 32.0, 1.0 / 64.0, 1.0 / 128.0];
        check_order(&*frozen, "ROS34PW2 frozen J", 3.0, &hs, problems());
    }

    #[test]
    fn transformed_ros34pw2_is_consistent() {
        let t = Tableau::ros34pw2();
        // Stiffly accurate: the last stage argument plus u_s is the solution, m = a_s + e_s.
        for j in 0..t.s {
            let a_last = if j == t.s - 1 { 1.0 } else { t.a[t.s - 1][j] };
            assert!(
                (t.m[j] - a_last).abs() < 1e-12,
                "m[{j}] {} vs {}",
                t.m[j],
                a_last
            );
        }
        // alpha_4 = 1 and gamma_4 = 0 for a stiffly accurate W-method.
        assert!((t.alpha[3] - 1.0).abs() < 1e-14);
        assert!(t.gamma_sum[3].abs() < 1e-14);
    }

    #[test]
    fn stiff_linear_needs_few_implicit_steps() {
        let opts = crate::solver::testing::adaptive(1e-6, 1e-9, 2, 10_000_000);
        let t_end = 2.0;
        let y0 = [2.0, 1.0];
        // y = V diag(e^{l1 t}, e^{-t}) V^-1 y0 with V^-1 y0 = (1, 1).
        let exact = [(LAM_FAST * t_end).exp() + (-t_end).exp(), (-t_end).exp()];
        let mut yd = y0;
        let sd = dopri5::integrate(&StiffLinear, 0.0, &mut yd, t_end, &opts, |_| {
            Control::Continue
        })
        .unwrap();
        for method in [Method::Rodas4, Method::Ros34pw2] {
            let mut yr = y0;
            let sr = integrate_with(method, &StiffLinear, 0.0, &mut yr, t_end, &opts, |_| {
                Control::Continue
            })
            .unwrap();
            eprintln!("stiff linear: dopri5 {sd:?}, {} {sr:?}", method.name());
            assert!(sr.steps < 200, "{} took {} steps", method.name(), sr.steps);
            assert!(
                sd.steps > 100 * sr.steps,
                "dopri5 {} vs {} {}",
                sd.steps,
                method.name(),
                sr.steps
            );
            for i in 0..2 {
                assert!(
                    (yr[i] - exact[i]).abs() < 1e-5,
                    "{}: {yr:?} vs {exact:?}",
                    method.name()
                );
            }
        }
        for i in 0..2 {
            assert!((yd[i] - exact[i]).abs() < 1e-5);
        }
    }

    #[test]
    fn adaptive_rodas4_meets_tolerance_on_oscillator() {
        let opts = crate::solver::testing::adaptive(1e-8, 1e-10, 2, 100_000);
        for method in [Method::Rodas4, Method::Ros34pw2] {
            let mut y = [1.0, 0.0];
            let st = integrate_with(method, &Osc, 0.0, &mut y, 10.0, &opts, |_| {
                Control::Continue
            })
            .unwrap();
            let e = (y[0] - 10f64.cos()).abs().max((y[1] + 10f64.sin()).abs());
            eprintln!(
                "{} adaptive oscillator: {st:?}, error {e:.2e}",
                method.name()
            );
            assert!(e < 1e-5, "{}: error {e}", method.name());
            assert!(st.jacobians >= 1);
        }
    }

    #[test]
    fn in_place_lu_matches_partial_piv_lu() {
        use faer::linalg::solvers::Solve;
        let n = 5;
        let a = Mat::<f64>::from_fn(n, n, |i, j| {
            ((i * 7 + j * 3) % 11) as f64 - 4.0 + if i == j { 9.0 } else { 0.0 }
        });
        let b = Mat::<f64>::from_fn(n, 1, |i, _| i as f64 + 1.0);
        let want = a.partial_piv_lu().solve(&b);
        let mut m = a.clone();
        let (mut p, mut pi) = (vec![0usize; n], vec![0usize; n]);
        let req = factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default())
            .or(solve::solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq));
        let mut buf = MemBuffer::new(req);
        let stack = MemStack::new(&mut buf);
        factor::lu_in_place(
            m.as_mut(),
            &mut p,
            &mut pi,
            Par::Seq,
            stack,
            Default::default(),
        );
        let mut x: Vec<f64> = (0..n).map(|i| i as f64 + 1.0).collect();
        let lu = m.as_ref();
        solve::solve_in_place_with_conj(
            lu,
            lu,
            PermRef::new_checked(&p, &pi, n),
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut x, n, 1),
            Par::Seq,
            stack,
        );
        for i in 0..n {
            assert!((x[i] - want[(i, 0)]).abs() < 1e-12, "{x:?}");
        }
    }
}
