r"""Readings of the paper's garbled Eq. (27), as explicit options.

The text extraction of Seo & Kang (2025) dropped minus signs, fraction bars and
brackets.  Each term that the print leaves ambiguous is an option here (see
``docs/model.md`` for the derivation and the numbers behind each choice):

``kinematics``
    ``"fixed_frame"``: the paper's :math:`\rho h\,\partial_t^2 w|_{XYZ}` applied to
    moving modes, which gives the gyroscopic block :math:`\pm 2n\Omega` and the
    softening :math:`-n^2\Omega^2` printed in Eq. (27).
    ``"material"``: the material acceleration of the rotating plate (the
    paper's own Eq. 4); for modes fixed to the material both terms vanish.
``friction_damping``
    Radial friction damping :math:`(\mu p_o/\Omega) R_R S_1`:
    ``"two_faces"`` reads :math:`R_R = \tfrac{h^2}{2}\int R_n'^2\,dr` (both pad
    faces, as derived); ``"one_face"`` reads :math:`(h/2)^2\int R_n'^2\,dr`
    (half of it), which the same token string allows.
``po_stiffness``
    Radial factor of the :math:`\mu p_o S_2^T` stiffness: ``"nRR"`` (derived from
    the :math:`-\Omega\partial_\theta\Phi_r` part of the sliding velocity),
    ``"nRR+nRC"`` (plus the :math:`-\Omega v` part, not in the print),
    ``"nRC"`` (the :math:`-\Omega v` part alone: the material kinematics of the ``derived`` preset),
    ``"RR"``, ``"unit"`` (the bare SI factor 1 m/kg the print literally shows),
    ``"none"``.  ``"RR"`` and ``"unit"`` are doublet-only literal readings.
``s2_orientation``
    ``"derived"``: :math:`S_2 = -P^T/n`; ``"transposed"`` swaps
    :math:`S_2 \leftrightarrow S_2^T` in the :math:`\mu k_c R_B` term.
``state_form``
    First-order form for Floquet: ``"exact"`` :math:`[[0,I],[-K,-C]]`,
    ``"symmetric"`` the paper's :math:`[[-C/2,I],[C^2/4-K,-C/2]]`,
    ``"literal"`` with :math:`C^2/2`.
``split_on``
    Which mode of the doublet carries the detuned frequency
    :math:`\omega_n' = (1+\varepsilon_n/100)\,\omega_n`: ``"sin"`` (paper) or ``"cos"``.

Two named presets: :data:`PAPER` reproduces the paper's figures as closely as
the readings allow; :data:`DERIVED` is the physically consistent model.
:data:`DEFAULT` is :data:`DERIVED`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..errors import check_choice

KINEMATICS = ("fixed_frame", "material")
FRICTION_DAMPING = ("two_faces", "one_face")
PO_STIFFNESS = ("nRR", "nRR+nRC", "nRC", "RR", "unit", "none")
S2_ORIENTATION = ("derived", "transposed")
STATE_FORM = ("exact", "symmetric", "literal")
SPLIT_ON = ("sin", "cos")


@dataclass(frozen=True)
class ModelReadings:
    """One consistent choice for every ambiguous term of Eq. (27)."""

    kinematics: str = "material"
    friction_damping: str = "two_faces"
    po_stiffness: str = "nRC"
    s2_orientation: str = "derived"
    state_form: str = "exact"
    split_on: str = "sin"
    name: str = "custom"

    def __post_init__(self) -> None:
        check_choice("readings.kinematics", self.kinematics, KINEMATICS)
        check_choice("readings.friction_damping", self.friction_damping, FRICTION_DAMPING)
        check_choice("readings.po_stiffness", self.po_stiffness, PO_STIFFNESS)
        check_choice("readings.s2_orientation", self.s2_orientation, S2_ORIENTATION)
        check_choice("readings.state_form", self.state_form, STATE_FORM)
        check_choice("readings.split_on", self.split_on, SPLIT_ON)

    @property
    def damping_factor(self) -> float:
        """Factor on the two-face friction damping (1 or 1/2)."""
        return 1.0 if self.friction_damping == "two_faces" else 0.5

    def with_(self, **changes: str) -> "ModelReadings":
        if "name" not in changes:
            changes["name"] = "custom"
        return replace(self, **changes)

    def describe(self) -> dict[str, str]:
        return {
            "name": self.name,
            "kinematics": self.kinematics,
            "friction_damping": self.friction_damping,
            "po_stiffness": self.po_stiffness,
            "s2_orientation": self.s2_orientation,
            "state_form": self.state_form,
            "split_on": self.split_on,
        }


#: The readings that reproduce the paper's figures most closely: fixed-frame
#: kinematics (G and -n^2 Omega^2 as printed), one-face friction damping (puts
#: the minima of the critical mu near eps = 0.7, 0.3, 0.2 % for n = 4, 5, 6),
#: the derived n R_R factor of the p_o stiffness, the paper's symmetric state form.
PAPER = ModelReadings(
    kinematics="fixed_frame",
    friction_damping="one_face",
    po_stiffness="nRR",
    s2_orientation="derived",
    state_form="symmetric",
    split_on="sin",
    name="paper",
)

#: The physically consistent derived model: material kinematics (moving modes
#: fixed to the rotating material carry no gyroscopic or softening term),
#: friction on both pad faces, the exact first-order form.  The p_o stiffness
#: keeps only the rigid-rotation part of the radial sliding velocity,
#: :math:`V_r = \dot u_r - \Omega u_\theta` (n R_C): the velocity of the material
#: point under the pad.  The other part, :math:`-\Omega\,\partial_\theta u_r`
#: (n R_R), is the time derivative at a fixed point of a mode moving with the
#: material; under material kinematics it is not there (it cancels against the
#: convective part of the material derivative).  Dropping it moves the
#: critical friction by at most 4e-4 (docs/model.md).
DERIVED = ModelReadings(
    kinematics="material",
    friction_damping="two_faces",
    po_stiffness="nRC",
    s2_orientation="derived",
    state_form="exact",
    split_on="sin",
    name="derived",
)

DEFAULT = DERIVED

READINGS_PRESETS = {"paper": PAPER, "derived": DERIVED}


def readings_preset(name: str) -> ModelReadings:
    """``"paper"`` or ``"derived"``."""
    check_choice("readings", name, tuple(READINGS_PRESETS))
    return READINGS_PRESETS[name]
