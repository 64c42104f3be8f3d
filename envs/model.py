"""The slider's MjModel, built from its MJCF: one mass, or N independent masses in one model.

Both builds start from the same file, so every mass has the same physics. The N-mass model
attaches N copies of the ``mass`` body (with its joints, actuators and limit sensors) under
the prefixes ``mass0/`` ... ``mass{N-1}/``; contacts are disabled in the MJCF, so the masses
never interact and each one follows exactly the trajectory it would follow alone.
``velocity_response`` measures, on the one-mass model, how the servo turns commands into motion.
"""

from __future__ import annotations

import dataclasses
import functools
import pathlib

import mujoco
import numpy as np

from ifc_bench.assets import asset_path

from .checks import check_count

__all__ = ["BODY", "JOINTS", "ACTUATORS", "POSITION_SENSORS", "MassIndex", "load_spec",
           "build_model", "build_multi_model", "multi_prefix", "velocity_response"]

BODY = "mass"
"""Name of the moving body (and of its geom) in the MJCF."""
JOINTS = ("slide_x", "slide_y")
"""Slide joints, in observation order."""
ACTUATORS = ("vel_x", "vel_y")
"""Velocity actuators, in action order, one per joint."""
POSITION_SENSORS = ("pos_x", "pos_y")
"""jointpos sensors, one per joint, whose history keeps the position at every substep."""

_PROBE = 1.0e9  # history probe values, far from any sensor reading


def multi_prefix(i: int) -> str:
    """Name prefix of mass ``i`` in an N-mass model."""
    return f"mass{i}/"


def _resolve(xml_file) -> pathlib.Path:
    """The MJCF path (default: the shipped slider.xml), which must exist."""
    path = asset_path() if xml_file is None else pathlib.Path(xml_file)
    if not path.is_file():
        raise FileNotFoundError(f"xml_file: no MJCF file at {str(path)!r}")
    return path.resolve()


def load_spec(xml_file=None, frame_skip: int = 10) -> mujoco.MjSpec:
    """Parse the MJCF; give each joint a position sensor whose history holds one control step.

    The sensors' ring buffers get ``nsample = frame_skip`` slots, so that after
    ``mj_step(..., nstep=frame_skip)`` they hold the position at each physics substep (the
    one that substep's constraints were built from). Sensors missing from the file are added.
    """
    path = _resolve(xml_file)
    frame_skip = check_count(frame_skip, "frame_skip")
    spec = mujoco.MjSpec.from_file(str(path))
    for joint, name in zip(JOINTS, POSITION_SENSORS):
        sensor = spec.sensor(name)
        if sensor is None:
            sensor = spec.add_sensor(name=name, type=mujoco.mjtSensor.mjSENS_JOINTPOS,
                                     objtype=mujoco.mjtObj.mjOBJ_JOINT, objname=joint)
        if sensor.type != mujoco.mjtSensor.mjSENS_JOINTPOS or sensor.objname != joint:
            raise ValueError(f"xml_file: sensor {name!r} in {path} must be a jointpos "
                             f"sensor on joint {joint!r}, got {sensor.type.name} on "
                             f"{sensor.objname!r}")
        sensor.nsample = frame_skip
        sensor.delay = 0.0
        sensor.interval = [0.0, 0.0]
    return spec


