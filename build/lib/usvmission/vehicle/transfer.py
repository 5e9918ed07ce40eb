"""
Ground-station bridge: upload a mission (with fence and rally), read it back,
compare, and set the vehicle parameters it expects.

ArduPilot truncates its stored mission as soon as an upload starts, so a failed
or mismatched upload is reported as such and says the stored mission may now be
partial.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

from usvmission.errors import (
    LinkError,
    LinkTimeout,
    MissionRejected,
    MissionVerifyError,
)
from usvmission.mission.items import Mission, MissionItem
from usvmission.mission.mavenums import MissionType
from usvmission.vehicle.protocol import MissionPort, TransferParams, download, upload
from usvmission.vehicle.verify import compare

Progress = Callable[[str, int, int], None]


@dataclass(frozen=True)
class UploadReport:
    """What went up and what came back."""

    counts: dict[str, int]
    verified: bool
    acked: dict[str, bool]


def _partial(exc: LinkError, kind: str) -> LinkError:
    note = " - the vehicle's stored mission may now be partial" if kind == "mission" else ""
    if isinstance(exc, LinkTimeout):
        err: LinkError = LinkTimeout(exc.stage + note, exc.retries)
    elif isinstance(exc, MissionRejected):
        err = MissionRejected(exc.result, exc.stage + note)
    else:
        err = LinkError(str(exc) + note)
    return err


def upload_and_verify(
    port: MissionPort,
    mission: Mission,
    fence: bool = True,
    rally: bool = True,
    params: TransferParams = TransferParams(),
    progress: Progress | None = None,
) -> UploadReport:
    """
    Upload mission (and fence, rally), then download each and compare item by item.

    Raises
    ------
    LinkTimeout, MissionRejected
        The transfer failed (the stored mission may be partial).
    MissionVerifyError
        The read-back differs beyond the vehicle's documented normalisation.
    """
    parts: list[tuple[MissionType, tuple[MissionItem, ...]]] = [(MissionType.MISSION, mission.items)]
    if fence:
        parts.append((MissionType.FENCE, mission.fence))
    if rally:
        parts.append((MissionType.RALLY, mission.rally))
    counts = {}
    acked = {}
    for mtype, items in parts:
        kind = mtype.name.lower()
        cb = (lambda done, total, k=kind: progress(f"upload {k}", done, total)) if progress else None
        try:
            acked[kind] = upload(port, items, mtype, params, progress=cb)
            got = download(port, mtype, params)
        except (LinkTimeout, MissionRejected) as exc:
            raise _partial(exc, kind) from None
        diffs = compare(items, got, mtype, home_at_zero=mission.dialect == "ardupilot")
        if diffs:
            more = f" (+{len(diffs) - 1} more)" if len(diffs) > 1 else ""
            note = "; the vehicle's stored mission may now be partial" if kind == "mission" else ""
            raise MissionVerifyError(f"read-back differs: {diffs[0]}{more}{note}")
        counts[kind] = len(items)
    return UploadReport(counts, True, acked)


def mission_from_download(mission: tuple[MissionItem, ...], fence: tuple[MissionItem, ...],
                          rally: tuple[MissionItem, ...]) -> Mission:
    """A Mission from downloaded items (ArduPilot: item 0 is home)."""
    lat, lon = (mission[0].lat_deg, mission[0].lon_deg) if mission else (0.0, 0.0)
    items = tuple(replace(it, seq=k) for k, it in enumerate(mission))
    return Mission(lat, lon, items, fence, rally)
