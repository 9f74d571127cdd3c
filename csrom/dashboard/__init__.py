"""Logic of the Streamlit dashboard (``app/``): everything the pages need, testable without a UI.

Modules: ``config`` (folders from the environment), ``query`` (form parsing, result text,
trust badge), ``plots`` (chart data and Altair charts), ``jobs`` / ``fe_job`` (background FE
runs into the training store and the refit), ``data`` (training-data table), ``quality``
(model cards and cross-validation), ``accuracy`` (accuracy-cost table), ``launch``
(``csrom app``). See docs/app.md.
"""
