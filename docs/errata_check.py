#!/usr/bin/env python3
"""Check the closed forms of the ECA paper's Appendix against the imaging matrices.

Run from the repository root:  python3 docs/errata_check.py   (needs sympy)

Every quantity is derived here from the homogeneous imaging matrices of the
paper (eq. 5-8) and the definitions of docs/model.md, then compared
with the printed Appendix formula.  One line per formula:

    PASS  the printed form equals the derivation everywhere it is finite;
    FAIL  it does not (the simplified difference and a counter-example follow).

A second, purely numerical part re-derives the on-axis baselines and
accuracies with floats (matrix path, bisection over the continuous camera
family, explicit intersection of the two pixel cones) and compares them with
the corrected closed forms given in docs/appendix-errata.md.
"""

import math
import sys

import sympy as sp

# --------------------------------------------------------------------------
# symbols
# --------------------------------------------------------------------------
fH, fp, b, ds, dp, ns, npl = sp.symbols("f_H f_p b d_s d_p n_s n_p", positive=True)
Hz, LH, tp, t, v, z, X = sp.symbols("H_z L_H t_p t v z X", real=True)
eps = sp.symbols("epsilon", real=True)

# adimensional parameters, as functions of the dimensional ones
al = LH / fH
ga = Hz / fH
be = b / fp
de = fp / fH
K = be * de - (be - 1) * (ga - 1)  # recurring Appendix denominator
C = al + ga - z / fH + 1  # Appendix's C
N = (al - z / fH) * (ga - 1) + ga**2  # recurring numerator/denominator; = (ga-1)*C + 1

half = sp.Rational(1, 2)
xt = tp - dp * (npl / 2 - t + half)  # micro-lens centre (paper's 1-based t)
xv = -ds * (ns / 2 - v + half)  # pixel centre


def Lens(f):
    return sp.Matrix([[f, 0, 0], [0, f, 0], [0, 1, f]])


def T(dx, dz):
    return sp.Matrix([[1, 0, dx], [0, 1, dz], [0, 0, 1]])


def dehom(p):
    return sp.simplify(p[0] / p[2]), sp.simplify(p[1] / p[2])


MAIN = T(0, Hz + LH) * Lens(fH) * T(0, -Hz)


def MICRO(xc):
    return T(xc, 0) * Lens(fp) * T(-xc, 0)


def simp(e):
    return sp.simplify(sp.factor(sp.together(e)))


RESULTS = []


def line(sec, name, status, diff, note=""):
    RESULTS.append(status)
    d = str(diff)
    print(f"[{sec}] {name:<34} {status:<4}  diff = {d}")
    if note:
        for n in note.strip().split("\n"):
            print(f"        {n}")


# Table I values (exact rationals) -------------------------------------------
R = sp.Rational
TABLE = {ds: R(9, 1000), ns: 4095, dp: R(135, 1000), fp: R(35, 100), npl: 273,
         fH: 80, Hz: 100, LH: 0, tp: 0}
FOC = {**TABLE, b: R(42, 100)}
AFO = {**TABLE, b: R(35, 100)}


print("ECA paper Appendix: closed forms vs. imaging-matrix derivation")
print("=" * 78)

# ==========================================================================
# A. FOCUSED CASE
# ==========================================================================
print("A. Focused case (b != f_p)")

# a) positions -------------------------------------------------------------
PWx, PWz = dehom(MAIN * sp.Matrix([xt, 0, 1]))
QWx, QWz = dehom(MAIN * MICRO(xt) * sp.Matrix([xv, -b, 1]))

pr_PWx = -xt / (ga - 1)
pr_PWz = fH * (al + ga**2 / (ga - 1))
pr_QWx = (be * xt + ds * (ns / 2 - v + half)) / K
pr_QWz = fH * (al + ga - (be - 1) / K + 1)
for nm, p_, d_ in (("P_W x", pr_PWx, PWx), ("P_W z", pr_PWz, PWz),
                   ("Q_W x", pr_QWx, QWx), ("Q_W z", pr_QWz, QWz)):
    dd = simp(p_ - d_)
    line("a", nm, "PASS" if dd == 0 else "FAIL", dd)

# Q_W of an arbitrary sensor point X behind lens t (used below)
QWX_x, QWX_z = dehom(MAIN * MICRO(xt) * sp.Matrix([X, -b, 1]))

# b) pitches ----------------------------------------------------------------
Dp = simp(sp.diff(PWx, t))
Ds = simp(sp.diff(QWx, v))
dd = simp(-dp / (ga - 1) - Dp)
line("b", "D_p", "PASS" if dd == 0 else "FAIL", dd)
dd = simp(-ds / K - Ds)
line("b", "D_s", "PASS" if dd == 0 else "FAIL", dd)

L_foc = simp(PWz - QWz)  # z_c - z_s (camera centre minus virtual sensor)

