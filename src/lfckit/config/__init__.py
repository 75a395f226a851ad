"""Input files: case files (:mod:`lfckit.config.case`) and sweep files (:mod:`lfckit.config.sweep`)."""
