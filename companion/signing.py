"""MAVLink 2 message signing: the key file format and switching signing on for a connection.

A key file holds, once stripped, either 64 hexadecimal characters (the 32-byte secret
key itself) or a passphrase whose SHA-256 is the key, as MAVProxy's ``signing setup
PASSPHRASE`` derives it. Used by the companion and by the SITL bridge alike.
"""

from __future__ import annotations

import hashlib
import re
import sys
from pathlib import Path
from typing import Any

_HEX_KEY = re.compile(r"[0-9a-fA-F]{64}")


class SigningError(ValueError):
    """The key file is unreadable or empty, or the connection cannot sign."""


def key_from_text(text: str) -> bytes:
    text = text.strip()
    if not text:
        raise SigningError("signing key is empty")
    if _HEX_KEY.fullmatch(text):
        return bytes.fromhex(text)
    return hashlib.sha256(text.encode("utf-8")).digest()


def load_signing_key(path: str | Path) -> bytes:
    """The 32-byte secret key from a key file."""
    try:
        text = Path(path).read_text()
    except OSError as err:
        raise SigningError(f"cannot read signing key file {path}: {err.strerror}") from None
    try:
        return key_from_text(text)
    except SigningError as err:
        raise SigningError(f"{path}: {err}") from None


def wire_protocol(mav_connection: Any) -> str:
    """The MAVLink version ("1.0" or "2.0") a pymavlink connection speaks."""
    return getattr(sys.modules[type(mav_connection.mav).__module__], "WIRE_PROTOCOL_VERSION", "1.0")


def enable_signing(mav_connection: Any, key: bytes, link_id: int = 0, sign_outgoing: bool = True,
                   accept_unsigned: bool = False) -> None:
    """Sign what ``mav_connection`` (a pymavlink mavfile) sends; drop unsigned input.

    With ``accept_unsigned`` False only correctly signed messages are accepted, except
    RADIO_STATUS, which radios inject unsigned.
    """
    if len(key) != 32:
        raise SigningError(f"a signing key is 32 bytes, got {len(key)}")
    if wire_protocol(mav_connection) != "2.0":
        raise SigningError("signing needs MAVLink 2 (set MAVLINK20=1 before importing pymavlink)")
    radio_status = getattr(sys.modules[type(mav_connection.mav).__module__], "MAVLINK_MSG_ID_RADIO_STATUS", 109)

    def allow_unsigned(_mav: Any, msg_id: int) -> bool:
        return accept_unsigned or msg_id == radio_status

    mav_connection.setup_signing(key, sign_outgoing=sign_outgoing, allow_unsigned_callback=allow_unsigned,
                                 link_id=link_id)
