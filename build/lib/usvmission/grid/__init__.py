"""
The environment model: even-r hex and square grids, exact labelling (rasterising), eq. (2) weights.

``hexgrid`` and ``squaregrid`` (layout, coordinates), ``raster`` (numba labelling kernels), ``costs``
(labels and weights), ``model`` (a chart + vessel + grid -> an immutable model in a local metric frame).
May import: ``charts``, ``errors``, ``geo``, ``units``, ``vessel``. Never GDAL, pymavlink or a CLI library.
"""
