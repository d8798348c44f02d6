#!/usr/bin/env python3
"""Independent reference of the elastic thread network (issue 25, item 2).

Written from docs/model.md ("The thread network", A3-A5, A11-A13, A21-A29), docs/hertz.md and
../shared/MODEL.md with NumPy/SciPy only; it imports nothing of the crate and takes none of the
crate's resolved constants (radii of curvature, Hertz constants, tooth compliances, sections,
segment stiffnesses, gaps, spacer interference): it resolves them here from the raw inputs.

Input (stdin or the file named as the first argument): a JSON list of cases, each
    {"name": str,
     "inputs": {...},            # the raw config fields (the crate's `Params::given`, SI units)
     "errors": {"screw": [...], "nut": [...],    # the machining-error draw, [k * n + i] (m)
                "screw_shift": [...], "nut_shift": [...]},  # thread shifts (m), optional
     "loads": [F, ...],          # external axial loads (N)
     "dynamic_load_rating": C_a} # catalogue rating for the life (N)
Output (stdout): a JSON list, one object per case:
    {"name", "resolved": {...}, "loads": [{"load", "screw_force", "nut_force", "network_stiffness",
     "static_stiffness", "deflection", "max_penetration", "life", "iterations"}...],
     "lift_off", "lift_off_floor_1e-12", "spacer_interference"}
with null where a quantity does not exist (no contact: no stiffness; no preload: no lift-off).

Model (docs/model.md, "The thread network"):
- Nodes: screw S_i, nut N_i, roller R_k,i, i = 0..n-1 from the nut's load end; axial
  displacements positive along the external load F, which acts on N_0. The screw is held at
  S_0 (`same_end`) or S_n-1 (`opposite_ends`).
- Body segments between neighbouring threads: springs E A / p with the load-carrying sections
  of A21 (screw and roller at their root diameter d - 2h, nut ring between d_N + 2h and the
  outer diameter, h = 0.2 p tan(alpha)).
- Contacts: screw-roller (k, i) approach R_k,i - S_i, roller-nut (k, i) approach N_i - R_k,i.
  Each has a front flank (penetration a - e) and a back flank (-a - e), e the gap, with the law
  d = (Q/K)^(2/3) + c_tooth Q (Hertz and both teeth in series), Q the axial flank load.
- Hertz (A3, A4, docs/hertz.md): roller flank a sphere of radius r_R / cos(alpha); screw and
  nut flanks straight axially, circumferential curvature +-cos(alpha)/r (Meusnier). Normal
  compliance k (delta_n = k Q_n^(2/3)) by Hamrock-Brewe (the crate's documented default, A4)
  and, for comparison, exactly (scipy.special.ellipk/ellipe, ellipticity equation solved by
  brentq). Axial flank stiffness K = k^(-3/2) (sin(alpha) cos(lambda_j))^(5/2), lambda_S =
  atan(L/(pi d_S)), lambda_N = atan(L/(pi d_N)), L = n_S p.
- Tooth (A22): plane-strain tapered cantilever, thickness t0 = 0.5 p at the pitch line growing
  linearly to t_r = 0.9 p at the root, height h; bending 12 W/E' int y^2/t^3 dy and shear
  (6/5) W/G int dy/t (both by quadrature here), root inclination 12 W h^2/(pi E' t_r^2), root
  shear (Yamamoto). Load spread over pi d_S/N (screw), pi d_N/N (nut), pi d_R/2 (roller); a
  contact's compliance is its two teeth in series (screw + roller, roller + nut).
- Gaps: clearance b + sigma; interference preload (A24) -(q0/K)^(2/3) - c_tooth q0 + sigma,
  q0 = P/(N n); double nut (A25) 20 um + sigma with the nut split at m = n/2, the nut segment
  (m-1, m) replaced by a spacer of stiffness E A_N/p and natural length delta (its
  interference), the roller segments (m-1, m) removed, delta fitted so that the net
  roller-nut force of the second half at zero load is P.
- Statics: minimum of the convex potential by Newton's method (dense Hessian, Levenberg-
  Marquardt shift where the step fails, Armijo backtracking on the energy).
- Network stiffness dF/dD, D = x(N_0) - x(screw support): 1 / (e^T H^-1 e), e the load node.
  Static stiffness: 1/k = 1/k_net + 1/K2 + (L/2pi)^2/K1, K1 = pi G d_S^4/(32 l), K2 = pi d_S^2
  E/(4 l) in series with the thrust bearing (A6).
- Life (A28, A61): L_j = (Q_j/q_j)^3 1e6 rev over both flanks of every contact, q_j the flank's
  axial load, Q_j its interface's axial capacity (`axial_capacity` of the case: the crate's
  Lundberg-Palmgren capacities scaled to the rating), L = (sum L_j^(-e))^(-1/e), e = 10/9.
- Lift-off (A29): the smallest positive load at which the back flanks (those opposing the
  load) carry nothing; "nothing" is the crate's floor, the sum of back-flank loads at most
  1e-9 P (found here by brentq to 1e-13 relative, the crate bisects to 1e-6 P). The same with
  a floor of 1e-12 P is reported beside it (`lift_off_floor_1e-12`) to show what the floor
  costs.

Where the docs are silent and the crate's code was read for the convention (noted here):
- the root-shear term of the tooth, 2 W/(pi E') [(p/t_r) ln((p + t_r/2)/(p - t_r/2))
  + 1/2 ln(4 p^2/t_r^2 - 1)]: A22 names "Yamamoto's two root terms" but prints only the root
  inclination; the formula is the one in the doc comment of src/contact/tooth.rs;
- the tooth thickness at the pitch line (0.5 p) and its linear taper to the root (A21's wording
  "0.5 p thick at the pitch line, 0.9 p at the root");
- the double nut's split (first thread of the second half m = floor(n/2)), which segments the
  spacer replaces (nut (m-1, m); roller segments (m-1, m) removed) and that the internal force P
  is measured as the second half's net roller-nut force at zero load (src/network/mod.rs);
- the lift-off floor 1e-9 P on the summed back-flank loads (src/network/life.rs);
- a config's `preload_method` applies only when `preload` > 0; with preload 0 the clearance
  (possibly 0) is used.
"""

