"""Interactive figures as plotly figure specs: plain dicts ``{"data", "layout", "frames"}`` that
the browser renders with plotly.js (the report writes them into report.html; numpy arrays in
them are sent as typed arrays). Building a spec never renders anything in Python.

- ``workspace``: the DWWIKP map as an IKPI-coloured point cloud with a U_min-floor slider and
  section planes, the planned paths, start, goal and obstacles;
- ``arm``: the arm's links animated along the adjustment stages and each trajectory;
- ``series``: the lock-angle curve, joint series with their limits, IKPI along each path.
"""
