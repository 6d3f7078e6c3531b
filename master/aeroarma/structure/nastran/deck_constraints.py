"""The constraints and the eigenvalue method of a NASTRAN deck's subcase: its SPC set (with the
GRIDs' PS), its rigid elements (RBE2, RBAR, RBE3) as relations for structure.nastran.constraints,
and its EIGRL/EIGR."""

from __future__ import annotations

import numpy as np

from .constraints import components, rigid_body_modes
from .deck import Deck

__all__ = ["TRIDIAGONAL_METHODS", "subcase_value", "constrained", "rigid_elements", "method_of"]


TRIDIAGONAL_METHODS = {"GIV", "MGIV", "HOU", "MHOU", "AGIV", "AHOU"}


def subcase_value(model, subcase: int | None, name: str):
    """A case-control integer (SPC, METHOD) of the subcase: the one named, else the first that has
    it, else the global one.

    Parameters
    ----------
    model : pyNastran BDF
        The deck.
    subcase : int or None
        The subcase asked for.
    name : str
        The case-control entry.

    Returns
    -------
    value : int or None
    subcase : int
        The subcase it came from (the asked one, or 1, without it).
    """
    cases = getattr(model, "subcases", {}) or {}
    for key in ([subcase] if subcase is not None else []) + sorted(k for k in cases if k != 0) + [0]:
        case = cases.get(key)
        if case is not None and case.has_parameter(name)[0]:
            return int(case[name][0]), key
    return None, (subcase if subcase is not None else 1)


def constrained(deck: Deck, spc_id: int | None) -> set[int]:
    """The g-set DOFs held at zero: the GRIDs' PS and the SPC/SPC1 of the set (through SPCADD).

    Parameters
    ----------
    deck : Deck
        The deck.
    spc_id : int or None
        The case control's SPC set (None: PS only).

    Returns
    -------
    set of int

    Raises
    ------
    CaseError
        For a set the deck does not define, or a constraint card of another kind.
    """
    model = deck.model
    held = set()
    for g in deck.grid_ids:
        for c in components(model.nodes[int(g)].ps):
            held.add(6 * deck.row[int(g)] + c - 1)
    if spc_id is None:
        return held
    pending, seen = [spc_id], set()
    while pending:
        sid = pending.pop()
        if sid in seen:
            continue
        seen.add(sid)
        for add in model.spcadds.get(sid, []):
            pending.extend(int(s) for s in add.sets)
        for card in model.spcs.get(sid, []):
            if card.type == "SPC1":
                pairs = [(n, card.components) for n in card.node_ids]
            elif card.type == "SPC":
                pairs = list(zip(card.node_ids, card.components))
            else:
                deck.refuse(card.type, f"{card.type} in SPC set {sid} is not supported (SPC, SPC1, SPCADD)")
            for node, comps in pairs:
                for c in components(comps):
                    held.add(6 * deck.grid_row(card.type, sid, node) + c - 1)
        if sid not in model.spcs and sid not in model.spcadds:
            deck.refuse("SPC", f"the case control's SPC = {spc_id} names set {sid}, which the deck does not define")
    return held


def _rigid_relation(deck: Deck, card: str, eid: int, rows: list[int], independent: list[tuple[int, int]],
                    dependent: list[tuple[int, int]]):
    """The dependent DOFs of a rigid element as combinations of its independent ones."""
    modes = rigid_body_modes(deck.positions[rows], deck.axes[rows], deck.positions[rows[0]])
    local = {r: k for k, r in enumerate(rows)}
    pick = lambda pairs: [6 * local[r] + c - 1 for r, c in pairs]  # noqa: E731
    phi_n, phi_m = modes[pick(independent)], modes[pick(dependent)]
    if phi_n.shape[0] != 6 or np.linalg.matrix_rank(phi_n, tol=1e-9 * max(1.0, np.abs(phi_n).max())) < 6:
        deck.refuse(card, f"{card} {eid}: its {len(independent)} independent DOFs do not fix a rigid body (six "
                          "independent components are needed)")
    coefficients = phi_m @ np.linalg.inv(phi_n)
    g = lambda pairs: [6 * r + c - 1 for r, c in pairs]  # noqa: E731
    return g(independent), dict(zip(g(dependent), coefficients))