import json
import math
import os
import sys

# One BLAS thread: the matrices are small, and the machine is shared (threads only contend).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np
from scipy import integrate, optimize, special

DOUBLE_NUT_CLEARANCE = 20e-6
LIFE_EXPONENT = 3.0
WEIBULL_SLOPE = 10.0 / 9.0
HB_Q = math.pi / 2.0 - 1.0
ROOT_FRACTION = 0.9
LOAD_LINE_FRACTION = 0.5

# Keys whose presence would hand the script a resolved constant: refused.
RESOLVED_KEYS = [
    "k_contact_screw", "k_contact_nut", "area_screw", "area_nut", "area_roller",
    "tooth_compliance_screw", "tooth_compliance_nut", "k_torsion", "k_compression",
]


# ---------------------------------------------------------------- Hertz contact

def curvature_sums(r_body, concave, r_roller, alpha):
    """Curvature sums of the two principal planes (1/m): (axial plane, circumferential plane)."""
    rho_roller = math.cos(alpha) / r_roller  # sphere of radius r_R / cos(alpha), A3
    rho_body = (-1.0 if concave else 1.0) * math.cos(alpha) / r_body  # Meusnier
    return rho_roller + 0.0, rho_roller + rho_body


def e_prime(e, nu):
    """Hamrock's effective modulus E' = 2 E*, 1/E* = 2 (1 - nu^2)/E for like materials."""
    return e / (1.0 - nu * nu)


