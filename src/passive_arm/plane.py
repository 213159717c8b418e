"""The plane of motion and the planar joint twists that :mod:`passive_arm.model` reads off
Pinocchio's model: the frame every planar quantity (positions, twists, gravity) is expressed in."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray


@dataclass(frozen=True)
class Plane:
    """Frame of the plane of motion, in world coordinates.

    ``rotation`` has columns (e_x, e_y, n): n is the passive joint's axis, and angles are counted
    positive about it. Plane coordinates of a world point p: ``(p - origin) @ rotation[:, :2]``.
    """

    origin: NDArray[np.float64]
    rotation: NDArray[np.float64]

    def to_plane(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """Plane coordinates (..., 2) [m] of world points (..., 3) [m]."""
        return np.asarray((points - self.origin) @ self.rotation[:, :2])

    def vector_to_plane(self, vectors: NDArray[np.float64]) -> NDArray[np.float64]:
        """In-plane components (..., 2) of world vectors (..., 3)."""
        return np.asarray(vectors @ self.rotation[:, :2])

    @cached_property
    def frame(self) -> pin.SE3:
        """The plane's frame as a placement in the world: ``frame.actInv`` maps world to plane."""
        return pin.SE3(self.rotation, self.origin)

    @cached_property
    def axes(self) -> pin.SE3:
        """The plane's axes alone (no origin shift): ``axes.actInv`` re-expresses a world-aligned
        spatial acceleration in plane components, in one Pinocchio call (the controller's hot
        path; ``vector_to_plane`` on its linear part costs twice as much)."""
        return pin.SE3(self.rotation, np.zeros(3))

    @cached_property
    def motion_to_plane(self) -> NDArray[np.float64]:
        """(6, 6) diag(R^T, R^T): world-aligned spatial motions or Jacobians to plane axes."""
        out = np.zeros((6, 6))
        out[:3, :3] = out[3:, 3:] = self.rotation.T
        return out


@dataclass(frozen=True)
class Twist2:
    """A planar joint twist at the zero configuration: velocity field u(p) = v + omega * J p.

    For a revolute joint omega = +-1 (its axis along +-n); for a prismatic one omega = 0 and v is
    the unit direction of motion. J is the rotation by +90 deg.
    """

    v: NDArray[np.float64]
    omega: float


def plane_frame(
    axis: NDArray[np.float64], point: NDArray[np.float64], gravity: NDArray[np.float64]
) -> Plane:
    """Plane through ``point`` normal to the passive joint's ``axis``.

    With gravity in the plane, e_y points up (against gravity) and e_x along the world x axis as
    far as it can, the normal n = e_x x e_y being +-axis; otherwise n = axis and e_x is the world
    x axis (or y) projected on the plane.
    """
    in_plane = gravity - (gravity @ axis) * axis
    if np.linalg.norm(in_plane) > 1e-9:
        e_y = -in_plane / np.linalg.norm(in_plane)
        for candidate in (np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])):
            e_x = candidate - (candidate @ axis) * axis - (candidate @ e_y) * e_y
            if np.linalg.norm(e_x) > 0.1:
                break
        e_x /= np.linalg.norm(e_x)
        normal = np.cross(e_x, e_y)
    else:
        normal = axis
        for candidate in (np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])):
            e_x = candidate - (candidate @ normal) * normal
            if np.linalg.norm(e_x) > 0.1:
                break
        e_x /= np.linalg.norm(e_x)
        e_y = np.cross(normal, e_x)
    origin = (normal @ point) * normal
    return Plane(origin=origin, rotation=np.column_stack([e_x, e_y, normal]))
