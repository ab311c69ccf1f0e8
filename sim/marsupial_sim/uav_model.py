"""The quadrotor's rigid-body figures, read from ``models/quadrotor.urdf`` (pure Python).

The URDF is the source of truth for the body's inertia and collision box; the sim builds the UAV
as the last link of the tether multibody from these figures (see :mod:`marsupial_sim.tether`).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from importlib import resources
from pathlib import Path


@dataclass(frozen=True)
class UavBody:
    """Rigid-body figures of the UAV.

    Attributes:
        mass_kg: mass [kg].
        inertia_diag: principal inertia about the centre of mass, body axes [kg m^2].
        collision_box_m: full extents of the collision box, centred on the centre of mass [m].
    """

    mass_kg: float
    inertia_diag: tuple[float, float, float]
    collision_box_m: tuple[float, float, float]


def default_urdf_path() -> Path:
    """Path of the shipped quadrotor URDF."""
    return Path(str(resources.files("marsupial_sim") / "models" / "quadrotor.urdf"))


def load_uav_body(path: str | Path | None = None) -> UavBody:
    """Read mass, inertia and collision box of the first link of a quadrotor URDF.

    Raises:
        ValueError: the file lacks an inertial block, a mass, an inertia or a box collision
            (the message names the element).
    """
    path = Path(path) if path is not None else default_urdf_path()
    root = ET.parse(path).getroot()
    link = root.find("link")
    if link is None:
        raise ValueError(f"{path}: no <link>")
    inertial = link.find("inertial")
    if inertial is None:
        raise ValueError(f"{path}: link has no <inertial>")
    mass_el = inertial.find("mass")
    inertia_el = inertial.find("inertia")
    if mass_el is None or inertia_el is None:
        raise ValueError(f"{path}: <inertial> needs <mass> and <inertia>")
    mass = float(mass_el.get("value"))
    inertia = tuple(float(inertia_el.get(k)) for k in ("ixx", "iyy", "izz"))
    box = link.find("collision/geometry/box")
    if box is None:
        raise ValueError(f"{path}: link needs a <collision><geometry><box>")
    size = tuple(float(v) for v in box.get("size").split())
    if len(size) != 3:
        raise ValueError(f"{path}: collision box size needs 3 numbers")
    return UavBody(mass_kg=mass, inertia_diag=inertia, collision_box_m=size)