@dataclasses.dataclass(frozen=True)
class MassIndex:
    """Where each of the N masses' quantities live in a compiled slider model."""

    qpos: np.ndarray
    """qpos addresses of (slide_x, slide_y), int (N, 2)."""
    dof: np.ndarray
    """dof (qvel) addresses of (slide_x, slide_y), int (N, 2)."""
    ctrl: np.ndarray
    """ctrl indices of (vel_x, vel_y), int (N, 2)."""
    geom: np.ndarray
    """Id of each mass's geom, int (N,)."""
    position_history: np.ndarray
    """Indices into ``data.history`` of the position sensors' samples, int (N, 2, frame_skip)."""
    range_low: np.ndarray
    """Lower ends of the joint ranges, (N, 2, 1)."""
    range_high: np.ndarray
    """Upper ends of the joint ranges, (N, 2, 1)."""
    margin: np.ndarray
    """Joint limit margins, (N, 2, 1): a limit is instantiated closer than this to its end."""

    @property
    def n_masses(self) -> int:
        """N, the number of masses."""
        return self.qpos.shape[0]

    @property
    def packed(self) -> bool:
        """True when qpos, qvel and ctrl are exactly [x0, y0, x1, y1, ...] (reshape to (N, 2))."""
        packed = np.arange(2 * self.n_masses).reshape(-1, 2)
        return (np.array_equal(self.qpos, packed) and np.array_equal(self.dof, packed)
                and np.array_equal(self.ctrl, packed))

    @classmethod
    def from_model(cls, model: mujoco.MjModel, prefixes) -> "MassIndex":
        """Look up and check the masses named ``prefix + 'slide_x'`` etc. for each prefix."""
        qpos, dof, ctrl, geom, sensors, joints = [], [], [], [], [], []
        for prefix in prefixes:
            body = _element(model, mujoco.mjtObj.mjOBJ_BODY, prefix + BODY)
            geom.append(_element(model, mujoco.mjtObj.mjOBJ_GEOM, prefix + BODY))
            row_q, row_d, row_c, row_s, row_j = [], [], [], [], []
            for joint, actuator, sensor in zip(JOINTS, ACTUATORS, POSITION_SENSORS):
                j = _element(model, mujoco.mjtObj.mjOBJ_JOINT, prefix + joint)
                a = _element(model, mujoco.mjtObj.mjOBJ_ACTUATOR, prefix + actuator)
                s = _element(model, mujoco.mjtObj.mjOBJ_SENSOR, prefix + sensor)
                _check_joint(model, j, body, prefix + joint)
                _check_actuator(model, a, j, prefix + actuator)
                if model.sensor_objid[s] != j or model.sensor_history[s, 0] < 1:
                    raise ValueError(f"sensor {prefix + sensor!r}: expected a jointpos "
                                     f"sensor with a history buffer on joint {prefix + joint!r}")
                row_j.append(j)
                row_q.append(model.jnt_qposadr[j])
                row_d.append(model.jnt_dofadr[j])
                row_c.append(a)
                row_s.append(s)
            qpos.append(row_q)
            dof.append(row_d)
            ctrl.append(row_c)
            sensors.append(row_s)
            joints.append(row_j)
        sensors, joints = np.asarray(sensors, dtype=int), np.asarray(joints, dtype=int)
        as_int = functools.partial(np.asarray, dtype=int)
        return cls(qpos=as_int(qpos), dof=as_int(dof), ctrl=as_int(ctrl), geom=as_int(geom),
                   position_history=_history_index(model, sensors),
                   range_low=model.jnt_range[joints, 0][..., None],
                   range_high=model.jnt_range[joints, 1][..., None],
                   margin=model.jnt_margin[joints][..., None])

    def limit_active(self, data: mujoco.MjData) -> np.ndarray:
        """Whether each joint's limit was active in any substep of the last control step, (N, 2).

        MuJoCo instantiates a joint limit when the distance to an end of the range is below
        the joint's margin: ``q − lo < margin`` or ``hi − q < margin``. The comparisons are
        written the same way, so they decide exactly as MuJoCo does.
        """
        q = data.history[self.position_history]
        return (((q - self.range_low) < self.margin)
                | ((self.range_high - q) < self.margin)).any(axis=-1)


def _element(model, objtype, name) -> int:
    """Id of a named model element, else a ValueError listing the names the slider needs."""
    i = mujoco.mj_name2id(model, objtype, name)
    if i < 0:
        kind = objtype.name.removeprefix("mjOBJ_").lower()
        raise ValueError(f"model: expected a {kind} named {name!r}; the slider MJCF must name "
                         f"its body {BODY!r}, joints {JOINTS}, actuators {ACTUATORS}")
    return i


def _check_joint(model, j, body, name):
    """A limited slide joint of the mass body, else ValueError."""
    if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_SLIDE or model.jnt_bodyid[j] != body:
        raise ValueError(f"joint {name!r}: expected a slide joint of body {BODY!r}")
    if not model.jnt_limited[j]:
        raise ValueError(f"joint {name!r}: expected a limited joint (range = the state space)")


def _check_actuator(model, a, j, name):
    """An actuator with a ctrlrange on joint j, else ValueError."""
    if (model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT
            or model.actuator_trnid[a, 0] != j):
        raise ValueError(f"actuator {name!r}: expected it to drive joint {model.joint(j).name!r}")
    if not model.actuator_ctrllimited[a]:
        raise ValueError(f"actuator {name!r}: expected ctrllimited with a ctrlrange "
                         f"(the action space)")


