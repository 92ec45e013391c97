"""One module per section of a study report, each exposing ``run(config, context) -> SectionResult``.

The protocol every section's ``run`` follows:

Parameters
----------
config : StudyConfig
    The study (:mod:`studies.study.config`).
context : StudyContext
    The output directory, flags, controllers and shared cache (:mod:`studies.study.runner`).

Returns
-------
SectionResult
    The section's text, tables, figures, claims and data for results.json
    (:mod:`studies.study.report_model`).
"""
