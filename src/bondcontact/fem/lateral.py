r"""The bonded pair's 4 x 4 lateral stiffness matrix (shear, bending and their coupling) from section forces.

Pure linear algebra on the section forces the Fourier-mode solves give (:mod:`bondcontact.fem.fourier` for the
half model; :mod:`bondcontact.fem.fourier_pair` checks its own matrix with :func:`rigid_body_residual`): the
matrix, its units and convention, and how far its rigid-body modes are from null vectors.
"""

from __future__ import annotations

import numpy as np

__all__ = ["lateral_matrix", "class_matrix", "LATERAL_UNITS", "rigid_body_residual", "lateral_summary",
           "record"]


def lateral_matrix(shear: np.ndarray, bending: np.ndarray) -> np.ndarray:
    r"""The pair's 4 x 4 lateral stiffness matrix from the half model's two 2 x 2 class matrices.

    ``shear`` and ``bending`` map the upper section's (t, w) to its (Q, M) in
    the shear (:math:`t_2 = -t_1, \omega_2 = \omega_1`) and bending
    (:math:`t_2 = t_1, \omega_2 = -\omega_1`) classes.  The result maps
    :math:`(t_1, \omega_1, t_2, \omega_2)` (translations of the sphere
    centres along x, rotations about y) to :math:`(Q_1, M_1, Q_2, M_2)`,
    moments about each sphere's centre: :math:`K = 2(A_s^T S A_s + A_b^T B A_b)`
    (the pair's energy is twice the half model's).
    """
    A_s = 0.5 * np.array([[1.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 1.0]])
    A_b = 0.5 * np.array([[1.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, -1.0]])
    return 2.0 * (A_s.T @ np.asarray(shear) @ A_s + A_b.T @ np.asarray(bending) @ A_b)


def class_matrix(forces: dict) -> np.ndarray:
    """The 2 x 2 (t, w) matrix of a class's section forces; a motion the class does not have is a zero row and column."""
    return np.array([[forces.get((i, j), 0.0) for j in ("t", "w")] for i in ("t", "w")])


#: Units of the lateral matrix's entries: rows (Q1, M1, Q2, M2), columns (t1, theta1, t2, theta2).
LATERAL_UNITS = [["N/m", "N/rad", "N/m", "N/rad"], ["N", "N m/rad", "N", "N m/rad"]] * 2


def rigid_body_residual(K: np.ndarray, modes: dict[str, np.ndarray]) -> dict[str, float]:
    r""":math:`\|K n\|_\infty / \||K|\,|n|\|_\infty` of each rigid-body mode ``n`` (0 for an exact null vector)."""
    return {name: float(np.abs(K @ n).max() / (np.abs(K) @ np.abs(n)).max()) for name, n in modes.items()}


def lateral_summary(zc: float, shear_forces: dict, bending_forces: dict) -> dict:
    r"""The pair's lateral stiffness matrix with its units, ks, kb, the coupling and its rigid-body modes.

    ``shear_forces``/``bending_forces``: the ``forces`` of :func:`solve_class`
    for the two mode-1 classes; ``zc`` the centres' height above the mid-plane.
    ``ks = K[0, 0]`` (relative translation, rotations held), ``kb`` the
    moment per relative rotation with the translations held, ``coupling =
    K[1, 0]``: the moment about its centre on a section per relative
    translation (by the statics of the half body, :math:`M_1 = -z_c Q_1`).
    The rigid translation :math:`(1, 0, 1, 0)` and the rigid rotation
    :math:`(z_c, 1, -z_c, 1)` of the pair are its null vectors;
    ``rigid_body_residual`` is :math:`\|K n\|_\infty / \||K|\,|n|\|_\infty` for each.
    """
    S, B = class_matrix(shear_forces), class_matrix(bending_forces)
    K = lateral_matrix(S, B)
    modes = {"translation": np.array([1.0, 0.0, 1.0, 0.0]), "rotation": np.array([zc, 1.0, -zc, 1.0])}
    residual = rigid_body_residual(K, modes)
    return record(K, modes, residual, float(abs(S[0, 1] - S[1, 0]) / max(abs(S[0, 1]), abs(S[1, 0]))),
                  displacements=["t_upper (m)", "theta_upper (rad)", "t_lower (m)", "theta_lower (rad)"],
                  forces=["Q_upper (N)", "M_upper (N m)", "Q_lower (N)", "M_lower (N m)"],
                  convention="translations of the sphere centres along x, rotations about y, moments about each "
                             "sphere's centre; a section rotated by theta about y moves by u_z = -theta x",
                  ks=float(S[0, 0] / 2), kb=float(B[1, 1] / 2), coupling=float(S[1, 0] / 2))


def record(K: np.ndarray, modes: dict[str, np.ndarray], residual: dict[str, float], asymmetry: float, *,
           displacements: list[str], forces: list[str], convention: str, ks: float, kb: float, coupling: float,
           **extra) -> dict:
    """The lateral matrix ``K`` as every model reports it: its units (:data:`LATERAL_UNITS`), the names of its
    displacements and forces, the convention, ks, kb and the coupling with their units, the rigid-body modes
    with their :func:`rigid_body_residual` and the asymmetry; ``extra``: a model's own entries (after the
    coupling)."""
    return {"matrix": np.asarray(K).tolist(), "units": LATERAL_UNITS, "displacements": displacements, "forces": forces,
            "convention": convention, "ks": ks, "kb": kb, "coupling": coupling, **extra,
            "ks_unit": "N/m", "kb_unit": "N m/rad", "coupling_unit": "N",
            "rigid_body_modes": {name: n.tolist() for name, n in modes.items()},
            "rigid_body_residual": residual, "asymmetry": asymmetry}
