"""A safe XML parse for the XML readers (CommonRoad, Bench-MR SVG): lxml without DTD loading,
entity resolution or network, and document type declarations refused before any parse.

An XML document can declare entities in its ``<!DOCTYPE ... [ ]>`` internal subset that expand
exponentially ("billion laughs") or name other files and URLs (external entities).  No map file
needs them, so a DOCTYPE with an internal subset is refused from the raw bytes, before lxml (or
the library reading the file afterwards) sees it; ``allow_external_doctype`` lets a bare
``<!DOCTYPE svg PUBLIC ...>`` line pass, as SVG editors write (its DTD is never loaded).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from nhplan.errors import MapFormatError

if TYPE_CHECKING:
    from lxml import etree

__all__ = ["element_path", "local_name", "parse_xml"]

_DOCTYPE = b"<!DOCTYPE"


def _refuse(src: str, line: int | None) -> MapFormatError:
    return MapFormatError(
        "XML document type declarations (<!DOCTYPE ...>) are refused: their entities can "
        "expand into huge documents (\"billion laughs\") or read other files, and map files "
        "need none",
        source=src, line=line,
    )


def parse_xml(data: bytes, src: str, *, allow_external_doctype: bool = False) -> etree._Element:
    """The root element of ``data``; bad XML and DOCTYPEs are a one-line ``MapFormatError``.

    Examples
    --------
    >>> parse_xml(b"<svg><path d='m 0,0 1,0 0,1 z'/></svg>", "w.svg").tag
    'svg'
    >>> parse_xml(b"<svg><path></svg>", "w.svg")
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: w.svg:1: XML syntax error: Opening and ending tag mismatch:
    path line 1 and svg...
    >>> parse_xml('<!DOCTYPE a [<!ENTITY b "c">]><a>&b;</a>'.encode("utf-16"), "a.xml")
    Traceback (most recent call last):
    ...
    nhplan.errors.MapFormatError: a.xml: XML document type declarations (<!DOCTYPE ...>) are
    refused: their entities can expand into huge documents ("billion laughs") or read other
    files, and map files need none
    """
    from lxml import etree

    at = data.find(_DOCTYPE)
    if at >= 0:
        end = data.find(b">", at)
        internal = b"[" in data[at : end if end >= 0 else len(data)]
        if internal or not allow_external_doctype:
            raise _refuse(src, data.count(b"\n", 0, at) + 1)
    parser = etree.XMLParser(
        resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False,
        remove_comments=True, remove_pis=True,
    )
    try:
        root = etree.fromstring(data, parser)
    except etree.XMLSyntaxError as err:
        msg = " ".join(str(err.msg or err).split())[:100]
        raise MapFormatError(f"XML syntax error: {msg}", source=src, line=err.lineno) from None
    except (ValueError, TypeError) as err:  # e.g. an encoding lxml cannot use
        raise MapFormatError(f"cannot parse XML ({err})", source=src) from None
    if root is None:
        raise MapFormatError("no XML content", source=src)
    info = root.getroottree().docinfo  # a declaration the byte scan missed (UTF-16 text)
    dtd = info.internalDTD
    if (dtd is not None and any(True for _ in dtd.iterentities())) or (
        info.doctype and not allow_external_doctype
    ):
        raise _refuse(src, None)
    return root


def local_name(tag: object) -> str:
    """A tag without its ``{namespace}``.

    Examples
    --------
    >>> local_name("{http://www.w3.org/2000/svg}path"), local_name("point")
    ('path', 'point')
    """
    text = str(tag)
    return text.rsplit("}", 1)[-1] if text.startswith("{") else text


def element_path(el: etree._Element) -> str:
    """A field name for an element: its tag path below the root, with IDs.

    Examples
    --------
    >>> root = parse_xml(b"<r><obstacle id='4'><shape><circle/></shape></obstacle></r>", "r")
    >>> element_path(root.find("obstacle/shape/circle"))
    'obstacle[id=4].shape.circle'
    """
    parts: list[str] = []
    node: etree._Element | None = el
    while node is not None and node.getparent() is not None:
        tag = local_name(node.tag)
        ident = node.get("id")
        parts.append(f"{tag}[id={ident}]" if ident is not None else tag)
        node = node.getparent()
    return ".".join(reversed(parts)) or local_name(el.tag)
