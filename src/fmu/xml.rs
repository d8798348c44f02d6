//! `modelDescription.xml` of the FMI 2.0 co-simulation FMU, written from [`VARIABLES`].

use super::variables::{Causality, Kind, Role, Variable, UNITS, VARIABLES};
use super::MODEL_IDENTIFIER;
use crate::params::Inputs;
use std::fmt::Write;

/// Escapes `s` for an XML attribute.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A real number in the shortest form that reads back to the same f64.
fn real(v: f64) -> String {
    format!("{v:?}")
}

fn variable(out: &mut String, v: &Variable, start: f64) {
    let (causality, variability, initial) = match (v.causality, v.kind) {
        (Causality::Parameter, _) => ("parameter", "fixed", Some("exact")),
        (Causality::Input, _) => ("input", "continuous", None),
        (Causality::Output, Kind::Real) => ("output", "continuous", None),
        (Causality::Output, _) => ("output", "discrete", None),
    };
    let _ = write!(
        out,
        "    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{causality}\" variability=\"{variability}\"",
        v.name,
        v.vr,
        escape(v.description)
    );
    if let Some(i) = initial {
        let _ = write!(out, " initial=\"{i}\"");
    }
    out.push_str(">\n      ");
    let has_start = v.causality != Causality::Output;
    match v.kind {
        Kind::Real => {
            out.push_str("<Real");
            if !v.unit.is_empty() {
                let _ = write!(out, " unit=\"{}\"", v.unit);
            }
            if let Some(m) = v.min {
                let _ = write!(out, " min=\"{}\"", real(m));
            }
            if let Some(m) = v.max {
                let _ = write!(out, " max=\"{}\"", real(m));
            }
            if has_start {
                let _ = write!(out, " start=\"{}\"", real(start));
            }
        }
        Kind::Integer => {
            out.push_str("<Integer");
            if let Some(m) = v.min {
                let _ = write!(out, " min=\"{}\"", m as i64);
            }
            if let Some(m) = v.max {
                let _ = write!(out, " max=\"{}\"", m as i64);
            }
            if has_start {
                let _ = write!(out, " start=\"{}\"", start as i64);
            }
        }
        Kind::Boolean => {
            out.push_str("<Boolean");
            if has_start {
                let _ = write!(out, " start=\"{}\"", start != 0.0);
            }
        }
    }
    out.push_str("/>\n    </ScalarVariable>\n");
}

/// The model description of an FMU on the embedded config `inp` with GUID `guid`; parameter
/// start values are the config's values.
pub fn model_description(inp: &Inputs, guid: &str) -> String {
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        s,
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{MODEL_IDENTIFIER}\" guid=\"{guid}\" description=\"Nonlinear bond-graph planetary roller screw actuator (clearance, machining errors, Hertz contact, LuGre friction, load sharing over threads and rollers)\" generationTool=\"rollerscrew {}\" variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">",
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        s,
        "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"false\" canSerializeFMUstate=\"false\" providesDirectionalDerivative=\"false\"/>"
    );
    s.push_str("  <UnitDefinitions>\n");
    for (name, [kg, m, sec, rad]) in UNITS {
        let _ = write!(s, "    <Unit name=\"{name}\"><BaseUnit");
        for (attr, e) in [("kg", kg), ("m", m), ("s", sec), ("rad", rad)] {
            if e != 0 {
                let _ = write!(s, " {attr}=\"{e}\"");
            }
        }
        s.push_str("/></Unit>\n");
    }
    s.push_str("  </UnitDefinitions>\n");
    s.push_str("  <LogCategories>\n    <Category name=\"logStatusError\" description=\"Errors: bad parameters, non-finite inputs, integrator failures\"/>\n    <Category name=\"logAll\" description=\"Every message\"/>\n  </LogCategories>\n");
    s.push_str("  <DefaultExperiment startTime=\"0.0\" stopTime=\"0.05\" stepSize=\"0.001\"/>\n");
    s.push_str("  <ModelVariables>\n");
    let mut outputs = Vec::new();
    for (i, v) in VARIABLES.iter().enumerate() {
        let start = match v.role {
            Role::Config(f) => f.get(inp),
            _ => 0.0,
        };
        let _ = writeln!(s, "    <!-- index {} -->", i + 1);
        variable(&mut s, v, start);
        if v.causality == Causality::Output {
            outputs.push(i + 1);
        }
    }
    s.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    for i in &outputs {
        let _ = writeln!(s, "      <Unknown index=\"{i}\"/>");
    }
    s.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for i in &outputs {
        let _ = writeln!(s, "      <Unknown index=\"{i}\"/>");
    }
    s.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    s
}
