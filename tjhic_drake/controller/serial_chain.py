"""The arm as a serial chain of one-dof joints, for the compiled kinematics and gravity
of the FKM and the ATJCM (kernels.serial_chain_kinematics).

Drake's MultibodyPlant answers X_WE(q), J_e(q) and g(q) for any tree, but each call
from a Python LeafSystem costs its binding and a Context to pose; per control tick the
FKM and the ATJCM paid about a sixth of the controller's time for them
(docs/performance.md). The arms here are serial chains, so the same quantities are a
short loop over the joints. :func:`serial_chain` reads that loop's constants from the
plant itself, once, at construction: each joint's fixed frames and axis, and each
link's mass and centre of mass from the controller's model Context (so a model with
scaled masses keeps them), with every body welded to a link lumped into it.

It handles a chain from the world (or a body welded to it) to the end-effector's body
whose every moving joint is a RevoluteJoint or a PrismaticJoint and lies on that path,
every body of the plant either welded to the world or to a link of the chain. For any
other tree it returns None with the reason, and the modules keep Drake's calls
(tests/test_serial_chain.py checks both paths, and the chain against Drake on every
shipped arm).
"""

import dataclasses as dc
import typing

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex, Frame, PrismaticJoint, RevoluteJoint, WeldJoint

from tjhic_drake import kernels


@dc.dataclass
class SerialChain:
    """The constants of kernels.serial_chain_kinematics for one arm model (module
    docstring); :meth:`compute` evaluates it."""

    position_index: np.ndarray      # (n,) int: q index of the chain's joint i
    velocity_index: np.ndarray      # (n,) int: q̇ index (the Jacobian's column)
    prismatic: np.ndarray           # (n,) bool
    X_LF: np.ndarray                # (n, 4, 4): link i−1 (W for i = 0) to joint i's F
    axis_F: np.ndarray              # (n, 3): joint i's unit axis in F
    X_ML: np.ndarray                # (n, 4, 4): joint i's M to link i
    X_LE: np.ndarray                # (4, 4): the last link to E
    mass: np.ndarray                # (n,) kg, link i with what is welded to it
    com_L: np.ndarray               # (n, 3) m, its centre of mass in link i's frame
    gravity: np.ndarray             # (3,) m/s², the plant's gravity field

    def compute(self, q, v, X, J_aug, Xdot, tau_g) -> None:
        """X (12), the rows [J_v; J_ω] of J_aug, Ẋ = J_e q̇ and τ_g (n), in place."""
        kernels.serial_chain_kinematics(
            q, v, self.position_index, self.velocity_index, self.prismatic, self.X_LF,
            self.axis_F, self.X_ML, self.X_LE, self.mass, self.com_L, self.gravity, X,
            J_aug, Xdot, tau_g)


def serial_chain(plant: MultibodyPlant, context, end_effector_frame: Frame
                 ) -> typing.Tuple[typing.Optional[SerialChain], str]:
    """(the chain, "") for ``plant`` (finalized) with the mass parameters of
    ``context``, to ``end_effector_frame``; (None, why) when the tree is not one the
    kernel handles (module docstring)."""
    world = plant.world_body().index()
    inboard = {}
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        inboard[joint.child_body().index()] = joint

    def fixed_to(body_index) -> typing.Tuple[typing.Any, RigidTransform]:
        """(the moving joint whose child the body is welded to, or None for the world;
        X_CB, C that joint's child body)."""
        X = RigidTransform()
        while body_index != world:
            joint = inboard.get(body_index)
            if joint is None:
                raise _Unsupported(f"body {plant.get_body(body_index).name()} has no "
                                   "inboard joint (a floating body)")
            if joint.num_velocities() != 0:
                return joint, X
            if not isinstance(joint, WeldJoint):
                raise _Unsupported(f"joint {joint.name()} is a {type(joint).__name__} "
                                   "with no degrees of freedom")
            X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
            X_CM = joint.frame_on_child().GetFixedPoseInBodyFrame()
            # the weld's own X_FM: WeldFrames(A, B, X_AB) (the arm's base_pose, the
            # pad's mount_offset) puts X_AB there, not in its frames
            X = X_PF @ joint.X_FM() @ X_CM.inverse() @ X
            body_index = joint.parent_body().index()
        return None, X

    try:
        chain = []
        body = end_effector_frame.body().index()
        joint, X_LE = fixed_to(body)
        X_LE = X_LE @ end_effector_frame.GetFixedPoseInBodyFrame()
        while joint is not None:
            if not isinstance(joint, (RevoluteJoint, PrismaticJoint)):
                raise _Unsupported(f"joint {joint.name()} is a {type(joint).__name__}")
            chain.append(joint)
            joint, _ = fixed_to(joint.parent_body().index())
        chain.reverse()
        n = plant.num_velocities()
        if len(chain) != n:
            raise _Unsupported(f"{n - len(chain)} of the plant's {n} joints are not on "
                               f"the path from the world to {end_effector_frame.name()}")
        links = {j.child_body().index(): i for i, j in enumerate(chain)}
        X_LF, X_ML = np.empty((n, 4, 4)), np.empty((n, 4, 4))
        axis = np.empty((n, 3))
        for i, joint in enumerate(chain):
            _, X_LP = fixed_to(joint.parent_body().index())      # link i−1 (or W) to P
            X_LF[i] = (X_LP @ joint.frame_on_parent().GetFixedPoseInBodyFrame()
                       ).GetAsMatrix4()
            X_ML[i] = joint.frame_on_child().GetFixedPoseInBodyFrame().inverse(
                ).GetAsMatrix4()
            axis[i] = (joint.translation_axis() if isinstance(joint, PrismaticJoint)
                       else joint.revolute_axis())
        mass, moment = np.zeros(n), np.zeros((n, 3))
        for index in (BodyIndex(b) for b in range(plant.num_bodies())):
            if index == world:
                continue
            body_ = plant.get_body(index)
            joint, X_CB = fixed_to(index)
            if joint is None:
                continue                               # welded to the world
            i = links.get(joint.child_body().index())
            if i is None:
                raise _Unsupported(f"body {body_.name()} moves with a joint off the chain")
            inertia = body_.CalcSpatialInertiaInBodyFrame(context)
            m = inertia.get_mass()
            mass[i] += m
            moment[i] += m * (X_CB @ inertia.get_com())
        com = np.divide(moment, mass[:, None], out=np.zeros_like(moment),
                        where=mass[:, None] > 0)
    except _Unsupported as e:
        return None, str(e)
    return SerialChain(
        position_index=np.array([j.position_start() for j in chain], dtype=np.int64),
        velocity_index=np.array([j.velocity_start() for j in chain], dtype=np.int64),
        prismatic=np.array([isinstance(j, PrismaticJoint) for j in chain]),
        X_LF=X_LF, axis_F=axis, X_ML=X_ML, X_LE=X_LE.GetAsMatrix4(), mass=mass,
        com_L=com, gravity=np.asarray(plant.gravity_field().gravity_vector(), dtype=float),
    ), ""


class _Unsupported(Exception):
    pass
