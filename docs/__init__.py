"""The documentation pages, shipped in the wheel as ``derail.docs`` so that a report can
carry the pages it links (``derail._data.DOCS`` is the folder)."""
