"""Provenance of every page: which hbrake, commit and lock file executed its outputs.

Two halves, one module (``book/_ext`` is on ``sys.path`` for the Sphinx build; the
``make notebooks`` recipe runs it as a script):

* Recording. ``python book/_ext/provenance.py snapshot`` prints, as JSON, the installed
  hbrake's version, the git commit of the tree (``HEAD``, with ``-dirty`` appended when a
  tracked file differs from it) and the SHA-256 of ``requirements.lock``. ``make
  notebooks`` takes this snapshot *before* it executes the notebooks (executing them
  rewrites them, which would make every tree "dirty") and passes it to
  ``strip_execution_metadata.py --provenance FILE``, which stores it in each notebook's
  metadata under :data:`KEY`. nbval compares outputs only, so the stored outputs stay
  comparable.
* Rendering. As a Sphinx extension (``sphinx.local_extensions`` in ``_config.yml``) it adds
  a line at the end of each page's body: for a notebook, the provenance stored in it
  (or that none is stored yet); for a Markdown page, which has no stored outputs, the
  provenance of the build itself (the API reference is generated from the hbrake that
  builds the book).
"""

from __future__ import annotations

import hashlib
import html
import json
import pathlib
import sys
from importlib import metadata

from hbrake._provenance import git_label

KEY = "hbrake_provenance"
"""Key of the provenance record in a notebook's metadata."""

FIELDS = ("hbrake_version", "git_commit", "lock_sha256")
"""The record's fields, in display order."""

STYLE = "margin-top: 2em; font-size: 0.8em; color: var(--pst-color-text-muted, #6c757d)"
"""Inline style of the line (small, muted; no stylesheet to ship)."""

ROOT = pathlib.Path(__file__).resolve().parents[2]
LOCK = ROOT / "requirements.lock"


def git_commit(root: pathlib.Path = ROOT) -> str:
    """``HEAD``'s full hash, ``-dirty`` appended if a tracked file has uncommitted changes.

    ``"unknown"`` outside a git work tree (e.g. an unpacked source archive). The one
    implementation is :func:`hbrake._provenance.git_label` (the sweeps' manifests use the same
    check).
    """
    return git_label(root)


def lock_sha256(lock: pathlib.Path = LOCK) -> str:
    """SHA-256 (hex) of the lock file's bytes; ``"unknown"`` if it is missing."""
    try:
        return hashlib.sha256(lock.read_bytes()).hexdigest()
    except OSError:
        return "unknown"


def hbrake_version() -> str:
    """Version of the installed hbrake distribution; ``"unknown"`` if none is installed."""
    try:
        return metadata.version("hbrake")
    except metadata.PackageNotFoundError:
        return "unknown"


def snapshot(root: pathlib.Path = ROOT) -> dict[str, str]:
    """The provenance record of the current environment and tree."""
    return {
        "hbrake_version": hbrake_version(),
        "git_commit": git_commit(root),
        "lock_sha256": lock_sha256(root / "requirements.lock"),
    }


def record(nb, prov: dict[str, str]) -> None:
    """Store ``prov`` (the fields of :data:`FIELDS`) in the notebook node ``nb``'s metadata."""
    missing = [f for f in FIELDS if not prov.get(f)]
    if missing:
        raise ValueError(f"provenance record lacks {', '.join(missing)}")
    nb.metadata[KEY] = {f: str(prov[f]) for f in FIELDS}


def read_notebook(path: pathlib.Path) -> dict[str, str] | None:
    """The provenance stored in the notebook at ``path`` (plain JSON read), or ``None``."""
    with open(path, encoding="utf-8") as f:
        prov = json.load(f).get("metadata", {}).get(KEY)
    if not isinstance(prov, dict) or not all(isinstance(prov.get(k), str) for k in FIELDS):
        return None
    return prov


def _short_commit(commit: str) -> str:
    base, dirty, _ = commit.partition("-dirty")
    return (base[:12] if len(base) == 40 else base) + ("-dirty" if dirty else "")


def render(prov: dict[str, str] | None, *, executed: bool) -> str:
    """The provenance line as HTML.

    ``executed``: the page is a notebook whose stored outputs ``prov`` describes (``None``:
    nothing recorded); otherwise ``prov`` is the build's own snapshot.
    """
    if prov is None:
        text = (
            "Stored outputs: provenance not recorded (executed before <code>make notebooks</code> "
            "recorded it)."
        )
    else:
        lead = "Stored outputs executed with" if executed else "No stored outputs; built with"
        commit, lock = prov["git_commit"], prov["lock_sha256"]
        text = (
            f"{lead} hbrake <code>{html.escape(prov['hbrake_version'])}</code>, "
            f'commit <code title="{html.escape(commit)}">{html.escape(_short_commit(commit))}</code>, '
            f'<code>requirements.lock</code> SHA-256 <code title="{html.escape(lock)}">'
            f"{html.escape(lock[:12])}</code>."
        )
    return f'\n<p class="hbrake-provenance" style="{STYLE}">{text}</p>\n'


def _add_to_page(app, pagename, templatename, context, doctree):
    if doctree is None or "body" not in context:
        return
    src = pathlib.Path(app.env.doc2path(pagename))
    if src.suffix == ".ipynb":
        line = render(read_notebook(src), executed=True)
    else:
        if not hasattr(app, "_hbrake_provenance"):
            app._hbrake_provenance = snapshot(pathlib.Path(app.srcdir))
        line = render(app._hbrake_provenance, executed=False)
    context["body"] += line


def setup(app):
    app.connect("html-page-context", _add_to_page)
    return {"parallel_read_safe": True, "parallel_write_safe": True}


def main(argv: list[str]) -> int:
    if argv == ["snapshot"]:
        print(json.dumps(snapshot(), indent=1))
        return 0
    print("usage: provenance.py snapshot", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
