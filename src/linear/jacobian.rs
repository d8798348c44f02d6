//! Numerical Jacobian of the model by central differences.
//!
//! Each state is perturbed by a step scaled to its own magnitude and typical size, then shrunk
//! until no thread flank changes contact state inside the stencil (the contact law has kinks at
//! |z| = e_i and at the end of the damping ramp). A state whose stencil cannot avoid a kink is
//! reported in [`Linearisation::kinks`].

use super::{IN_FORCE, IN_OMEGA, OUT_DEFORMATION, OUT_FRICTION, OUT_OMEGA};
use crate::model::drive::Sources;
use crate::model::{state, Model};
use faer::Mat;

/// The linear model dx/dt = A x + B u, y = C x + D u around an operating point.
#[derive(Debug, Clone)]
pub struct Linearisation {
    /// State matrix, (n + 1) x (n + 1) with theta_in as the last state.
    pub a: Mat<f64>,
    /// Input matrix, (n + 1) x 2.
    pub b: Mat<f64>,
    /// Output matrix, 3 x (n + 1).
    pub c: Mat<f64>,
    /// Feed-through, 3 x 2.
    pub d: Mat<f64>,
    /// The operating state (with theta_in last).
    pub x0: Vec<f64>,
    /// The operating inputs [F_a, omega_in].
    pub u0: [f64; 2],
    /// Names of states whose stencil sits on a contact kink.
    pub kinks: Vec<String>,
}

/// Typical magnitude of state `i` (state units), used to scale the difference steps (also by
/// the harmonic balance, `crate::hb::prs`).
pub fn typical(model: &Model, i: usize) -> f64 {
    let lpr = model.lead_per_rad;
    let x = 1e-6; // m
    let v = 1e-3; // m/s
    match i {
        state::PHI => x / lpr,
        state::P_S => model.rotation.j_eq * v / lpr,
        state::P_AS => model.axial.m_s * v,
        state::P_N => model.axial.m_n * v,
        _ if i >= state::FIXED => match (i - state::FIXED) % state::PER_ROLLER {
            1 => model.m_r * v,
            _ => x,
        },
        _ => x,
    }
}

/// Smallest distance (m) from any contact displacement of `y` to a flank kink (gap edge or the
/// end of the damping ramp), over every thread of every roller.
fn kink_distance(model: &Model, y: &[f64], src: &Sources) -> f64 {
    let mut d = f64::INFINITY;
    for k in 0..model.rollers {
        let [zs, _, zn, _] = model.contact_displacements(y, src, k);
        if let Some(c) = &model.condensed {
            // The condensed laws are C1 except at the gap's edges, and at the nodes of an
            // interval whose tangents the monotone limit scaled (`condense::monotone_tangents`,
            // near first contact under machining errors: a jump of slope, not counted here).
            for (t, z) in [(&c[k].screw, zs), (&c[k].nut, zn)] {
                if let Some((a, b)) = t.gap_edges() {
                    d = d.min((z - a).abs()).min((z - b).abs());
                }
            }
            continue;
        }
        for (gaps, z, ramp) in [
            (model.threads_screw(k), zs, model.screw_law.ramp_m),
            (model.threads_nut(k), zn, model.nut_law.ramp_m),
        ] {
            d = d.min(gaps.kink_distance(z, ramp));
        }
    }
    d
}

/// Evaluates f and the outputs at the augmented state `x` (theta_in last) and inputs `u`.
fn eval(model: &Model, x: &[f64], u: [f64; 2], f: &mut [f64], out: &mut [f64; 3]) {
    let n = model.dim();
    let src = Sources {
        omega_in: u[IN_OMEGA],
        theta_in: x[n],
        force: u[IN_FORCE],
    };
    let aux = model.derivatives(&x[..n], &src, &mut f[..n]);
    f[n] = u[IN_OMEGA];
    out[OUT_DEFORMATION] = model.deformation(&x[..n], &src);
    out[OUT_OMEGA] = model.rotation.omega(x[state::P_S]);
    out[OUT_FRICTION] = aux.friction_force;
}

