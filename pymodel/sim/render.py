"""Off-screen rendering of a scene with MuJoCo's classic OpenGL renderer (EGL / llvmpipe on the CPU).

Two passes, each only when asked for:
- colour: the RGB image (every step: it feeds the event emulator);
- labels: ONE render with MuJoCo's segmentation colouring, from which both the depth buffer and
  the prey mask are read (cheaper than separate depth and segmentation passes).
Shadows, MSAA and reflections are off (see toolchain notes); set ``LP_NUM_THREADS=0`` before
the first GL call to keep llvmpipe in the calling thread (one core).

Depth: MuJoCo 4 renders reverse-Z; we linearise it to metric z-depth along the optical axis
(metres; pixels that see the sky get the far-plane distance ``far_m``).
"""

from __future__ import annotations

import math
import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
os.environ.setdefault("LP_NUM_THREADS", "0")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from pymodel.sim.kinematics import matrix_to_quat  # noqa: E402
from pymodel.sim.obstacles import Obstacles  # noqa: E402
from pymodel.sim.scenes import PREY_PALETTES, SceneInfo  # noqa: E402


class SceneRenderer:
    """One compiled scene, its MjData and a GL context; places the drones and renders the camera."""

    def __init__(self, info: SceneInfo, width: int, height: int):
        self.info, self.width, self.height = info, width, height
        self.model = mujoco.MjModel.from_xml_string(info.xml, info.assets)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._gl = mujoco.GLContext(width, height)
        self._gl.make_current()
        self._ctx = mujoco.MjrContext(m, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._ctx)
        self._ctx.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR
        self._scene = mujoco.MjvScene(m, maxgeom=m.ngeom + 64)
        self._opt = mujoco.MjvOption()
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._cam.fixedcamid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, "front")
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        self._scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = True
        self.extent = float(m.stat.extent)
        self.near_m = float(m.vis.map.znear) * self.extent
        self.far_m = float(m.vis.map.zfar) * self.extent

        def jadr(name: str) -> int:
            return int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)])

        self._prey_q = jadr("prey_root")
        self._pred_q = jadr("predator_root")
        self._rotor_q = [jadr(f"rotor{i}") for i in range(4)]
        prey_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "prey")
        self._predator_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "predator")
        root = m.body_rootid[m.geom_bodyid]
        self.prey_geoms = np.flatnonzero(root == prey_body)
        self._prey_geom_set = frozenset(int(g) for g in self.prey_geoms)
        self._prey_segids: np.ndarray | None = None
        self._rgb_buf = np.empty((height, width, 3), np.uint8)
        self._depth_buf = np.empty((height, width), np.float32)

    # --- appearance (model fields read at render time: no recompilation) -------------------
    def set_lighting(self, sun_azimuth_deg: float, sun_elevation_deg: float, sun_intensity: float,
                     ambient: float) -> None:
        """Point the "sun" light (it shines FROM azimuth/elevation) and set the ambient level."""
        m = self.model
        sun = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_LIGHT, "sun")
        az, el = math.radians(sun_azimuth_deg), math.radians(sun_elevation_deg)
        m.light_dir[sun] = -np.array([math.cos(az) * math.cos(el), math.sin(az) * math.cos(el), math.sin(el)])
        m.light_diffuse[sun] = sun_intensity
        m.vis.headlight.ambient[:] = ambient

    def set_prey_palette(self, palette: int) -> None:
        """Recolour the prey's frame and props with one of ``PREY_PALETTES``."""
        m = self.model
        body, prop = PREY_PALETTES[palette]
        for g in self.prey_geoms:
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, int(g)) or ""
            if name.startswith(("prey_hull", "prey_canopy", "prey_arm")):
                m.geom_rgba[g, :3] = body
            elif name.startswith("prey_prop"):
                m.geom_rgba[g, :3] = prop

    # --- placement ------------------------------------------------------------------------
    def set_poses(self, pred_pos: np.ndarray, pred_r: np.ndarray, prey_pos: np.ndarray,
                  prey_r: np.ndarray, rotor_angles: np.ndarray) -> None:
        q = self.data.qpos
        q[self._pred_q:self._pred_q + 3] = pred_pos
        q[self._pred_q + 3:self._pred_q + 7] = matrix_to_quat(pred_r)
        q[self._prey_q:self._prey_q + 3] = prey_pos
        q[self._prey_q + 3:self._prey_q + 7] = matrix_to_quat(prey_r)
        for a, adr in zip(rotor_angles, self._rotor_q, strict=True):
            q[adr] = a
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_camlight(self.model, self.data)

    def camera_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """World position and rotation (columns: camera x right, y up, z backwards) of the camera."""
        return self.data.cam_xpos[self._cam.fixedcamid].copy(), self.data.cam_xmat[self._cam.fixedcamid].reshape(3, 3).copy()

    # --- geometry queries -----------------------------------------------------------------
    def static_boxes(self, min_top_m: float) -> Obstacles:
        """World axis-aligned bounding boxes of the scene's static geoms (all but planes) whose top
        is above ``min_top_m``: lane markings, rocks and logs under the flight floor are left out."""
        m, d = self.model, self.data
        mujoco.mj_kinematics(m, d)
        g = np.flatnonzero((m.geom_bodyid == 0) & (m.geom_type != mujoco.mjtGeom.mjGEOM_PLANE))
        rot = d.geom_xmat[g].reshape(-1, 3, 3)
        centre = d.geom_xpos[g] + np.einsum("nij,nj->ni", rot, m.geom_aabb[g, :3])
        half = np.einsum("nij,nj->ni", np.abs(rot), m.geom_aabb[g, 3:])
        keep = centre[:, 2] + half[:, 2] > min_top_m
        return Obstacles(centre[keep] - half[keep], centre[keep] + half[keep])

    def prey_occluded(self, eye: np.ndarray) -> bool:
        """Whether some geom other than the prey's (and the predator's own) lies on the sight line
        from ``eye`` to the prey's centre. Exact geometry (MuJoCo's ray cast), poses as last set."""
        target = self.data.qpos[self._prey_q:self._prey_q + 3]
        geom = np.full(1, -1, np.int32)
        x = mujoco.mj_ray(self.model, self.data, np.asarray(eye, float), target - eye, None, True,
                          self._predator_body, geom)
        return bool(0.0 <= x < 1.0 and geom[0] not in self._prey_geom_set)

    # --- rendering ------------------------------------------------------------------------
    def _update(self) -> None:
        self._gl.make_current()
        mujoco.mjv_updateScene(self.model, self.data, self._opt, None, self._cam,
                               mujoco.mjtCatBit.mjCAT_ALL, self._scene)

    def render_rgb(self) -> np.ndarray:
        """The colour image, (H, W, 3) uint8, row 0 at the top."""
        self._update()
        mujoco.mjr_render(self._rect, self._scene, self._ctx)
        mujoco.mjr_readPixels(self._rgb_buf, None, self._rect, self._ctx)
        return self._rgb_buf[::-1].copy()

    def render_labels(self, want_depth: bool = True) -> tuple[np.ndarray | None, np.ndarray]:
        """(depth_m (H, W) float32 or None, prey_mask (H, W) bool) from one segmentation render."""
        self._update()
        flags = self._scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = True
        flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = True
        try:
            mujoco.mjr_render(self._rect, self._scene, self._ctx)
            mujoco.mjr_readPixels(self._rgb_buf, self._depth_buf if want_depth else None, self._rect, self._ctx)
        finally:
            flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = False
            flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = False
        seg = self._rgb_buf[::-1]
        segid = seg[..., 0].astype(np.int32) | (seg[..., 1].astype(np.int32) << 8) | (seg[..., 2].astype(np.int32) << 16)
        mask = np.isin(segid, self._prey_segids_plus_one())
        depth = self._linear_depth(self._depth_buf[::-1]) if want_depth else None
        return depth, mask

    def _prey_segids_plus_one(self) -> np.ndarray:
        """Segmentation colours (segid + 1) of the prey's geoms in the current scene list."""
        sc = self._scene
        n = sc.ngeom
        if self._prey_segids is None or self._prey_segids[0] != n:
            prey = set(int(g) for g in self.prey_geoms)
            ids = [sc.geoms[i].segid + 1 for i in range(n)
                   if sc.geoms[i].objtype == mujoco.mjtObj.mjOBJ_GEOM and sc.geoms[i].objid in prey]
            self._prey_segids = np.array([n, *ids], np.int32)
        return self._prey_segids[1:]

    def _linear_depth(self, z: np.ndarray) -> np.ndarray:
        """Reverse-Z window depth -> metric depth (the inverse of MuJoCo's projection, in float64)."""
        zf, zn = np.float32(self.far_m), np.float32(self.near_m)
        c = -(zf + zn) / (zf - zn)
        d = -(np.float32(2) * zf * zn) / (zf - zn)
        c = np.float32(-0.5) * c - np.float32(0.5)
        d = np.float32(-0.5) * d
        out = (d / (z.astype(np.float64) + c)).astype(np.float32)
        np.minimum(out, np.float32(self.far_m), out=out)
        return out

    def close(self) -> None:
        if self._gl is not None:
            # free the GL objects with THIS context current: another renderer's context may be
            # current now, and MjrContext.free() deletes by id in whatever context is current
            self._gl.make_current()
            self._ctx.free()
            self._gl.free()
            self._gl = None

    def __del__(self):  # pragma: no cover - best-effort GL clean-up
        try:
            self.close()
        except Exception:
            pass
