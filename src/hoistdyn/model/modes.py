"""Natural frequencies and mode shapes of the mass-loaded crane beam (eq. 1-17), dimensional."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .beam import MassLoadedBeam
from .case import Case


@dataclass(frozen=True)
class BeamModes:
    """First ``n`` modes of the beam with the carriages as lumped masses (payload and ropes absent).

    ``shape(x)`` gives Y_j(x / l_b), mass-orthonormal by eq. 16, shape ``(*x.shape, n)``;
    the physical deflection is ``y(x, t) = l_b Y(xi)^T q(t)`` (eq. 15).
    """

    beta: NDArray
    angular_frequencies: NDArray
    span: float
    carriage_positions: NDArray
    at_carriages: NDArray  # Y_j(xi_i), shape (carriages in case order, n)
    _beam: MassLoadedBeam
    _coeffs: tuple[NDArray, ...]

    @property
    def frequencies_hz(self) -> NDArray:
        return self.angular_frequencies / (2 * np.pi)

    @property
    def n(self) -> int:
        return len(self.beta)

    def shape(self, x: ArrayLike, derivative: int = 0) -> NDArray:
        """Y_j^(derivative) at positions ``x`` [m] (derivative with respect to xi)."""
        return self.shapes(x, (derivative,))[0]

    def shapes(self, x: ArrayLike, derivatives=(0, 1, 2)) -> list[NDArray]:
        """Several derivatives at once (one evaluation of the basis), each of shape ``(*x.shape, n)``."""
        xi = np.asarray(x, dtype=float) / self.span
        return self._beam.evaluate_modes(self.beta, self._coeff_array, xi, tuple(derivatives))

    @cached_property
    def _coeff_array(self) -> NDArray:
        return np.stack(self._coeffs)


def mass_loaded_beam(case: Case) -> MassLoadedBeam:
    """The non-dimensional kernel of a case: xi_i and M_i of eq. 2."""
    rho_a_l = case.beam.mass
    return MassLoadedBeam.from_arrays(
        [c.position / case.beam.span for c in case.carriage], [c.mass / rho_a_l for c in case.carriage]
    )


def angular_frequencies(beta: NDArray, case: Case) -> NDArray:
    """omega_j = beta_j^2 sqrt(EI / (rho A l_b^4)) [rad/s] (eq. 5): EI enters the modes only here."""
    b = case.beam
    return beta**2 * np.sqrt(b.bending_stiffness / (b.mass_per_length * b.span**4))


def with_bending_stiffness(modes: BeamModes, case: Case) -> BeamModes:
    """``modes`` of a girder that differs from ``case``'s in EI alone: the same shapes, the
    frequencies of ``case`` (the non-dimensional kernel depends on x_i / l_b and m_i / (rho A l_b))."""
    from dataclasses import replace

    return replace(modes, angular_frequencies=angular_frequencies(modes.beta, case))


def beam_modes(case: Case, n: int | None = None) -> BeamModes:
    """First ``n`` (default ``case.analysis.modes``) modes of the mass-loaded beam, eq. 5 and 11."""
    from .numbers import count

    n = case.analysis.modes if n is None else count("beam_modes(n)", n)
    beam = mass_loaded_beam(case)
    beta = beam.roots(n)
    coeffs = tuple(beam.shape_coefficients(b) for b in beta)
    b = case.beam
    omega = angular_frequencies(beta, case)
    xs = np.array([c.position for c in case.carriage])
    at = np.stack([beam.evaluate(bj, cj, xs / b.span) for bj, cj in zip(beta, coeffs)], axis=-1)
    return BeamModes(beta, omega, b.span, xs, at, beam, coeffs)
