"""mkdocs hooks (mkdocs.yml `hooks:`): the docstrings' Sphinx roles (:class:`~a.b.C`, :func:`f`,
:meth:, :mod:, :data:, :attr:), which mkdocstrings' Markdown leaves as they are, shown as the
code they name (the last part of a ``~`` name, as Sphinx shows it)."""

from __future__ import annotations

import re

ROLE = re.compile(r":(?:class|func|meth|mod|data|attr|exc):<code>(~?)([\w.]+)(\(\))?"
                  r"(?:\s*&lt;[\w.]+&gt;)?</code>")  # `Title <target>`: the title shown


def _code(m: re.Match) -> str:
    name = m.group(2).rsplit(".", 1)[-1] if m.group(1) else m.group(2)
    return f"<code>{name}{m.group(3) or ''}</code>"


def on_page_content(html: str, **kwargs) -> str:
    return ROLE.sub(_code, html)