/// Linearises `model` at state `y` (motor angle `theta_in`, rad) under inputs `u0`
/// = [F_a (N), omega_in (rad/s)].
pub fn linearise(model: &Model, y: &[f64], theta_in: f64, u0: [f64; 2]) -> Linearisation {
    let n = model.dim();
    let na = n + 1;
    let mut x0 = y.to_vec();
    x0.push(theta_in);
    let mut a = Mat::<f64>::zeros(na, na);
    let mut b = Mat::<f64>::zeros(na, 2);
    let mut c = Mat::<f64>::zeros(3, na);
    let mut d = Mat::<f64>::zeros(3, 2);
    let mut fp = vec![0.0; na];
    let mut fm = vec![0.0; na];
    let (mut op, mut om) = ([0.0; 3], [0.0; 3]);
    let mut xp = x0.clone();
    let src0 = Sources {
        omega_in: u0[IN_OMEGA],
        theta_in,
        force: u0[IN_FORCE],
    };
    let margin = kink_distance(model, y, &src0);
    let mut kinks = Vec::new();
    let eps = f64::EPSILON.cbrt();
    for j in 0..na {
        let scale = if j < n {
            typical(model, j)
        } else {
            1e-6 / model.lead_per_rad
        };
        let mut h = eps * x0[j].abs().max(scale);
        // A displacement step moves contact displacements by at most h (times L/2pi for angles):
        // keep it inside half the distance to the nearest kink.
        let lever = match j {
            _ if j == n || j == state::PHI => model.lead_per_rad,
            state::U_S | state::U_N => 1.0,
            _ if j >= state::FIXED && (j - state::FIXED).is_multiple_of(state::PER_ROLLER) => 1.0,
            _ => 0.0,
        };
        if lever > 0.0 {
            let limit = 0.5 * margin / lever;
            if limit < 1e-6 * h {
                kinks.push(if j < n {
                    state::name(j)
                } else {
                    "theta_in".into()
                });
            } else {
                h = h.min(limit);
            }
        }
        xp[j] = x0[j] + h;
        eval(model, &xp, u0, &mut fp, &mut op);
        xp[j] = x0[j] - h;
        eval(model, &xp, u0, &mut fm, &mut om);
        xp[j] = x0[j];
        for i in 0..na {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
        for i in 0..3 {
            c[(i, j)] = (op[i] - om[i]) / (2.0 * h);
        }
    }
    let u_scale = [1.0 + u0[IN_FORCE].abs(), 1.0];
    for j in 0..2 {
        let h = eps * u_scale[j];
        let (mut up, mut um) = (u0, u0);
        up[j] += h;
        um[j] -= h;
        eval(model, &x0, up, &mut fp, &mut op);
        eval(model, &x0, um, &mut fm, &mut om);
        for i in 0..na {
            b[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
        for i in 0..3 {
            d[(i, j)] = (op[i] - om[i]) / (2.0 * h);
        }
    }
    Linearisation {
        a,
        b,
        c,
        d,
        x0,
        u0,
        kinks,
    }
}

/// Central-difference Jacobian of a general function (for tests and small systems):
/// J_ij = d f_i / d x_j with steps h_j = eps^(1/3) max(|x_j|, scale_j).
pub fn finite_difference(f: impl Fn(&[f64], &mut [f64]), x0: &[f64], scale: &[f64]) -> Mat<f64> {
    let n = x0.len();
    let mut j = Mat::<f64>::zeros(n, n);
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    let mut x = x0.to_vec();
    let eps = f64::EPSILON.cbrt();
    for c in 0..n {
        let h = eps * x0[c].abs().max(scale[c]);
        x[c] = x0[c] + h;
        f(&x, &mut fp);
        x[c] = x0[c] - h;
        f(&x, &mut fm);
        x[c] = x0[c];
        for r in 0..n {
            j[(r, c)] = (fp[r] - fm[r]) / (2.0 * h);
        }
    }
    j
}
