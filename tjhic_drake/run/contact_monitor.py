"""The true contact force between the pad and the environment, for logs and metrics.

The controller only sees the wrist sensor (F_e, with its filter, noise and bias). To judge
a run we also want the physical force, straight from Drake's ContactResults.
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.multibody.tree import RigidBody

from tjhic_drake.leaf_system import PythonLeafSystem


class PadContactForce(PythonLeafSystem):
    """f_contact: the force the pad exerts on everything it touches (N, in W): the paper's
    F_e sign, so pressing down on a table gives f_contact,z < 0. It is minus the sum of
    the hydroelastic and point contact forces acting on the pad's body.

    Ports::

        contact_results (abstract, the plant's) ──▶ PadContactForce ──▶ f_contact (3)
    """

    def __init__(self, plant: MultibodyPlant, pad_body: RigidBody):
        super().__init__()
        self._pad_geometries = set(plant.GetCollisionGeometriesForBody(pad_body))
        self._pad_body_index = pad_body.index()
        self._results = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        self.DeclareVectorOutputPort("f_contact", 3, self._calc,
                                     {self._results.ticket()})

    def _calc(self, context, output) -> None:
        results = self._results.Eval(context)
        force_on_pad = np.zeros(3)
        for i in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(i)
            surface = info.contact_surface()
            if surface.id_M() in self._pad_geometries:
                force_on_pad += info.F_Ac_W().translational()
            elif surface.id_N() in self._pad_geometries:
                force_on_pad -= info.F_Ac_W().translational()
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            if info.bodyA_index() == self._pad_body_index:
                force_on_pad -= info.contact_force()   # contact_force() acts on B
            elif info.bodyB_index() == self._pad_body_index:
                force_on_pad += info.contact_force()
        output.SetFromVector(-force_on_pad)
