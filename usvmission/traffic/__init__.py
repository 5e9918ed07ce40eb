"""
Other ships: AIS targets, their closest point of approach to our boat, and the traffic a route crosses.

The core (:mod:`~usvmission.traffic.cpa`, :mod:`~usvmission.traffic.targets`,
:mod:`~usvmission.traffic.encounter`) works in a local metric frame on plain values; decoding AIVDM with
``pyais`` lives in :mod:`~usvmission.traffic.aivdm` alone, and a live feed in :mod:`~usvmission.traffic.feed`.
"""
