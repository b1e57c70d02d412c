"""Tables the studies write into the README between marker lines, so that no measured number there is hand-edited."""

from __future__ import annotations


def replace_block(readme: str, begin: str, end: str, body: str) -> None:
    """Replace what lies between the lines `begin` and `end` of the file `readme` by `body`; a SettingError (naming
    --readme) if the file lacks them."""
    with open(readme) as f:
        text = f.read()
    if begin not in text or end not in text:
        from ..errors import SettingError

        raise SettingError("--readme", readme, f"a file with the lines {begin!r} and {end!r}")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    with open(readme, "w") as f:
        f.write(head + begin + "\n" + body + end + tail)


__all__ = ["replace_block"]