# c) view direction -----------------------------------------------------------
# centre of the virtual sensor = Q_W image of the centre of the pixel block;
# block centre written x_t + eps (eps = 0 when the block is centred on x_t).
sc_x = QWX_x.subs(X, xt + eps)
vd_arg = simp((sc_x - PWx) / (QWz - PWz))  # tan of the view direction
pr_vd_arg = -xt / fH
dd0 = simp((pr_vd_arg - vd_arg).subs(eps, 0))
dd = simp(pr_vd_arg - vd_arg)


def block(tt, tpv):
    """Straight-behind pixel block of lens tt (1-based), Table I focused, exact."""
    xtv = tpv - FOC[dp] * (R(FOC[npl], 2) - tt + half)
    lo, hi = xtv - FOC[dp] / 2, xtv + FOC[dp] / 2
    vs = [vv for vv in range(1, FOC[ns] + 1)
          if lo <= -FOC[ds] * (R(FOC[ns], 2) - vv + half) < hi]
    cen = sum(-FOC[ds] * (R(FOC[ns], 2) - vv + half) for vv in vs) / len(vs)
    return xtv, vs, cen


xtv, vs, cen = block(1, R(3, 1000))
true_vd = sp.atan(vd_arg.subs(FOC).subs({tp: R(3, 1000), t: 1, eps: cen - xtv}))
pr_vd = sp.atan(pr_vd_arg.subs(FOC).subs({tp: R(3, 1000), t: 1}))
line("c", "VD (block centred on x_t)", "PASS" if dd0 == 0 else "FAIL", dd0)
line("c", "VD (t_p shifts the block)", "FAIL", f"tan_printed - tan_true = {dd}",
     f"block centre = x_t + epsilon; Table I, t_p = 0.003, t = 1: block v = {vs[0]}..{vs[-1]},\n"
     f"epsilon = {sp.N(cen - xtv, 6)} mm, VD true = {sp.N(sp.deg(true_vd), 8)} deg, "
     f"printed = {sp.N(sp.deg(pr_vd), 8)} deg")

# d) angle of view ------------------------------------------------------------
s_plus = simp((QWX_x.subs(X, xt + dp / 2) - PWx) / (QWz - PWz))  # slope to edge x_t + d_p/2
s_minus = simp((QWX_x.subs(X, xt - dp / 2) - PWx) / (QWz - PWz))
A_pr = (tp - dp * (dp / 2 - t + half)) / fH  # as printed (d_p/2)
A_fx = (tp - dp * (npl / 2 - t + half)) / fH  # with n_p/2
B_pr = dp * (ga - 1) / (2 * be * de * fH)
# printed AOV = atan(A+B) - atan(A-B); the true AOV is |atan(s+) - atan(s-)|.
# With A_fx: A+B = -s_minus and A-B = -s_plus, so printed = atan(s+) - atan(s-).
c1 = simp(A_fx + B_pr + s_minus)
c2 = simp(A_fx - B_pr + s_plus)
c3 = simp(A_pr - A_fx)


def aov_true(subs):
    return abs(sp.atan(s_plus.subs(subs)) - sp.atan(s_minus.subs(subs)))


def aov_pr(subs, A):
    return sp.atan((A + B_pr).subs(subs)) - sp.atan((A - B_pr).subs(subs))


s1 = {**FOC, t: 1}
s2 = {**FOC, t: 1, Hz: 60}
line("d", "AOV focused", "FAIL",
     f"A_printed - A(n_p/2) = {c3};  with n_p/2: (A+B)+s_-={c1}, (A-B)+s_+={c2}",
     "printed (n_p/2 fixed) = atan(s+) - atan(s-), true = |atan(s+) - atan(s-)|, sign(B)=sign(gamma-1)\n"
     f"Table I, t=1: true {sp.N(sp.deg(aov_true(s1)), 8)} deg, printed (d_p/2) "
     f"{sp.N(sp.deg(aov_pr(s1, A_pr)), 8)} deg, with n_p/2 {sp.N(sp.deg(aov_pr(s1, A_fx)), 8)} deg\n"
     f"H_z=60 (gamma<1), t=1: true {sp.N(sp.deg(aov_true(s2)), 8)} deg, printed with n_p/2 "
     f"{sp.N(sp.deg(aov_pr(s2, A_fx)), 8)} deg (negative)")

# corrected focused VD / AOV for any block: k pixels centred at c = x_t + epsilon
kk = sp.symbols("k", positive=True)
sg_p = simp((QWX_x.subs(X, xt + eps + kk * ds / 2) - PWx) / (QWz - PWz))
sg_m = simp((QWX_x.subs(X, xt + eps - kk * ds / 2) - PWx) / (QWz - PWz))
g_, e_ = Hz - fH, b - fp
A_gen = (xt - eps * g_ / b) / fH  # -tan(VD)
B_gen = kk * ds * g_ / (2 * b * fH)
c4, c5, c6 = simp(sg_p + A_gen - B_gen), simp(sg_m + A_gen + B_gen), simp(vd_arg + A_gen)
line("c,d", "corrected VD/AOV (any block)", "PASS" if c4 == c5 == c6 == 0 else "FAIL",
     f"{c6}, {c4}, {c5}",
     "VD = -atan(A'), AOV = atan(A'+|B'|) - atan(A'-|B'|), A' = (x_t - epsilon g/b)/f_H, B' = k d_s g/(2 b f_H)")