def compliance_hamrock_brewe(c1, c2, e, nu):
    inv_rx, inv_ry = max(c1, c2), min(c1, c2)  # R_y >= R_x
    sum_rho = inv_rx + inv_ry
    alpha_r = inv_rx / inv_ry
    ke = alpha_r ** (2.0 / math.pi)
    ee = 1.0 + HB_Q / alpha_r
    kk = math.pi / 2.0 + HB_Q * math.log(alpha_r)
    ep = e_prime(e, nu)
    return kk * (9.0 * sum_rho / (2.0 * ee * (math.pi * ke * ep) ** 2)) ** (1.0 / 3.0)


def ellipticity_residual(kappa, f_rho):
    m = 1.0 - 1.0 / (kappa * kappa)
    kk, ee = special.ellipk(m), special.ellipe(m)
    return ((kappa * kappa + 1.0) * ee - 2.0 * kk) / ((kappa * kappa - 1.0) * ee) - f_rho


def compliance_exact(c1, c2, e, nu):
    """Exact Hertz: kappa from F(rho) = [(kappa^2+1) E - 2 K]/[(kappa^2-1) E] (Johnson s. 4.2)."""
    inv_rx, inv_ry = max(c1, c2), min(c1, c2)
    sum_rho = inv_rx + inv_ry
    f_rho = (inv_rx - inv_ry) / sum_rho
    if f_rho == 0.0:
        kappa = 1.0
        m = 0.0
    else:
        kappa = optimize.brentq(ellipticity_residual, 1.0 + 1e-9, 1e4, args=(f_rho,),
                                xtol=1e-15, rtol=1e-15, maxiter=200)
        m = 1.0 - 1.0 / (kappa * kappa)
    kk, ee = special.ellipk(m), special.ellipe(m)
    ep = e_prime(e, nu)
    k = kk * (9.0 * sum_rho / (2.0 * math.pi ** 2 * kappa ** 2 * ep ** 2 * ee)) ** (1.0 / 3.0)
    return k, kappa


def axial_stiffness(k, alpha, helix):
    return k ** -1.5 * (math.sin(alpha) * math.cos(helix)) ** 2.5


# ---------------------------------------------------------------- tooth and sections

def root_depth(pitch, alpha):
    """Depth h from the pitch line to the root: the flank runs at pi/2 - alpha to the radial
    direction, so the thickness grows by 2 cot(alpha) per unit depth (A21)."""
    return (ROOT_FRACTION - LOAD_LINE_FRACTION) * pitch / (2.0 / math.tan(alpha))


def tooth_compliance(pitch, alpha, width, e, nu):
    ep = e_prime(e, nu)
    g = e / (2.0 * (1.0 + nu))
    t0, tr = LOAD_LINE_FRACTION * pitch, ROOT_FRACTION * pitch
    h = root_depth(pitch, alpha)

    def t(y):
        return t0 + (tr - t0) * y / h

    i_bend, _ = integrate.quad(lambda y: y * y / t(y) ** 3, 0.0, h, epsabs=0.0, epsrel=1e-13,
                               limit=200)
    i_shear, _ = integrate.quad(lambda y: 1.0 / t(y), 0.0, h, epsabs=0.0, epsrel=1e-13,
                                limit=200)
    bending = 12.0 / ep * i_bend
    shear = 1.2 / g * i_shear
    root_incl = 12.0 * h * h / (math.pi * ep * tr * tr)
    ratio = pitch / tr
    root_shear = 2.0 / (math.pi * ep) * (ratio * math.log((pitch + tr / 2.0) / (pitch - tr / 2.0))
                                         + 0.5 * math.log(4.0 * ratio * ratio - 1.0))
    return (bending + shear + root_incl + root_shear) / width


# ---------------------------------------------------------------- flank law

