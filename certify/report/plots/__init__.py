"""The report's figures: styles and drawing only (matplotlib, SVG, no display).

- :mod:`~certify.report.plots.style`: sizes, rcParams, colours, a new figure;
- :mod:`~certify.report.plots.output`: figures to SVG bytes, reproducibly;
- :mod:`~certify.report.plots.planar`: x-y regions (x-y motion and slices of x-y-z sets);
- :mod:`~certify.report.plots.axis`: one-axis motion, bars along the axis and the
  tension bound beneath;
- :mod:`~certify.report.plots.volume`: x-y-z motion, slices in 3-D and area against depth.

Plotting functions follow the python-control / shapely convention: they take
data (certified sets, answers, facts' records), draw on ``ax`` (a new figure
when ``ax`` is None) and return the axes (or the figure).  Which figures a
report has, and what they are drawn from, is the report view's choice
(:mod:`certify.report.view`).  matplotlib is imported only when something is
drawn, and pyplot never (no global state, no GUI backend).
"""
