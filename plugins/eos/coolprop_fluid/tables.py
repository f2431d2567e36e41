"""Construction of the CoolProp table from HEOS: the parameter array of :mod:`.layout`
(see the package docstring for the blocks and their coordinates)."""

from __future__ import annotations

import math
import time

import numpy as np

from shockmix.plugin import NumericalFailure, SceneError

from . import kernels
from .heos import HEOS, coolprop, default_T_min, density_at, physical
from .layout import (
    CB_H, CB_X0, COL_FIELDS, COLUMN, H_COLS, H_FORMAT, H_NB1, H_NB2, H_NETA, H_NR, H_NRF, H_NS, H_NSAT, H_OFF_B1, H_OFF_B2,
    H_OFF_LNODES, H_OFF_ROWS, H_OFF_SAT, H_OUT_MODE, H_RC, H_SIZE, H_STRETCH, H_TC, H_TMAX, H_TMIN, H_VC, H_XMAX, H_XMIN,
    NODE, OUT_ERROR, ROW, SAT, TABLE_FORMAT,
)


def fd_derivative(values, h, axis):
    """Second-order finite differences along ``axis`` with spacing h (one-sided at the ends)."""
    v = np.moveaxis(values, axis, 0)
    d = np.empty_like(v)
    d[1:-1] = (v[2:] - v[:-2]) / (2 * h)
    d[0] = (-3 * v[0] + 4 * v[1] - v[2]) / (2 * h)
    d[-1] = (3 * v[-1] - 4 * v[-2] + v[-3]) / (2 * h)
    return np.moveaxis(d, 0, axis)


class Layout:
    """Sizes and offsets of the parameter array for one set of table settings."""

    def __init__(self, counts, ns, n_sat, n_bot, n_rows, n_eta, refine):
        self.counts, self.ns, self.n_sat, self.n_bot, self.n_rows, self.n_eta = counts, ns, n_sat, n_bot, n_rows, n_eta
        self.refine, self.n_fine = refine, (n_rows - 1) * refine + 1
        off = H_SIZE
        self.cols = []
        for n in counts:
            self.cols.append((off, off + COLUMN * n))
            off += COLUMN * n + NODE * n * ns
        self.sat = off
        off += SAT * n_sat
        self.bot1 = off
        off += 2 * n_bot
        self.bot2 = off
        off += 2 * n_bot
        self.rows = off
        off += ROW * self.n_fine
        self.lnodes = off
        off += NODE * n_rows * n_eta
        self.size = off


