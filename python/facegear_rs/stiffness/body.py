"""The gear body under its teeth's root stresses (core ``facegear_core::stiffness::body``).

A member's body, per unit face width in plane strain (or plane stress), loaded through the
root segments of its teeth by the root stresses of beam theory (Sainsot, Velex & Duverger,
J. Mech. Des. 126, 2004): the normal stress F_x / S_f - 12 M s / S_f^3 and the uniform shear
F_y / S_f over the root width S_f (on the ring, M with the uniform shear M / (b S_f) that
cancels the tangential resultant of its radial tractions: a pure couple). Two bodies:

- ``"ring"``: an annulus of root radius b (``radius_mm``) on a fixed bore ``depth_mm`` below
  (the pinion on its shaft);
- ``"layer"``: a flat layer ``depth_mm`` thick bonded to a rigid base, periodic with the
  period 2 pi R (R = ``radius_mm``) of the ``n_teeth`` teeth at radius R (the face gear's
  rim on its back plane, unrolled at R).

Tooth m's root is centred at 2 pi m / n_teeth (arc length m p on the layer, p the pitch). Its
local frame: x along the outward normal of the loaded surface, y along increasing angle, z
out of the plane. ``root_compliance`` returns G(m), the 3 x 3 matrix mapping the resultant
(F_x, F_y, M) that tooth 0 puts on the body (N/mm, N/mm, N mm/mm per unit width; M about z
through the root centre) to the rigid motion (w, u, omega) of tooth m's root segment: the
mean normal and tangential displacements (mm) and the rotation (rad). Entries in mm^2/N,
mm/N and 1/N. Reciprocity: G(m)^T = G(-m). G(0) is a tooth's fillet-foundation compliance
matrix; G(m != 0) couples the teeth through the body.

The solution is exact in depth per Fourier harmonic around the body (finite elements of
quadratic order through the depth, graded on each harmonic's decay length; the
half-plane's 1 / n law beyond), see the core module doc.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _core
from .._utils import check_bool, check_choice, check_float, check_int

#: The bodies of `root_compliance`.
BODY_KINDS = ("ring", "layer")


def root_compliance(
    kind: str,
    outer_radius_mm: float,
    depth_mm: float,
    n_teeth: int,
    root_width_mm: float,
    youngs_modulus_MPa: float,
    poissons_ratio: float,
    offsets: Any = (0,),
    *,
    plane_strain: bool = True,
) -> npt.NDArray[np.float64]:
    """G(m) for each tooth offset m in ``offsets``: an array (len(offsets), 3, 3) (module doc).

    ``kind``: "ring" (``outer_radius_mm`` the root radius b, the bore at b - ``depth_mm``) or
    "layer" (``depth_mm`` thick, period 2 pi ``outer_radius_mm``); ``root_width_mm``: S_f,
    below the pitch 2 pi R / n_teeth; mm, MPa.
    """
    kind = check_choice("kind", kind, BODY_KINDS)
    r = check_float("outer_radius_mm", outer_radius_mm, 0.0, math.inf, True, True)
    d = check_float("depth_mm", depth_mm, 0.0, r if kind == "ring" else math.inf, True, True)
    n = check_int("n_teeth", n_teeth, 3, 100_000)
    w = check_float("root_width_mm", root_width_mm, 0.0, 2.0 * math.pi * r / n, True, True)
    e = check_float("youngs_modulus_MPa", youngs_modulus_MPa, 0.0, math.inf, True, True)
    nu = check_float("poissons_ratio", poissons_ratio, -1.0, 0.5, True, True)
    check_bool("plane_strain", plane_strain)
    try:
        offs = [int(o) for o in np.atleast_1d(np.asarray(offsets))]
    except (TypeError, ValueError):
        raise ValueError(f"offsets = {offsets!r} is invalid: allowed a sequence of integers (tooth offsets)") from None
    if not offs or any(abs(o) > n for o in offs):
        raise ValueError(f"offsets = {offsets!r} is invalid: allowed a non-empty sequence of integers in [-{n}, {n}]")
    flat = _core.stiffness_body_root_compliance(kind, r, d, n, w, e, nu, bool(plane_strain), offs)
    return np.asarray(flat).reshape(len(offs), 3, 3)
