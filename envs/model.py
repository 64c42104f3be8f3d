"""A body's MjModel, built from its MJCF: one body, or N independent copies in one model.

Both builds start from the same file, so every copy has the same physics. The N-body model
attaches N copies of the root body (``mass`` for the slider, ``upper_arm`` for the arm; with
their joints, actuators and limit sensors) under the prefixes ``mass0/`` ... ``mass{N-1}/``;
contacts are disabled in the MJCF, so the copies never interact and each one follows exactly
the trajectory it would follow alone. Which body is a ``envs.bodies.BodySpec`` (default the
slider). ``velocity_response`` measures, on the one-body model, how the servo turns commands
into motion.
"""

from __future__ import annotations

import dataclasses
import functools
import pathlib

import mujoco
import numpy as np

from ifc_bench.assets import asset_path

from .bodies import SLIDER, body_spec
from .checks import check_count

__all__ = ["BODY", "JOINTS", "ACTUATORS", "POSITION_SENSORS", "MassIndex", "load_spec",
           "build_model", "build_multi_model", "multi_prefix", "velocity_response"]

BODY = SLIDER.root
"""Name of the slider's moving body (and of its geom) in the MJCF."""
JOINTS = SLIDER.joints
"""The slider's slide joints, in observation order."""
ACTUATORS = SLIDER.actuators
"""The slider's velocity actuators, in action order, one per joint."""
POSITION_SENSORS = SLIDER.sensors
"""The slider's jointpos sensors, one per joint."""
_JOINT_TYPES = {"slide": mujoco.mjtJoint.mjJNT_SLIDE, "hinge": mujoco.mjtJoint.mjJNT_HINGE}

_PROBE = 1.0e9  # history probe values, far from any sensor reading


def multi_prefix(i: int) -> str:
    """Name prefix of mass ``i`` in an N-mass model."""
    return f"mass{i}/"


def _resolve(xml_file, body=SLIDER) -> pathlib.Path:
    """The MJCF path (default: the body's shipped asset), which must exist."""
    path = asset_path(body.asset) if xml_file is None else pathlib.Path(xml_file)
    if not path.is_file():
        raise FileNotFoundError(f"xml_file: no MJCF file at {str(path)!r}")
    return path.resolve()


def load_spec(xml_file=None, frame_skip: int = 10, body=SLIDER) -> mujoco.MjSpec:
    """Parse the MJCF; give each joint a position sensor whose history holds one control step.

    The sensors' ring buffers get ``nsample = frame_skip`` slots, so that after
    ``mj_step(..., nstep=frame_skip)`` they hold the position at each physics substep (the
    one that substep's constraints were built from). Sensors missing from the file are added.
    """
    body = body_spec(body)
    path = _resolve(xml_file, body)
    frame_skip = check_count(frame_skip, "frame_skip")
    spec = mujoco.MjSpec.from_file(str(path))
    for joint, name in zip(body.joints, body.sensors):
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
    """Where each of the N bodies' quantities live in a compiled model (J joints each)."""

    qpos: np.ndarray
    """qpos addresses of the joints (slide_x, slide_y for the slider), int (N, J)."""
    dof: np.ndarray
    """dof (qvel) addresses of the joints, int (N, J)."""
    ctrl: np.ndarray
    """ctrl indices of the actuators (vel_x, vel_y), int (N, J)."""
    geom: np.ndarray
    """Id of each body's root geom (named as the root body), int (N,)."""
    position_history: np.ndarray
    """Indices into ``data.history`` of the position sensors' samples, int (N, J, frame_skip)."""
    range_low: np.ndarray
    """Lower ends of the joint ranges, (N, J, 1)."""
    range_high: np.ndarray
    """Upper ends of the joint ranges, (N, J, 1)."""
    margin: np.ndarray
    """Joint limit margins, (N, J, 1): a limit is instantiated closer than this to its end."""

    @property
    def n_masses(self) -> int:
        """N, the number of masses."""
        return self.qpos.shape[0]

    @property
    def packed(self) -> bool:
        """True when qpos, qvel and ctrl are exactly [x0, y0, x1, y1, ...] (reshape to (N, J))."""
        packed = np.arange(self.qpos.size).reshape(self.qpos.shape)
        return (np.array_equal(self.qpos, packed) and np.array_equal(self.dof, packed)
                and np.array_equal(self.ctrl, packed))

    @classmethod
    def from_model(cls, model: mujoco.MjModel, prefixes, body=SLIDER) -> "MassIndex":
        """Look up and check the bodies named ``prefix + 'slide_x'`` etc. for each prefix."""
        spec = body_spec(body)
        qpos, dof, ctrl, geom, sensors, joints = [], [], [], [], [], []
        for prefix in prefixes:
            root = _element(model, mujoco.mjtObj.mjOBJ_BODY, prefix + spec.root, spec)
            geom.append(_element(model, mujoco.mjtObj.mjOBJ_GEOM, prefix + spec.root, spec))
            row_q, row_d, row_c, row_s, row_j = [], [], [], [], []
            for joint, actuator, sensor in zip(spec.joints, spec.actuators, spec.sensors):
                j = _element(model, mujoco.mjtObj.mjOBJ_JOINT, prefix + joint, spec)
                a = _element(model, mujoco.mjtObj.mjOBJ_ACTUATOR, prefix + actuator, spec)
                s = _element(model, mujoco.mjtObj.mjOBJ_SENSOR, prefix + sensor, spec)
                _check_joint(model, j, root, prefix + joint, spec)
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
        """Whether each joint's limit was active in any substep of the last control step, (N, J).

        MuJoCo instantiates a joint limit when the distance to an end of the range is below
        the joint's margin: ``q − lo < margin`` or ``hi − q < margin``. The comparisons are
        written the same way, so they decide exactly as MuJoCo does.
        """
        q = data.history[self.position_history]
        return (((q - self.range_low) < self.margin)
                | ((self.range_high - q) < self.margin)).any(axis=-1)