def table_geometry(heos: HEOS, settings) -> dict:
    """Bounds of the table and node counts of its column blocks."""
    AS = heos.AS
    Tc, rhoc = AS.T_critical(), AS.rhomass_critical()
    T_min = settings.T_min if settings.T_min is not None else default_T_min(heos)
    T_max = settings.T_max if settings.T_max is not None else AS.Tmax()
    p_max = settings.p_max if settings.p_max is not None else AS.pmax()
    rho_l0, rho_v0 = heos.sat(0.0, T_min)[1], heos.sat(1.0, T_min)[1]
    rho_max = density_at(heos, p_max, T_min, rho_l0 * 1.01)
    # default: below rho_v(T_min) / 100 and the (ideal-gas) density of 1 kPa at T_max
    rho_min = settings.rho_min if settings.rho_min is not None else min(rho_v0 / 100.0, 1e3 * AS.molar_mass() / (8.314462618 * T_max))
    if not (rho_min < rho_v0 and T_min < Tc < T_max and rho_max > rho_l0):
        raise SceneError(
            f"table bounds rho_min = {rho_min:g} kg/m^3 (must be below rho_v(T_min) = {rho_v0:g}), T_min = {T_min:g} K, "
            f"T_max = {T_max:g} K (must enclose T_c = {Tc:g} K), p_max = {p_max:g} Pa (must exceed p_sat(T_min))",
            "table",
        )
    x = np.log([rho_min, rho_v0, rhoc, rho_l0, rho_max])
    # the dilute vapour below rho_v(T_min) is nearly ideal: a spacing of 0.05 in ln rho
    # suffices there; the rest of n_rho_vapour goes to the vapour up to rho_c
    nv = settings.n_rho_vapour
    n0 = int(min(max(8, math.ceil((x[1] - x[0]) / 0.05)), nv // 2))
    counts = [n0, max(8, nv - n0), settings.n_rho_dense]
    return dict(T_min=T_min, T_max=T_max, p_max=p_max, T_c=Tc, rho_c=rhoc, p_c=AS.p_critical(), rho_min=rho_min, rho_max=rho_max,
                rho_l0=rho_l0, rho_v0=rho_v0, x=x, counts=counts)


def fill_column_block(heos, geo, params, lay, b, T_lo_known, sigma, xi, dxi):
    """Nodes of column block b (0, 1: vapour side, 2: dense supercritical) from its column data."""
    n, ns = lay.counts[b], lay.ns
    base = H_COLS + COL_FIELDS * b
    x0, h = params[base + CB_X0], params[base + CB_H]
    oc, on = lay.cols[b]
    col = params[oc : oc + COLUMN * n].reshape(n, COLUMN)
    nodes = np.empty((n, ns, NODE))
    heos.phase(b == 2)
    T_bottom = geo["T_c"]
    for i in range(n):
        rho = math.exp(x0 + i * h)
        e_lo, de_lo, e_hi, de_hi = col[i]
        width, dwidth = e_hi - e_lo, de_hi - de_lo
        T = T_lo_known[i] if T_lo_known is not None else heos.temperature(rho, e_lo, T_bottom)
        T_bottom = T
        for j in range(ns):
            e = e_lo + xi[j] * width
            if j == ns - 1:
                T = geo["T_max"]
            elif j > 0:
                T = heos.temperature(rho, e, T)
            p, p_x, p_e, T, T_x, T_e, _ = physical(heos, rho, T)
            de_dx = de_lo + xi[j] * dwidth  # de/dx at fixed sigma
            de_ds = width * dxi[j]  # de/dsigma at fixed x
            nodes[i, j] = p, p_x + p_e * de_dx, p_e * de_ds, 0.0, T, T_x + T_e * de_dx, T_e * de_ds, 0.0
    hs = sigma[1] - sigma[0]
    for q in (0, 4):
        nodes[:, :, q + 3] = fd_derivative(nodes[:, :, q + 1], hs, 1)
    params[on : on + nodes.size] = nodes.ravel()


def build_table_params(fluid: str, settings) -> tuple[np.ndarray, dict]:
    """Build the parameter array (header + data) of the table of ``fluid`` from HEOS."""
    CP = coolprop()
    start = time.perf_counter()
    heos = HEOS(CP, fluid)
    geo = table_geometry(heos, settings)
    x = geo["x"]
    T_min, T_max, Tc = geo["T_min"], geo["T_max"], geo["T_c"]
    lay = Layout(geo["counts"], settings.n_e, settings.n_sat, settings.n_bot, settings.n_liquid_rows, settings.n_liquid_rho, settings.boundary_refine)
    params = np.zeros(lay.size)
    params[H_FORMAT], params[H_OUT_MODE] = TABLE_FORMAT, OUT_ERROR
    params[H_XMIN : H_XMAX + 1] = x
    params[H_NS], params[H_STRETCH] = lay.ns, settings.stretch
    params[H_TMIN], params[H_TC], params[H_NSAT], params[H_OFF_SAT], params[H_TMAX] = T_min, Tc, lay.n_sat, lay.sat, T_max
    params[H_NR], params[H_NETA], params[H_OFF_ROWS], params[H_OFF_LNODES] = lay.n_rows, lay.n_eta, lay.rows, lay.lnodes
    params[H_NB1], params[H_OFF_B1], params[H_NB2], params[H_OFF_B2] = lay.n_bot, lay.bot1, lay.n_bot, lay.bot2
    params[H_NRF] = lay.n_fine
    params[H_VC] = 1.0 / geo["rho_c"]
    spans = [(x[0], x[1]), (x[1], x[2]), (x[2], x[4])]
    for b, (lo, hi) in enumerate(spans):
        n = lay.counts[b]
        params[H_COLS + COL_FIELDS * b : H_COLS + COL_FIELDS * (b + 1)] = lo, (hi - lo) / (n - 1), n, *lay.cols[b], 1.0 if b == 1 else 0.0

    # saturation curve on s: T = T_c - (T_c - T_min) (1 - s)^2
    s = np.linspace(0.0, 1.0, lay.n_sat)
    Ts = Tc - (Tc - T_min) * (1.0 - s) ** 2
    dTds = 2.0 * (Tc - T_min) * (1.0 - s)
    heos.phase(True)
    u_c = heos.u_cv(geo["rho_c"], Tc)[0]
    sat = np.empty((lay.n_sat, SAT))
    for k in range(lay.n_sat):
        if k == lay.n_sat - 1:
            sat[k, 0::2] = geo["p_c"], 1.0 / geo["rho_c"], 1.0 / geo["rho_c"], u_c, u_c
            sat[k, 1::2] = math.nan
            continue
        pl, rl, ul, dpl, drl, dul = heos.sat(0.0, Ts[k])
        pv, rv, uv, dpv, drv, duv = heos.sat(1.0, Ts[k])
        sat[k, 0::2] = pl, 1.0 / rl, 1.0 / rv, ul, uv
        sat[k, 1::2] = np.array([dpl, -drl / rl**2, -drv / rv**2, dul, duv]) * dTds[k]
    bad = ~np.isfinite(sat[:, 1::2])
    fd = fd_derivative(sat[:, 0::2], s[1] - s[0], 0)
    sat[:, 1::2][bad] = fd[bad]  # at T_c HEOS has no finite slope: differences
    params[lay.sat : lay.sat + sat.size] = sat.ravel()

    # e_bot: the T_min isotherm on [x_l0, x_max]; below x_l0 (z = x_l0 - x in [0, L]) a
    # continuation with slope g(z) = s0 (1 - z / L) + c z (1 - z / l)^2 [z < l],
    # c = s0 / L - k0, l = L / 5: the isotherm's slope s0 and curvature k0 at x_l0 (e_bot
    # is C2), relaxing to zero slope at x_c, i.e. flatter than the saturated-liquid curve,
    # so that every row crosses that curve once (checked below).
    heos.phase(True)
    xb2 = np.linspace(x[3], x[4], lay.n_bot)
    bot2 = np.empty((lay.n_bot, 2))
    for k, xx in enumerate(xb2):
        rho = math.exp(xx)
        p, _, _, dpdT, _ = heos.at(rho, T_min)
        bot2[k] = heos.AS.umass(), (p - T_min * dpdT) / rho

    def slope(xx):
        p, _, _, dpdT, _ = heos.at(math.exp(xx), T_min)
        return (p - T_min * dpdT) / math.exp(xx)

    d = 1e-4 * (x[4] - x[3])
    s0 = bot2[0, 1]
    k0 = (-3 * s0 + 4 * slope(x[3] + d) - slope(x[3] + 2 * d)) / (2 * d)
    L = x[3] - x[2]
    ell = L / 5
    c = s0 / L - k0
    z = x[3] - np.linspace(x[2], x[3], lay.n_bot)
    zl = np.minimum(z, ell)
    g = s0 * (1 - z / L) + np.where(z < ell, c * z * (1 - z / ell) ** 2, 0.0)
    G = s0 * (z - z**2 / (2 * L)) + c * (zl**2 / 2 - 2 * zl**3 / (3 * ell) + zl**4 / (4 * ell**2))
    bot1 = np.column_stack([bot2[0, 0] - G, g])
    params[lay.bot1 : lay.bot1 + bot1.size] = bot1.ravel()
    params[lay.bot2 : lay.bot2 + bot2.size] = bot2.ravel()
    e_bot = lambda xx: kernels.e_bot(params, xx)  # noqa: E731  (the kernel's own interpolant)
    r_c = u_c - e_bot(x[2])[0]
    params[H_RC] = r_c

    # saturated-liquid boundary x_s(r), r = e - e_bot(x), on a fine grid uniform in [0, r_c];
    # the liquid rows are every refine-th of its nodes
    rows = np.empty((lay.n_fine, ROW))
    T_fine = np.empty(lay.n_fine)
    r_fine = np.linspace(0.0, r_c, lay.n_fine)

    def R(T):
        _, rl, ul, _, drl, dul = heos.sat(0.0, T)
        xl = math.log(rl)
        eb, ebp = e_bot(xl)
        dxl = drl / rl
        return ul - eb, dul - ebp * dxl, xl, dxl

    T = T_min
    for k, rk in enumerate(r_fine):
        if k == 0:
            T = T_min
        elif k == lay.n_fine - 1:
            T = Tc
        else:
            lo, hi = T_fine[k - 1], Tc
            for _ in range(100):
                f, df, _, _ = R(T)
                f -= rk
                if f > 0:
                    hi = T
                else:
                    lo = T
                T_new = T - f / df if df > 0 else 0.5 * (lo + hi)
                if not (lo < T_new < hi):
                    T_new = 0.5 * (lo + hi)
                if abs(T_new - T) < 1e-14 * T:
                    T = T_new
                    break
                T = T_new
        T_fine[k] = T
        if k == lay.n_fine - 1:
            rows[k] = x[2], math.nan
        else:
            _, dR, xl, dxl = R(T)
            rows[k] = xl, dxl / dR
    rows[-1, 1] = 3 * rows[-2, 1] - 3 * rows[-3, 1] + rows[-4, 1]
    rows[0, 0] = x[3]
    if not (np.all(np.diff(T_fine) > 0) and np.all(np.diff(rows[:, 0]) < 0)):
        raise NumericalFailure(f"the liquid rows of the {fluid} table do not cross the saturation curve once each; try another T_min")
    params[lay.rows : lay.rows + rows.size] = rows.ravel()
    r_nodes = r_fine[:: lay.refine]
    T_rows = T_fine[:: lay.refine]
    rows = rows[:: lay.refine]

    # liquid nodes: x = x_s(r) + eta (x_max - x_s(r)), e = e_bot(x) + r
    heos.phase(True)
    eta = np.linspace(0.0, 1.0, lay.n_eta)
    lnodes = np.empty((lay.n_rows, lay.n_eta, NODE))
    for k, rk in enumerate(r_nodes):
        xs, xsp = rows[k]
        W = x[4] - xs
        T = T_rows[k]
        for m, et in enumerate(eta):
            xx = xs + et * W
            rho = math.exp(xx)
            eb, ebp = e_bot(xx)
            if m > 0:
                T = heos.temperature(rho, eb + rk, T)
            p, p_x, p_e, T, T_x, T_e, _ = physical(heos, rho, T)
            dxdr = xsp * (1.0 - et)
            dedr = 1.0 + ebp * dxdr
            lnodes[k, m] = (p, p_e * dedr + p_x * dxdr, (p_x + p_e * ebp) * W, 0.0,
                            T, T_e * dedr + T_x * dxdr, (T_x + T_e * ebp) * W, 0.0)
    for q in (0, 4):
        lnodes[:, :, q + 3] = fd_derivative(lnodes[:, :, q + 1], eta[1] - eta[0], 1)
    params[lay.lnodes : lay.lnodes + lnodes.size] = lnodes.ravel()

    # column blocks: data, then nodes
    ns, a = lay.ns, settings.stretch
    sigma = np.linspace(0.0, 1.0, ns)
    xi = sigma * (a + (1.0 - a) * sigma)
    dxi = a + 2.0 * (1.0 - a) * sigma
    for b in range(3):
        n = lay.counts[b]
        base = H_COLS + COL_FIELDS * b
        xs = params[base + CB_X0] + params[base + CB_H] * np.arange(n)
        col = np.empty((n, COLUMN))
        T_lo = np.full(n, T_min)
        for i, xx in enumerate(xs):
            rho = math.exp(xx)
            if b == 0:
                heos.phase(False)
                p, _, _, dpdT, _ = heos.at(rho, T_min)
                col[i, :2] = heos.AS.umass(), (p - T_min * dpdT) / rho
            elif b == 1:
                if i == 0:
                    _, _, u, _, drho, du = heos.sat(1.0, T_min)
                    col[i, :2] = u, du * rho / drho
                elif i == n - 1:
                    T_lo[i], col[i, :2] = Tc, (u_c, math.nan)
                else:
                    T_lo[i], col[i, 0], col[i, 1] = heos.sat_at_density(rho, 1.0)
            else:
                eb, ebp = e_bot(xx)
                col[i, :2] = eb + r_c, ebp
            heos.phase(b == 2)
            p, _, _, dpdT, _ = heos.at(rho, T_max)
            col[i, 2:] = heos.AS.umass(), (p - T_max * dpdT) / rho
        if b == 1:  # at the critical point: extrapolated slope
            col[-1, 1] = 3 * col[-2, 1] - 3 * col[-3, 1] + col[-4, 1]
        oc = lay.cols[b][0]
        params[oc : oc + col.size] = col.ravel()
        fill_column_block(heos, geo, params, lay, b, None if b == 2 else T_lo, sigma, xi, dxi)
    heos.AS.unspecify_phase()
    if not np.all(np.isfinite(params)):
        raise NumericalFailure(f"the CoolProp table of {fluid} holds non-finite entries; try other table bounds")
    info = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in geo.items()}
    info["build_seconds"] = time.perf_counter() - start
    info["nodes"] = int(sum(lay.counts) * lay.ns + lay.n_rows * lay.n_eta)
    info["r_c"] = r_c
    return params, info