# e) depth of field ---------------------------------------------------------
# definition check: shadow width A*|z-z_s|/|z_c-z| = p at the two boundaries
Aa, pp, LL = sp.symbols("A p L", positive=True)
u_near, u_far = pp * LL / (Aa + pp), -pp * LL / (Aa - pp)
chk = [simp(Aa * abs(u) - pp * abs(LL - u)) for u in (u_near,)]
chk_far = simp(Aa * (-u_far) - pp * (LL - u_far))  # u_far<0, L-u_far>0 for A>p
total = simp(u_near - u_far)
dof_sig = simp(2 * Dp * Ds * L_foc / (Dp**2 - Ds**2))  # 2 A p L/(A^2-p^2), signed
pr_dof = -2 * be * de * dp * fH * ds / (ds**2 * (ga - 1)**2 - dp**2 * K**2)
dd = simp(pr_dof - dof_sig)
# D_p*D_s*L is a positive expression: ratio to a manifest square form is 1
prodpos = simp(Dp * Ds * L_foc / (b * dp * ds * fH**2 / ((Hz - fH)**2 * K**2)))
cnt = {**FOC, Hz: 82}
A_c, p_c = abs(Dp.subs(cnt)), abs(Ds.subs(cnt))
line("e", "DOF focused", "FAIL",
     f"printed - 2*D_p*D_s*L/(D_p^2-D_s^2) = {dd};  D_p*D_s*L / (b d_p d_s f_H^2/(g^2 K^2)) = {prodpos} (> 0)",
     f"(definition: total = {total} = 2ApL/(A^2-p^2) for A>p; near/far residuals {chk[0]}, {chk_far})\n"
     "so printed = 2|D_p||D_s||L|/(D_p^2-D_s^2): right where |D_p|>|D_s| (finite DOF), a pole at\n"
     "|D_p|=|D_s| (hyperfocal), but finite and NEGATIVE where |D_p|<|D_s| (true DOF infinite).\n"
     f"Table I with H_z=82: A=|D_p|={sp.N(A_c, 6)}, p=|D_s|={sp.N(p_c, 6)} (A<p, DOF infinite); "
     f"printed = {sp.N(pr_dof.subs(cnt), 8)} mm\n"
     f"Table I (H_z=100): printed = derived = {sp.N(pr_dof.subs(FOC), 10)} mm (correct)")

# f) baseline (theoretical, on-axis point (z,0)) ------------------------------
# continuous family: camera parameter x = lens centre (unclamped); its block
# spans x +- d_p/2; it sees (z,0) iff the line centre->point meets the plane of
# Q_W inside the image of the block.
xx = sp.symbols("x", real=True)
Xc, _ = dehom(MAIN * sp.Matrix([xx, 0, 1]))  # P_W x of a lens centred at x
gx, _ = dehom(MAIN * MICRO(xx) * sp.Matrix([X, -b, 1]))
Ec = simp(gx.subs(X, xx))  # image of the block centre
Ep = simp(gx.subs(X, xx + dp / 2))  # image of the block edge x + d_p/2
proj = simp(Xc + (0 - Xc) * (QWz - PWz) / (z - PWz))  # projection of (0,z) onto Q_W plane
kappa = simp(sp.diff(proj - Ec, xx))  # proj - Ec = kappa * x
hw = simp(Ep - Ec)  # signed half width of the virtual sensor
mP = simp(sp.diff(Xc, xx))
assert simp(proj - Ec - kappa * xx) == 0 and simp(sp.diff(hw, xx)) == 0
Bsig_f = simp(2 * mP * hw / kappa)  # |.| = theoretical baseline
pr_bln_f = -dp * ((ga - 1) * C + 1) / (be * de * (ga - 1) * C)
dd = simp(pr_bln_f - Bsig_f)
# in-lens form: d_p * z' / (b (gamma-1)), z' = conjugate of z behind the main lens (MLA at 0)
u = z - Hz - LH
zprime = Hz + fH * u / (fH - u)
dd_inlens = simp(Bsig_f + dp * zprime / (b * (ga - 1)))
line("f", "Baseline focused", "FAIL",
     f"printed - S = {dd}, S = 2 m_P h/kappa;  S + d_p z'/(b(gamma-1)) = {dd_inlens}",
     "true baseline = |S| = d_p |z'| / (b |gamma-1|); printed = S < 0 where z'/(gamma-1) > 0\n"
     f"Table I: z=300: printed {sp.N(pr_bln_f.subs(FOC).subs(z, 300), 8)}, true "
     f"{sp.N(abs(Bsig_f.subs(FOC).subs(z, 300)), 8)};  z=1000: printed "
     f"{sp.N(pr_bln_f.subs(FOC).subs(z, 1000), 8)}, true {sp.N(abs(Bsig_f.subs(FOC).subs(z, 1000)), 8)}")

