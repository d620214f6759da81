"""Sphinx configuration: the API reference from the numpydoc docstrings, and the guide."""
from importlib.metadata import version as _version

project = "antisway"
author = "the antisway authors"
release = _version("antisway")
version = release

extensions = ["sphinx.ext.autodoc", "sphinx.ext.mathjax", "numpydoc", "sphinx_gallery.gen_gallery"]
# examples/plot_*.py run in the build and become the gallery (their figures and output);
# a failing example fails the build
sphinx_gallery_conf = {
    "examples_dirs": "../examples",
    "gallery_dirs": "gallery",
    "filename_pattern": r"/plot_",
    "ignore_pattern": r"hoisting_comparison\.py",  # the full table; plot_03 draws it
    "within_subsection_order": "FileNameSortKey",
    "abort_on_example_error": True,
    "download_all_examples": False,
    "show_memory": False,
    "remove_config_comments": True,
    "reset_modules": ("matplotlib",),
}
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # types are in the numpydoc Parameters sections
numpydoc_show_class_members = False
numpydoc_xref_param_type = False
exclude_patterns = ["_build", "gallery/*.ipynb", "gallery/*.py"]
html_theme = "alabaster"
# wide enough for the gallery's code and output lines (100 characters)
html_theme_options = {"page_width": "1240px", "body_max_width": "none", "sidebar_width": "230px"}
copyright = "the antisway authors"
html_static_path = []
nitpicky = False
