//! Quadrature of the tests' hand oracles (written here, not taken from the crate).

/// Composite Simpson on [0, h] with m (even) intervals.
pub fn simpson(f: impl Fn(f64) -> f64, h: f64, m: usize) -> f64 {
    let dx = h / m as f64;
    let mut s = f(0.0) + f(h);
    for j in 1..m {
        s += if j % 2 == 1 { 4.0 } else { 2.0 } * f(j as f64 * dx);
    }
    s * dx / 3.0
}
