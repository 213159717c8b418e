"""A meshcat viewer of the arm: its URDF visual geometry, animated along a plan or a tracking run.

Built on Pinocchio's ``MeshcatVisualizer`` and meshcat from PyPI. The viewer runs meshcat's local
server (on 127.0.0.1) and can export the animated scene as one self-contained HTML file, which
plays in any browser with no server and no network (meshcat's page carries its own scripts).
In a notebook, ``viewer.live_in_notebook()`` shows the live viewer, and
``viewer.show_in_notebook()`` embeds the exported scene in the cell (self-contained).

meshcat is imported when a viewer is made, so the rest of passive-arm works without it.
"""

from __future__ import annotations

import contextlib
import io
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from passive_arm import kinematics
from passive_arm.exceptions import ViewerUnavailableError
from passive_arm.export import atomic_write
from passive_arm.model import Arm
from passive_arm.simulation import TrackingResult
from passive_arm.trajectory import PlanSample
from passive_arm.urdf import read_description

Array = NDArray[np.float64]

FRAME_RATE = 30
"""Animation frames per second of motion time: the animation plays at real speed."""


@dataclass(frozen=True)
class Motion:
    """What the viewer animates: times (N,) [s] and joint coordinates (N, 3), with an optional
    CP path (N, 2) and reference CP path (M, 2) in plane coordinates [m]."""

    t: Array
    q: Array
    cp: Array | None = None
    cp_reference: Array | None = None


def _meshcat() -> Any:
    try:
        import meshcat
        import meshcat.animation
        import meshcat.geometry
    except ImportError as error:
        raise ViewerUnavailableError(
            f"the viewer needs meshcat ({error}); install it with: pip install meshcat"
        ) from None
    return meshcat


class ArmViewer:
    """Meshcat view of ``arm``: ``animate(motion)``, then ``save_html(path)`` or
    ``show_in_notebook()``. Use as a context manager, or call ``close()``, to stop the server."""

    def __init__(self, arm: Arm) -> None:
        meshcat = _meshcat()
        from pinocchio.visualize import MeshcatVisualizer

        self.arm = arm
        model, geometry, self.missing = _visual_model(arm)
        self._visualizer = MeshcatVisualizer(model, geometry, geometry)
        try:
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL
                self._meshcat = meshcat.Visualizer()
        except Exception as error:  # zmq or the server subprocess
            raise ViewerUnavailableError(f"cannot start meshcat's server: {error}") from None
        self._visualizer.initViewer(viewer=self._meshcat)
        self._visualizer.loadViewerModel(rootNodeName=arm.name)
        self._model = model
        self.show(np.zeros(3))

    @property
    def url(self) -> str:
        """Address of the live viewer (meshcat's local server)."""
        return str(self._meshcat.url())

    def show(self, q: ArrayLike) -> None:
        """Place the arm at joint coordinates ``q`` (3,)."""
        self._visualizer.display(self.arm.configuration(q))

    def animate(self, motion: Motion, strokes: int = 12) -> None:
        """Animate ``motion`` at real speed (time slider in meshcat's controls), drawing its CP
        path, the reference CP path and ``strokes`` poses of the passive link (Figs. 2, 7, 10)."""
        meshcat = _meshcat()
        frames = np.arange(0.0, motion.t[-1] + 1e-12, 1.0 / FRAME_RATE)
        q = np.column_stack([np.interp(frames, motion.t, motion.q[:, k]) for k in range(3)])
        animation = meshcat.animation.Animation(default_framerate=FRAME_RATE)
        live = self._visualizer.viewer
        try:
            for i, qi in enumerate(q):
                with animation.at_frame(self._meshcat, i) as frame:
                    self._visualizer.viewer = frame
                    self._visualizer.display(self.arm.configuration(qi))
        finally:
            self._visualizer.viewer = live
        self._draw_paths(motion, strokes)
        self._aim_camera(motion)
        self._meshcat.set_animation(animation, play=True, repetitions=1)

    def set_visuals(self, visible: bool) -> None:
        """Show or hide the arm's geometry (the paths stay)."""
        self._visualizer.displayVisuals(visible)

    def _aim_camera(self, motion: Motion) -> None:
        """Look at the plane's origin from above the plane, tilted, from a distance that takes in
        the motion (meshcat's orbit controls keep the origin as their centre)."""
        base = kinematics.base_position(self.arm, motion.q[:, :2])
        reach = float(np.max(np.linalg.norm(base, axis=1))) + min(self.arm.K, 1.0)
        plane = self.arm.plane
        position = plane.origin + reach * (0.9 * plane.rotation[:, 2] - 0.7 * plane.rotation[:, 1])
        x, y, z = position  # meshcat's camera node is y-up: (x, z, -y)
        self._meshcat["/Cameras/default/rotated/<object>"].set_property("position", [x, z, -y])

    def _draw_paths(self, motion: Motion, strokes: int) -> None:
        geometry = _meshcat().geometry
        for name, path, colour in (
            ("cp", motion.cp, 0x202020),
            ("cp_reference", motion.cp_reference, 0x2CA02C),
        ):
            if path is not None:
                points = self._world(path)
                self._meshcat["paths"][name].set_object(
                    geometry.Line(
                        geometry.PointsGeometry(points.T),
                        geometry.LineBasicMaterial(color=colour, linewidth=2),
                    )
                )
        index = np.linspace(0, motion.t.size - 1, strokes).round().astype(int)
        base = kinematics.base_position(self.arm, motion.q[index, :2])
        theta = kinematics.link_angle(self.arm, motion.q[index])
        length = self.arm.K if self.arm.K < 1.5 else 0.2  # to the CP, unless it is far away
        tips = base + length * np.column_stack([np.cos(theta), np.sin(theta)])
        segments = np.empty((2 * index.size, 2))
        segments[0::2], segments[1::2] = base, tips
        self._meshcat["paths"]["link3_poses"].set_object(
            geometry.LineSegments(
                geometry.PointsGeometry(self._world(segments).T),
                geometry.LineBasicMaterial(color=0x8040C0, linewidth=1),
            )
        )

    def _world(self, plane_points: Array) -> Array:
        plane = self.arm.plane
        return np.asarray(plane.origin + plane_points @ plane.rotation[:, :2].T)

    def static_html(self) -> str:
        """The current scene and animation as one self-contained HTML page."""
        return str(self._meshcat.static_html())

    def save_html(self, path: str | Path) -> Path:
        """Write :meth:`static_html` to ``path``: it plays offline in any browser."""
        page = self.static_html()
        with atomic_write(path) as handle:
            handle.write(page)
        return Path(path)

    def live_in_notebook(self, height: int = 450) -> Any:
        """meshcat's live viewer in a notebook cell: it follows later ``show`` and ``animate``
        calls (the browser must reach the kernel's 127.0.0.1, as on a local Jupyter)."""
        return self._meshcat.jupyter_cell(height=height)

    def show_in_notebook(self, height: int = 450) -> Any:
        """An HTML object embedding the scene (self-contained) for a notebook cell."""
        from IPython.display import HTML

        page = self.static_html().replace("&", "&amp;").replace('"', "&quot;")
        return HTML(  # type: ignore[no-untyped-call]
            f'<iframe srcdoc="{page}" style="width: 100%; height: {height}px; border: none">'
            "</iframe>"
        )

    def close(self) -> None:
        """Stop meshcat's server process."""
        process = getattr(self._meshcat.window, "server_proc", None)
        if process is not None and process.poll() is None:
            process.kill()
            process.wait()

    def __enter__(self) -> ArmViewer:
        return self

    def __exit__(self, *_: object) -> None:
        self.close()


