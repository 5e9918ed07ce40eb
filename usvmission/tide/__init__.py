"""
Tides: the height of the water above the chart's sounding datum at a time and place.

A tide source is a station's harmonic constituents and datums, as the public repository
``neaps/tide-database`` stores NOAA's (:func:`~usvmission.tide.source.read_tide`), or a CSV of heights
above a named datum. :func:`~usvmission.tide.clock.tide_clock` turns a source and the chart's sounding datum
(S-57 ``DSPM_SDAT``) into a :class:`~usvmission.tide.clock.TideClock`: heights above that datum at any time
of the span it covers. The prediction itself (the one place that imports ``utide``) is
:mod:`usvmission.tide.harmonic`.
"""
