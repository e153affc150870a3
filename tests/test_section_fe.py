"""The plane FE of a tooth section (core stiffness::section_fe, `section_compliance`): the
tooth term of the analytic contact's slices, against an independent scikit-fem model of the
same clamped section, and against beam theory where beam theory holds.

Physics checked: a tapered stubby section under a flank load, clamped at its root, gives the
same centre-line displacement along the load as scikit-fem's biquadratic elements on a fine
mapped mesh of the same section (within 2 %; measured 0.2-0.9 % below with the core's default
16 x 4 elements, the same to 4 digits on 64 x 16 against 96 x 32); a slender section gives
Timoshenko's beam (`slice_compliance`) within 2 %; a stubby one is much stiffer than the
cantilever with shear coefficient 1.2 (1.5-2.3 times here: the reason the analytic contact
uses the plane FE).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from facegear_rs.stiffness.analytic import section_compliance, slice_compliance

E, NU = 206800.0, 0.29


def skfem_centre_line_compliance(height: float, y_root: float, y_tip: float, x_load: float, angle: float,
                                 n_up: int = 48, n_across: int = 16) -> float:
    """The same quantity by scikit-fem: a straight-tapered section |y| <= y(x), clamped at x = 0,
    a unit point force on the flank node (x_load, -y(x_load)) along (-sin a, cos a), the
    displacement along it of the centre-line node at u_f = x_load - y(x_load) tan(a); plane
    strain. The mesh has node columns at x_load and u_f."""
    skfem = pytest.importorskip("skfem")
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    def half(x: np.ndarray | float) -> np.ndarray | float:
        return y_root + (y_tip - y_root) * np.asarray(x) / height

    offset = float(half(x_load))
    uf = x_load - offset * math.tan(angle)
    xs = np.unique(np.concatenate([np.linspace(0.0, height, n_up + 1), [x_load, uf]]))
    eta = np.linspace(-1.0, 1.0, n_across + 1)
    m = skfem.MeshQuad.init_tensor(xs, eta)
    p = m.p.copy()
    p[1] = p[1] * half(p[0])
    mesh = skfem.MeshQuad(p, m.t)
    basis = skfem.Basis(mesh, skfem.ElementVector(skfem.ElementQuad2()))
    K = skfem.asm(linear_elasticity(*lame_parameters(E, NU)), basis)
    clamp = basis.get_dofs(lambda x: x[0] < 1e-9).all()
    d = np.array([-math.sin(angle), math.cos(angle)])

    def vertex(x: float, y: float) -> int:
        return int(np.argmin((mesh.p[0] - x) ** 2 + (mesh.p[1] - y) ** 2))

    f = np.zeros(basis.N)
    load_dofs = basis.nodal_dofs[:, vertex(x_load, -offset)]
    f[load_dofs] = d
    u = skfem.solve(*skfem.condense(K, f, D=clamp))
    return float(u[basis.nodal_dofs[:, vertex(uf, 0.0)]] @ d)


@pytest.mark.parametrize(("x_load", "angle"), [(6.0, 0.35), (9.0, 0.5), (12.0, 0.45)])
def test_a_stubby_tapered_section_matches_an_independent_fe(x_load: float, angle: float) -> None:
    # A face-gear-like rack tooth: 14.3 mm high, 20 mm thick at the root, 7 mm at the tip.
    height, y0, y1 = 14.3, 10.0, 3.5
    ref = skfem_centre_line_compliance(height, y0, y1, x_load, angle)
    y_load = y0 + (y1 - y0) * x_load / height
    ours = section_compliance([0.0, height], [y0, y1], x_load, y_load, angle, youngs_modulus_MPa=E,
                              poissons_ratio=NU)
    assert ours == pytest.approx(ref, rel=0.02), (ours, ref)
    # and the cantilever (shear coefficient 1.2) over-predicts this stubby tooth
    beam = slice_compliance([0.0, height], [y0, y1], x_load, y_load, angle, youngs_modulus_MPa=E,
                            poissons_ratio=NU)
    assert beam.bending + beam.shear + beam.compression > 1.2 * ours


def test_a_slender_section_is_timoshenkos_beam() -> None:
    # l / t = 15, load square to the axis at the tip face: beam theory within 2 %
    length, c = 60.0, 2.0
    ours = section_compliance([0.0, length], [c, c], length, c, 0.0, poissons_ratio=NU, plane_strain=True,
                              n_up=40, n_across=4)
    beam = slice_compliance([0.0, length], [c, c], length, c, 0.0, poissons_ratio=NU, plane_strain=True)
    assert ours == pytest.approx(beam.bending + beam.shear + beam.compression, rel=0.02)


def test_bad_section_input_names_the_field() -> None:
    with pytest.raises(ValueError, match="half_thickness"):
        section_compliance([0.0, 10.0], [2.0, -1.0], 5.0, 1.0, 0.2)
    with pytest.raises(ValueError, match="n_up"):
        section_compliance([0.0, 10.0], [2.0, 1.0], 5.0, 1.5, 0.2, n_up=0)
