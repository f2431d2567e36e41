"""Layout of the CoolProp table's parameter array (float64) and of its counters array.

The parameter array is a header of named fields (:data:`HEADER`; ``H_<NAME>`` is the
index of each), the three column-block records (:data:`COLUMN_BLOCK`, at ``H_COLS``), then
the data blocks whose offsets the header holds. The ln-density axis is split at
x_v0 = ln rho_v(T_min), x_c = ln rho_c and x_l0 = ln rho_l(T_min). The array is read-only
to the kernels: what they count goes into a separate counters array (:data:`COUNTERS`).
"""

from __future__ import annotations

import math

#: bump when the table layout or its construction changes (part of the cache key)
TABLE_FORMAT = 3

#: header fields, in order (x_min ... x_max must stay contiguous)
HEADER = (
    "format", "out_mode",
    "x_min", "x_v0", "x_c", "x_l0", "x_max",
    "n_sigma", "stretch",  # sigma nodes of the column blocks, stretching a
    "T_min", "T_c", "n_sat", "off_sat", "T_max",  # saturation curve
    "r_c", "n_rows", "n_eta", "off_rows", "off_lnodes",  # liquid block
    "n_bot1", "off_bot1", "n_bot2", "off_bot2", "v_c",  # e_bot on [x_c, x_l0], [x_l0, x_max]; v_c
    "n_fine",  # nodes of the saturated-liquid boundary x_s(r) (a refinement of the rows)
)
(H_FORMAT, H_OUT_MODE, H_XMIN, H_XV0, H_XC, H_XL0, H_XMAX, H_NS, H_STRETCH, H_TMIN, H_TC, H_NSAT, H_OFF_SAT, H_TMAX,
 H_RC, H_NR, H_NETA, H_OFF_ROWS, H_OFF_LNODES, H_NB1, H_OFF_B1, H_NB2, H_OFF_B2, H_VC, H_NRF) = range(len(HEADER))
#: three column blocks: vapour below rho_v(T_min), vapour to rho_c, dense supercritical
H_COLS = len(HEADER)
#: fields of a column-block record: first ln density, spacing, node count, offsets of the
#: column data and of the node data, dome flag (1: the block's lower boundary is the dome)
COLUMN_BLOCK = ("x0", "h", "n", "off_columns", "off_nodes", "dome")
CB_X0, CB_H, CB_N, CB_OFF_COLUMNS, CB_OFF_NODES, CB_DOME = range(len(COLUMN_BLOCK))
COL_FIELDS = len(COLUMN_BLOCK)
H_SIZE = H_COLS + 3 * COL_FIELDS

#: a node: p, p_1, p_2, p_12, T, T_1, T_2, T_12 (derivatives along the block's two coordinates)
NODE = 8
NODE_P, NODE_T = 0, 4
#: a column: e_lo, de_lo/dx, e_hi, de_hi/dx
COLUMN = 4
COLUMN_LO, COLUMN_HI = 0, 2
#: a saturation node: p, v_l, v_v, u_l, u_v, each followed by its s-derivative
SAT = 10
SAT_P, SAT_VL, SAT_VV, SAT_UL, SAT_UV = 0, 2, 4, 6, 8
#: a boundary node: x_s, dx_s/dr, the saturated-liquid ln-density on the fine r grid
ROW = 2

#: ``out_mode``: states outside are an error, or are clamped into the table
OUT_ERROR, OUT_CLAMP = 0.0, 1.0
#: evaluation status: single phase, equilibrium mixture, outside the table (nan), not a
#: state at all (rho <= 0 or non-finite input: nan, not counted); CLAMPED is added to OK or
#: DOME for a state outside the table evaluated at the nearest one (clamp mode)
OK, DOME, OUT, NOT_A_STATE, CLAMPED = 0, 1, 2, 3, 4
NAN7 = (math.nan, math.nan, math.nan, math.nan, math.nan, math.nan, OUT)
NOT_A_STATE7 = NAN7[:6] + (NOT_A_STATE,)

#: the counters array (float64) of an EOS instance, written by the counting kernels
COUNTERS = ("clamped", "out_of_table", "first_out_rho", "first_out_e")
N_CLAMPED, N_OUT, OUT_RHO, OUT_E = range(len(COUNTERS))
