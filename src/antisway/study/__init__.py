"""Studies, figures and reports built on the library (the only place matplotlib is used)."""