class Law:
    """d = (Q/K)^(2/3) + c Q, vectorised over contacts."""

    def __init__(self, k, c):
        self.k = np.asarray(k, dtype=float)
        self.c = np.asarray(c, dtype=float)
        self.a = self.k ** (-2.0 / 3.0)

    def approach(self, q, idx=None):
        k = self.k if idx is None else self.k[idx]
        c = self.c if idx is None else self.c[idx]
        return (q / k) ** (2.0 / 3.0) + c * q

    def load(self, d):
        """Flank load Q, tangent dQ/dd and energy int Q dd at penetrations d (arrays)."""
        d = np.asarray(d, dtype=float)
        q = np.zeros_like(d)
        t = np.zeros_like(d)
        en = np.zeros_like(d)
        on = d > 0.0
        if not np.any(on):
            return q, t, en
        dd, a, c = d[on], self.a[on], self.c[on]
        # s = Q^(1/3) solves c s^3 + a s^2 = d; f convex increasing for s > 0, so Newton from
        # an upper bound (each one-term root bounds it) decreases monotonically to the root.
        with np.errstate(divide="ignore"):
            s = np.minimum(np.sqrt(dd / a), np.where(c > 0.0, np.cbrt(dd / np.where(c > 0, c, 1.0)),
                                                     np.inf))
        for _ in range(100):
            f = (c * s + a) * s * s - dd
            df = (3.0 * c * s + 2.0 * a) * s
            step = f / df
            s_new = s - step
            done = np.all(np.abs(step) <= 2e-16 * s)
            s = s_new
            if done:
                break
        qq = s ** 3
        q[on] = qq
        t[on] = 1.0 / (2.0 * a / (3.0 * s) + c)
        # Energy = Q d - complementary energy, int d dQ = (3/5) a Q^(5/3) + c Q^2 / 2.
        en[on] = qq * dd - 0.6 * a * qq ** (5.0 / 3.0) - 0.5 * c * qq * qq
        return q, t, en


# ---------------------------------------------------------------- resolution

def resolve(inp):
    for key in RESOLVED_KEYS:
        if inp.get(key) is not None:
            raise ValueError(f"{key}: a resolved constant was handed in; the reference computes it")
    if inp.get("load_sharing", "elastic") != "elastic":
        raise ValueError("load_sharing: the reference implements the elastic network only")
    d_s, d_r, d_n = inp["d_s"], inp["d_r"], inp["d_n"]
    pitch = inp["pitch"]
    alpha = inp["contact_angle"]
    e, nu = inp["youngs_modulus"], inp["poisson_ratio"]
    nr, n = int(inp["rollers"]), int(inp["threads_per_roller"])
    lead = inp["starts_screw"] * pitch
    lam_s = math.atan(lead / (math.pi * d_s))
    lam_n = math.atan(lead / (math.pi * d_n))
    cs = curvature_sums(d_s / 2.0, False, d_r / 2.0, alpha)
    cn = curvature_sums(d_n / 2.0, True, d_r / 2.0, alpha)
    k_hb_s = compliance_hamrock_brewe(*cs, e, nu)
    k_hb_n = compliance_hamrock_brewe(*cn, e, nu)
    k_ex_s, kappa_s = compliance_exact(*cs, e, nu)
    k_ex_n, kappa_n = compliance_exact(*cn, e, nu)
    h = root_depth(pitch, alpha)
    q4 = math.pi / 4.0
    a_s = q4 * (d_s - 2.0 * h) ** 2
    a_r = q4 * (d_r - 2.0 * h) ** 2
    a_n = q4 * (inp["nut_outer_diameter"] ** 2 - (d_n + 2.0 * h) ** 2)
    c_screw = tooth_compliance(pitch, alpha, math.pi * d_s / nr, e, nu)
    c_nut = tooth_compliance(pitch, alpha, math.pi * d_n / nr, e, nu)
    c_roller = tooth_compliance(pitch, alpha, math.pi * d_r / 2.0, e, nu)
    g = e / (2.0 * (1.0 + nu))
    l = inp["screw_length"]
    k1 = math.pi * g * d_s ** 4 / (32.0 * l)
    k2 = math.pi * d_s ** 2 * e / (4.0 * l)
    kb = inp.get("thrust_bearing_stiffness", 0.0) or 0.0
    k2_eff = 1.0 / (1.0 / k2 + 1.0 / kb) if kb > 0.0 else k2
    return {
        "rollers": nr, "threads": n, "pitch": pitch, "lead": lead,
        "helix_screw": lam_s, "helix_nut": lam_n,
        "curvature_sums_screw": list(cs), "curvature_sums_nut": list(cn),
        "k_hertz_hb_screw": k_hb_s, "k_hertz_hb_nut": k_hb_n,
        "k_hertz_exact_screw": k_ex_s, "k_hertz_exact_nut": k_ex_n,
        "kappa_exact_screw": kappa_s, "kappa_exact_nut": kappa_n,
        "K_screw": axial_stiffness(k_hb_s, alpha, lam_s),
        "K_nut": axial_stiffness(k_hb_n, alpha, lam_n),
        "K_exact_screw": axial_stiffness(k_ex_s, alpha, lam_s),
        "K_exact_nut": axial_stiffness(k_ex_n, alpha, lam_n),
        "root_depth": h, "area_screw": a_s, "area_nut": a_n, "area_roller": a_r,
        "tooth_screw": c_screw + c_roller, "tooth_nut": c_roller + c_nut,
        "k1": k1, "k2_eff": k2_eff,
        "seg_screw": e * a_s / pitch, "seg_nut": e * a_n / pitch, "seg_roller": e * a_r / pitch,
    }


