"""One module per section of a study report; each exposes ``run(config, context) -> SectionResult``."""
