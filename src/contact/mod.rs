//! Thread contact: Hertz stiffness of one flank ([`hertz`]), the per-flank law with clearance,
//! interference and damping ([`flank`]), and the machining errors of every thread ([`errors`]).

pub mod capacity;
pub mod ellipse;
pub mod errors;
pub mod flank;
pub mod hertz;
pub mod pair;
pub mod tooth;

/// The bracket `(lo, hi)` of the root of `g`, increasing on `[lo, hi]` with `g(lo) < 0 <= g(hi)`,
/// by bisection until `hi - lo <= tol` (at most 200 halvings): `lo` stays on the negative side.
pub fn bracket_increasing_root(
    g: impl Fn(f64) -> f64,
    mut lo: f64,
    mut hi: f64,
    tol: f64,
) -> (f64, f64) {
    for _ in 0..200 {
        if hi - lo <= tol {
            break;
        }
        let mid = 0.5 * (lo + hi);
        if g(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo, hi)
}
