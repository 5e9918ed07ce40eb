"""
Sensor actions at the ends of survey lines: the command items an operator switches a sonar or a camera with.

A line action is written ``NAME,P1[,P2[,P3]]`` (``DO_SET_RELAY,0,1``: relay 0 on; ``DO_SET_SERVO,9,1900``;
``DO_SET_CAM_TRIGG_DIST,5``: a trigger every 5 m). The same text is taken by ``usvmission survey
--line-start/--line-end`` and by a spec's ``[[survey]] line_start / line_end``.
"""

from __future__ import annotations

from dataclasses import dataclass

from usvmission.mission.items import MissionItem
from usvmission.mission.mavenums import MavCmd, MavFrame

#: The commands a line may start and end with, and how many params each takes.
LINE_ACTIONS = {"DO_SET_RELAY": 2, "DO_SET_SERVO": 2, "DO_SET_CAM_TRIGG_DIST": 3}


@dataclass(frozen=True)
class LineAction:
    """One of :data:`LINE_ACTIONS` with its params (missing params are 0)."""

    command: str
    params: tuple[float, ...]

    def item(self) -> MissionItem:
        """The command as a mission item (its seq is set when the mission is numbered)."""
        p = [*self.params, 0.0, 0.0, 0.0][:3]
        return MissionItem(0, MavFrame.MISSION, MavCmd[self.command], param1=p[0], param2=p[1], param3=p[2])


def parse_line_action(text: str) -> LineAction:
    """
    ``NAME,P1[,P2[,P3]]`` as a :class:`LineAction` (``MAV_CMD_`` before the name is allowed).

    Raises
    ------
    ValueError
        An unknown command, a param that is not a number, or too few or many params; the message names the text.
    """
    name, *params = [p.strip() for p in str(text).split(",")]
    name = name.upper().removeprefix("MAV_CMD_")
    if name not in LINE_ACTIONS:
        raise ValueError(f"{text!r}: the command is one of {', '.join(LINE_ACTIONS)}")
    try:
        values = tuple(float(p) for p in params)
    except ValueError:
        raise ValueError(f"{text!r}: its params must be numbers") from None
    if not 1 <= len(values) <= LINE_ACTIONS[name]:
        raise ValueError(f"{text!r}: {name} takes 1 to {LINE_ACTIONS[name]} params")
    return LineAction(name, values)
