"""The time-varying mesh stiffness of one gear pair of a transmission description (Cai tooth pair,
normalised, calibrated): the bridge from :class:`~rattle.transmission.spec.GearPair` to
:class:`~rattle.components.mesh.MeshStiffness`."""

from __future__ import annotations

from rattle._validate import check_choice, check_positive
from rattle.components.mesh import MeshStiffness
from rattle.errors import ParameterError
from rattle.transmission.spec import GearPair


def pair_mesh_stiffness(
    pair: GearPair, target_mean: float | str = "laden", member: str = "input", normalization: str = "B"
) -> MeshStiffness:
    """Calibrated synthesized stiffness of a transmission pair.

    Parameters
    ----------
    pair : rattle.transmission.spec.GearPair
        The pair (its geometry gives ``eps``, ``eps_alpha``, ``C_a``).
    target_mean : float or {"laden", "unladen"}
        Mean stiffness [N/m], or the pair's ``laden_stiffness`` / ``unladen_stiffness``.
    member : {"input", "output"}
        Driving member, whose teeth set the angle/time period (laden: ``"input"``; unladen: the fixed member).
    normalization : {"B", "A"}
        Cai normalisation.

    Returns
    -------
    MeshStiffness
    """
    if not isinstance(pair, GearPair):
        raise ParameterError("pair", pair, "a rattle.transmission.GearPair (e.g. Transmission.pair(2))")
    if target_mean == "laden":
        target = pair.laden_stiffness
    elif target_mean == "unladen":
        target = pair.unladen_stiffness
    elif isinstance(target_mean, str):
        raise ParameterError("target_mean", target_mean, "'laden', 'unladen' or a real > 0 N/m")
    else:
        target = check_positive("target_mean", target_mean, "N/m")
    check_choice("member", member, ("input", "output"))
    g = pair.geometry
    m = MeshStiffness(eps=g.eps, eps_alpha=g.eps_alpha, ca=pair.cai_coefficient, kp=1.0,
                      teeth=pair.teeth(member), normalization=normalization)
    return m.calibrated(target)

