"""Mesh convergence of a quantity from three meshes: the observed order, the Richardson
extrapolation and the grid convergence index (GCI), for refinement ratios that need not be equal.

The procedure is the one the Journal of Fluids Engineering asks of its authors (Celik, Ghia, Roache,
Freitas, Coleman and Raad, "Procedure for estimation and reporting of uncertainty due to
discretization in CFD applications", J. Fluids Eng. 130, 078001, 2008): with the representative
spacing h = N^(-1/D) of a mesh of N nodes in D dimensions, meshes 1 (finest), 2 and 3 (coarsest),
r21 = h2 / h1, r32 = h3 / h2, e21 = phi2 - phi1 and e32 = phi3 - phi2, the observed order p solves

    p = | ln|e32 / e21| + ln((r21^p - s) / (r32^p - s)) | / ln r21,     s = sign(e32 / e21),

the extrapolated value is (r21^p phi1 - phi2) / (r21^p - 1), and GCI_fine = 1.25 |e21 / phi1| /
(r21^p - 1). When e21 and e32 differ in sign (s < 0) the sequence oscillates: p and the
extrapolation are still computed, but they say less, and `kind` says so; when the difference grows
with refinement the sequence diverges, and there is no extrapolation.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

__all__ = ["MeshConvergence", "mesh_convergence"]


@dataclass(frozen=True)
class MeshConvergence:
    """A quantity on three meshes, finest first, and what its differences say.

    Parameters
    ----------
    values : tuple of float
        The three meshes' values, finest first.
    nodes : tuple of int
        Their node counts, finest (largest) first.
    ratios : tuple of float
        The refinement ratios (r21, r32) of the representative spacings, h2 / h1 and h3 / h2.
    order : float
        The observed order p.
    extrapolated : float
        The Richardson value at h = 0 (NaN when divergent).
    gci_fine : float
        The finest mesh's grid convergence index, a fraction of its value (NaN when divergent, or
        when the finest value is 0).
    kind : str
        "monotone", "oscillatory" or "divergent".
    """

    values: tuple[float, float, float]
    nodes: tuple[int, int, int]
    ratios: tuple[float, float]
    order: float
    extrapolated: float
    gci_fine: float
    kind: str

    def __repr__(self) -> str:
        return (f"MeshConvergence({self.kind}, p = {self.order:.3g}, extrapolated {self.extrapolated:.6g}, "
                f"GCI_fine {100 * self.gci_fine:.3g}%, values {self.values} on {self.nodes} nodes)")


def mesh_convergence(values, nodes, dimension: int = 3) -> MeshConvergence:
    """The observed order, Richardson extrapolation and GCI of a quantity on three meshes.

    Parameters
    ----------
    values : sequence of float
        Three finite values, the quantity on each mesh, in any order of the meshes.
    nodes : sequence of int
        Three distinct positive integers, the meshes' node counts, in the order of `values`.
    dimension : int, optional
        The meshes' dimension D, 1, 2 or 3 (spacing h = N^(-1/D)).

    Returns
    -------
    MeshConvergence
        Finest mesh first. `kind` is "monotone" (e21 and e32 of one sign, the differences
        shrinking), "oscillatory" (of opposite signs) or "divergent" (the difference growing with
        refinement: the only root of the order's equation is the mirror image of its absolute
        value, and the extrapolation and GCI are NaN). The GCI is relative to the finest value, so
        it is NaN when that value is 0. Celik et al. ask for ratios above 1.3.

    Raises
    ------
    ValueError
        Naming the values and node counts: not three meshes, a value not finite, node counts not
        distinct positive integers, a dimension not 1, 2 or 3, a difference of zero, or no observed
        order in [1e-4, 20].
    """
    values, nodes = list(values), list(nodes)
    if len(values) != 3 or len(nodes) != 3:
        raise ValueError(f"mesh_convergence needs three meshes: values {values}, node counts {nodes}")
    if not all(isinstance(v, numbers.Real) and math.isfinite(v) for v in values):
        raise ValueError(f"mesh_convergence: the values {values} (on {nodes} nodes) are not all finite numbers")
    if not all(isinstance(n, numbers.Integral) or (isinstance(n, float) and n.is_integer()) for n in nodes) \
            or len(set(nodes)) != 3 or min(nodes) <= 0:
        raise ValueError(f"mesh_convergence needs three meshes of distinct, positive integer node counts: {nodes}")
    if dimension not in (1, 2, 3):
        raise ValueError(f"mesh_convergence: dimension {dimension} is not 1, 2 or 3")
    (n1, phi1), (n2, phi2), (n3, phi3) = sorted(zip((int(n) for n in nodes), (float(v) for v in values)),
                                                 reverse=True)
    h1, h2, h3 = (n ** (-1.0 / dimension) for n in (n1, n2, n3))
    r21, r32 = h2 / h1, h3 / h2
    e21, e32 = phi2 - phi1, phi3 - phi2
    described = f"values {phi1}, {phi2}, {phi3} on {n1}, {n2}, {n3} nodes"
    if e21 == 0.0 or e32 == 0.0:
        raise ValueError(f"mesh_convergence: a difference between meshes is zero ({described}), so the observed "
                         "order is undefined")
    s = math.copysign(1.0, e32 / e21)
    log_ratio = math.log(abs(e32 / e21))

    def balance(p: float) -> float:  # ln|e32 / e21| + q(p), which is p ln r21 at a true order
        return log_ratio + math.log((r21 ** p - s) / (r32 ** p - s))

    order = _observed_order(lambda p: p - abs(balance(p)) / math.log(r21), described)
    growth = r21 ** order
    if balance(order) < 0.0:  # the mirror root: |e| grows with refinement
        return MeshConvergence((phi1, phi2, phi3), (n1, n2, n3), (r21, r32), order, math.nan, math.nan,
                               "divergent")
    extrapolated = (growth * phi1 - phi2) / (growth - 1.0)
    gci_fine = 1.25 * abs(e21 / phi1) / (growth - 1.0) if phi1 != 0.0 else math.nan
    return MeshConvergence((phi1, phi2, phi3), (n1, n2, n3), (r21, r32), order, extrapolated, gci_fine,
                           "monotone" if s > 0 else "oscillatory")


def _observed_order(residual, described: str) -> float:
    """The smallest root of residual(p) = 0 at which it rises through zero. With unequal ratios the
    residual need not be monotone (it falls again at large p when r32 > r21), and Celik's fixed-point
    iteration need not converge, so the root is bracketed on a scan of p and then refined."""
    orders = np.geomspace(1e-4, 20.0, 2001)
    signs = np.array([residual(p) for p in orders])
    rising = np.flatnonzero((signs[:-1] <= 0.0) & (signs[1:] > 0.0))
    if rising.size == 0:
        reason = "the order is above 20" if signs[-1] <= 0.0 else "the differences are not of a power law"
        raise ValueError(f"mesh_convergence: no observed order in [{orders[0]:g}, {orders[-1]:g}] ({described}): "
                         f"{reason}")
    i = rising[0]
    return brentq(residual, orders[i], orders[i + 1], xtol=1e-14)