# g) accuracies -----------------------------------------------------------------
# pixel cone width at depth z (cross-section of every pixel cone centred on the point)
Wsig_f = simp(Ds * (z - PWz) / (QWz - PWz))
pr_tr_f = -ds * ((al - z / fH) * (ga - 1) + ga**2) / (be * de)
dd = simp(pr_tr_f - Wsig_f)
line("g", "Trans. acc. focused", "FAIL",
     f"printed - w_s = {dd}, w_s = D_s (z - z_P)/(z_Q - z_P)",
     "true = |w_s| = d_s |N| / (beta delta) where the region is bounded (B >= |w_s|), infinite otherwise;\n"
     f"Table I: z=300: printed {sp.N(pr_tr_f.subs(FOC).subs(z, 300), 8)} (true "
     f"{sp.N(abs(Wsig_f.subs(FOC).subs(z, 300)), 8)});  z=6000: B={sp.N(abs(Bsig_f.subs(FOC).subs(z, 6000)), 6)}"
     f" < w={sp.N(abs(Wsig_f.subs(FOC).subs(z, 6000)), 6)}: true inf, printed "
     f"{sp.N(pr_tr_f.subs(FOC).subs(z, 6000), 8)}")

# generic two-camera region: cameras at (-B/2, Zc), (B/2, Zc), sensor plane Zs,
# point (0, z); pixel cones centred on the point's projections.  The region's
# vertices are intersections of the four boundary lines.
Bq, wq, Zc, zq = sp.symbols("B w Z_c z_q", positive=True)


def bline(c, xs):
    """line through camera (c, Zc) and point (xs, zq): returns x(Z)."""
    Z = sp.Symbol("Z")
    return sp.Lambda(Z, c + (xs - c) * (Z - Zc) / (zq - Zc))


Zsym = sp.Symbol("Z")
a1, b1 = bline(-Bq / 2, wq / 2), bline(-Bq / 2, -wq / 2)
a2, b2 = bline(Bq / 2, wq / 2), bline(Bq / 2, -wq / 2)
Z_ab = sp.solve(sp.Eq(a1(Zsym), b2(Zsym)), Zsym)[0]
Z_ba = sp.solve(sp.Eq(b1(Zsym), a2(Zsym)), Zsym)[0]
Z_aa = sp.solve(sp.Eq(a1(Zsym), a2(Zsym)), Zsym)[0]
lat = simp(a1(Z_aa))  # lateral vertex x
long_gen = simp(Z_ba - Z_ab)  # z-extent (B > w): 2 B w (z - Zc)/(B^2 - w^2)
assert simp(Z_aa - zq) == 0 and simp(lat - wq / 2) == 0
assert simp(long_gen - 2 * Bq * wq * (zq - Zc) / (Bq**2 - wq**2)) == 0
Lsig_f = simp(2 * Bsig_f * Wsig_f * (z - PWz) / (Bsig_f**2 - Wsig_f**2))
pr_lo_f = 2 * fH * ds * ((ga - 1) * C + 1) * C / (dp**2 - ds**2 * (ga - 1)**2 * C**2)
ratio = simp(pr_lo_f / Lsig_f)
dd2 = simp(dp * pr_lo_f + Lsig_f)
corr_lo_f = 2 * fH * dp * ds * N * C / (dp**2 - ds**2 * (ga - 1)**2 * C**2)
line("g", "Long. acc. focused", "FAIL",
     f"printed / S_l = {ratio};  d_p*printed + S_l = {dd2}",
     f"(region: lateral vertices at the point's depth, x = +-w/2; z-extent = {long_gen} for B>w)\n"
     "missing factor d_p (printed is not even a length) and missing |.|; infinite where B <= w\n"
     f"Table I: z=600: printed {sp.N(pr_lo_f.subs(FOC).subs(z, 600), 8)}, true "
     f"{sp.N(abs(Lsig_f.subs(FOC).subs(z, 600)), 8)} mm;  z=300: printed "
     f"{sp.N(pr_lo_f.subs(FOC).subs(z, 300), 8)}, true {sp.N(abs(Lsig_f.subs(FOC).subs(z, 300)), 8)} mm")
assert simp(corr_lo_f - Lsig_f) == 0 or simp(corr_lo_f + Lsig_f) == 0
assert simp((ga - 1) * C + 1 - N) == 0

# ==========================================================================
# B. AFOCAL CASE
# ==========================================================================
print("B. Afocal case (b = f_p)")
PWx_a, PWz_a = PWx, PWz
hq = (MAIN * MICRO(xt) * sp.Matrix([xv, -b, 1])).subs(b, fp)  # micro-lens sends it to infinity
QWx_a, QWz_a = dehom(hq)
pr_D = tp + ds * (ns / 2 - v + half) - dp * (npl / 2 - t + half)
pr_QWx_a = pr_D / de
pr_QWz_a = fH * (al + ga + 1)
for nm, p_, d_ in (("P_W x", pr_PWx, PWx_a), ("P_W z", pr_PWz, PWz_a),
                   ("Q_W x", pr_QWx_a, QWx_a), ("Q_W z", pr_QWz_a, QWz_a)):
    dd = simp(p_ - d_)
    line("h", nm, "PASS" if dd == 0 else "FAIL", dd)

