//! Linearisation of the full nonlinear model around an operating point: numerical Jacobian
//! ([`jacobian`]) at an operating point ([`operating`]), eigen-analysis ([`modes`]), transfer
//! functions ([`transfer`]), the one-period map that jumps a forced time run to its periodic
//! state ([`monodromy`]) and the time scales that set every time run's length
//! ([`timescales`]).
//!
//! The linear state is the model's state augmented with the motor angle theta_in (so that the
//! motor speed can be an input): x_lin = [y; theta_in], inputs u = [F_a, omega_in], outputs
//! [axial deformation x, screw speed omega_S, friction force].

pub mod jacobian;
pub mod modes;
pub mod monodromy;
pub mod operating;
pub mod timescales;
pub mod transfer;

/// Input index: axial force F_a (N).
pub const IN_FORCE: usize = 0;
/// Input index: motor speed omega_in (rad/s).
pub const IN_OMEGA: usize = 1;
/// Output index: axial deformation x (m).
pub const OUT_DEFORMATION: usize = 0;
/// Output index: screw speed omega_S (rad/s).
pub const OUT_OMEGA: usize = 1;
/// Output index: friction force (N).
pub const OUT_FRICTION: usize = 2;
