"""Build fixes for the Jupyter Book 1.x stack (Sphinx 7.4), loaded through
``sphinx.local_extensions`` in ``_config.yml``.

Inline scripts added with ``app.add_js_file(None, body=...)`` after the HTML builder has
started (sphinx-thebe does so from ``env-before-read-docs``) end up twice on every page,
once with ``filename=None`` and once with ``filename=''``. Two copies of
``const THEBE_JS_URL = ...`` are a JavaScript SyntaxError in the browser console.
Sphinx fixed this upstream in 8.2 (sphinx-doc/sphinx#13402), but jupyter-book 1.x
pins ``sphinx~=7.0``; this drops the duplicates from each page's script list.
Remove this extension once the book builds on Sphinx >= 8.2.
"""

from __future__ import annotations


def _script_key(js):
    filename = getattr(js, "filename", js) or ""
    attributes = getattr(js, "attributes", {}) or {}
    return (str(filename), tuple(sorted((k, str(v)) for k, v in attributes.items())))


def _dedupe_scripts(app, pagename, templatename, context, doctree):
    scripts = context.get("script_files")
    if not scripts:
        return
    seen = set()
    unique = []
    for js in scripts:
        key = _script_key(js)
        if key not in seen:
            seen.add(key)
            unique.append(js)
    if len(unique) != len(scripts):
        # In place: the builder restores its own list after each page.
        scripts[:] = unique


def setup(app):
    # Late priority, so scripts added by other html-page-context handlers are seen too.
    app.connect("html-page-context", _dedupe_scripts, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
