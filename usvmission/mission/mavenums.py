"""MAVLink enums used by the mission model and the link, by name (values from common.xml)."""

from __future__ import annotations

from enum import IntEnum


class MavCmd(IntEnum):
    """MAV_CMD values of the mission items we write or read."""

    NAV_WAYPOINT = 16
    NAV_LOITER_UNLIM = 17
    NAV_LOITER_TURNS = 18
    NAV_LOITER_TIME = 19
    NAV_RETURN_TO_LAUNCH = 20
    DO_SET_MODE = 176
    DO_JUMP = 177
    DO_CHANGE_SPEED = 178
    DO_SET_RELAY = 181
    DO_SET_SERVO = 183
    DO_SET_CAM_TRIGG_DIST = 206
    DO_SET_MISSION_CURRENT = 224
    COMPONENT_ARM_DISARM = 400
    MISSION_START = 300
    REQUEST_MESSAGE = 512
    PREFLIGHT_REBOOT_SHUTDOWN = 246
    NAV_FENCE_RETURN_POINT = 5000
    NAV_FENCE_POLYGON_VERTEX_INCLUSION = 5001
    NAV_FENCE_POLYGON_VERTEX_EXCLUSION = 5002
    NAV_FENCE_CIRCLE_INCLUSION = 5003
    NAV_FENCE_CIRCLE_EXCLUSION = 5004
    NAV_RALLY_POINT = 5100


class MavMsgId(IntEnum):
    """MAVLink message ids asked for by MAV_CMD_REQUEST_MESSAGE."""

    GLOBAL_POSITION_INT = 33


class MavFrame(IntEnum):
    """MAV_FRAME values."""

    GLOBAL = 0
    MISSION = 2
    GLOBAL_RELATIVE_ALT = 3
    GLOBAL_INT = 5
    GLOBAL_RELATIVE_ALT_INT = 6
    GLOBAL_TERRAIN_ALT = 10
    GLOBAL_TERRAIN_ALT_INT = 11

    def non_int(self) -> MavFrame:
        """The non-INT variant ArduPilot reports on download."""
        return {MavFrame.GLOBAL_INT: MavFrame.GLOBAL, MavFrame.GLOBAL_RELATIVE_ALT_INT: MavFrame.GLOBAL_RELATIVE_ALT,
                MavFrame.GLOBAL_TERRAIN_ALT_INT: MavFrame.GLOBAL_TERRAIN_ALT}.get(self, self)


class MissionType(IntEnum):
    """MAV_MISSION_TYPE."""

    MISSION = 0
    FENCE = 1
    RALLY = 2
    ALL = 255


class MissionResult(IntEnum):
    """MAV_MISSION_RESULT, carried by MISSION_ACK."""

    ACCEPTED = 0
    ERROR = 1
    UNSUPPORTED_FRAME = 2
    UNSUPPORTED = 3
    NO_SPACE = 4
    INVALID = 5
    INVALID_PARAM1 = 6
    INVALID_PARAM2 = 7
    INVALID_PARAM3 = 8
    INVALID_PARAM4 = 9
    INVALID_PARAM5_X = 10
    INVALID_PARAM6_Y = 11
    INVALID_PARAM7 = 12
    INVALID_SEQUENCE = 13
    DENIED = 14
    OPERATION_CANCELLED = 15


class MavResult(IntEnum):
    """MAV_RESULT, carried by COMMAND_ACK."""

    ACCEPTED = 0
    TEMPORARILY_REJECTED = 1
    DENIED = 2
    UNSUPPORTED = 3
    FAILED = 4
    IN_PROGRESS = 5
    CANCELLED = 6


class MavType(IntEnum):
    """MAV_TYPE values we care about."""

    GENERIC = 0
    GCS = 6
    GROUND_ROVER = 10
    SURFACE_BOAT = 11


class MavParamType(IntEnum):
    """MAV_PARAM_TYPE values we use."""

    REAL32 = 9


class MavAutopilot(IntEnum):
    """MAV_AUTOPILOT values we care about."""

    GENERIC = 0
    ARDUPILOTMEGA = 3
    INVALID = 8
    PX4 = 12


class RoverMode(IntEnum):
    """ArduPilot Rover custom modes."""

    MANUAL = 0
    ACRO = 1
    STEERING = 3
    HOLD = 4
    LOITER = 5
    FOLLOW = 6
    SIMPLE = 7
    AUTO = 10
    RTL = 11
    SMART_RTL = 12
    GUIDED = 15
    INITIALISING = 16


class MavState(IntEnum):
    """MAV_STATE: the ``system_status`` of a HEARTBEAT."""

    UNINIT = 0
    BOOT = 1
    CALIBRATING = 2
    STANDBY = 3
    ACTIVE = 4
    CRITICAL = 5
    EMERGENCY = 6
    POWEROFF = 7
    FLIGHT_TERMINATION = 8


#: Heartbeat states in which a vehicle is still starting up (ArduPilot answers uploads with NO_SPACE then).
NOT_READY_STATES = (MavState.BOOT, MavState.CALIBRATING)
#: MAV_SYS_STATUS_PREARM_CHECK in SYS_STATUS's sensor bits: present and enabled while the autopilot runs its arming
#: checks, healthy once they pass (ArduPilot sets it from its periodic pre-arm checks).
MAV_SYS_STATUS_PREARM_CHECK = 0x10000000
#: GPS_RAW_INT fix_type of a 3D fix.
GPS_FIX_3D = 3


class MissionState(IntEnum):
    """MISSION_STATE of MISSION_CURRENT."""

    UNKNOWN = 0
    NO_MISSION = 1
    NOT_STARTED = 2
    ACTIVE = 3
    PAUSED = 4
    COMPLETE = 5
