//! The interpolant of a condensed table's interval (docs/model.md A27): the cubic Hermite on
//! the nodes' forces and tangents, the tangents limited so that the law never falls
//! ([`monotone_tangents`]), as the lookups evaluate it ([`Cubic`]) and as the potential
//! integrates it ([`monotone_integral`]).

use super::ladder::Row;

/// The end tangents (N/m) an interval of length `h` (m) from force `f0` to `f1` (N) is
/// interpolated with: the nodes' tangents `k0`, `k1` where the cubic Hermite on them is monotone,
/// else both scaled into the circle alpha^2 + beta^2 = 9 (alpha, beta the tangents over the
/// secant), whose cubic is (F. N. Fritsch and R. E. Carlson, "Monotone piecewise cubic
/// interpolation", SIAM J. Numer. Anal. 17 (1980) 238-246; docs/model.md A27). A node's exact
/// tangent over-shoots where a load step engages many threads at once (near first contact
/// under machining errors: the next node's tangent can exceed three times the secant), and a
/// force that falls with the deflection is no interface law. Bit for bit the nodes' tangents
/// wherever the cubic on them is monotone.
#[inline(always)]
pub(crate) fn monotone_tangents(h: f64, f0: f64, f1: f64, k0: f64, k1: f64) -> (f64, f64) {
    let df = f1 - f0;
    // alpha + beta <= 2: monotone (the common case, no division).
    if (k0 + k1) * h <= 2.0 * df {
        return (k0, k1);
    }
    if df <= 0.0 {
        // Not reached: a table's forces are its ladder's loads, which ascend.
        return (k0, k1);
    }
    let (a, b) = (k0 * h / df, k1 * h / df);
    let monotone = 2.0 * a + b <= 3.0
        || a + 2.0 * b <= 3.0
        || a - (2.0 * a + b - 3.0).powi(2) / (3.0 * (a + b - 2.0)) >= 0.0;
    if monotone {
        return (k0, k1);
    }
    let tau = 3.0 / (a * a + b * b).sqrt();
    (tau * k0, tau * k1)
}

/// [`hermite`] on the interval's [`monotone_tangents`] (the reference of [`Cubic`]).
#[cfg(test)]
fn monotone_hermite(t: f64, h: f64, f0: f64, f1: f64, k0: f64, k1: f64) -> (f64, f64) {
    let (k0, k1) = monotone_tangents(h, f0, f1, k0, k1);
    hermite(t, h, f0, f1, k0, k1)
}

/// [`hermite_integral`] on the interval's [`monotone_tangents`].
#[inline]
pub(crate) fn monotone_integral(t: f64, h: f64, f0: f64, f1: f64, k0: f64, k1: f64) -> f64 {
    let (k0, k1) = monotone_tangents(h, f0, f1, k0, k1);
    hermite_integral(t, h, f0, f1, k0, k1)
}

/// One interval's interface law in powers of t = (d - delta_0) / h: the cubic Hermite on its
/// nodes' forces and [`monotone_tangents`], F = c0 + c1 t + c2 t^2 + c3 t^3, with 1 / h, so that
/// a lookup takes no division and no tangent test (the same cubic as [`hermite`] on those
/// tangents, to the rounding of its coefficients: at t = 1 it returns f1 within a few units in
/// the last place of the interval's forces).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Cubic {
    pub(super) c: [f64; 4],
    /// 1 / h (1/m).
    pub(super) inv_h: f64,
    /// The interval's ends delta_0, delta_1 (m).
    pub(super) d0: f64,
    pub(super) d1: f64,
    /// The elastic excess at delta_0 (N), its rise over the interval (N) and its slope (N/m):
    /// the linear interpolation's terms as [`Segment::lerp`] and [`Segment::slope`] form them.
    pub(super) ex0: f64,
    pub(super) dex: f64,
    pub(super) dex_slope: f64,
}

impl Cubic {
    /// The cubic of the interval from row `a` to row `b`.
    pub(super) fn of(a: &Row, b: &Row) -> Cubic {
        let h = b.delta - a.delta;
        let (k0, k1) = monotone_tangents(h, a.force, b.force, a.tangent, b.tangent);
        let (p0, p1, m0, m1) = (a.force, b.force, h * k0, h * k1);
        let dp = p1 - p0;
        Cubic {
            c: [p0, m0, 3.0 * dp - 2.0 * m0 - m1, m0 + m1 - 2.0 * dp],
            inv_h: 1.0 / h,
            d0: a.delta,
            d1: b.delta,
            ex0: a.excess,
            dex: b.excess - a.excess,
            dex_slope: (b.excess - a.excess) / h,
        }
    }