def _visual_model(arm: Arm) -> tuple[pin.Model, pin.GeometryModel, tuple[str, ...]]:
    """The arm's model with its visual geometry; visuals whose mesh is missing are left out."""
    description = read_description(arm.urdf_path)
    resolved = {m.uri: m.path for m in description.meshes}
    tree = ET.parse(arm.urdf_path)
    missing = []
    for link in tree.getroot().iter("link"):
        for visual in list(link.iter("visual")):
            mesh = visual.find("geometry/mesh")
            if mesh is None:
                continue
            path = resolved.get(mesh.get("filename", ""))
            if path is None:
                missing.append(f"{link.get('name')}: {mesh.get('filename')}")
                link.remove(visual)
            else:
                mesh.set("filename", str(path))
    with tempfile.TemporaryDirectory() as folder:
        copy = Path(folder) / arm.urdf_path.name
        tree.write(copy)
        model = pin.buildModelFromUrdf(str(copy))
        geometry = pin.buildGeomFromUrdf(model, str(copy), pin.GeometryType.VISUAL)
    if arm.locked is not None:
        ids, reference = arm.locked
        model, geometry = pin.buildReducedModel(model, geometry, list(ids), reference)
    return model, geometry, tuple(missing)


def plan_motion_of(sample: PlanSample) -> Motion:
    """The :class:`Motion` of a :class:`~passive_arm.trajectory.PlanSample`."""
    return Motion(t=sample.t, q=sample.joints.q, cp=sample.flat[:, 0])


def tracking_motion_of(result: TrackingResult) -> Motion:
    """The :class:`Motion` of a :class:`~passive_arm.simulation.TrackingResult`."""
    return Motion(t=result.t, q=result.q, cp=result.cp, cp_reference=result.cp_reference)
