"""glTF URIs (buffers, images): ``data:`` URIs and relative paths inside the asset's folder only.

glTF 2.0 §3.6.1 lets ``uri`` be a data URI or a URI reference relative to the asset. A loader
that follows every reference can be turned against its user (``../../home/me/.ssh/id_rsa``,
``file:///etc/passwd``, ``http://`` to a tracker), so this module refuses everything else:

* a scheme other than ``data:`` (``file:``, ``http:``, ``C:`` read as a scheme, …);
* an absolute path (``/x``, ``\\\\server\\x``, ``C:/x``) or a ``..`` segment (after
  percent-decoding, RFC 3986 §2.1: ``%2E%2E%2F`` is ``../``), unless it lands in a folder the
  user allowed with ``--allow-dir``;
* a path that resolves outside the folder through a symbolic link (the shared rule of
  :mod:`burnish.scene.confine`, which also allows folders named with ``--allow-dir``, refuses
  anything but a regular file and reads with a size limit).

The reference is split into path, query and fragment before decoding (RFC 3986 §3); the
query and fragment do not name a file and are dropped.
"""

from __future__ import annotations

import base64
import binascii
import os
import re
import urllib.parse
from pathlib import Path

from .confine import ConfinementError, check_file, read_file, roots

# RFC 3986 §3.1: scheme = ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ), then ":".
SCHEME = re.compile(r"^([A-Za-z][A-Za-z0-9+.\-]*):")
# A Windows drive path ("C:/x", "C:\\x"); RFC 3986 would read "C:" as a scheme.
DRIVE = re.compile(r"^[A-Za-z]:[/\\]")
ALLOWED = ("allowed: data: URIs and relative paths inside the asset's folder, or a folder named with "
           "`burnish --allow-dir DIR`")
PREVIEW_CHARS = 80             # longest URI quoted in a message (data URIs can be megabytes)


class UriError(ConfinementError):
    """A URI that is refused or cannot be read; the message says which and why."""


def quote(uri: str) -> str:
    """The URI for a message, shortened and with control characters escaped."""
    text = uri if len(uri) <= PREVIEW_CHARS else uri[:PREVIEW_CHARS - 1] + "…"
    return repr(text)


def is_data_uri(uri: str) -> bool:
    return uri[:5].lower() == "data:"


def decode_data_uri(uri: str) -> tuple[bytes, str]:
    """The bytes and media type of a ``data:`` URI (RFC 2397), base64 or percent-encoded.

    Raises
    ------
    UriError
        No comma, or a payload that is not valid base64.
    """
    header, comma, payload = uri[5:].partition(",")
    if not comma:
        raise UriError(f"data URI {quote(uri)} has no ',' before its data (RFC 2397)")
    parameters = header.split(";")
    media_type = parameters[0].strip().lower()
    if parameters[-1].strip().lower() == "base64":
        # Whitespace may wrap long base64 text; anything else outside the alphabet is an error.
        text = re.sub(r"\s+", "", urllib.parse.unquote(payload))
        try:
            return base64.b64decode(text, validate=True), media_type
        except (binascii.Error, ValueError):
            raise UriError(f"data URI {quote(uri)} does not hold valid base64") from None
    return urllib.parse.unquote_to_bytes(payload), media_type


def resolve_path(uri: str, folder: Path) -> Path:
    """The file a relative URI names, after the checks in the module docstring.

    Parameters
    ----------
    uri : the ``uri`` string from the glTF JSON (not a data URI).
    folder : the folder of the ``.gltf``/``.glb`` file.

    Raises
    ------
    UriError
        The URI is refused (the message says which rule) or names no readable file.
    """
    if not uri:
        raise UriError(f"the uri is empty ({ALLOWED})")
    scheme = SCHEME.match(uri)
    if scheme and not DRIVE.match(uri):
        raise UriError(f"uri {quote(uri)} uses the scheme '{scheme.group(1)}:', which is refused ({ALLOWED})")
    path_part = re.split(r"[?#]", uri, maxsplit=1)[0]
    try:
        decoded = urllib.parse.unquote(path_part, errors="strict")
    except UnicodeDecodeError:
        raise UriError(f"uri {quote(uri)} percent-encodes bytes that are not UTF-8") from None
    if "\0" in decoded:
        raise UriError(f"uri {quote(uri)} contains a NUL character")
    if not decoded.strip("/\\."):
        raise UriError(f"uri {quote(uri)} names the asset's folder, not a file")
    # The rule is where the file lies (burnish.scene.confine): an absolute path or a '..' that
    # lands in a folder the user allowed with --allow-dir is followed; elsewhere it is refused
    # with the reason the spelling gives.
    if decoded.startswith("\\") or DRIVE.match(decoded):   # Windows forms: absolute wherever the asset goes
        raise UriError(f"uri {quote(uri)} is an absolute path, which is refused ({ALLOWED})")
    target = folder / decoded.replace("\\", "/")
    if not any(Path(os.path.abspath(target)).is_relative_to(root) for root in roots(folder)):
        if decoded.startswith("/"):
            raise UriError(f"uri {quote(uri)} is an absolute path, which is refused ({ALLOWED})")
        if ".." in re.split(r"[/\\]", decoded):
            raise UriError(f"uri {quote(uri)} leaves the asset's folder (a '..' segment), which is refused ({ALLOWED})")
    try:
        return check_file(target, folder, name=f"uri {quote(uri)}")
    except ConfinementError as error:
        raise UriError(str(error)) from None


def read_uri(uri: str, folder: Path, *, limit: int, exact: int | None = None) -> bytes:
    """The bytes a buffer or image URI names (a data URI, or a file found by :func:`resolve_path`).

    ``limit``: the most bytes read (the asset's remaining budget), known before reading;
    ``exact``: read only that many (a buffer's ``byteLength``), see :func:`~burnish.scene.confine.read_file`.
    """
    if is_data_uri(uri):
        # base64 holds 3 bytes in 4 characters: the decoded size is known before decoding.
        estimate = len(uri.partition(",")[2]) * 3 // 4
        if estimate > limit:
            raise UriError(f"data URI {quote(uri)} decodes to about {estimate} bytes "
                           f"(allowed: ≤ {limit} bytes, the asset's remaining budget)")
        return decode_data_uri(uri)[0]
    path = resolve_path(uri, folder)
    try:
        return read_file(path, limit, name=f"uri {quote(uri)}", exact=exact)
    except ConfinementError as error:
        raise UriError(str(error)) from None
