"""What every control of a live run shares: its state in the Context, its changes on
one output port, and its poll of the page."""

import typing

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus

from tjhic_drake.leaf_system import PythonLeafSystem
from tjhic_drake.run.live.live_config import LiveConfig, poll_every


class LiveControl(PythonLeafSystem):
    """A control of a live run (tjhic_drake.run.live): every ``live.poll_period`` (a
    control tick t_k: live_config.poll_every) it reads its widgets (:meth:`read`);
    when that differs from the last reading, :meth:`changed` turns the changes so far
    into new ones (a tuple, replaced whole: the CTGM memoizes by identity). Its state,
    (changes, the last reading, the user's changes with their times), is abstract state
    of the Context; the changes leave on the output port ``name``.
    """

    def __init__(self, name: str, first_reading, config: LiveConfig,
                 control_period: float):
        super().__init__()
        self._T = control_period
        self._state = self.DeclareAbstractState(AbstractValue.Make(
            ((), first_reading, ())))
        self.DeclareAbstractOutputPort(
            name, lambda: AbstractValue.Make(()), self._calc_changes,
            {self.abstract_state_ticket(self._state)})
        self.DeclarePeriodicUnrestrictedUpdateEvent(poll_every(config, control_period),
                                                    0.0, self._poll)

    def read(self):
        """The widgets' reading now (compared with the last one by ==)."""
        raise NotImplementedError

    def changed(self, changes: tuple, last, t: float, reading
                ) -> typing.Tuple[tuple, "tuple | None"]:
        """(the changes after ``reading`` at ``t``, the user's change to record or
        None), the last reading being ``last``."""
        raise NotImplementedError

    def changes(self, context) -> tuple:
        """The changes so far (the TaskConfig field the control writes)."""
        return context.get_abstract_state(self._state).get_value()[0]

    def user_changes(self, context) -> tuple:
        """Each change the user made, with its time (metrics.json's live_changes)."""
        return context.get_abstract_state(self._state).get_value()[2]

    def _calc_changes(self, context, output) -> None:
        output.set_value(self.changes(context))

    def _poll(self, context, state) -> EventStatus:
        changes, last, user = context.get_abstract_state(self._state).get_value()
        reading = self.read()
        if reading == last:
            return EventStatus.DidNothing()
        changes, made = self.changed(changes, last, context.get_time(), reading)
        state.get_mutable_abstract_state(self._state).set_value(
            (changes, reading, user + ((made,) if made is not None else ())))
        return EventStatus.Succeeded()