# ---------------------------------------------------------------- network

class Network:
    def __init__(self, inp, res, errors):
        n, nr = res["threads"], res["rollers"]
        self.n, self.nr = n, nr
        preload = inp.get("preload", 0.0) or 0.0
        self.preload = preload
        self.double_nut = preload > 0.0 and inp.get("preload_method") == "double_nut"
        self.nodes = 2 * n + nr * n
        self.attach = 0 if inp.get("mounting", "same_end") == "same_end" else n - 1
        self.load_node = self.node_nut(0)
        law_s = (res["K_screw"], res["tooth_screw"])
        law_n = (res["K_nut"], res["tooth_nut"])
        q0 = preload / (nr * n)

        def base(k, c):
            if preload > 0.0:
                if self.double_nut:
                    return DOUBLE_NUT_CLEARANCE
                return -((q0 / k) ** (2.0 / 3.0) + c * q0)
            return inp["clearance"]

        bs, bn = base(*law_s), base(*law_n)
        es, en = np.asarray(errors["screw"], float), np.asarray(errors["nut"], float)
        assert es.size == nr * n and en.size == nr * n, "errors: need rollers * threads values"
        # An axially shifted thread (lead, thread-position errors): its shift s adds to the
        # contact's approach, so the flanks' penetrations are (a + s) - e and -(a + s) - e.
        ss = np.asarray(errors.get("screw_shift", np.zeros(nr * n)), float)
        sn = np.asarray(errors.get("nut_shift", np.zeros(nr * n)), float)
        shift = []
        p_idx, q_idx, kk, cc, gap, is_screw = [], [], [], [], [], []
        for k in range(nr):
            for i in range(n):
                # screw-roller, approach R - S
                p_idx.append(self.node_roller(k, i)); q_idx.append(self.node_screw(i))
                kk.append(law_s[0]); cc.append(law_s[1]); gap.append(bs + es[k * n + i])
                shift.append(ss[k * n + i]); is_screw.append(True)
                # roller-nut, approach N - R
                p_idx.append(self.node_nut(i)); q_idx.append(self.node_roller(k, i))
                kk.append(law_n[0]); cc.append(law_n[1]); gap.append(bn + en[k * n + i])
                shift.append(sn[k * n + i]); is_screw.append(False)
        self.cp, self.cq = np.array(p_idx), np.array(q_idx)
        self.law = Law(kk, cc)
        self.gap = np.array(gap)
        self.shift = np.array(shift)
        self.is_screw = np.array(is_screw)
        split = n // 2
        self.split = split
        sa, sb, sk, srest = [], [], [], []
        self.spacer = None
        for i in range(n - 1):
            sa.append(self.node_screw(i)); sb.append(self.node_screw(i + 1))
            sk.append(res["seg_screw"]); srest.append(0.0)
            is_split = self.double_nut and i + 1 == split
            if is_split:
                self.spacer = len(sa)
            sa.append(self.node_nut(i)); sb.append(self.node_nut(i + 1))
            sk.append(res["seg_nut"]); srest.append(0.0)  # the spacer is E A_N / p too
            if not is_split:
                for k in range(nr):
                    sa.append(self.node_roller(k, i)); sb.append(self.node_roller(k, i + 1))
                    sk.append(res["seg_roller"]); srest.append(0.0)
        self.sa, self.sb = np.array(sa), np.array(sb)
        self.sk, self.srest = np.array(sk), np.array(srest)
        self.free = np.array([j for j in range(self.nodes) if j != self.node_screw(self.attach)])
        self.var = -np.ones(self.nodes, dtype=int)
        self.var[self.free] = np.arange(self.free.size)
        self.res = res
        self.spacer_interference = 0.0
        self.last_u = None

    def node_screw(self, i):
        return i

    def node_nut(self, i):
        return self.n + i

    def node_roller(self, k, i):
        return 2 * self.n + k * self.n + i

    def x_of(self, u):
        x = np.zeros(self.nodes)
        x[self.free] = u
        return x

    def evaluate(self, u, f, hessian=True):
        x = self.x_of(u)
        m = self.free.size
        grad_x = np.zeros(self.nodes)
        elong = x[self.sb] - x[self.sa] - self.srest
        energy = 0.5 * np.sum(self.sk * elong ** 2)
        np.add.at(grad_x, self.sb, self.sk * elong)
        np.add.at(grad_x, self.sa, -self.sk * elong)
        a = x[self.cp] - x[self.cq] + self.shift
        qp, tp, ep = self.law.load(a - self.gap)
        qm, tm, em = self.law.load(-a - self.gap)
        energy += np.sum(ep + em)
        netq = qp - qm
        np.add.at(grad_x, self.cp, netq)
        np.add.at(grad_x, self.cq, -netq)
        energy -= f * x[self.load_node]
        grad_x[self.load_node] -= f
        g = grad_x[self.free]
        if not hessian:
            return energy, g, None
        nn = self.nodes
        kv = np.concatenate([self.sk, tp + tm])
        ia = np.concatenate([self.sa, self.cp])
        ib = np.concatenate([self.sb, self.cq])
        flat = np.concatenate([ia * nn + ia, ib * nn + ib, ia * nn + ib, ib * nn + ia])
        vals = np.concatenate([kv, kv, -kv, -kv])
        hx = np.bincount(flat, weights=vals, minlength=nn * nn).reshape(nn, nn)
        hh = hx[np.ix_(self.free, self.free)]
        assert hh.shape == (m, m)
        return energy, g, hh

    def start(self, f):
        """A start near the answer: every contact at the mean load's approach (rigid sharing)."""
        res = self.res
        nr, n = self.nr, self.n
        u = np.zeros(self.free.size)
        if self.double_nut:
            return u  # the spacer fit moves it; the solver handles the rest
        q = abs(f) / (nr * n)
        sgn = 1.0 if f >= 0 else -1.0
        gs = np.mean(self.gap[self.is_screw])
        gn = np.mean(self.gap[~self.is_screw])
        if self.preload > 0.0:
            return u
        ds = gs + self.law.approach(q, 0)
        dn = gn + self.law.approach(q, 1)
        x = np.zeros(self.nodes)
        for i in range(n):
            x[self.node_nut(i)] = sgn * (ds + dn) if q > 0 else 0.0
            for k in range(nr):
                x[self.node_roller(k, i)] = sgn * ds if q > 0 else 0.0
        return x[self.free]

    def solve(self, f, u0=None):
        u = self.start(f) if u0 is None else u0.copy()
        scale = max(abs(f), self.preload, 1.0)
        energy, g, h = self.evaluate(u, f)
        mu = 0.0
        it = 0
        best = np.max(np.abs(g))
        stall = 0
        for it in range(500):
            res = np.max(np.abs(g))
            if res <= 1e-13 * scale:
                break
            dmax = np.max(np.diag(h))
            accepted = False
            for _ in range(80):
                hm = h + (mu * dmax) * np.eye(h.shape[0]) if mu > 0.0 else h
                try:
                    step = -np.linalg.solve(hm, g)
                    ok = np.all(np.isfinite(step))
                except np.linalg.LinAlgError:
                    ok = False
                if not ok:
                    mu = max(mu * 10.0, 1e-14)
                    continue
                slope = float(step @ g)
                alpha = 1.0
                for _ in range(40):
                    e2, g2, _ = self.evaluate(u + alpha * step, f, hessian=False)
                    res2 = np.max(np.abs(g2))
                    if e2 <= energy + 1e-4 * alpha * slope or (
                            e2 <= energy + 1e-13 * abs(energy) and res2 < res):
                        accepted = True
                        break
                    alpha *= 0.5
                if accepted:
                    break
                mu = max(mu * 10.0, 1e-14)
            if not accepted:
                break
            u = u + alpha * step
            mu = mu * 0.1 if mu > 1e-14 else 0.0
            energy, g, h = self.evaluate(u, f)
            r = np.max(np.abs(g))
            if r < 0.5 * best:
                best = r
                stall = 0
            else:
                # Round-off floor: a Newton step no longer halves the residual.
                stall += 1
                if stall >= 2 and r <= 1e-10 * scale:
                    break
        return u, it, np.max(np.abs(g))

    def forces(self, u):
        x = self.x_of(u)
        a = x[self.cp] - x[self.cq] + self.shift
        dp, dm = a - self.gap, -a - self.gap
        qp, _, _ = self.law.load(dp)
        qm, _, _ = self.law.load(dm)
        return qp, qm, dp, dm

    def stiffness(self, u, f):
        _, _, dp, dm = self.forces(u)
        if not (np.any(dp > 0.0) or np.any(dm > 0.0)):
            return None
        _, _, h = self.evaluate(u, f)
        e = np.zeros(self.free.size)
        e[self.var[self.load_node]] = 1.0
        # A floating roller (all its contacts inside their gaps) is a flat direction decoupled
        # from the load node: least squares gives the minimum-norm answer, zero along it.
        sol = np.linalg.lstsq(h, e, rcond=1e-13)[0]
        dd = sol[self.var[self.load_node]] - (0.0 if self.var[self.node_screw(self.attach)] < 0
                                              else sol[self.var[self.node_screw(self.attach)]])
        return 1.0 / dd if dd > 0.0 else None

    def set_spacer(self, delta):
        self.spacer_interference = delta
        self.srest[self.spacer] = delta

    def half_b_force(self, u):
        qp, qm, _, _ = self.forces(u)
        net = qp - qm
        nut = net[~self.is_screw].reshape(self.nr, self.n)
        return float(np.sum(nut[:, self.split:]))

    def double_nut_start(self, delta):
        """Start for the spacer fit: the second half pushed +delta/2, the first -delta/2, each
        half's rollers half-way."""
        x = np.zeros(self.nodes)
        for i in range(self.n):
            s = 0.5 if i >= self.split else -0.5
            x[self.node_nut(i)] = s * delta
            for k in range(self.nr):
                x[self.node_roller(k, i)] = 0.5 * s * delta
        return x[self.free]

    def fit_spacer(self):
        p = self.preload
        q = p / (self.nr * (self.n - self.split))
        est = 2.0 * (2.0 * DOUBLE_NUT_CLEARANCE + self.law.approach(q, 0)
                     + self.law.approach(q, 1))

        def resid(delta):
            self.set_spacer(delta)
            u0 = self.double_nut_start(delta) if self.last_u is None else self.last_u
            u, _, _ = self.solve(0.0, u0)
            self.last_u = u
            return self.half_b_force(u) - p

        lo, hi = 0.5 * est, 2.0 * est
        while resid(lo) > 0.0:
            lo *= 0.5
        while resid(hi) < 0.0:
            hi *= 2.0
        delta = optimize.brentq(resid, lo, hi, xtol=1e-22, rtol=1e-15, maxiter=200)
        self.set_spacer(delta)
        return delta