def rigid_elements(deck: Deck) -> list:
    """The deck's RBE2, RBAR and RBE3 as relations for structure.nastran.constraints.

    Parameters
    ----------
    deck : Deck
        The deck.

    Returns
    -------
    list of (card, id, independent DOFs, {dependent DOF: coefficients})

    Raises
    ------
    CaseError
        For another rigid element, or independent DOFs that do not fix what they must.
    """
    out = []
    for eid, elem in sorted(deck.model.rigid_elements.items()):
        card = elem.type
        if card == "RBE2":
            n = deck.grid_row(card, eid, elem.gn)
            dependents = [deck.grid_row(card, eid, g) for g in elem.Gmi]
            rows = [n] + dependents
            independent = [(n, c) for c in range(1, 7)]
            dependent = [(m, c) for m in dependents for c in components(elem.cm)]
        elif card == "RBAR":
            a, b = (deck.grid_row(card, eid, g) for g in (elem.ga, elem.gb))
            rows = [a, b]
            independent = [(a, c) for c in components(elem.cna)] + [(b, c) for c in components(elem.cnb)]
            cma, cmb = components(elem.cma), components(elem.cmb)
            if not cma and not cmb:  # NASTRAN: every DOF not independent
                cma = [c for c in range(1, 7) if c not in components(elem.cna)]
                cmb = [c for c in range(1, 7) if c not in components(elem.cnb)]
            dependent = [(a, c) for c in cma] + [(b, c) for c in cmb]
        elif card == "RBE3":
            out.append(_rbe3_relation(deck, elem))
            continue
        else:
            deck.refuse(card, f"{card} {eid}: this rigid element is not supported (RBE2, RBAR, RBE3)")
        out.append((card, eid) + _rigid_relation(deck, card, eid, rows, independent, dependent))
    return out


def _rbe3_relation(deck: Deck, elem):
    """RBE3: the reference grid's REFC components as the weighted least-squares rigid fit of the
    independent (grid, component) set: u_ref = (Phi^T W Phi)^-1 Phi^T W u_n."""
    card, eid = "RBE3", elem.eid
    if elem.Gmi:
        deck.refuse(card, f"RBE3 {eid}: UM (other dependent DOFs) is not supported")
    ref = deck.grid_row(card, eid, elem.refgrid)
    pairs, weights = [], []
    for weight, comps, grids in zip(elem.weights, elem.comps, elem.Gijs):
        for g in grids:
            row = deck.grid_row(card, eid, g)
            for c in components(comps):
                pairs.append((row, c))
                weights.append(float(weight))
    rows = sorted({r for r, _ in pairs})
    distances = np.linalg.norm(deck.positions[rows] - deck.positions[ref], axis=1)
    lc = float(distances.mean()) if distances.mean() > 0 else 1.0
    modes = rigid_body_modes(deck.positions[rows], deck.axes[rows], deck.positions[ref])
    local = {r: k for k, r in enumerate(rows)}
    phi = modes[[6 * local[r] + c - 1 for r, c in pairs]]
    w = np.array([wt * (lc**2 if c > 3 else 1.0) for (r, c), wt in zip(pairs, weights)])
    normal = phi.T @ (w[:, None] * phi)
    # the independent DOFs may fix only part of the rigid body (four grids' T3: plunge, pitch and
    # roll); the REFC components must lie in that part, and the fit is the minimum-norm one
    values, vectors = np.linalg.eigh(normal)
    free_motions = vectors[:, values <= 1e-9 * max(values.max(), 1e-300)]
    to_cd = np.kron(np.eye(2), deck.axes[ref].T)                   # basic (u, theta) -> the reference's CD
    dependent = components(elem.refc)
    undetermined = [c for c in dependent if np.abs(to_cd[c - 1] @ free_motions).max(initial=0.0) > 1e-9]
    if undetermined:
        deck.refuse(card, f"RBE3 {eid}: its independent DOFs do not determine the reference's component(s) "
                          f"{undetermined} (too few or collinear grids for them)")
    fit = to_cd @ np.linalg.pinv(normal, rcond=1e-9, hermitian=True) @ (phi.T * w)
    relation = {6 * ref + c - 1: fit[c - 1] for c in dependent}
    return card, eid, [6 * r + c - 1 for r, c in pairs], relation


def method_of(deck: Deck, method_id: int | None):
    """(lower, upper) omega^2, the number of modes at most, and the normalization (0 MASS, 1 MAX)
    of the case control's EIGRL or EIGR.

    Parameters
    ----------
    deck : Deck
        The deck.
    method_id : int or None
        The case control's METHOD.

    Returns
    -------
    lower, upper : float
    count : int or None
    normalization : int

    Raises
    ------
    CaseError
        Without the card, or for NORM POINT.
    """
    model = deck.model
    if method_id is None or method_id not in model.methods:
        deck.refuse("EIGRL", f"the case control's METHOD = {method_id} names no EIGRL or EIGR card")
    m = model.methods[method_id]
    if m.type == "EIGRL":
        f1, f2, nd, ne = m.v1, m.v2, m.nd, None
    else:
        f1, f2, nd, ne = m.f1, m.f2, m.nd, m.ne
        if m.method in TRIDIAGONAL_METHODS and nd:  # these find every root; ND vectors, the lowest
            f1 = f2 = None
    norm = (m.norm or "MASS").upper()
    if norm not in ("MASS", "MAX"):
        deck.refuse(m.type, f"{m.type} {method_id}: NORM {norm!r} is not supported (MASS or MAX)")
    lower = -np.inf if f1 is None or f1 <= 0 else (2 * np.pi * f1) ** 2
    upper = np.inf if f2 is None or f2 <= 0 else (2 * np.pi * f2) ** 2
    count = int(nd or ne or 0) or None
    return lower, upper, count, 0 if norm == "MASS" else 1
