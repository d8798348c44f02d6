//! One co-simulation instance in safe Rust: its parameters and inputs, its own model, state,
//! time and integrator sub-step, and the FMI 2.0 state machine (instantiated -> initialisation
//! -> stepping -> terminated; reset goes back to instantiated). The C functions of
//! [`super::ffi`] only translate pointers into calls of this type.

use super::variables::{Causality, Field, Kind, Output, Role, Variable, SEED_MAX, VARIABLES};
use crate::model::drive::Sources;
use crate::model::{state, Model};
use crate::params::{Inputs, Params};
use crate::solver::{dopri5, OdeSystem, Options};
use thiserror::Error;

/// Why an FMI call failed: one line, naming the variable or the call.
#[derive(Debug, Error)]
pub enum FmuError {
    /// A parameter is non-physical or inconsistent (the resolution's message names the field).
    #[error("parameter {0}")]
    Parameter(#[from] crate::Error),
    /// The integrator failed (step-size floor, non-finite state).
    #[error("fmi2DoStep at t = {t} s: {source}")]
    Solver {
        /// Communication point the step started from (s).
        t: f64,
        /// The integrator's error.
        source: crate::solver::SolverError,
    },
    /// An input is NaN or infinite when a step starts.
    #[error("{name}: input is {value} at t = {t} s; inputs must be finite")]
    NonFiniteInput {
        /// Input name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Communication point (s).
        t: f64,
    },
    /// A value outside its declared range or of the wrong form.
    #[error("{name}: {reason}")]
    BadValue {
        /// Variable name.
        name: &'static str,
        /// Why it is refused.
        reason: String,
    },
    /// A value reference unknown for the base type.
    #[error("no {kind:?} variable has value reference {vr}")]
    UnknownReference {
        /// Value reference.
        vr: u32,
        /// Base type asked for.
        kind: Kind,
    },
    /// A call not allowed in the instance's current state.
    #[error("{call} is not allowed {phase}")]
    Sequence {
        /// The call.
        call: &'static str,
        /// The state, as words.
        phase: &'static str,
    },
    /// The host's communication point disagrees with the instance's time.
    #[error(
        "fmi2DoStep: communication point {given} s differs from the instance time {expected} s"
    )]
    Time {
        /// The instance's time (s).
        expected: f64,
        /// The host's communication point (s).
        given: f64,
    },
}

/// FMI 2.0 states of an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// After instantiation or reset: parameters and inputs may be set.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    Initialising,
    /// Stepping.
    Stepping,
    /// After fmi2Terminate.
    Terminated,
    /// After a failed call: only get, reset and free are allowed.
    Failed,
}

impl Phase {
    fn words(self) -> &'static str {
        match self {
            Phase::Instantiated => "before initialisation",
            Phase::Initialising => "in initialisation mode",
            Phase::Stepping => "after initialisation",
            Phase::Terminated => "after fmi2Terminate",
            Phase::Failed => "after an error (reset or free the instance)",
        }
    }
}

/// The running simulation of an initialised instance.
#[derive(Debug, Clone)]
struct Run {
    model: Model,
    opts: Options,
    y: Vec<f64>,
    /// Time (s).
    t: f64,
    /// Motor angle theta_in (rad), integral of the held omega_in.
    theta_in: f64,
    /// Sub-step the integrator proposed at the end of the last step (s).
    h_next: Option<f64>,
}

/// The model with both inputs held over one communication step from `t0`: omega_in constant,
/// so theta_in grows linearly from `theta0`; F_a constant.
struct HeldInputs<'a> {
    model: &'a Model,
    t0: f64,
    theta0: f64,
    omega_in: f64,
    force: f64,
}

impl OdeSystem for HeldInputs<'_> {
    fn dim(&self) -> usize {
        self.model.dim()
    }

    #[inline]
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        let src = Sources {
            omega_in: self.omega_in,
            theta_in: self.theta0 + self.omega_in * (t - self.t0),
            force: self.force,
        };
        self.model.derivatives(y, &src, dy);
    }

    fn state_name(&self, i: usize) -> String {
        state::name(i)
    }
}

/// One FMU instance.
#[derive(Debug, Clone)]
pub struct Instance {
    /// The embedded config of the FMU (resources/config.toml).
    embedded: Inputs,
    /// Values of the parameters and inputs, one per entry of [`VARIABLES`] (outputs unused).
    values: Vec<f64>,
    /// Which parameters the host set (a preload set alone replaces the embedded clearance).
    set_by_host: Vec<bool>,
    phase: Phase,
    start_time: f64,
    rtol: Option<f64>,
    run: Option<Run>,
}

fn start_values(embedded: &Inputs) -> Vec<f64> {
    VARIABLES
        .iter()
        .map(|v| match v.role {
            Role::Config(f) => f.get(embedded),
            _ => 0.0,
        })
        .collect()
}

