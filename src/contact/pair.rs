//! The preloaded pair of Hertz contacts: the working loads of its two halves under an axial
//! load (issue 28 item 1, docs/model.md A61), the rigid-body law that catalogues approximate by
//! max(F, P + F/2).

/// The working loads (x1, x2), in units of the preload P, of the two halves of a preloaded
/// pair of Hertz contacts under the axial load F = `f_over_p` P: the halves' approaches add up
/// to twice the preload's, x1^(2/3) + x2^(2/3) = 2, and the load is their difference,
/// x1 - x2 = F / P; from |F| = 2^(3/2) P on, one half carries everything (x2 = 0). The same
/// law holds for the double nut's two halves and for the two flanks of an interference-
/// preloaded thread (both Hertz contacts, equal approaches at F = 0). Solved by Newton on x2
/// (monotone, to round-off). For F < 0 the roles swap: x1 is then the half loaded by -F.
pub fn preloaded_pair(f_over_p: f64) -> (f64, f64) {
    let r = f_over_p.abs();
    let lift = 2f64.powf(1.5);
    if r >= lift {
        return (r, 0.0);
    }
    // g(x2) = (x2 + r)^(2/3) + x2^(2/3) - 2 = 0, increasing in x2, root in [0, 1].
    let g = |x: f64| (x + r).powf(2.0 / 3.0) + x.powf(2.0 / 3.0) - 2.0;
    let (lo, hi) = super::bracket_increasing_root(g, 0.0, 1.0, 1e-16);
    let x2 = 0.5 * (lo + hi);
    (x2 + r, x2)
}