def _element(model, objtype, name, spec=SLIDER) -> int:
    """Id of a named model element, else a ValueError listing the names the body needs."""
    i = mujoco.mj_name2id(model, objtype, name)
    if i < 0:
        kind = objtype.name.removeprefix("mjOBJ_").lower()
        raise ValueError(f"model: expected a {kind} named {name!r}; the {spec.name} MJCF must "
                         f"name its body {spec.root!r}, joints {spec.joints}, actuators "
                         f"{spec.actuators}")
    return i


def _check_joint(model, j, root, name, spec=SLIDER):
    """A limited joint of the spec's type in the root body's subtree, else ValueError."""
    if (model.jnt_type[j] != _JOINT_TYPES[spec.joint_type]
            or model.body_rootid[model.jnt_bodyid[j]] != model.body_rootid[root]):
        raise ValueError(f"joint {name!r}: expected a {spec.joint_type} joint of body "
                         f"{spec.root!r}")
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


def build_model(xml_file=None, frame_skip: int = 10, body=SLIDER
                ) -> tuple[mujoco.MjModel, MassIndex]:
    """Compile the one-body model (default the slider) and index it (names as in the MJCF)."""
    body = body_spec(body)
    model = load_spec(xml_file, frame_skip, body).compile()
    return model, MassIndex.from_model(model, [""], body)


def _mass_template(xml_file, frame_skip, spec_of) -> mujoco.MjSpec:
    """The MJCF reduced to the root body and what it references (for attaching N copies)."""
    spec = load_spec(xml_file, frame_skip, spec_of)
    world = spec.worldbody
    for element in [*world.geoms, *world.cameras, *world.lights, *world.sites]:
        spec.delete(element)
    for body in list(world.bodies):
        if body.name != spec_of.root:
            spec.delete(body)
    geoms = spec.body(spec_of.root).find_all(mujoco.mjtObj.mjOBJ_GEOM)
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
def _compiled_multi(n, path, mtime_ns, frame_skip, body):
    """The n-body model and index for one MJCF file version (cached by build_multi_model)."""
    spec = load_spec(path, frame_skip, body)
    spec.delete(spec.body(body.root))
    template = _mass_template(path, frame_skip, body)
    for i in range(n):
        spec.worldbody.add_frame().attach_body(template.copy().body(body.root),
                                               multi_prefix(i), "")
    model = spec.compile()
    index = MassIndex.from_model(model, [multi_prefix(i) for i in range(n)], body)
    if not index.packed:
        raise RuntimeError(f"multi-body model: expected qpos/qvel/ctrl packed as "
                           f"(N, {body.n_joints})")
    return model, index


def build_multi_model(n: int, xml_file=None, frame_skip: int = 10, body=SLIDER
                      ) -> tuple[mujoco.MjModel, MassIndex]:
    """Compile (or fetch from a small cache) the model with ``n`` independent bodies.

    Returns the model and its index; qpos, qvel and ctrl are packed as (n, J). The cached
    model is shared: copy it (``copy.copy(model)``) before changing any of its fields.
    """
    n = check_count(n, "n", expected="an int >= 1 masses")
    body = body_spec(body)
    path = _resolve(xml_file, body)
    return _compiled_multi(n, str(path), path.stat().st_mtime_ns,
                           check_count(frame_skip, "frame_skip"), body)


@functools.lru_cache(maxsize=4)
def velocity_response(frame_skip=10, max_taps=20, tol=1e-10, body=SLIDER):
    """Taps h_k of a body's velocity response: realized velocity Σ_k h_k u_{t−k}.

    Measured on the MuJoCo model from an impulse of the first joint's servo: a unit command
    for one control step from rest, then zero, at the middle of the joint ranges. The slider's
    servo is linear, so its taps describe every command sequence; the arm's joint inertia
    changes a little with its pose (``assets/arm.xml``), so its taps are those of the
    mid-range pose. They stop once the rest of the response is below ``tol``.
    """
    body = body_spec(body)
    model, index = build_model(frame_skip=frame_skip, body=body)
    data = mujoco.MjData(model)
    axis = index.qpos[0, 0]
    data.qpos[index.qpos[0]] = (index.range_low[0, :, 0] + index.range_high[0, :, 0]) / 2
    mujoco.mj_forward(model, data)
    dt = model.opt.timestep * frame_skip
    taps = []
    impulse = np.zeros(body.n_joints)
    for t in range(max_taps):
        impulse[0] = 1.0 if t == 0 else 0.0
        data.ctrl[index.ctrl[0]] = impulse
        before = data.qpos[axis]
        mujoco.mj_step(model, data, nstep=frame_skip)
        taps.append((data.qpos[axis] - before) / dt)
        if t > 0 and abs(1.0 - sum(taps)) < tol:
            break
    return tuple(taps)
