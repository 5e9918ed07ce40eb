"""
Reading charts and judging water.

``reader`` is the only module in usvmission that imports GDAL (through pyogrio): S-57 cells with their
updates, folders, GeoPackage and GeoJSON. ``navigable`` turns a chart into navigable water for a vessel
with shapely; ``watch`` checks live positions against it. May import: ``errors``, ``geo``, ``vessel``, ``units``; nothing else of usvmission.
"""