Dp_a = simp(sp.diff(PWx_a, t))
Ds_a = simp(sp.diff(QWx_a, v))
dd = simp(-dp / (ga - 1) - Dp_a)
line("i", "D_p", "PASS" if dd == 0 else "FAIL", dd)
dd = simp(-ds / de - Ds_a)
line("i", "D_s", "PASS" if dd == 0 else "FAIL", dd)

# j) view direction: centre = Q_W (any pixel of the offset), virtual sensor = the
# n_p micro-lens images on P_W; its centre is the image of the MLA centre x = t_p.
mla_c = PWx_a.subs(t, (npl + 1) / 2)
vd_a = simp((mla_c - QWx_a) / (PWz_a - QWz_a))
pr_vd_a = -(de * tp + (ga - 1) * pr_D) / (de * fH)
dd = simp(pr_vd_a - vd_a)
line("j", "VD afocal", "PASS" if dd == 0 else "FAIL", f"tan_printed - tan_true = {dd}")

# k) angle of view
edge_p = PWx_a.subs(t, npl + half)  # outer edge of lens n_p  (x = t_p + n_p d_p/2)
edge_m = PWx_a.subs(t, half)  # outer edge of lens 1      (x = t_p - n_p d_p/2)
assert simp(xt.subs(t, npl + half) - (tp + npl * dp / 2)) == 0
sa_p = simp((edge_p - QWx_a) / (PWz_a - QWz_a))
sa_m = simp((edge_m - QWx_a) / (PWz_a - QWz_a))
E_where = (de * tp + (ga - 1) * pr_D) / (de * fH)
E_first = de * tp + (ga - 1) * pr_D
hh = npl * dp / (2 * fH)
k1 = simp(E_where + hh + sa_p)  # E+h = -s_(+edge)
k2 = simp(E_where - hh + sa_m)  # E-h = -s_(-edge)
pr_aov_a = sp.atan(E_where - hh) - sp.atan(E_where + hh)


def aov_a_true(subs):
    return abs(sp.atan(sa_p.subs(subs)) - sp.atan(sa_m.subs(subs)))


sk = {**AFO, t: 1, v: 1}
line("k", "AOV afocal", "FAIL",
     f"(E+h)+s_+ = {k1}, (E-h)+s_- = {k2}  =>  printed = atan(-s_-) - atan(-s_+) = -(atan(E+h)-atan(E-h)) <= 0",
     f"true = atan(E+h) - atan(E-h), h = n_p d_p/(2 f_H) > 0\n"
     f"Table I afocal, t=1, v=1: true {sp.N(sp.deg(aov_a_true(sk)), 8)} deg, printed "
     f"{sp.N(sp.deg(pr_aov_a.subs(sk)), 8)} deg")
dd = simp(E_first / E_where)
line("k", "E (two definitions)", "FAIL", f"E_first / E_where = {dd} (not 1)",
     "E = delta t_p + (gamma-1) D (a length) conflicts with E = (delta t_p + (gamma-1) D)/(delta f_H);\n"
     "only the second (= tan of -VD) is consistent; the first would mix mm with a slope")

# l) depth of field: aperture = one pixel image (|D_s|), virtual pixels = |D_p|
L_afo = simp(QWz_a - PWz_a)  # z_c - z_s
dof_sig_a = simp(2 * Ds_a * Dp_a * L_afo / (Ds_a**2 - Dp_a**2))
pr_dof_a = 2 * de * dp * fH * ds / (ds**2 * (ga - 1)**2 - de**2 * dp**2)
dd = simp(pr_dof_a + dof_sig_a)
prodneg = simp(Ds_a * Dp_a * L_afo / (-ds * dp * fH**4 / (fp * (Hz - fH)**2)))
cnt_a = {**AFO, Hz: 84}
line("l", "DOF afocal", "FAIL",
     f"printed + 2*D_s*D_p*L/(D_s^2-D_p^2) = {dd};  D_s*D_p*L / (-d_s d_p f_H^4/(f_p g^2)) = {prodneg} (< 0)",
     "so printed = 2|D_s||D_p||L|/(D_s^2-D_p^2): right where |D_s|>|D_p| (finite DOF),\n"
     "finite and NEGATIVE where |D_s|<|D_p| (true DOF infinite)\n"
     f"H_z=84: A=|D_s|={sp.N(abs(Ds_a.subs(cnt_a)), 6)}, p=|D_p|={sp.N(abs(Dp_a.subs(cnt_a)), 6)} "
     f"(A<p, infinite); printed {sp.N(pr_dof_a.subs(cnt_a), 8)} mm;  H_z=80 (P_W at infinity): printed "
     f"{sp.N(pr_dof_a.subs({**AFO, Hz: 80}), 8)} mm (true: infinite)\n"
     f"Table I (H_z=100): printed = derived = {sp.N(pr_dof_a.subs(AFO), 10)} mm (correct)")