impl Instance {
    /// A new instance on the embedded config `embedded`, in the instantiated state.
    pub fn new(embedded: Inputs) -> Instance {
        Instance {
            values: start_values(&embedded),
            set_by_host: vec![false; VARIABLES.len()],
            embedded,
            phase: Phase::Instantiated,
            start_time: 0.0,
            rtol: None,
            run: None,
        }
    }

    /// The current FMI state.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Marks the instance failed (after an error or a caught panic).
    pub fn fail(&mut self) {
        self.phase = Phase::Failed;
    }

    /// The instance time (s): the last communication point reached, or the start time.
    pub fn time(&self) -> f64 {
        self.run.as_ref().map_or(self.start_time, |r| r.t)
    }

    fn sequence(&self, call: &'static str) -> FmuError {
        FmuError::Sequence {
            call,
            phase: self.phase.words(),
        }
    }

    /// fmi2SetupExperiment: start time (s) and, when given, the relative tolerance of the
    /// integrator (default that of the analyses, 1e-6).
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
    ) -> Result<(), FmuError> {
        if self.phase != Phase::Instantiated {
            return Err(self.sequence("fmi2SetupExperiment"));
        }
        if !start_time.is_finite() {
            return Err(FmuError::BadValue {
                name: "startTime",
                reason: format!("{start_time} is not finite"),
            });
        }
        if let Some(tol) = tolerance {
            if !(1e-12..=1e-2).contains(&tol) {
                return Err(FmuError::BadValue {
                    name: "tolerance",
                    reason: format!("{tol} must lie in [1e-12, 1e-2]"),
                });
            }
        }
        self.rtol = tolerance;
        self.start_time = start_time;
        Ok(())
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialisation(&mut self) -> Result<(), FmuError> {
        if self.phase != Phase::Instantiated {
            return Err(self.sequence("fmi2EnterInitializationMode"));
        }
        self.phase = Phase::Initialising;
        Ok(())
    }

    /// fmi2ExitInitializationMode: resolves the parameters, builds the model and starts it at
    /// the static equilibrium under the current F_a with the screw at rest (docs/fmu.md).
    pub fn exit_initialisation(&mut self) -> Result<(), FmuError> {
        if self.phase != Phase::Initialising {
            return Err(self.sequence("fmi2ExitInitializationMode"));
        }
        if self.run.is_none() {
            self.run = Some(self.initial_run()?);
        }
        self.phase = Phase::Stepping;
        Ok(())
    }

    /// The resolved parameter set of the current parameter values.
    pub fn params(&self) -> Result<Params, FmuError> {
        let mut inp = self.embedded.clone();
        for (i, v) in VARIABLES.iter().enumerate() {
            if let Role::Config(f) = v.role {
                f.set(&mut inp, self.values[i]);
            }
        }
        let set = |f: Field| {
            VARIABLES
                .iter()
                .zip(&self.set_by_host)
                .any(|(v, &s)| s && v.role == Role::Config(f))
        };
        // As with the command-line flags: a preload set alone replaces the configured
        // clearance, a clearance set alone the configured preload.
        if set(Field::Preload) && !set(Field::Clearance) && inp.preload > 0.0 {
            inp.clearance = 0.0;
        }
        if set(Field::Clearance) && !set(Field::Preload) && inp.clearance > 0.0 {
            inp.preload = 0.0;
        }
        Ok(Params::resolve(inp)?)
    }

    fn initial_run(&self) -> Result<Run, FmuError> {
        let params = self.params()?;
        let model = Model::new(&params, 0);
        let force = self.input(Role::AxialForce);
        if !force.is_finite() {
            return Err(FmuError::NonFiniteInput {
                name: "F_a",
                value: force,
                t: self.start_time,
            });
        }
        let eq = crate::statics::solve(&model, force, 0.0)?;
        let mut opts = crate::experiments::default_options(&model);
        if let Some(r) = self.rtol {
            opts.rtol = r;
        }
        Ok(Run {
            y: eq.y,
            opts,
            model,
            t: self.start_time,
            theta_in: 0.0,
            h_next: None,
        })
    }

    fn input(&self, role: Role) -> f64 {
        VARIABLES
            .iter()
            .position(|v| v.role == role)
            .map_or(f64::NAN, |i| self.values[i])
    }

    /// Sets variable `index` of [`VARIABLES`] to `value`.
    pub fn set(&mut self, index: usize, value: f64) -> Result<(), FmuError> {
        let v: &Variable = &VARIABLES[index];
        match v.causality {
            Causality::Output => {
                return Err(FmuError::BadValue {
                    name: v.name,
                    reason: "an output cannot be set".into(),
                })
            }
            Causality::Parameter => {
                if !matches!(self.phase, Phase::Instantiated | Phase::Initialising) {
                    return Err(FmuError::BadValue {
                        name: v.name,
                        reason: format!(
                            "a fixed parameter is set only before fmi2ExitInitializationMode (called {})",
                            self.phase.words()
                        ),
                    });
                }
                if v.kind == Kind::Integer && value.fract() != 0.0 {
                    return Err(FmuError::BadValue {
                        name: v.name,
                        reason: format!("{value} is not an integer"),
                    });
                }
                // A changed parameter invalidates an initial state computed in initialisation mode.
                self.run = None;
                self.set_by_host[index] = true;
            }
            Causality::Input => {
                if !matches!(
                    self.phase,
                    Phase::Instantiated | Phase::Initialising | Phase::Stepping
                ) {
                    return Err(self.sequence("fmi2SetReal"));
                }
                if self.phase == Phase::Initialising && v.role == Role::AxialForce {
                    self.run = None;
                }
            }
        }
        self.values[index] = value;
        Ok(())
    }

    /// The value of variable `index` of [`VARIABLES`]: parameters and inputs as set, outputs
    /// from the state (in initialisation mode, from the initial state of the current values).
    pub fn get(&mut self, index: usize) -> Result<f64, FmuError> {
        let v: &Variable = &VARIABLES[index];
        let Role::Out(out) = v.role else {
            return Ok(self.values[index]);
        };
        if self.run.is_none() {
            if self.phase != Phase::Initialising {
                return Err(self.sequence("reading an output"));
            }
            self.run = Some(self.initial_run()?);
        }
        let omega_in = self.input(Role::OmegaIn);
        let force = self.input(Role::AxialForce);
        let Some(run) = self.run.as_ref() else {
            return Err(self.sequence("reading an output"));
        };
        let src = Sources {
            omega_in,
            theta_in: run.theta_in,
            force,
        };
        let m = &run.model;
        let y = &run.y;
        Ok(match out {
            Output::NutPosition => y[state::U_N],
            Output::NutVelocity => m.nut_velocity(y),
            Output::ScrewSpeed => m.rotation.omega(y[state::P_S]),
            Output::Deformation => m.deformation(y, &src),
            Output::FrictionForce | Output::FrictionTorque => {
                let mut dy = vec![0.0; m.dim()];
                let aux = m.derivatives(y, &src, &mut dy);
                if out == Output::FrictionForce {
                    aux.friction_force
                } else {
                    aux.friction_torque
                }
            }
            Output::FlanksInContact => m.flanks_in_contact(y, &src) as f64,
        })
    }

    /// fmi2DoStep: integrates from `t` to `t + h` (s) with the inputs held, the crate's
    /// Dormand-Prince integrator under its own error control landing exactly on `t + h`, and
    /// the sub-step carried over from the previous step.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmuError> {
        if self.phase != Phase::Stepping {
            return Err(self.sequence("fmi2DoStep"));
        }
        let omega_in = self.input(Role::OmegaIn);
        let force = self.input(Role::AxialForce);
        for (name, value) in [("omega_in", omega_in), ("F_a", force)] {
            if !value.is_finite() {
                return Err(FmuError::NonFiniteInput { name, value, t });
            }
        }
        if !(h >= 0.0 && h.is_finite()) {
            return Err(FmuError::BadValue {
                name: "communicationStepSize",
                reason: format!("{h} must be finite and not negative"),
            });
        }
        let Some(run) = self.run.as_mut() else {
            return Err(FmuError::Sequence {
                call: "fmi2DoStep",
                phase: "without an initial state",
            });
        };
        if (t - run.t).abs() > 1e-9 * run.t.abs().max(h).max(1e-3) {
            return Err(FmuError::Time {
                expected: run.t,
                given: t,
            });
        }
        if h == 0.0 {
            return Ok(());
        }
        let sys = HeldInputs {
            model: &run.model,
            t0: t,
            theta0: run.theta_in,
            omega_in,
            force,
        };
        run.opts.h_init = run.h_next;
        let (_, h_next) =
            dopri5::integrate_resumable(&sys, t, &mut run.y, t + h, &run.opts, |_| {
                crate::solver::Control::Continue
            })
            .map_err(|source| FmuError::Solver { t, source })?;
        run.h_next = Some(h_next);
        run.t = t + h;
        run.theta_in += omega_in * h;
        Ok(())
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Result<(), FmuError> {
        if !matches!(self.phase, Phase::Stepping | Phase::Failed) {
            return Err(self.sequence("fmi2Terminate"));
        }
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// fmi2Reset: back to the state right after instantiation, start values restored.
    pub fn reset(&mut self) {
        *self = Instance::new(std::mem::take(&mut self.embedded));
    }
}

/// Checks a value set through `fmi2SetInteger` or `fmi2SetBoolean` against its variable.
pub fn integral_value(index: usize, value: i32) -> Result<f64, FmuError> {
    let v = &VARIABLES[index];
    if v.role == Role::Config(Field::Seed) && !(0.0..=SEED_MAX).contains(&f64::from(value)) {
        return Err(FmuError::BadValue {
            name: v.name,
            reason: format!("{value} must lie in 0..=2147483647"),
        });
    }
    Ok(f64::from(value))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmu::variables::lookup;

    fn index(name: &str) -> usize {
        VARIABLES.iter().position(|v| v.name == name).unwrap()
    }

    fn started(clearance: f64, load: f64) -> Instance {
        let mut i = Instance::new(Inputs::default());
        i.set(index("clearance"), clearance).unwrap();
        i.set(index("F_a"), load).unwrap();
        i.setup_experiment(None, 0.0).unwrap();
        i.enter_initialisation().unwrap();
        i.exit_initialisation().unwrap();
        i
    }

    #[test]
    fn starts_at_the_static_equilibrium_and_holds_it() {
        let mut i = started(2e-5, 16e3);
        let x0 = i.get(index("x")).unwrap();
        assert!(x0 > 2e-5, "the load closes the clearance: x = {x0}");
        for k in 0..5 {
            i.do_step(k as f64 * 1e-4, 1e-4).unwrap();
        }
        let x1 = i.get(index("x")).unwrap();
        assert!((x1 - x0).abs() < 1e-3 * x0, "{x0} {x1}");
        assert!(i.get(index("flanks_in_contact")).unwrap() > 0.0);
    }

    /// A double nut (its spacer deforms the assembly at zero load): x is measured from the
    /// unloaded assembly (A58), so it is 0 at F_a = 0, and under a load it is the thread
    /// network's displacement from the unloaded assembly plus the screw's own compliance,
    /// computed by `network::loads` on the static network alone.
    #[test]
    fn a_double_nut_sits_at_x_zero_unloaded_and_at_the_network_displacement_loaded() {
        let inputs = Inputs {
            clearance: 0.0,
            preload: 3000.0,
            preload_method: crate::params::PreloadMethod::DoubleNut,
            sd: 0.0,
            error_model: crate::params::ErrorModel::Paper,
            ..Inputs::default()
        };
        let p = Params::resolve(inputs.clone()).unwrap();
        for load in [0.0, 2000.0, 8000.0] {
            let mut i = Instance::new(inputs.clone());
            i.set(index("F_a"), load).unwrap();
            i.setup_experiment(None, 0.0).unwrap();
            i.enter_initialisation().unwrap();
            i.exit_initialisation().unwrap();
            let x = i.get(index("x")).unwrap();
            let l = crate::network::loads(&p, load).unwrap();
            eprintln!("F {load}: x {x:.6e} m, network {:.6e} m", l.displacement);
            if load == 0.0 {
                // measured 0 (before A58: -4.7e-5 m, the spacer's deformation), tolerance
                // 1e-12 m (1e-7 of the 10 um deflections)
                assert!(x.abs() < 1e-12, "{x}");
            } else {
                // measured 3.4e-7 (the statics and network solvers' tolerances), tolerance 2.5e-6
                assert!(
                    (x / l.displacement - 1.0).abs() < 2.5e-6,
                    "{x} {}",
                    l.displacement
                );
            }
        }
    }

    #[test]
    fn a_step_size_floor_is_an_error_and_the_instance_then_only_resets() {
        let mut i = started(2e-5, 16e3);
        // A floor above the ceiling: the first sub-step is below it.
        if let Some(run) = i.run.as_mut() {
            run.opts.h_min = 1e-3;
        }
        let e = i.do_step(0.0, 1e-2).unwrap_err().to_string();
        assert!(e.contains("fell below its floor"), "{e}");
        i.fail();
        assert!(i.do_step(0.0, 1e-2).is_err());
        i.reset();
        assert_eq!(i.phase(), Phase::Instantiated);
    }

    #[test]
    fn nan_input_and_bad_parameter_are_errors_naming_the_variable() {
        let mut i = started(0.0, 1e3);
        i.set(index("omega_in"), f64::NAN).unwrap();
        let e = i.do_step(0.0, 1e-3).unwrap_err().to_string();
        assert!(e.starts_with("omega_in"), "{e}");
        let mut j = Instance::new(Inputs::default());
        j.set(index("mu_c"), -0.1).unwrap();
        j.enter_initialisation().unwrap();
        let e = j.exit_initialisation().unwrap_err().to_string();
        assert!(e.contains("mu_c"), "{e}");
        assert!(lookup(999, Kind::Real).is_none());
    }
}
