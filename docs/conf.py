"""Sphinx configuration for the scoutplan docs.

Build: ``pip install -e '.[docs]'``, then ``python -m sphinx -W -b html docs docs/_build/html``
(warnings are errors). The gallery (``docs/examples/plot_*.py``) runs at build time on
small built-in scenes only, so a build needs neither the authors' maps nor a network.
"""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")  # the gallery draws headless, in CI too

import scoutplan  # noqa: E402

project = "scoutplan"
author = "the scoutplan authors"
copyright = "the scoutplan authors, MIT licence"
release = version = scoutplan.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",
    "sphinx.ext.mathjax",
    "sphinxarg.ext",
    "sphinx_gallery.gen_gallery",
    "myst_parser",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "README_proposed.md", "examples/README.rst",
                    "**/sg_execution_times.rst"]
templates_path = ["_templates"]

# -- API reference ------------------------------------------------------------------------
# Every name of scoutplan.__all__ gets a page (docs/api.rst lists them; tests/test_docs.py
# checks the list is complete). The pages are generated into docs/generated/.
autosummary_generate = True
autosummary_imported_members = True
autodoc_typehints = "none"  # numpydoc's Parameters sections carry the types
autodoc_default_options = {"members": False}
# numpydoc: the class pages list their members themselves (templates/autosummary/class.rst);
# numpydoc's own member tables would repeat them and warn on dataclass fields.
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# -- Markdown (MyST) ----------------------------------------------------------------------
myst_enable_extensions = ["colon_fence", "deflist"]
myst_heading_anchors = 3

# -- Gallery ------------------------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": "examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "image_scrapers": ("matplotlib",),
    "matplotlib_animations": False,
    "abort_on_example_error": True,
    "show_memory": False,
    "reset_modules": ("matplotlib",),
    "write_computation_times": False,
}

# -- HTML ---------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"scoutplan {release}"
html_static_path: list[str] = []
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
}
html_context = {"default_mode": "light"}
# No network at build time (CI, offline builds): no intersphinx, no remote images.
os.environ.setdefault("MPLBACKEND", "Agg")
