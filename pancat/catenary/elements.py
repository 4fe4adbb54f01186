"""Element matrices of the tensioned Euler-Bernoulli (Hermite cubic) beam.

Element DOFs, in one plane: ``[w1, theta1, w2, theta2]`` (displacement [m] and slope
[rad] at both ends of an element of length h [m]). The wire is a beam of bending
stiffness EI [N m^2] under axial tension T [N]; the tension enters through the
geometric stiffness (string term) so that T = 0 leaves a pure beam and EI = 0 a pure
string. Shape functions (xi = s/h in [0, 1]):

    N1 = 1 - 3 xi^2 + 2 xi^3,  N2 = h (xi - 2 xi^2 + xi^3),
    N3 = 3 xi^2 - 2 xi^3,      N4 = h (xi^3 - xi^2).
"""

from __future__ import annotations

import numpy as np


def bending_stiffness(h: float, ei: float) -> np.ndarray:
    """Bending stiffness [N/m, N, N m] of one element, shape (4, 4)."""
    return ei / h**3 * np.array(
        [[12, 6 * h, -12, 6 * h],
         [6 * h, 4 * h * h, -6 * h, 2 * h * h],
         [-12, -6 * h, 12, -6 * h],
         [6 * h, 2 * h * h, -6 * h, 4 * h * h]]
    )


def tension_stiffness(h: float, tension: float) -> np.ndarray:
    """Geometric (string) stiffness of the tension T [N], shape (4, 4)."""
    return tension / (30.0 * h) * np.array(
        [[36, 3 * h, -36, 3 * h],
         [3 * h, 4 * h * h, -3 * h, -h * h],
         [-36, -3 * h, 36, -3 * h],
         [3 * h, -h * h, -3 * h, 4 * h * h]]
    )


def consistent_mass(h: float, mass_per_length: float) -> np.ndarray:
    """Consistent mass matrix [kg, kg m, kg m^2] of one element, shape (4, 4)."""
    return mass_per_length * h / 420.0 * np.array(
        [[156, 22 * h, 54, -13 * h],
         [22 * h, 4 * h * h, 13 * h, -3 * h * h],
         [54, 13 * h, 156, -22 * h],
         [-13 * h, -3 * h * h, -22 * h, 4 * h * h]]
    )


def linear_load_matrix(h: float | np.ndarray) -> np.ndarray:
    """Consistent nodal loads of a load per length varying linearly along the element.

    Returns L, shape (4, 2), such that ``L @ [q1, q2]`` are the loads [N, N m] on
    ``[w1, theta1, w2, theta2]`` of a load q [N/m] equal to q1 at node 1 and q2 at node 2;
    for element lengths h of shape (n_e,), shape (4, 2, n_e).
    """
    return np.array(
        [[7 * h / 20, 3 * h / 20],
         [h * h / 20, h * h / 30],
         [3 * h / 20, 7 * h / 20],
         [-h * h / 30, -h * h / 20]]
    )


def shape_functions(xi: float, h: float) -> tuple[float, float, float, float]:
    """Hermite shape functions at xi = s/h (scalar math, no arrays)."""
    xi2 = xi * xi
    xi3 = xi2 * xi
    return (1.0 - 3.0 * xi2 + 2.0 * xi3, h * (xi - 2.0 * xi2 + xi3),
            3.0 * xi2 - 2.0 * xi3, h * (xi3 - xi2))


def shape_slopes(xi: float, h: float) -> tuple[float, float, float, float]:
    """x-derivatives [1/m, -] of the Hermite shape functions at xi = s/h."""
    xi2 = xi * xi
    return ((6.0 * xi2 - 6.0 * xi) / h, 1.0 - 4.0 * xi + 3.0 * xi2,
            (6.0 * xi - 6.0 * xi2) / h, 3.0 * xi2 - 2.0 * xi)
