"""
Reading charts and judging water.

``chart`` holds the chart values (features by S-57 object class, what identifies each cell). ``reader`` is
the only module in usvmission that imports GDAL (through pyogrio): S-57 cells with their updates, exchange
sets, folders, GeoPackage and GeoJSON. ``catalogue`` picks the files to read (exchange-set catalogues with
their CRCs, update gaps, editions, age); ``quilt`` lets the most detailed cell govern where cells overlap;
``rules`` says what an ECDIS route check treats as unsafe (structures, soundings, overhead clearance, areas
with special conditions by an area policy, traffic lanes, zones of confidence); ``navigable`` turns a chart
into navigable water for a vessel with shapely; ``watch`` checks live positions against it.
May import: ``errors``, ``geo``, ``vessel``, ``units``; nothing else of usvmission.
"""