def _history_index(model, sensors) -> np.ndarray:
    """Locate every sample slot of the given sensors in ``data.history``: (..., nsample).

    MuJoCo does not document the buffer layout, so it is found by writing distinct values
    with ``mj_initSensorHistory`` into a scratch MjData and reading where they landed.
    """
    nsample = model.sensor_history[sensors, 0]
    if np.any(nsample != nsample.flat[0]) or np.any(model.sensor_dim[sensors] != 1):
        raise ValueError("limit sensors: expected scalar sensors with equal history lengths")
    nsample = int(nsample.flat[0])
    data = mujoco.MjData(model)
    flat = sensors.reshape(-1)
    for k, s in enumerate(flat):
        values = _PROBE + k * nsample + np.arange(nsample, dtype=float)
        mujoco.mj_initSensorHistory(model, data, int(s), None, values.reshape(nsample, 1), 0.0)
    where = np.flatnonzero(data.history >= _PROBE)
    slot = np.full(flat.size * nsample, -1)
    slot[(data.history[where] - _PROBE).astype(int)] = where
    if where.size != slot.size or np.any(slot < 0):
        raise RuntimeError("limit sensors: could not locate the history samples in "
                           "mjData.history (has MuJoCo's buffer layout changed?)")
    return slot.reshape(*sensors.shape, nsample)


def build_model(xml_file=None, frame_skip: int = 10) -> tuple[mujoco.MjModel, MassIndex]:
    """Compile the one-mass slider model and index its mass (names as in the MJCF)."""
    model = load_spec(xml_file, frame_skip).compile()
    return model, MassIndex.from_model(model, [""])


def _mass_template(xml_file, frame_skip) -> mujoco.MjSpec:
    """The MJCF reduced to the mass body and what it references (for attaching N copies)."""
    spec = load_spec(xml_file, frame_skip)
    world = spec.worldbody
    for element in [*world.geoms, *world.cameras, *world.lights, *world.sites]:
        spec.delete(element)
    for body in list(world.bodies):
        if body.name != BODY:
            spec.delete(body)
    geoms = spec.body(BODY).find_all(mujoco.mjtObj.mjOBJ_GEOM)
    materials = {g.material for g in geoms} - {""}
    meshes = {g.meshname for g in geoms} - {""}
    for material in list(spec.materials):
        if material.name not in materials:
            spec.delete(material)
    textures = {t for material in spec.materials for t in material.textures} - {""}
    for texture in list(spec.textures):
        if texture.name not in textures:
            spec.delete(texture)
    for mesh in list(spec.meshes):
        if mesh.name not in meshes:
            spec.delete(mesh)
    return spec


@functools.lru_cache(maxsize=8)
def _compiled_multi(n, path, mtime_ns, frame_skip):
    """The n-mass model and index for one MJCF file version (cached by build_multi_model)."""
    spec = load_spec(path, frame_skip)
    spec.delete(spec.body(BODY))
    template = _mass_template(path, frame_skip)
    for i in range(n):
        spec.worldbody.add_frame().attach_body(template.copy().body(BODY), multi_prefix(i), "")
    model = spec.compile()
    index = MassIndex.from_model(model, [multi_prefix(i) for i in range(n)])
    if not index.packed:
        raise RuntimeError("multi-mass model: expected qpos/qvel/ctrl packed as (N, 2)")
    return model, index


def build_multi_model(n: int, xml_file=None, frame_skip: int = 10
                      ) -> tuple[mujoco.MjModel, MassIndex]:
    """Compile (or fetch from a small cache) the model with ``n`` independent masses.

    Returns the model and its index; qpos, qvel and ctrl are packed as (n, 2). The cached
    model is shared: copy it (``copy.copy(model)``) before changing any of its fields.
    """
    n = check_count(n, "n", expected="an int >= 1 masses")
    path = _resolve(xml_file)
    return _compiled_multi(n, str(path), path.stat().st_mtime_ns,
                           check_count(frame_skip, "frame_skip"))


@functools.lru_cache(maxsize=4)
def velocity_response(frame_skip=10, max_taps=20, tol=1e-10):
    """Taps h_k of the slider's velocity response: realized velocity Σ_k h_k u_{t−k}.

    Measured on the MuJoCo model from an impulse: a unit command for one control step from
    rest, then zero, away from the walls. The servo is linear, so the taps describe every
    command sequence; they stop once the rest of the response is below ``tol``.
    """
    model, index = build_model(frame_skip=frame_skip)
    data = mujoco.MjData(model)
    axis = index.qpos[0, 0]
    data.qpos[index.qpos[0]] = 0.5
    mujoco.mj_forward(model, data)
    dt = model.opt.timestep * frame_skip
    taps = []
    for t in range(max_taps):
        data.ctrl[index.ctrl[0]] = (1.0 if t == 0 else 0.0, 0.0)
        before = data.qpos[axis]
        mujoco.mj_step(model, data, nstep=frame_skip)
        taps.append((data.qpos[axis] - before) / dt)
        if t > 0 and abs(1.0 - sum(taps)) < tol:
            break
    return tuple(taps)