# m) baseline: continuous family of cameras centred on the front focal plane,
# centre x_c unclamped, each with the full virtual sensor (n_p lens images, t_p = 0).
xc = sp.symbols("x_c", real=True)
zF = QWz_a
proj_a = simp(xc + (0 - xc) * (PWz_a - zF) / (z - zF))  # projection onto the P_W plane
Wsen = simp(edge_p - edge_m)  # signed width of the virtual sensor
Bsig_a = simp(Wsen / sp.diff(proj_a, xc))  # |.| = baseline
pr_bln_a = -npl * dp * C / N
dd = simp(pr_bln_a - Bsig_a)
line("m", "Baseline afocal", "FAIL",
     f"printed - S = {dd}, S = W_sensor / (d proj / d x_c)",
     "true = |S| = n_p d_p |C| / |N|; printed is negative where C/N > 0\n"
     f"Table I afocal: z=300: printed {sp.N(pr_bln_a.subs(AFO).subs(z, 300), 8)} (true "
     f"{sp.N(abs(Bsig_a.subs(AFO).subs(z, 300)), 8)});  z=1000: printed "
     f"{sp.N(pr_bln_a.subs(AFO).subs(z, 1000), 8)} (true {sp.N(abs(Bsig_a.subs(AFO).subs(z, 1000)), 8)});"
     f"  z->inf: printed -> {sp.limit(pr_bln_a.subs(AFO), z, sp.oo)}")

# n) accuracies
Wsig_a = simp(Dp_a * (z - zF) / (PWz_a - zF))
pr_tr_a = dp * C
dd = simp(pr_tr_a - Wsig_a)
line("n", "Trans. acc. afocal", "FAIL",
     f"printed - w_s = {dd}, w_s = D_p (z - z_F)/(z_P - z_F)",
     "true = |w_s| = d_p |C| where bounded (|N| <= n_p), infinite otherwise; printed < 0 for z > z_F\n"
     f"Table I afocal: z=1000: printed {sp.N(pr_tr_a.subs(AFO).subs(z, 1000), 8)}, true "
     f"{sp.N(abs(Wsig_a.subs(AFO).subs(z, 1000)), 8)}")
Lsig_a = simp(2 * Bsig_a * Wsig_a * (z - zF) / (Bsig_a**2 - Wsig_a**2))
pr_lo_a = 2 * npl * fH * N * C / (N**2 - npl**2)
dd = simp(pr_lo_a + Lsig_a)
line("n", "Long. acc. afocal", "FAIL",
     f"printed + S_l = {dd}, S_l = 2 B_s w_s (z - z_F)/(B_s^2 - w_s^2)",
     "true = 2 n_p f_H |N C|/(n_p^2 - N^2) for |N| < n_p, infinite for |N| >= n_p;\n"
     "printed = -2 n_p f_H N C/(n_p^2 - N^2): negative where N C > 0, finite where the truth is infinite\n"
     f"Table I afocal: z=300: printed {sp.N(pr_lo_a.subs(AFO).subs(z, 300), 8)}, true "
     f"{sp.N(abs(Lsig_a.subs(AFO).subs(z, 300)), 8)};  z=1000: printed "
     f"{sp.N(pr_lo_a.subs(AFO).subs(z, 1000), 8)}, true {sp.N(abs(Lsig_a.subs(AFO).subs(z, 1000)), 8)};"
     f"  z=1e5: printed {sp.N(pr_lo_a.subs(AFO).subs(z, 100000), 8)} (true inf)")

# ==========================================================================
# C. corrected forms in dimensional notation (g = H_z - f_H, e = b - f_p)
# ==========================================================================
print("C. Corrected forms, dimensional (g = H_z - f_H, e = b - f_p, W = b f_p - e g)")
g_, e_ = Hz - fH, b - fp
Wq = b * fp - e_ * g_
zF_ = Hz + LH + fH
zP_ = LH + Hz**2 / g_
zQ_ = Hz + LH + fH - fH**2 * e_ / Wq
checks = [
    ("z_P", zP_, PWz), ("z_Q", zQ_, QWz), ("z_F = z_Q (afocal)", zF_, QWz_a),
    ("D_p", -fH * dp / g_, Dp), ("D_s", -fH * fp * ds / Wq, Ds), ("D_s afocal", -fH * ds / fp, Ds_a),
    ("L = z_P - z_Q", b * fp * fH**2 / (g_ * Wq), L_foc),
    ("DOF focused", 2 * b * dp * ds * fp**2 * fH**2 / (dp**2 * Wq**2 - ds**2 * g_**2 * fp**2), dof_sig),
    ("DOF afocal", 2 * fp * dp * ds * fH**2 / (ds**2 * g_**2 - fp**2 * dp**2), -dof_sig_a),
    ("Bln focused", dp * fH * (zP_ - z) / (b * (zF_ - z)), Bsig_f),
    ("Trans focused", ds * g_ * (zP_ - z) / (b * fH), Wsig_f),
    ("Long focused", 2 * dp * ds * fH**2 * g_ * (zP_ - z) * (zF_ - z)
     / (dp**2 * fH**4 - ds**2 * g_**2 * (zF_ - z)**2), Lsig_f),
    ("Bln afocal", npl * dp * fH * (zF_ - z) / (g_ * (zP_ - z)), Bsig_a),
    ("Trans afocal", dp * (zF_ - z) / fH, Wsig_a),
    ("Long afocal", 2 * npl * fH**2 * g_ * (zP_ - z) * (zF_ - z)
     / (npl**2 * fH**4 - g_**2 * (zP_ - z)**2), Lsig_a),
]
for nm, dim, der in checks:
    dd = simp(dim**2 - der**2)  # equal up to the sign that |.| removes
    line("C", nm, "PASS" if dd == 0 else "FAIL", f"(dimensional)^2 - (derived)^2 = {dd}")