# ---------------------------------------------------------------- case

def system_life(qp, qm, is_screw, cap):
    p, e = LIFE_EXPONENT, WEIBULL_SLOPE
    qc = np.where(is_screw, cap["screw"], cap["nut"])
    total = float(np.sum((np.maximum(qp, 0.0) / qc) ** (p * e))
                  + np.sum((np.maximum(qm, 0.0) / qc) ** (p * e)))
    if total <= 0.0:
        return None
    return 1e6 * total ** (-1.0 / e)


def run_case(case):
    inp = case["inputs"]
    res = resolve(inp)
    net = Network(inp, res, case["errors"])
    out = {"name": case.get("name"), "resolved": res, "spacer_interference": None}
    if net.double_nut:
        out["spacer_interference"] = net.fit_spacer()
    rows = []
    for f in case["loads"]:
        u, it, r = net.solve(f, net.last_u)
        net.last_u = u
        qp, qm, dp, dm = net.forces(u)
        netq = qp - qm
        k_net = net.stiffness(u, f)
        x = net.x_of(u)
        defl = x[net.load_node] - x[net.node_screw(net.attach)]
        lpr = res["lead"] / (2.0 * math.pi)
        k_static = None if k_net is None else 1.0 / (1.0 / k_net + 1.0 / res["k2_eff"]
                                                     + lpr * lpr / res["k1"])
        rows.append({
            "load": f,
            "screw_force": netq[net.is_screw].tolist(),
            "nut_force": netq[~net.is_screw].tolist(),
            "network_stiffness": k_net,
            "static_stiffness": k_static,
            "deflection": float(defl),
            "max_penetration": float(max(0.0, np.max(dp), np.max(dm))),
            "life": system_life(qp, qm, net.is_screw, case["axial_capacity"]),
            "iterations": it,
            "residual": float(r),
        })
    out["loads"] = rows
    out["lift_off"] = None
    out["lift_off_floor_1e-12"] = None
    if net.preload > 0.0:
        p = net.preload
        floor = 1e-9 * p
        memo = {}

        def solved(f):
            if f not in memo:
                memo[f] = net.solve(f, net.last_u)[0]
                net.last_u = memo[f]
            return memo[f]

        def reverse(f):
            _, qm, _, _ = net.forces(solved(f))
            return float(np.sum(qm)) - floor

        lo, hi = 0.0, 2.0 * p
        while reverse(hi) > 0.0:
            lo, hi = hi, hi * 1.5
        out["lift_off"] = optimize.brentq(reverse, lo, hi, xtol=1e-13 * p, rtol=1e-15)
        # The same with a floor 1000 times lower (1e-12 P, still above the solver's residual
        # forces): how much the crate's floor moves the answer.
        out["lift_off_floor_1e-12"] = optimize.brentq(
            lambda f: reverse(f) + floor - 1e-3 * floor, lo, hi, xtol=1e-13 * p, rtol=1e-15)
    return out


def main():
    text = open(sys.argv[1]).read() if len(sys.argv) > 1 else sys.stdin.read()
    cases = json.loads(text)
    print(json.dumps([run_case(c) for c in cases]))


if __name__ == "__main__":
    main()
