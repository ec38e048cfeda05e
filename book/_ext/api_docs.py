"""Autodoc settings for the API reference (``book/api.md``), loaded through
``sphinx.local_extensions`` in ``_config.yml``.

napoleon reads the first line of an attribute's or a module constant's docstring as
Google style's inline ``type: description`` whenever it holds a colon, so
the docstring "Rotor moment of inertia (kg·m²); not in the thesis: an assumption." would render
as *type* "Rotor moment of inertia (kg·m²); not in the thesis" and, under ``-n``, fail the
build with an unresolved ``py:class``. hbrake's docstrings are numpy style: an attribute's
docstring is prose and its type is the annotation. This handler runs before napoleon and
prefixes that first line with an empty type (``": "``), which napoleon removes again, so
the line renders unchanged and napoleon adds no ``:type:``.

It also leaves ``object`` out of the "Bases:" line of plain classes.
"""

from __future__ import annotations

ATTRIBUTE_KINDS = {"attribute", "data", "property"}


def _prose_attribute_docstring(app, what, name, obj, options, lines):
    if what not in ATTRIBUTE_KINDS:
        return
    for i, line in enumerate(lines):
        if line.strip():
            if ":" in line:
                lines[i] = ": " + line
            return


def _drop_object_base(app, name, obj, options, bases):
    # show-inheritance would print "Bases: object" under every plain class.
    bases[:] = [b for b in bases if b is not object]


def setup(app):
    app.setup_extension("sphinx.ext.autodoc")
    # napoleon's own handler has the default priority (500); this one runs first.
    app.connect("autodoc-process-docstring", _prose_attribute_docstring, priority=400)
    app.connect("autodoc-process-bases", _drop_object_base)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