# ==========================================================================
# Numerical cross-check with floats: matrix path + bisection + cone intersection
# ==========================================================================
print("=" * 78)
print("Numerical cross-check (floats, matrix path, Table I) of the corrected forms")


def mat(f):
    return [[f, 0, 0], [0, f, 0], [0, 1, f]]


def tr(dx, dz):
    return [[1, 0, dx], [0, 1, dz], [0, 0, 1]]


def mul(A, B_):
    return [[sum(A[i][k] * B_[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def app(A, p):
    return [sum(A[i][k] * p[k] for k in range(3)) for i in range(3)]


def deh(p):
    return p[0] / p[2], p[1] / p[2]


P = {k: float(vv) for k, vv in {"ds": 0.009, "dp": 0.135, "fp": 0.35, "np": 273,
                                 "fH": 80.0, "Hz": 100.0, "LH": 0.0}.items()}


def main_m(P):
    return mul(tr(0, P["Hz"] + P["LH"]), mul(mat(P["fH"]), tr(0, -P["Hz"])))


def cone_region(cams, Zc, Zs, pix, zpt):
    """cams: camera x at plane Zc; pixel cones of width pix on plane Zs centred on the
    projection of (0, zpt).  Returns (x-extent, z-extent) of the intersection of the
    half-cones that contain the point (inf when unbounded)."""
    wedges = []
    for c in cams:
        pr = c + (0 - c) * (Zs - Zc) / (zpt - Zc)
        sgn = 1.0 if (zpt - Zc) * (Zs - Zc) > 0 else -1.0
        d1 = (sgn * (pr - pix / 2 - c), sgn * (Zs - Zc))
        d2 = (sgn * (pr + pix / 2 - c), sgn * (Zs - Zc))
        wedges.append(((c, Zc), d1, d2))

    def cross(a, b_):
        return a[0] * b_[1] - a[1] * b_[0]

    def inside(q, w, tol=1e-9):
        (cx, cz), d1, d2 = w
        r = (q[0] - cx, q[1] - cz)
        s = cross(d1, d2)
        return cross(d1, r) * s >= -tol * abs(s) * (1 + abs(r[0]) + abs(r[1])) and \
            cross(r, d2) * s >= -tol * abs(s) * (1 + abs(r[0]) + abs(r[1]))

    def dir_in(d, w):
        _, d1, d2 = w
        s = cross(d1, d2)
        return cross(d1, d) * s >= 0 and cross(d, d2) * s >= 0
    # unbounded iff a boundary direction of one wedge lies in the other wedge's cone
    w1, w2 = wedges
    for wa, wb in ((w1, w2), (w2, w1)):
        for d in (wa[1], wa[2]):
            if dir_in(d, wb):
                return math.inf, math.inf
    lines = []
    for (cx, cz), d1, d2 in wedges:
        lines += [((cx, cz), d1), ((cx, cz), d2)]
    pts = []
    for i in range(4):
        for j in range(i + 1, 4):
            (p1, e1), (p2, e2) = lines[i], lines[j]
            den = cross(e1, e2)
            if abs(den) < 1e-300:
                continue
            s = cross((p2[0] - p1[0], p2[1] - p1[1]), e2) / den
            q = (p1[0] + s * e1[0], p1[1] + s * e1[1])
            if all(inside(q, w) for w in wedges):
                pts.append(q)
    xs = [q[0] for q in pts]
    zs_ = [q[1] for q in pts]
    return max(xs) - min(xs), max(zs_) - min(zs_)


def bisect_edge(sees, lo, hi):
    """sees(lo) True, sees(hi) False -> boundary."""
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if sees(mid):
            lo = mid
        else:
            hi = mid
    return lo


def focused_numeric(P, b_, zpt):
    M_ = main_m(P)
    fp_ = P["fp"]

    def cam(x):  # lens centred at x: centre, virtual-sensor edges, plane z's
        c = deh(app(M_, [x, 0, 1]))
        mic = mul(M_, mul(tr(x, 0), mul(mat(fp_), tr(-x, 0))))
        e1 = deh(app(mic, [x - P["dp"] / 2, -b_, 1]))
        e2 = deh(app(mic, [x + P["dp"] / 2, -b_, 1]))
        return c, e1, e2

    def sees(x):
        c, e1, e2 = cam(x)
        pr = c[0] + (0 - c[0]) * (e1[1] - c[1]) / (zpt - c[1])
        return min(e1[0], e2[0]) <= pr <= max(e1[0], e2[0])
    hi = 1.0
    while sees(hi):
        hi *= 2
    xm = bisect_edge(sees, 0.0, hi)
    cA, cB = cam(-xm), cam(xm)
    (c1, Zc), (c2, _) = cA[0], cB[0]
    Zs = cA[1][1]
    pix = abs(cA[2][0] - cA[1][0]) / round(P["dp"] / P["ds"])
    tr_, lo_ = cone_region([c1, c2], Zc, Zs, pix, zpt)
    return abs(c2 - c1), tr_, lo_


def afocal_numeric(P, zpt):
    M_ = main_m(P)
    fp_ = P["fp"]
    Wl = P["np"] * P["dp"]
    t0 = P.get("tp", 0.0)

    def centre(off):  # pixel at offset off behind the lens at x=0 (any lens gives the same)
        mic = mul(M_, mul(tr(0, 0), mul(mat(fp_), tr(0, 0))))
        return deh(app(mic, [off, -fp_, 1]))
    s1_, s2_ = deh(app(M_, [t0 - Wl / 2, 0, 1])), deh(app(M_, [t0 + Wl / 2, 0, 1]))
    pitch = abs(s2_[0] - s1_[0]) / P["np"]

    def sees(off):
        c = centre(off)
        pr = c[0] + (0 - c[0]) * (s1_[1] - c[1]) / (zpt - c[1])
        return min(s1_[0], s2_[0]) <= pr <= max(s1_[0], s2_[0])
    ends = []
    for sgn in (-1.0, 1.0):  # the camera of offset 0 sees the axis point; bisect each side
        hi = 1e-3
        while sees(sgn * hi):
            hi *= 2
        ends.append(sgn * bisect_edge(lambda q: sees(sgn * q), 0.0, hi))
    cA, cB = centre(ends[0]), centre(ends[1])
    tr_, lo_ = cone_region([cA[0], cB[0]], cA[1], s1_[1], pitch, zpt)
    return abs(cB[0] - cA[0]), tr_, lo_


def corrected_focused(P, b_, zz):
    a, g, bb, d = P["LH"] / P["fH"], P["Hz"] / P["fH"], b_ / P["fp"], P["fp"] / P["fH"]
    Cc = a + g - zz / P["fH"] + 1
    Nn = (g - 1) * Cc + 1
    B_ = P["dp"] * abs(Nn) / (bb * d * abs(g - 1) * abs(Cc))
    w_ = P["ds"] * abs(Nn) / (bb * d)
    den = P["dp"]**2 - P["ds"]**2 * (g - 1)**2 * Cc**2
    lo_ = 2 * P["fH"] * P["dp"] * P["ds"] * abs(Nn * Cc) / den if den > 0 else math.inf
    return B_, (w_ if den >= 0 else math.inf), lo_


def corrected_afocal(P, zz):
    a, g = P["LH"] / P["fH"], P["Hz"] / P["fH"]
    Cc = a + g - zz / P["fH"] + 1
    Nn = (g - 1) * Cc + 1
    B_ = P["np"] * P["dp"] * abs(Cc) / abs(Nn)
    w_ = P["dp"] * abs(Cc)
    den = P["np"]**2 - Nn**2
    lo_ = 2 * P["np"] * P["fH"] * abs(Nn * Cc) / den if den > 0 else math.inf
    return B_, (w_ if den >= 0 else math.inf), lo_


def close(a, b_):
    if math.isinf(a) or math.isinf(b_):
        return math.isinf(a) and math.isinf(b_)
    return abs(a - b_) <= 1e-6 * max(1.0, abs(b_))


for label, fn, corr, zlist, Pset in (
        ("focused", lambda P_, zz: focused_numeric(P_, 0.42, zz),
         lambda P_, zz: corrected_focused(P_, 0.42, zz), (150, 300, 537.5, 1000, 4000, 6000),
         (P, dict(P, Hz=60.0), dict(P, Hz=120.0, LH=5.0))),
        ("afocal", afocal_numeric, corrected_afocal, (120, 300, 700, 3000, 90000),
         (P, dict(P, Hz=60.0), dict(P, Hz=120.0, LH=5.0), dict(P, tp=2.0)))):
    for Pq in Pset:
        for zz in zlist:
            if Pq["Hz"] + Pq["LH"] >= zz:
                continue
            nb, nt, nl = fn(Pq, float(zz))
            cb, ct, cl = corr(Pq, float(zz))
            ok = close(nb, cb) and close(nt, ct) and close(nl, cl)
            RESULTS.append("PASS" if ok else "FAIL")
            print(f"[num] {label:<7} H_z={Pq['Hz']:<5} L_H={Pq['LH']:<3} t_p={Pq.get('tp', 0.0):<3} z={zz:<7} "
                  f"{'PASS' if ok else 'FAIL'}  Bln {nb:.9g}/{cb:.9g}  Tr {nt:.9g}/{ct:.9g}  "
                  f"Lo {nl:.9g}/{cl:.9g}")

print("=" * 78)
npass = RESULTS.count("PASS")
print(f"{npass} PASS, {len(RESULTS) - npass} FAIL "
      "(FAIL lines are the Appendix errata; every [num] line must PASS)")
sys.exit(0)
