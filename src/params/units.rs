//! The unit of every configuration key, as `params --json` reports it in its `units` map
//! (issue 26 item 7). One table for the top-level keys and the `[design_limits]` and
//! `[operating_point]` tables; "1" marks a dimensionless number, "-" a choice or a flag.

/// Unit of a top-level config key (SI), `None` for a key this table does not know.
pub fn unit(key: &str) -> Option<&'static str> {
    Some(match key {
        "d_s" | "d_r" | "d_n" | "pitch" | "lead" | "clearance" | "sd" | "screw_length"
        | "nut_outer_diameter" | "roller_length" | "damping_ramp" | "unsupported_length" => "m",
        "starts_screw" | "threads_per_roller" | "rollers" | "seed" | "t" | "slide_roll"
        | "poisson_ratio" | "damping_ratio" | "mu_c" | "mu_s" | "mu_r" => "1",
        "contact_angle" | "helix_angle" | "helix_angle_nut" => "rad",
        "preload" | "normal_force_floor" => "N",
        "youngs_modulus" => "Pa",
        "density" => "kg/m^3",
        "load_mass" | "mass_nut" | "mass_roller" | "mass_screw_axial" => "kg",
        "thrust_bearing_stiffness" | "k_compression" | "lugre_k0" => "N/m",
        "k_contact_screw" | "k_contact_nut" => "N/m^1.5",
        "k_torsion" => "N m/rad",
        "inertia_screw" | "inertia_roller" | "inertia_screw_eq" => "kg m^2",
        "c_contact_screw" | "c_contact_nut" | "c_compression" | "lugre_k1" | "lugre_k2" => "N s/m",
        "c_torsion" => "N m s/rad",
        "lugre_vs" => "m/s",
        "omega_sign" => "rad/s",
        "area_screw" | "area_nut" | "area_roller" => "m^2",
        "tooth_compliance_screw" | "tooth_compliance_nut" => "m/N",
        "friction" | "bristle_scaling" | "load_sharing" | "mounting" | "preload_method"
        | "shaft_fixity" | "error_model" | "screw_alignment" => "-",
        "accuracy_class" => "1",
        _ => return None,
    })
}

/// Unit of a key of the `[design_limits]`, `[operating_point]` or `[error_components]` table.
pub fn table_unit(key: &str) -> Option<&'static str> {
    Some(match key {
        "mean_load" | "load_amplitude" | "dynamic_load_rating" | "static_load_rating" => "N",
        "max_contact_pressure" => "Pa",
        "max_dn" => "mm rpm",
        "band_low" | "band_high" => "Hz",
        "speed" => "rad/s",
        "max_drag_torque" => "N m",
        "max_drag_power" => "W",
        "min_life" => "rev",
        "min_clearance" | "max_lost_motion" => "m",
        "target_stiffness" => "N/m",
        "band_points"
        | "preload_ceiling_ratio"
        | "error_quantile"
        | "lift_off_margin"
        | "reliability"
        | "min_static_safety"
        | "min_buckling_margin"
        | "min_speed_margin" => "1",
        "branch" => "-",
        "roller_diameter"
        | "roller_thread_position"
        | "lead_periodic"
        | "screw_eccentricity"
        | "nut_eccentricity" => "m",
        "lead_drift" => "m/m",
        _ => return None,
    })
}