    /// Force (N) and tangent dF/dd (N/m) at t.
    #[inline(always)]
    pub(super) fn eval(&self, t: f64) -> (f64, f64) {
        let [c0, c1, c2, c3] = self.c;
        let f = c0 + t * (c1 + t * (c2 + t * c3));
        let df = (c1 + t * (2.0 * c2 + t * (3.0 * c3))) * self.inv_h;
        (f, df)
    }
}

#[cfg(test)]
#[inline]
fn hermite(t: f64, h: f64, f0: f64, f1: f64, k0: f64, k1: f64) -> (f64, f64) {
    let t2 = t * t;
    let t3 = t2 * t;
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + t;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = t3 - t2;
    let f = h00 * f0 + h10 * h * k0 + h01 * f1 + h11 * h * k1;
    let d00 = 6.0 * t2 - 6.0 * t;
    let d10 = 3.0 * t2 - 4.0 * t + 1.0;
    let d01 = -6.0 * t2 + 6.0 * t;
    let d11 = 3.0 * t2 - 2.0 * t;
    let df = (d00 * f0 + d01 * f1) / h + d10 * k0 + d11 * k1;
    (f, df)
}

/// int_0^t of the Hermite basis times h (the force integrated from the interval's start).
#[inline]
fn hermite_integral(t: f64, h: f64, f0: f64, f1: f64, k0: f64, k1: f64) -> f64 {
    let t2 = t * t;
    let t3 = t2 * t;
    let t4 = t3 * t;
    let i00 = t - t3 + 0.5 * t4;
    let i10 = 0.5 * t2 - 2.0 / 3.0 * t3 + 0.25 * t4;
    let i01 = t3 - 0.5 * t4;
    let i11 = -t3 / 3.0 + 0.25 * t4;
    h * (i00 * f0 + i10 * h * k0 + i01 * f1 + i11 * h * k1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lookup's cubic in powers of t is the monotone Hermite on the nodes (the two
    /// written out independently: [`hermite`]'s basis functions against [`Cubic`]'s
    /// coefficients) to rounding: 20 000 random intervals (secants 0 to 1e9 N/m over 1e-10 to
    /// 1e-6 m, tangents up to five times the secant, so that the monotone limit applies to
    /// many), at t = 0, 1 and 30 random t. Force within 4.5e-15 of the interval's force scale
    /// max(|f0|, |f1|, h k0, h k1) (measured 4.5e-16), tangent within 1.2e-14 of its scale
    /// (measured 1.2e-15), and exactly f0 at t = 0.
    #[test]
    fn the_lookups_cubic_is_the_monotone_hermite() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(7);
        let (mut worst_f, mut worst_k) = (0.0f64, 0.0f64);
        for _ in 0..20_000 {
            let h = 10f64.powf(rng.random_range(-10.0..-6.0));
            let f0 = rng.random_range(-1e4..1e4);
            let secant = 10f64.powf(rng.random_range(0.0..9.0));
            let f1 = f0 + secant * h;
            let k0 = rng.random_range(0.0..5.0) * secant;
            let k1 = rng.random_range(0.0..5.0) * secant;
            let row = |delta: f64, force: f64, tangent: f64| Row {
                delta,
                force,
                tangent,
                excess: 0.0,
                penetration: 0.0,
                potential: 0.0,
            };
            let a0 = rng.random_range(-1e-5..1e-5);
            let (a, b) = (row(a0, f0, k0), row(a0 + h, f1, k1));
            let cu = Cubic::of(&a, &b);
            let hb = b.delta - a.delta;
            let (km0, km1) = monotone_tangents(hb, f0, f1, k0, k1);
            let fs = f0.abs().max(f1.abs()).max(hb * km0).max(hb * km1);
            let ks = fs / hb;
            assert_eq!(cu.eval(0.0).0, f0);
            let mut ts = vec![0.0, 1.0];
            ts.extend((0..30).map(|_| rng.random_range(0.0..1.0)));
            for t in ts {
                let (f, k) = cu.eval(t);
                let (fr, kr) = monotone_hermite(t, hb, f0, f1, k0, k1);
                worst_f = worst_f.max((f - fr).abs() / fs);
                worst_k = worst_k.max((k - kr).abs() / ks);
            }
        }
        assert!(worst_f <= 4.5e-15, "force {worst_f:e}");
        assert!(worst_k <= 1.2e-14, "tangent {worst_k:e}");
    }
}
