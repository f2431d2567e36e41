"""Cell volumes and face areas of a grid, behind one interface so that curvilinear
geometries need no change to the stages.

Metrics depend on axis 0 only (the radius in cylindrical and axisymmetric grids), so
each is a 1D array over the padded axis 0: ``volume[i]`` of cell ``i``,
``area[0][i]`` of the face between cells ``i-1`` and ``i`` (length ``n0 + 1``), and
``area[1][i]``, ``area[2][i]`` of the faces of cell ``i`` normal to axes 1 and 2.

Geometries (``grid.geometry``):

``cartesian``
    ``V = dx dy dz``, ``A_d = V / dx_d``; an absent axis counts with unit extent.
``cylindrical`` (1D, axis 0 = r)
    per radian and per unit length of the axis: ``V_i = (r_{i+1/2}^2 - r_{i-1/2}^2)/2``,
    ``A_{i+1/2} = r_{i+1/2}``.
``axisymmetric`` (2D, axes (r, z))
    per radian: ``V_i = (r_{i+1/2}^2 - r_{i-1/2}^2)/2 dz``, radial faces
    ``A_{i+1/2} = r_{i+1/2} dz``, axial faces ``A_z = (r_{i+1/2}^2 - r_{i-1/2}^2)/2``.
``spherical`` (1D, axis 0 = r)
    per steradian: ``V_i = (r_{i+1/2}^3 - r_{i-1/2}^3)/3``, ``A_{i+1/2} = r_{i+1/2}^2``.

The cylindrical metrics are *per radian* of azimuth, the spherical ones *per steradian*:
every total built from them (mass, energy and momentum in the diagnostics and in the HDF5
attributes) is the amount in a 1-radian wedge (1-steradian cone); multiply by 2 pi (4 pi)
for the whole cylinder (sphere). The radial difference of the face areas,
``A_{i+1/2} - A_{i-1/2}``, is exactly the integral of the hoop source over the cell (``dr``
times ``dz`` for ``p/r`` per radian; ``r_hi^2 - r_lo^2`` for ``2 p/r`` per steradian), so
the stages' hoop term ``p_i (A_hi - A_lo)`` is the geometric source of the radial momentum
and a uniform pressure exerts no net force.

Volumes are computed without the cancellation of the differences of powers:
``(|r_lo| + |r_hi|)/2 dr`` and ``(r_lo^2 + |r_lo r_hi| + r_hi^2)/3 dr``; all radii of ghost
cells are taken as ``|r|``: ghost layers below the axis (centre) are the mirror images of
the first interior cells (bit for bit when ``lower[0] = 0``) and every metric is finite
and positive except the axis (centre) face itself, whose area is exactly 0.
"""

from __future__ import annotations

import numpy as np

#: geometries whose axis 0 is the radius (the scene model checks their number of axes and the axis boundary)
CURVILINEAR = ("cylindrical", "axisymmetric", "spherical")


def cartesian_metrics(shape: tuple[int, int, int], spacing: tuple[float, float, float], lower0: float = 0.0, ghosts0: int = 0):
    """Uniform Cartesian metrics: V = dx dy dz, A_d = V / dx_d (inactive axes count their full extent)."""
    volume = float(np.prod(spacing))
    n0 = shape[0]
    return (
        np.full(n0, volume),
        (np.full(n0 + 1, volume / spacing[0]), np.full(n0, volume / spacing[1]), np.full(n0, volume / spacing[2])),
    )


def face_radii(n0: int, dr: float, lower0: float, ghosts0: int) -> np.ndarray:
    """``|r|`` of the ``n0 + 1`` faces normal to axis 0 of a padded axis with ``ghosts0``
    ghost layers below ``lower0``: face ``i`` lies at ``lower0 + (i - ghosts0) dr``."""
    return np.abs(lower0 + (np.arange(n0 + 1) - ghosts0) * dr)


def _ring(r: np.ndarray, dr: float) -> np.ndarray:
    """Per-radian area of the annuli between consecutive face radii: ``(r_hi^2 - r_lo^2)/2``."""
    return 0.5 * (r[:-1] + r[1:]) * dr


def cylindrical_metrics(shape, spacing, lower0, ghosts0):
    """1D cylinder, per radian and unit length: V = (r_hi^2 - r_lo^2)/2, A_r = r_f
    (axes 1 and 2 are absent; their face areas are V over their unit extent)."""
    dr = spacing[0]
    r = face_radii(shape[0], dr, lower0, ghosts0)
    volume = _ring(r, dr) * spacing[1] * spacing[2]
    return volume, (r * spacing[1] * spacing[2], volume / spacing[1], volume / spacing[2])


def axisymmetric_metrics(shape, spacing, lower0, ghosts0):
    """2D (r, z), per radian: V = (r_hi^2 - r_lo^2)/2 dz, A_r = r_f dz, A_z = (r_hi^2 - r_lo^2)/2."""
    dr, dz = spacing[0], spacing[1]
    r = face_radii(shape[0], dr, lower0, ghosts0)
    ring = _ring(r, dr) * spacing[2]
    return ring * dz, (r * dz * spacing[2], ring, ring * dz / spacing[2])


def spherical_metrics(shape, spacing, lower0, ghosts0):
    """1D sphere, per steradian: V = (r_hi^3 - r_lo^3)/3, A_r = r_f^2 (axes 1 and 2 absent)."""
    dr = spacing[0]
    r = face_radii(shape[0], dr, lower0, ghosts0)
    lo, hi = r[:-1], r[1:]
    volume = (lo * lo + lo * hi + hi * hi) / 3.0 * dr
    return volume, (r * r, volume, volume)


METRICS = {"cartesian": cartesian_metrics, "cylindrical": cylindrical_metrics, "axisymmetric": axisymmetric_metrics, "spherical": spherical_metrics}
