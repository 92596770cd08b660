"""Read an LMS zip safely into a scratch folder.

The zip comes from outside (an LMS, or students through it), so it is read
defensively: members whose name is absolute or climbs out with ``..`` are
skipped, as are links, encrypted members, ``__MACOSX/`` and AppleDouble
``._*`` files; only ``.py`` files are written with content (each capped just
past the grader's 1 MiB source limit, so an oversized one is still reported
as oversized), every other file becomes an empty placeholder (its name is
all discovery needs); and the member count and total bytes are capped, so a
zip bomb costs nothing.
"""

from __future__ import annotations

import stat
import zipfile
from pathlib import Path, PurePosixPath

from .submission import MAX_SOURCE_BYTES, InputError

MAX_MEMBERS = 20_000
MAX_TOTAL_BYTES = 512 * 1024 * 1024
SKIPPED_PARTS = {"__MACOSX"}


def extract_zip(path: Path, dest: Path, warnings: list[str]) -> Path:
    """Extract ``path`` into ``dest`` (see the module doc); return the folder to read.

    When the zip holds a single top folder (``submissions/...``), that folder
    is returned, so the layout below it is recognised.
    """
    try:
        with zipfile.ZipFile(path) as archive:
            members = archive.infolist()
            if len(members) > MAX_MEMBERS:
                raise InputError(f"{path}: {len(members)} members; the limit is {MAX_MEMBERS}")
            _extract_all(archive, members, dest, warnings, path)
    except (zipfile.BadZipFile, OSError) as error:
        raise InputError(f"{path}: not a readable zip ({error})") from None
    return _single_top_folder(dest)


def _extract_all(archive: zipfile.ZipFile, members, dest: Path, warnings: list[str],
                 path: Path) -> None:
    dest.mkdir(parents=True, exist_ok=True)
    total = 0
    for info in members:
        relative = safe_member_path(info.filename)
        if relative is None:
            warnings.append(f"skipped {path}:{info.filename}: unsafe name")
            continue
        if _skipped(relative) or _is_link(info):
            continue
        target = dest.joinpath(*relative.parts)
        if info.is_dir():
            target.mkdir(parents=True, exist_ok=True)
            continue
        if info.flag_bits & 0x1:
            warnings.append(f"skipped {path}:{info.filename}: encrypted")
            continue
        total += _write_member(archive, info, target, relative)
        if total > MAX_TOTAL_BYTES:
            raise InputError(f"{path}: more than {MAX_TOTAL_BYTES >> 20} MiB of sources")


def _write_member(archive: zipfile.ZipFile, info: zipfile.ZipInfo, target: Path,
                  relative: PurePosixPath) -> int:
    target.parent.mkdir(parents=True, exist_ok=True)
    data = b""
    if relative.suffix == ".py":
        # read() with a bound: the header's sizes may lie, the bytes cannot.
        with archive.open(info) as member:
            data = member.read(MAX_SOURCE_BYTES + 1)
    target.write_bytes(data)
    return len(data)


def safe_member_path(name: str) -> PurePosixPath | None:
    """The member's path relative to the extraction folder, or None if unsafe.

    Windows zips may use backslashes; both separators are honoured, so
    ``..\\..\\x`` is caught too.
    """
    parts = [p for p in name.replace("\\", "/").split("/") if p not in ("", ".")]
    if not parts or name.startswith(("/", "\\")) or ":" in parts[0]:
        return None
    if any(part == ".." for part in parts):
        return None
    return PurePosixPath(*parts)


def _skipped(relative: PurePosixPath) -> bool:
    return any(p in SKIPPED_PARTS for p in relative.parts) or relative.name.startswith("._")


def _is_link(info: zipfile.ZipInfo) -> bool:
    return stat.S_ISLNK(info.external_attr >> 16)


def _single_top_folder(dest: Path) -> Path:
    entries = [p for p in dest.iterdir() if not p.name.startswith(".")]
    if len(entries) == 1 and entries[0].is_dir():
        return entries[0]
    return dest
