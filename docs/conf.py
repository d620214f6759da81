"""Sphinx configuration: the API reference from the numpydoc docstrings, and the guide."""
from importlib.metadata import version as _version

project = "antisway"
author = "the antisway authors"
release = _version("antisway")
version = release

extensions = ["sphinx.ext.autodoc", "sphinx.ext.mathjax", "numpydoc",
              "matplotlib.sphinxext.plot_directive"]
plot_html_show_source_link = False
plot_html_show_formats = False
plot_formats = [("png", 100)]
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # types are in the numpydoc Parameters sections
numpydoc_show_class_members = False
numpydoc_xref_param_type = False
exclude_patterns = ["_build"]
html_theme = "alabaster"
html_static_path = []
nitpicky = False
